"""Writing result tables (CSV, NPZ, NetCDF, MATLAB, Zarr) atomically and deterministically.

Every file goes through :func:`atomic_path`: it is written to a temporary file in the target's
directory, flushed to disk (``fsync``) and moved over the target with ``os.replace``. An
interrupted write therefore never leaves a truncated target, and an existing target stays untouched
until the new file is complete. The same input gives byte-identical files: no format here records a
timestamp (the MATLAB header's date is replaced by fixed text, zip entries of ``.npz`` carry a
fixed date).

A table is a mapping of column name to a 1-D array, all of one length (one row per entry).
Columns may hold floats, integers, booleans or text (e.g. a status); a text column with few
values may come as a :class:`Categorical` (codes into labels), written exactly as the same text
without formatting every row (a 10^6-row map's statuses). How each format stores them:

* ``.csv`` -- a header row, then one row per entry; floats in the shortest text that reads back
  to the same double (``repr``; written fast by :mod:`cablewec.io.float_text`), NaN as an empty
  field. ``meta`` is not written.
* ``.npz`` -- one array per column (text as a fixed-width unicode array), ``meta`` as JSON in the
  entry ``cablewec_meta``; read with ``numpy.load`` (no pickles).
* ``.nc`` -- NetCDF classic (64-bit offsets). Results over a grid (maps, workspaces,
  comparisons, sweeps: ``write_table(..., dataset=...)``) are written as a gridded CF data set,
  one dimension per axis (:mod:`cablewec.io.gridded`); other tables as one variable per column
  over the dimension ``row``, text columns as integer codes with the CF attributes
  ``flag_values`` / ``flag_meanings``, ``meta`` as global attributes (non-scalar values as
  JSON text).
* ``.zarr`` -- a Zarr directory store holding what ``.nc`` holds (:mod:`cablewec.io.gridded`).
* ``.mat`` -- MATLAB 5 file (``scipy.io.savemat``), one variable per column (text as a char
  matrix), ``meta`` as JSON text in ``cablewec_meta``.
"""

from __future__ import annotations

import contextlib
import contextvars
import io
import json
import math
import os
import re
import tempfile
import zlib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CablewecError, WriteError
from .deflate import (
    MIN_LONG_RUN,
    ZLIB_WORTH,
    bit_view,
    deflate,
    deflate_long_runs,
    deflate_repeats,
    few_runs,
    runs,
    shrink_ratio,
)
from .float_text import float_cells
from .zip_archive import Member, write_zip

SUFFIXES = (".csv", ".npz", ".nc", ".mat", ".zarr")
#: Name of the metadata entry in ``.npz`` and ``.mat`` files.
META_NAME = "cablewec_meta"
#: Fixed text of the 116-byte MATLAB 5 file header (the default carries the current date).
MAT_HEADER = b"MATLAB 5.0 MAT-file, written by cablewec"
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_CSV_CHUNK = 65536
_UNIQUE_SAMPLE = 256
_COMPRESS_SAMPLE = 65536
_COMPRESS_WORTH = 0.8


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


# -- atomic writes ---------------------------------------------------------------------------------
def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # pragma: no cover (platforms without directory fds)
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def _new_file_mode(target: Path) -> int:
    try:
        return os.stat(target).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _check_directory(target: Path) -> Path:
    directory = target.parent
    if not directory.is_dir():
        raise CablewecError(f"directory {str(directory)!r} does not exist", source=str(target))
    if target.is_dir():
        raise CablewecError("is a directory, not a file", source=str(target))
    return directory


def write_failed(target, err: OSError) -> WriteError:
    """The one-line error for an output that could not be written (exit status 1)."""
    why = err.strerror or str(err)
    return WriteError(f"cannot write: {why} (errno {err.errno})" if err.errno else
                      f"cannot write: {why}", source=str(target))


def _temp_prefix(target: Path) -> str:
    return f".{target.name}."


def _new_temporary(target: Path) -> Path:
    """A new empty file ``.NAME.PID.XXXX.tmpSUFFIX`` beside ``target`` (the name
    :func:`remove_stale_temporaries` knows); an operating-system error is the write's one-line
    error (:func:`write_failed`)."""
    try:
        fd, name = tempfile.mkstemp(prefix=f"{_temp_prefix(target)}{os.getpid()}.",
                                    suffix=f".tmp{target.suffix}", dir=target.parent)
        os.close(fd)
    except OSError as e:
        raise write_failed(target, e) from None
    return Path(name)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


def remove_stale_temporaries(target) -> list[Path]:
    """Remove the temporary files that an earlier, killed write of ``target`` left behind.

    Temporary files are named ``.NAME.PID.XXXX.tmpSUFFIX`` beside the target; one whose process
    no longer runs can never be finished (``kill -9`` during the final write) and is deleted.
    Returns the paths removed.
    """
    target = Path(target)
    prefix, suffix = _temp_prefix(target), f".tmp{target.suffix}"
    removed = []
    try:
        names = os.listdir(target.parent)
    except OSError:
        return removed
    for name in names:
        if not (name.startswith(prefix) and name.endswith(suffix)):
            continue
        pid_text = name[len(prefix):].split(".", 1)[0]
        if not pid_text.isdigit() or _pid_alive(int(pid_text)):
            continue
        with contextlib.suppress(OSError):
            os.unlink(target.parent / name)
            removed.append(target.parent / name)
    return removed


@dataclass
class _Staged:
    tmp: Path
    target: Path
    mode: int
    directory: bool = False  # a directory store (.zarr), :mod:`cablewec.io.gridded`

    def discard(self) -> None:
        if self.directory:
            import shutil

            shutil.rmtree(self.tmp, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                os.unlink(self.tmp)

    def commit(self) -> None:
        if self.directory:
            from .gridded import replace_directory

            replace_directory(self.tmp, self.target)
        else:
            os.chmod(self.tmp, self.mode)
            os.replace(self.tmp, self.target)


#: The staging list of the innermost :func:`output_transaction`, or None.
_STAGE: contextvars.ContextVar[list[_Staged] | None] = contextvars.ContextVar(
    "cablewec_output_stage", default=None)


@contextlib.contextmanager
def output_transaction() -> Iterator[None]:
    """Write several outputs all or none.

    Inside the block every :func:`atomic_path` (and so every table and figure writer) writes its
    complete file beside its target but replaces nothing; when the block ends normally every
    target is replaced in turn, and when it raises every temporary file is removed and every
    target is untouched. Checkpoint chunks (``defer=False``) are written at once.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> try:
    ...     with output_transaction():
    ...         atomic_write_bytes(d / "a.txt", b"new")
    ...         raise RuntimeError("the second output failed")
    ... except RuntimeError:
    ...     pass
    >>> sorted(p.name for p in d.iterdir())
    []
    """
    outer = _STAGE.get()
    if outer is not None:  # nested: the outer transaction commits
        yield
        return
    staged: list[_Staged] = []
    token = _STAGE.set(staged)
    try:
        yield
    except BaseException:
        for st in staged:
            st.discard()
        raise
    finally:
        _STAGE.reset(token)
    for i, st in enumerate(staged):
        try:
            st.commit()
        except OSError as e:
            for rest in staged[i:]:
                rest.discard()
            raise write_failed(st.target, e) from None
    for directory in {st.target.parent for st in staged}:
        _fsync_dir(directory)


@contextlib.contextmanager
def atomic_path(path, *, defer: bool = True) -> Iterator[Path]:
    """A temporary path to write in place of ``path``; it replaces ``path`` only on success.

    The temporary file lives in the same directory and keeps the target's suffix (so writers that
    pick a format from the name, like ``matplotlib.figure.Figure.savefig``, work). When the block
    ends normally the file is fsynced and moved over ``path`` with ``os.replace`` -- or, inside an
    :func:`output_transaction` (and ``defer``), when the transaction ends. When it raises
    (including ``KeyboardInterrupt``) the temporary file is removed and ``path`` is untouched. An
    operating-system error (read-only file system, full disk) becomes a :class:`WriteError`
    naming ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("hello")
    >>> (d / "a.txt").read_text()
    'hello'
    """
    target = Path(path)
    directory = _check_directory(target)
    mode = _new_file_mode(target)
    remove_stale_temporaries(target)
    tmp = _new_temporary(target)
    stage = _STAGE.get() if defer else None
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        if stage is not None:
            stage.append(_Staged(tmp, target, mode))
            return
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise write_failed(target, e) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(directory)


@contextlib.contextmanager
def atomic_open(path, mode: str = "wb", **kwargs) -> Iterator[io.IOBase]:
    """Open a file for writing that replaces ``path`` atomically when the block ends normally.

    ``mode`` is ``"wb"`` or ``"w"`` (``kwargs`` go to :func:`open`, e.g. ``encoding``). Use it to
    hand a file object to a writer, e.g. ``fig.savefig(f, format="png")``.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open writes new files: mode must be 'w' or 'wb', got {mode!r}")
    with atomic_path(path) as tmp, open(tmp, mode, **kwargs) as f:
        yield f
        f.flush()


def atomic_write_bytes(path, data: bytes, *, defer: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_path`); returns the path."""
    with atomic_path(path, defer=defer) as tmp, open(tmp, "wb") as f:
        f.write(data)
    return Path(path)


# -- tables ----------------------------------------------------------------------------------------
def _columns(columns: Mapping[str, np.ndarray], target: Path) -> dict[str, np.ndarray]:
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
    return out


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


def _as_text(arr):
    """A column as the formats that store text as text see it (npz, mat)."""
    return arr.strings() if isinstance(arr, Categorical) else arr


def _categorical_codes(col: Categorical, given: Sequence[str] | None, name: str,
                       target: Path) -> tuple[list, np.ndarray]:
    """NetCDF codes of a categorical column: into ``given`` (the caller's list) or, without one,
    into the sorted labels present, as :func:`_categories` / :func:`_encode` make for text."""
    present = np.unique(col.codes)
    found = sorted({col.labels[i] for i in present.tolist()})
    cats = found if given is None else _categories(np.array(found, dtype=str), given, name,
                                                   target)
    lookup = {c: i for i, c in enumerate(cats)}
    remap = np.array([lookup.get(label, -1) for label in col.labels])
    dtype = np.int8 if len(cats) <= 127 else np.int32
    return cats, remap[col.codes].astype(dtype)


def _categories(arr: np.ndarray, given: Sequence[str] | None, name: str, target: Path) -> list:
    found = sorted(set(arr.tolist()))
    if given is None:
        return found
    cats = [str(c) for c in given]
    missing = [c for c in found if c not in cats]
    if missing:
        raise CablewecError(f"column {name!r} holds {missing[0]!r}, not among its categories",
                            source=str(target))
    return cats


def _encode(arr: np.ndarray, cats: list) -> np.ndarray:
    lookup = {c: i for i, c in enumerate(cats)}
    dtype = np.int8 if len(cats) <= 127 else np.int32
    return np.array([lookup[v] for v in arr.tolist()], dtype=dtype)


def _jsonable(meta: Mapping) -> dict:
    try:
        return json.loads(json.dumps(dict(meta), allow_nan=False, sort_keys=False))
    except (TypeError, ValueError) as e:
        raise CablewecError(f"metadata is not JSON-serialisable: {e}") from None


def _cell_bytes(cells: list[str]) -> np.ndarray:
    return np.array([c.encode("utf-8") for c in cells], dtype=bytes)


def _quoted(v: str) -> str:
    return '"' + v.replace('"', '""') + '"' if any(c in v for c in ',"\n\r') else v


def _csv_cells(arr: np.ndarray) -> np.ndarray:
    """The CSV text of a column as a fixed-width byte array ``(R,)`` (NUL-padded): floats as
    the shortest text that reads back to the same double (``repr``), NaN as an empty cell,
    booleans ``true`` / ``false``, text quoted where it holds a comma, quote or line break.
    A column with few distinct values is formatted once per value."""
    if isinstance(arr, Categorical):
        if any("\x00" in v for v in arr.labels):
            raise _NulInText
        return _cell_bytes([_quoted(v) for v in arr.labels])[arr.codes]
    kind = arr.dtype.kind
    if kind == "b":
        return np.array([b"false", b"true"])[arr.astype(np.int8)]
    if kind == "f":
        arr = arr.astype(float)
        # A column of few values (grid coordinates) is formatted once per value; a sample
        # decides whether to look (the text is the same either way).
        if arr.size > 64 and np.unique(arr[:_UNIQUE_SAMPLE]).size * 4 <= min(arr.size,
                                                                              _UNIQUE_SAMPLE):
            uniq, inverse = np.unique(arr, return_inverse=True)  # NaNs sort last, one or many
            # (np.unique merges -0.0 with 0.0, whose texts differ: then cell by cell)
            if uniq.size * 4 <= arr.size and not np.any(np.signbit(arr) & (arr == 0)):
                return float_cells(uniq)[inverse]
        return float_cells(arr)
    if kind in "iu":
        return _cell_bytes([str(v) for v in arr.tolist()])
    uniq, inverse = np.unique(arr, return_inverse=True)
    cells = uniq.tolist()
    if any("\x00" in v for v in cells):  # it would be lost with the NUL padding
        raise _NulInText
    return _cell_bytes([_quoted(v) for v in cells])[inverse]


class _NulInText(ValueError):
    """A text cell holds a NUL character, which the fixed-width CSV cells cannot carry."""


def _csv_rows(columns: list[np.ndarray]) -> bytes:
    """Rows ``cell,cell,...\n`` of byte columns ``(R,)`` (from :func:`_csv_cells`), joined
    in one vectorised pass: the NUL padding of the fixed-width cells is dropped."""
    R = columns[0].shape[0]
    sep = np.full((R, 1), ord(","), np.uint8)
    parts = []
    for j, col in enumerate(columns):
        width = max(col.dtype.itemsize, 1)
        parts.append(np.ascontiguousarray(col).view(np.uint8).reshape(R, width)
                     if col.dtype.itemsize else np.zeros((R, 1), np.uint8))
        parts.append(sep if j + 1 < len(columns) else np.full((R, 1), ord("\n"), np.uint8))
    return np.concatenate(parts, axis=1).tobytes().translate(None, b"\x00")


def _write_csv(target: Path, cols: dict[str, np.ndarray]) -> None:
    """Rows in chunks of ``_CSV_CHUNK``, formatted by two threads (numpy's passes release the
    GIL) and written in order: the same bytes as one thread."""
    names = list(cols)
    rows = next(iter(cols.values())).shape[0]

    def chunk(start: int) -> bytes:
        stop = min(rows, start + _CSV_CHUNK)
        cells = []
        for n in names:
            try:
                cells.append(_csv_cells(cols[n][start:stop]))
            except _NulInText:  # refused; the temporary file is removed, nothing replaced
                raise CablewecError(f"column {n!r} holds a NUL character",
                                    source=str(target)) from None
        return _csv_rows(cells)

    starts = range(0, rows, _CSV_CHUNK)
    with atomic_open(target, "wb") as f:
        f.write((",".join(names) + "\n").encode("utf-8"))
        if len(starts) < 4:
            for start in starts:
                f.write(chunk(start))
            return
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=2) as pool:
            pending = []
            for start in starts:  # at most three chunks in memory at once
                pending.append(pool.submit(chunk, start))
                if len(pending) == 3:
                    f.write(pending.pop(0).result())
            for job in pending:
                f.write(job.result())


def _compressible(data) -> bool:
    """Is deflating worth its time? Decided on the first 64 KiB: a column of random-looking
    doubles (a WEC column) shrinks by a few percent at a cost of about 0.3 s per 10^6 rows,
    so it is stored as it is; coordinates, codes and text shrink many times, cheaply."""
    sample = data[:_COMPRESS_SAMPLE]
    return len(zlib.compress(sample, 1)) <= _COMPRESS_WORTH * len(sample)


def _npy_header(dtype: np.dtype, shape: tuple[int, ...]) -> bytes:
    """The ``.npy`` header ``np.save`` writes for an array of ``dtype`` and ``shape`` (C order):
    format 1.0, or 2.0 when the header outgrows it."""
    d = np.lib.format.header_data_from_array_1_0(np.empty((0,), dtype))
    d["shape"] = tuple(shape)
    buf = io.BytesIO()
    try:
        np.lib.format.write_array_header_1_0(buf, d)
    except ValueError:  # pragma: no cover - a header over 64 KiB (not a table's column)
        buf = io.BytesIO()
        np.lib.format.write_array_header_2_0(buf, d)
    return buf.getvalue()


def _text_codes(col) -> tuple[np.ndarray, np.ndarray] | None:
    """A text column as (labels, codes): a categorical column's labels (fixed-width unicode, as
    wide as the longest) with its codes, a 1-D unicode array's distinct values (its own width)
    with their indices; None for any other column. Equal labels get one code, so that a
    categorical column and its text are written the same."""
    if isinstance(col, Categorical):
        labels = np.array(col.labels, dtype=str)
        uniq, canon = np.unique(labels, return_inverse=True)
        return uniq, canon.reshape(-1)[col.codes]
    arr = np.asarray(col)
    if arr.dtype.kind == "U" and arr.ndim == 1:
        uniq, codes = np.unique(arr, return_inverse=True)
        return uniq, codes.reshape(-1)
    return None


def _npz_member(name: str, col) -> Member:
    """One column as the NPZ member ``NAME.npy``: the bytes ``np.save`` writes for it (a
    categorical column as its text), deflated (:mod:`cablewec.io.deflate`)

    * by runs of one cell, without building the text, for a text column of few runs;
    * by zlib where a sample shrinks at least ``ZLIB_WORTH`` times (grid coordinates);
    * else with its long runs of one value as repeats and the rest stored, where it has such
      runs (a WEC column's NaN stretches); else stored as it is.

    A categorical column and its text give the same bytes.
    """
    text = _text_codes(col)
    if text is not None:
        labels, codes = text
        header = _npy_header(labels.dtype, codes.shape)
        starts, lengths = runs(codes)
        if few_runs(lengths, codes.size):
            cell = [bytes(c) for c in labels.view(np.uint8).reshape(labels.size, -1)]
            pieces, crc, size = deflate_repeats([cell[k] for k in codes[starts].tolist()],
                                                lengths, prefix=header)
            return Member(name, pieces, crc, size, True)
        if isinstance(col, Categorical):
            col = labels[codes]
    arr = np.asarray(col)
    if not arr.flags.c_contiguous:
        arr = arr.copy(order="C")
    header = _npy_header(arr.dtype, arr.shape)
    data = memoryview(arr.reshape(-1).view(np.uint8))
    if shrink_ratio(data) >= ZLIB_WORTH:
        return Member(name, *deflate(data, prefix=header), True)
    bits = bit_view(arr)
    if bits is not None:
        starts, lengths = runs(bits)
        long = lengths >= MIN_LONG_RUN
        if long.any():
            return Member(name, *deflate_long_runs(data, arr.dtype.itemsize, starts[long],
                                                   lengths[long], prefix=header), True)
    return Member(name, [header, data], zlib.crc32(data, zlib.crc32(header)),
                  len(header) + data.nbytes, False)


def _write_npz(target: Path, cols: dict[str, np.ndarray], meta: dict | None) -> None:
    """The columns (and the metadata, as JSON text) as ``.npy`` members of a zip archive, what
    ``np.savez_compressed`` would hold for them; the members are compressed by two threads
    (zlib releases the GIL) and written in order (:mod:`cablewec.io.zip_archive`)."""
    from concurrent.futures import ThreadPoolExecutor

    entries = dict(cols)
    if meta is not None:
        entries[META_NAME] = np.array(json.dumps(meta, allow_nan=False))
    with ThreadPoolExecutor(max_workers=2) as pool:
        members = list(pool.map(lambda kv: _npz_member(kv[0] + ".npy", kv[1]), entries.items()))
    with atomic_open(target, "wb") as f:
        write_zip(f, members)


def _nc_text(v: str):
    """A text attribute as scipy's NetCDF-3 writer takes it: ASCII as it is, anything else as
    UTF-8 bytes (scipy would fail on it; xarray decodes such bytes back to the text, as it
    writes them itself)."""
    return v if v.isascii() else v.encode("utf-8")


def _nc_attr(v):
    if isinstance(v, str):
        return _nc_text(v)
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, int | float):
        return v
    return json.dumps(v, allow_nan=False)


def _nc_variables(cols: dict[str, np.ndarray], categories: Mapping[str, Sequence[str]],
                  target: Path) -> Iterator[tuple[str, np.ndarray, dict]]:
    """The NetCDF-3 variables ``(name, data, attrs)`` of a flat table's columns: text as
    integer codes with ``flag_values`` / ``flag_meanings``, booleans as ``int8``."""
    for name, arr in cols.items():
        kind = "c" if isinstance(arr, Categorical) else arr.dtype.kind
        attrs = {}
        if kind in "cU":
            if kind == "c":
                cats, data = _categorical_codes(arr, categories.get(name), name, target)
            else:
                cats = _categories(arr, categories.get(name), name, target)
                data = _encode(arr, cats)
            attrs = {"flag_values": np.arange(len(cats), dtype=data.dtype),
                     "flag_meanings": " ".join(c.replace(" ", "_") for c in cats)}
        elif kind == "b":
            data = arr.astype(np.int8)
        elif kind in "iu":
            if arr.size and (arr.min() < -(2**31) or arr.max() >= 2**31):
                raise CablewecError(f"column {name!r} does not fit NetCDF int32",
                                    source=str(target))
            data = arr.astype(np.int8 if arr.dtype.itemsize == 1 else np.int32)
        else:
            data = arr.astype(np.float64)
        yield name, data, attrs


def _write_nc(target: Path, cols: dict[str, np.ndarray], meta: dict | None,
              categories: Mapping[str, Sequence[str]]) -> None:
    from scipy.io import netcdf_file

    rows = next(iter(cols.values())).shape[0]
    if rows == 0:
        raise CablewecError("a NetCDF table needs at least one row", source=str(target))
    with atomic_path(target) as tmp:
        nc = netcdf_file(tmp, "w", version=2, mmap=False)
        try:
            for k, v in (meta or {}).items():
                setattr(nc, k, _nc_attr(v))
            nc.createDimension("row", rows)
            for name, data, attrs in _nc_variables(cols, categories, target):
                var = nc.createVariable(name, data.dtype, ("row",))
                var[:] = data
                for k, v in attrs.items():
                    setattr(var, k, _nc_text(v) if isinstance(v, str) else v)
        finally:
            nc.close()


def table_dataset(cols: dict[str, np.ndarray], meta: dict | None,
                  categories: Mapping[str, Sequence[str]], target: Path):
    """A flat table as an :class:`xarray.Dataset` over ``row``, encoded as ``.nc`` stores it
    (for ``.zarr`` outputs of tables without a grid)."""
    import xarray as xr

    data = {name: ("row", d, attrs) for name, d, attrs in _nc_variables(cols, categories, target)}
    return xr.Dataset(data, attrs={k: _nc_attr(v) for k, v in (meta or {}).items()})


def _mat_element(name: str, value) -> list:
    """One variable's data element: a float64 or ASCII text column built and compressed here
    (:mod:`cablewec.io.mat_elements`; a categorical column as its text), anything else by
    ``savemat`` (compressed or not as :func:`_compressible` says)."""
    from .mat_elements import column_element, compressed

    text = None if isinstance(value, str) else _text_codes(value)
    if text is not None:
        labels, codes = text
        element = column_element(name, codes, tuple(labels.tolist()),
                                 width=labels.dtype.itemsize // 4)
    else:
        element = None if isinstance(value, str) else column_element(name, value)
    if element is not None:
        return compressed(element)
    from scipy.io import savemat

    value = _as_text(value)
    raw = np.asarray(value)
    one = io.BytesIO()  # the sample is read through a view: no copy of the column
    savemat(one, {name: value}, oned_as="column",
            do_compression=raw.dtype.kind in "OSU"
            or _compressible(memoryview(np.ascontiguousarray(raw)).cast("B")))
    return [one.getbuffer()[128:]]


def _write_mat(target: Path, cols: dict[str, np.ndarray], meta: dict | None) -> None:
    """A MAT 5 file: the header (its date replaced by fixed text), then one data element per
    variable (:func:`_mat_element`), built by two threads (zlib releases the GIL) and written
    in order."""
    from concurrent.futures import ThreadPoolExecutor

    from scipy.io import savemat

    mdict: dict = dict(cols)
    if meta is not None:
        mdict[META_NAME] = json.dumps(meta, allow_nan=False)
    empty = io.BytesIO()
    savemat(empty, {})
    parts = [MAT_HEADER.ljust(116, b" "), empty.getbuffer()[116:128]]
    with ThreadPoolExecutor(max_workers=2) as pool:
        for element in pool.map(lambda kv: _mat_element(*kv), mdict.items()):
            parts += element
    with atomic_open(target, "wb") as f:
        for part in parts:
            f.write(part)


def _same_file(a: Path, b: Path) -> bool:
    """Do ``a`` and ``b`` name one file (also through links)?"""
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def check_outputs(paths: Iterable, *, inputs: Iterable = (),
                  suffixes: Sequence[str] = SUFFIXES, what: str = "output") -> list[Path]:
    """Validate every output path of a command before any work.

    Each path needs a suffix among ``suffixes`` and an existing directory; no two may name the
    same file, and none may be (or link to) one of the ``inputs`` (robot files, task files):
    writing a map over its own robot file would destroy the robot.

    Raises
    ------
    CablewecError
        Naming the path and the problem; nothing has been written then.
    """
    out: list[Path] = []
    ins = [Path(p) for p in inputs]
    for p in paths:
        target = Path(p)
        if target.suffix.lower() not in suffixes:
            raise CablewecError(f"unknown {what} format {target.suffix or '(no suffix)'!r}; use "
                                f"one of {', '.join(suffixes)}", source=str(target))
        if target.suffix.lower() == ".zarr":
            from .gridded import check_store

            if not target.parent.is_dir():
                _check_directory(target)
            check_store(target)
        else:
            _check_directory(target)
        for src in ins:
            if _same_file(target, src):
                raise CablewecError(f"is an input of this command ({src}); writing it would "
                                    f"destroy it: choose another output name",
                                    source=str(target))
        for prev in out:
            if _same_file(target, prev):
                raise CablewecError(f"is given twice as an output (also as {prev})",
                                    source=str(target))
        out.append(target)
    # An output directory nothing can be created in (read-only, a pseudo file system such as
    # /sys, no permission) is refused before any work: one temporary is made in each and
    # removed, with the error the write itself would give (exit status 1), only sooner.
    probed = set()
    for target in out:
        if target.parent not in probed:
            probed.add(target.parent)
            with contextlib.suppress(OSError):
                os.unlink(_new_temporary(target))
    return out


def write_table(path, columns: Mapping[str, np.ndarray], *, meta: Mapping | None = None,
                categories: Mapping[str, Sequence[str]] | None = None,
                dataset=None) -> Path:
    """Write a table of columns to ``path``, the format chosen by its suffix, atomically.

    Parameters
    ----------
    path : str or Path
        Target file; its suffix is one of ``.csv``, ``.npz``, ``.nc``, ``.mat`` or ``.zarr``
        (a directory store).
    columns : mapping of str to ndarray (or :class:`Categorical`), each shape (R,)
        Column name (a letter, then letters, digits or ``_``) to values: float (NaN for "no
        value"), integer, boolean or text.
    meta : mapping, optional
        JSON-serialisable metadata (robot, query, grid ...); stored by ``.npz``, ``.nc`` and
        ``.mat``, not by ``.csv``.
    categories : mapping of str to sequence of str, optional
        For text columns in ``.nc``: the list of possible values, whose index is the stored code
        (default: the sorted distinct values).
    dataset : xarray.Dataset or callable returning one, optional
        The same data over a grid (:mod:`cablewec.io.labelled`, ``labels=False``): ``.nc`` and
        ``.zarr`` write it (:func:`cablewec.io.gridded.write_dataset`) rather than the flat
        columns over one dimension ``row``; the callable is called only for those formats.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    CablewecError
        Unknown suffix, missing directory, or malformed columns; nothing is written then.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = write_table(p, {"x": np.array([0.1, 2.0]), "wec": np.array([np.nan, 3.5])})
    >>> p.read_text()
    'x,wec\\n0.1,\\n2.0,3.5\\n'
    """
    (target,) = check_outputs([path])
    suffix = target.suffix.lower()
    if dataset is not None and suffix in (".nc", ".zarr"):
        from .gridded import write_dataset

        return write_dataset(target, dataset() if callable(dataset) else dataset)
    cols = _columns(columns, target)
    meta_d = None if meta is None else _jsonable(meta)
    if suffix == ".csv":
        _write_csv(target, cols)
    elif suffix == ".npz":
        _write_npz(target, cols, meta_d)
    elif suffix == ".nc":
        _write_nc(target, cols, meta_d, categories or {})
    elif suffix == ".zarr":
        from .gridded import write_dataset

        write_dataset(target, table_dataset(cols, meta_d, categories or {}, target))
    else:
        _write_mat(target, cols, meta_d)
    return target


def read_table(path) -> dict[str, np.ndarray]:
    """Read back a table written by :func:`write_table` (columns only), for tests and scripts.

    CSV columns come back as float where every field parses as a number (empty -> NaN), else
    as text. NetCDF and Zarr coded columns are decoded through their ``flag_meanings``; a data
    set over a grid comes back as rows in C order (:func:`cablewec.io.gridded.table_columns`).
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix == ".csv":
        import csv

        from ..numbers import read_float

        with open(target, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
        names, body = rows[0], rows[1:]
        out = {}
        for j, name in enumerate(names):
            cells = [r[j] for r in body]
            try:
                out[name] = np.array([math.nan if c == "" else read_float(c) for c in cells])
            except ValueError:
                out[name] = np.array(cells, dtype=str)
        return out
    if suffix == ".npz":
        with np.load(target, allow_pickle=False) as z:
            return {k: z[k] for k in z.files if k != META_NAME}
    if suffix in (".nc", ".zarr"):
        from .gridded import read_dataset, table_columns

        return table_columns(read_dataset(target, labels=True))
    if suffix == ".mat":
        from scipy.io import loadmat

        raw = loadmat(target, squeeze_me=True, chars_as_strings=True)
        out = {}
        for k, v in raw.items():
            if k.startswith("__") or k == META_NAME:
                continue
            v = np.atleast_1d(v)
            out[k] = np.char.rstrip(v) if v.dtype.kind == "U" else v
        return out
    raise CablewecError(f"unknown output format {target.suffix!r}; use one of "
                        f"{', '.join(SUFFIXES)}", source=str(target))
