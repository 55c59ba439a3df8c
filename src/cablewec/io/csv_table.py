"""``.csv`` tables: a header row, then one row per entry.

Floats in the shortest text that reads back to the same double (``repr``; written fast by
:mod:`cablewec.io.float_text`), NaN as an empty field, booleans ``true`` / ``false``, text (a
:class:`~cablewec.io.columns.Categorical` too) as its words, quoted where it holds a comma, a
quote or a line break. The metadata is not written. The rows are formatted in chunks by two
threads (numpy's passes release the GIL) and written in order: the same bytes as one thread.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cablewec._base.atomic import atomic_open
from cablewec._base.errors import CablewecError
from cablewec.io.columns import Categorical
from cablewec.io.float_text import float_cells

_CSV_CHUNK = 65536
_UNIQUE_SAMPLE = 256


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


def write_csv(target: Path, cols: dict[str, np.ndarray]) -> None:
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


def read_csv(target: Path) -> dict[str, np.ndarray]:
    """The columns of a ``.csv`` table: float where every field parses as a number (empty ->
    NaN), else text."""
    import csv

    from cablewec._base.numbers import read_float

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
