"""``.mat`` tables: MATLAB 5 files written with ``scipy.io.savemat``, read with MATLAB's ``load``
or ``scipy.io.loadmat``.

One variable per column (a column vector); a text column of few values (status, solver ...)
is its ``int8`` codes ``NAME`` and a cellstr of its labels ``NAME_labels`` (in MATLAB:
``status_labels(status + 1)`` is the text); the metadata is JSON text in ``cablewec_meta``.

A MAT 5 file is a 128-byte header and one independent data element per variable: each
variable is written by ``savemat`` on its own, compressed (``miCOMPRESSED``) only where that
shrinks it many times (:func:`cablewec.io.columns.worth_compressing`: coordinates and codes; a
column of WEC values is stored), two at a time (zlib releases the GIL), and the elements follow
one header whose text is fixed (``savemat`` writes the current date into it): the same table
gives the same bytes.
"""

from __future__ import annotations

import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from cablewec._base.atomic import atomic_open
from cablewec.io.columns import LABELS_SUFFIX, META_NAME, coded_entries, decoded, worth_compressing

#: Fixed text of the 116-byte MATLAB 5 file header (the default carries the current date).
MAT_HEADER = b"MATLAB 5.0 MAT-file, written by cablewec"


def _element(name: str, value) -> memoryview:
    """The data element ``savemat`` writes for one variable (the file's bytes after its
    header)."""
    from scipy.io import savemat

    one = io.BytesIO()
    savemat(one, {name: value}, oned_as="column",
            do_compression=worth_compressing(value.encode("utf-8") if isinstance(value, str)
                                             else value))
    return one.getbuffer()[128:]


def write_mat(target: Path, cols: dict[str, np.ndarray], meta: dict | None,
              categories: Mapping[str, Sequence[str]]) -> None:
    """Write the table ``cols`` (and ``meta``) to the ``.mat`` file ``target`` atomically."""
    from concurrent.futures import ThreadPoolExecutor

    from scipy.io import savemat

    mdict: dict = coded_entries(cols, categories, target, labels_as=object)
    if meta is not None:
        mdict[META_NAME] = json.dumps(meta, allow_nan=False)
    empty = io.BytesIO()
    savemat(empty, {})  # the header: its text (with the date) replaced, then version, endian
    parts = [MAT_HEADER.ljust(116, b" "), empty.getbuffer()[116:128]]
    with ThreadPoolExecutor(max_workers=2) as pool:
        parts += pool.map(lambda kv: _element(*kv), mdict.items())
    with atomic_open(target, "wb") as f:
        for part in parts:
            f.write(part)


def _text(v) -> str:
    """One label of a cellstr as ``loadmat`` gives it (an empty text as an empty array)."""
    return v if isinstance(v, str) else "".join(np.atleast_1d(v).astype(str).tolist())


def read_mat(target: Path) -> dict[str, np.ndarray]:
    """The columns of a ``.mat`` table, coded text decoded (for tests and scripts)."""
    from scipy.io import loadmat

    raw = {k: np.atleast_1d(v) for k, v in
           loadmat(target, squeeze_me=True, chars_as_strings=True).items()
           if not k.startswith("__")}
    cols = {}
    for k, v in raw.items():
        base = k.removesuffix(LABELS_SUFFIX)
        labels = base != k and base in raw and raw[base].dtype.kind in "iu"
        if v.dtype.kind == "O" or labels:  # a cellstr (one label: loadmat gives its text)
            v = np.array([_text(s) for s in v.tolist()], dtype=str)
        elif v.dtype.kind == "U":  # a char matrix (text of many values): padded rows
            v = np.char.rstrip(v)
        cols[k] = v
    return decoded(cols)
