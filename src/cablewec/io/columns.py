"""A table's columns, as every writer of :mod:`cablewec.io.output` takes them: validation, the
one categorical (CF flag) encoder, and the one test of whether compressing a column is worth it.

A table is a mapping of column name to a 1-D array, all of one length (one row per entry):
floats, integers, booleans or text. A text column with few distinct values (a status, a
solver, a robot's name) may come as a :class:`Categorical` (codes into labels), which every
format writes exactly as the text it stands for. Every text column is stored by its format as:

* ``.csv`` -- its words;
* ``.npz`` / ``.mat`` -- ``int8`` codes ``NAME`` and the labels ``NAME_labels`` (an array of
  text / a cellstr), ``labels[code]`` being row i's text (:func:`categorical`); a column of
  more than :data:`MAX_LABELS` distinct values as its text;
* ``.nc`` / ``.zarr`` -- integer codes with the CF attributes ``flag_values`` /
  ``flag_meanings`` (:func:`flag_attrs`), as the gridded data sets of
  :mod:`cablewec.io.labelled` hold their status and solver.

The labels of a column are the caller's list (``categories``, in its order) or else the sorted
distinct values present; so a :class:`Categorical` and its text give the same codes.
"""

from __future__ import annotations

import json
import re
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cablewec._base.errors import CablewecError

#: Name of the metadata entry in ``.npz`` and ``.mat`` files.
META_NAME = "cablewec_meta"
#: A text column of at most this many labels is stored as ``int8`` codes (``.npz``, ``.mat``);
#: 127 keeps MATLAB's ``labels(code + 1)`` inside ``int8``.
MAX_LABELS = 127
#: The suffix of the labels entry of a coded column in ``.npz`` and ``.mat``.
LABELS_SUFFIX = "_labels"
#: Compressing is worth its time for data whose sample zlib shrinks at least this many times
#: (grid coordinates, codes: fast); data it barely shrinks (a WEC column's doubles: slow, for
#: little; measured in docs/performance.md) is stored as it is.
COMPRESS_WORTH = 5.0
#: The sample of :func:`worth_compressing`: this many slices of 4 KiB, spread over the data.
_SAMPLE_SLICES = 16
_SLICE = 4096
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


@dataclass(frozen=True, eq=False)
class Categorical:
    """A text column as integer codes into a list of labels: ``labels[codes[i]]`` is row i.

    Written exactly as the text column ``np.array(labels, dtype=str)[codes]`` would be (same
    bytes in every format), without formatting or sorting a string per row.

    >>> c = Categorical(np.array([1, 0, 1]), ("optimal", "infeasible"))
    >>> c.strings().tolist()
    ['infeasible', 'optimal', 'infeasible']
    """

    codes: np.ndarray
    labels: tuple[str, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return np.shape(self.codes)

    def __getitem__(self, rows) -> Categorical:
        return Categorical(self.codes[rows], self.labels)

    def strings(self) -> np.ndarray:
        """The column as text ``(R,)`` (fixed-width unicode, as wide as the longest label)."""
        return np.array(self.labels, dtype=str)[self.codes]


def labels_name(name: str) -> str:
    """The entry holding the labels of the coded column ``name`` (``.npz``, ``.mat``)."""
    return name + LABELS_SUFFIX


def code_dtype(count: int) -> np.dtype:
    """The integer type of codes into ``count`` labels: ``int8``, or ``int32`` past
    :data:`MAX_LABELS`."""
    return np.dtype(np.int8 if count <= MAX_LABELS else np.int32)


def flag_attrs(labels: Sequence[str], dtype=np.int8) -> dict:
    """The CF attributes of codes into ``labels``: ``flag_values`` (0, 1, ...) and
    ``flag_meanings`` (the labels, blanks as ``_``: CF's meanings are words)."""
    return {"flag_values": np.arange(len(labels), dtype=dtype),
            "flag_meanings": " ".join(str(v).replace(" ", "_") for v in labels)}


def decode(codes, labels) -> np.ndarray:
    """Codes back to their text: ``labels[codes]`` (fixed-width unicode)."""
    return np.array([str(v) for v in labels], dtype=str)[np.asarray(codes).astype(np.intp)]


def _checked_labels(found: list[str], given: Sequence[str] | None, name: str,
                    target: Path | None) -> list[str]:
    if given is None:
        return found
    cats = [str(c) for c in given]
    known = set(cats)
    missing = [c for c in found if c not in known]
    if missing:
        raise CablewecError(f"column {name!r} holds {missing[0]!r}, not among its categories",
                            source=None if target is None else str(target))
    return cats


def categorical(col, given: Sequence[str] | None = None, *, name: str = "",
                target: Path | None = None) -> Categorical | None:
    """A text column as codes into its labels, or None for a column that is not text.

    The one encoder of text columns (``.npz``, ``.mat``, ``.nc``, ``.zarr``). The labels are
    ``given`` (every value present must be among them; their order is the codes') or else the
    sorted distinct values present; equal labels of a :class:`Categorical` get one code, labels
    it does not use none. Codes are ``int8`` (``int32`` past :data:`MAX_LABELS` labels).

    >>> c = categorical(np.array(["optimal", "infeasible", "optimal"]))
    >>> c.labels, c.codes.tolist(), c.codes.dtype.name
    (('infeasible', 'optimal'), [1, 0, 1], 'int8')
    """
    if isinstance(col, Categorical):
        codes = np.asarray(col.codes)
        used = np.flatnonzero(np.bincount(codes.ravel(), minlength=len(col.labels)))
        found = sorted({col.labels[i] for i in used.tolist()})
        own = list(col.labels)
    else:
        arr = np.asarray(col)
        if arr.dtype.kind != "U":
            return None
        uniq, inverse = np.unique(arr, return_inverse=True)
        found = own = uniq.tolist()
        codes = inverse.reshape(arr.shape)
    labels = _checked_labels(found, given, name, target)
    dtype = code_dtype(len(labels))
    if own != labels:
        lookup = {c: i for i, c in enumerate(labels)}
        remap = np.array([lookup.get(v, -1) for v in own], dtype=dtype)
        return Categorical(remap[codes], tuple(labels))
    return Categorical(codes.astype(dtype, copy=False), tuple(labels))


def worth_compressing(data) -> bool:
    """Is deflating ``data`` (an array, or bytes) worth its time? The one test of the writers
    (``.npz`` members, ``.mat`` variables): zlib (level 1) must shrink a sample at least
    :data:`COMPRESS_WORTH` times -- 16 slices of 4 KiB spread evenly over the data, so that a
    column whose start differs from the rest (a map's first grid row, all infeasible) is judged
    by all of it."""
    arr = np.asarray(data)
    if arr.dtype.kind == "O":  # a cellstr of labels: small
        return True
    view = memoryview(np.ascontiguousarray(arr).reshape(-1).view(np.uint8))
    n = view.nbytes
    if n == 0:
        return False
    if n <= _SAMPLE_SLICES * _SLICE:
        sample = bytes(view)
    else:
        at = np.linspace(0, n - _SLICE, _SAMPLE_SLICES).astype(np.int64).tolist()
        sample = b"".join(view[a:a + _SLICE] for a in at)
    return len(sample) >= COMPRESS_WORTH * len(zlib.compress(sample, 1))


def coded_entries(cols: Mapping[str, np.ndarray], categories: Mapping[str, Sequence[str]],
                  target: Path, *, labels_as=str) -> dict[str, np.ndarray]:
    """The variables of ``.npz`` and ``.mat`` files for a table's columns: a text column of at
    most :data:`~cablewec.io.columns.MAX_LABELS` labels as its codes and ``NAME_labels``
    (``np.array(labels, dtype=labels_as)``: text, or ``object`` for a MATLAB cellstr); one of
    more labels as its text; any other column as it is."""
    out: dict[str, np.ndarray] = {}
    for name, col in cols.items():
        cat = categorical(col, categories.get(name), name=name, target=target)
        if cat is None:
            out[name] = col
        elif len(cat.labels) <= MAX_LABELS:
            out[name] = cat.codes
            out[labels_name(name)] = np.array(cat.labels, dtype=labels_as)
        else:
            out[name] = col.strings() if isinstance(col, Categorical) else col
    return out


def decoded(raw: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The columns of ``.npz`` or ``.mat`` variables ``raw`` (1-D arrays; labels as text or a
    cellstr): every coded column decoded to its text, its ``NAME_labels`` dropped."""
    out = {}
    for name, v in raw.items():
        if name == META_NAME:
            continue
        labels = raw.get(labels_name(name))
        if labels is not None and np.asarray(v).dtype.kind in "iu":
            out[name] = decode(v, np.atleast_1d(labels).tolist())
            continue
        base = name.removesuffix(LABELS_SUFFIX)
        if base != name and base in raw and np.asarray(raw[base]).dtype.kind in "iu":
            continue  # the labels of the column base
        out[name] = v
    return out


def jsonable(meta: Mapping) -> dict:
    """``meta`` as plain JSON values (a copy), or a :class:`CablewecError`."""
    try:
        return json.loads(json.dumps(dict(meta), allow_nan=False, sort_keys=False))
    except (TypeError, ValueError) as e:
        raise CablewecError(f"metadata is not JSON-serialisable: {e}") from None


def _checked_codes(col: Categorical, name: str, target: Path) -> Categorical:
    codes = np.asarray(col.codes)
    labels = tuple(str(v) for v in col.labels)
    if codes.ndim != 1 or codes.dtype.kind not in "iu":
        raise CablewecError(f"column {name!r}: categorical codes must be 1-D integers",
                            source=str(target))
    if codes.size and (codes.min() < 0 or codes.max() >= len(labels)):
        raise CablewecError(f"column {name!r}: a categorical code is not among its "
                            f"{len(labels)} labels", source=str(target))
    return Categorical(codes, labels)


def check_columns(columns: Mapping[str, np.ndarray], target: Path) -> dict[str, np.ndarray]:
    """The columns of a table as arrays (or :class:`Categorical`), all 1-D of one length, or a
    :class:`CablewecError` naming the column: names a letter then letters, digits or ``_``
    (neither :data:`META_NAME` nor ``NAME_labels`` beside a column ``NAME``: the entry of its
    labels), types float, integer, boolean or text."""
    if not columns:
        raise CablewecError("a table needs at least one column", source=str(target))
    out: dict[str, np.ndarray] = {}
    length = None
    for name, col in columns.items():
        if not isinstance(name, str) or not _NAME_RE.match(name) or name == META_NAME:
            raise CablewecError(f"column name {name!r} must be a letter followed by letters, "
                                f"digits or '_' (and not {META_NAME!r})", source=str(target))
        if isinstance(col, Categorical):
            arr = _checked_codes(col, name, target)  # 1-D integer codes, each a label
        else:
            arr = np.asarray(col)
            if arr.ndim != 1:
                raise CablewecError(f"column {name!r} must be 1-D, got shape {arr.shape}",
                                    source=str(target))
            if arr.dtype.kind == "O":
                arr = arr.astype(str)
            if arr.dtype.kind not in "fiubU":
                raise CablewecError(f"column {name!r} has unsupported type {arr.dtype}",
                                    source=str(target))
        if length is None:
            length = arr.shape[0]
        elif arr.shape[0] != length:
            raise CablewecError(f"column {name!r} has {arr.shape[0]} rows, expected {length}",
                                source=str(target))
        out[name] = arr
    for name in out:
        base = name.removesuffix(LABELS_SUFFIX)
        if base != name and base in out:  # the entry of base's labels in .npz and .mat
            raise CablewecError(f"column name {name!r} is the name of the labels of column "
                                f"{base!r}: rename it", source=str(target))
    return out
