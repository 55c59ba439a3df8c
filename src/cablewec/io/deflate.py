"""Raw deflate streams (RFC 1951) of table columns, built fast: the compressed members of NPZ.

A deflate stream may be any sequence of blocks, and a block that ends with a full flush refers
to nothing before it; so a stream can be put together from pieces made apart:

* :func:`deflate` -- zlib at level 1 (``wbits=-15``: no zlib header, as a zip member holds it),
  with the CRC-32 of the input: for data zlib shrinks many times (grid coordinates), where it is
  fast (:func:`shrink_ratio` judges on a sample). zlib releases the GIL, so columns compress
  side by side.
* :func:`deflate_repeats` -- a column of few distinct cells in long runs (a map's ``status`` and
  ``solver`` text, 40 bytes a cell) without building it: each run as blocks of ``2**j`` copies
  of its cell, each block compressed once and reused (at most ``2**MAX_BLOCK_POWER`` copies,
  which bounds the memory); the CRC-32 over the same copies, in order.
* :func:`deflate_long_runs` -- a column zlib barely shrinks but for long runs of one value (a
  WEC column's NaN stretches): the runs as blocks of repeats, the rest as stored blocks (the
  column's own bytes, not copied), with no time spent looking for matches that are not there.

Each stream inflates to exactly the column's bytes (``tests/test_deflate.py`` checks them
against ``zlib.decompress`` on seeded columns and run patterns).
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

#: The largest block of :func:`deflate_repeats`: 2**16 copies of a cell.
MAX_BLOCK_POWER = 16

#: :func:`deflate_repeats` is used when a column has at most this many runs per row (fewer,
#: longer runs); with more (short runs), zlib's own matching compresses better.
MAX_RUNS_PER_ROW = 1 / 64

#: A run of at least this many equal cells is a run for :func:`deflate_long_runs`.
MIN_LONG_RUN = 64

#: Zlib is worth its time on data whose sample it shrinks at least this many times (it is fast on
#: such data, slow on data it barely shrinks: 8 MB of WEC values took 0.12 s for 43 %).
ZLIB_WORTH = 5.0

#: The sample of :func:`shrink_ratio`: this many slices of 4 KiB, spread over the data.
_SAMPLE_SLICES = 16

#: The last block of every stream: an empty fixed-Huffman block with BFINAL set.
_FINAL_BLOCK = b"\x03\x00"

#: A stored block holds at most this many bytes.
_STORED_MAX = 0xFFFF


def _block(data: bytes) -> bytes:
    """``data`` as deflate blocks that end with a full flush (byte-aligned, no history)."""
    c = zlib.compressobj(1, zlib.DEFLATED, -15)
    return c.compress(data) + c.flush(zlib.Z_FULL_FLUSH)


def deflate(data, *, prefix: bytes = b"", suffix: bytes = b"",
            check=zlib.crc32) -> tuple[list[bytes], int, int]:
    """``prefix + data + suffix`` deflated at level 1: ``(pieces, checksum, size)``, the
    compressed stream being ``b"".join(pieces)``, the checksum ``check`` of the uncompressed
    bytes (``zlib.crc32`` for a zip member, ``zlib.adler32`` for a zlib stream) and ``size``
    their length."""
    c = zlib.compressobj(1, zlib.DEFLATED, -15)
    view = memoryview(data).cast("B")
    pieces = [c.compress(prefix), c.compress(view), c.compress(suffix), c.flush(zlib.Z_FINISH)]
    total = check(suffix, check(view, check(prefix)))
    return pieces, total, len(prefix) + view.nbytes + len(suffix)


def shrink_ratio(data) -> float:
    """How many times zlib (level 1) shrinks a sample of ``data`` (bytes-like): 16 slices of
    4 KiB spread evenly over it, so that a column whose start differs from the rest (a map's
    first grid row, all infeasible) is judged by all of it."""
    view = memoryview(data).cast("B")
    n = view.nbytes
    if n == 0:
        return 1.0
    size = 4096
    if n <= _SAMPLE_SLICES * size:
        sample = bytes(view)
    else:
        at = np.linspace(0, n - size, _SAMPLE_SLICES).astype(np.int64).tolist()
        sample = b"".join(view[a:a + size] for a in at)
    return len(sample) / max(1, len(zlib.compress(sample, 1)))


def _stored(view: memoryview) -> list:
    """``view`` as stored (uncompressed) deflate blocks, not final: the bytes themselves are
    pieces, not copies."""
    out = []
    for i in range(0, view.nbytes, _STORED_MAX):
        part = view[i:i + _STORED_MAX]
        out += [struct.pack("<BHH", 0, part.nbytes, 0xFFFF ^ part.nbytes), part]
    return out


def deflate_long_runs(data, width: int, starts: np.ndarray, lengths: np.ndarray, *,
                      prefix: bytes = b"") -> tuple[list, int, int]:
    """``prefix + data`` deflated with each run of ``width``-byte cells given by ``starts`` and
    ``lengths`` (cell indices, increasing, not overlapping) as blocks of repeats, the bytes
    between runs stored: ``(pieces, crc32, size)`` as :func:`deflate` gives. For a column that
    zlib would barely shrink but for its long runs (a WEC column's NaN stretches): no time spent
    matching what does not match."""
    view = memoryview(data).cast("B")
    pieces = [_block(prefix)] if prefix else []
    cache: dict[tuple[bytes, int], tuple[bytes, bytes]] = {}
    at = 0
    for s0, n in zip(np.asarray(starts).tolist(), np.asarray(lengths).tolist(), strict=True):
        a = s0 * width
        if a > at:
            pieces += _stored(view[at:a])
        pieces += _repeat_blocks(bytes(view[a:a + width]), n, cache)[0]
        at = a + n * width
    if at < view.nbytes:
        pieces += _stored(view[at:])
    pieces.append(_FINAL_BLOCK)
    return pieces, zlib.crc32(view, zlib.crc32(prefix)), len(prefix) + view.nbytes


def _repeat_blocks(cell: bytes, n: int, cache: dict) -> tuple[list, list]:
    """``n`` copies of ``cell`` as deflate blocks (``2**j`` copies each, at most
    ``2**MAX_BLOCK_POWER``, each compressed once and kept in ``cache``): the blocks, and the
    uncompressed bytes of each (for the CRC), in order."""

    def block(j: int) -> tuple[bytes, bytes]:
        if (cell, j) not in cache:
            raw = cell * (1 << j)
            cache[(cell, j)] = (raw, _block(raw))
        return cache[(cell, j)]

    packed, raws = [], []
    whole, rest = divmod(n, 1 << MAX_BLOCK_POWER)
    if whole:
        raw, blk = block(MAX_BLOCK_POWER)
        packed += [blk] * whole
        raws += [raw] * whole
    j = 0
    while rest:
        if rest & 1:
            raw, blk = block(j)
            packed.append(blk)
            raws.append(raw)
        rest >>= 1
        j += 1
    return packed, raws


def runs(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Runs of equal values in ``values`` ``(R,)`` (compared as given: pass a bit view to
    compare floats bit for bit): each run's first index and length."""
    values = np.asarray(values).ravel()
    if values.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    starts = np.concatenate([[0], np.flatnonzero(values[1:] != values[:-1]) + 1])
    return starts, np.diff(np.append(starts, values.size))


def bit_view(column: np.ndarray) -> np.ndarray | None:
    """A 1-D column's cells as unsigned integers of the same width (equal exactly when the cells'
    bytes are: NaN equals itself, -0.0 differs from 0.0), or None for another width."""
    width = column.dtype.itemsize
    if column.ndim != 1 or width not in (1, 2, 4, 8):
        return None
    return np.ascontiguousarray(column).view(f"u{width}")


def few_runs(lengths: np.ndarray, rows: int) -> bool:
    """Are there few enough runs (long enough) for :func:`deflate_repeats`?"""
    return rows > 0 and lengths.size <= MAX_RUNS_PER_ROW * rows


def deflate_repeats(cells: list[bytes], lengths, *,
                    prefix: bytes = b"") -> tuple[list[bytes], int, int]:
    """``prefix`` and then ``lengths[i]`` copies of ``cells[i]`` for each run i, deflated without
    building the data: ``(pieces, crc32, size)`` as :func:`deflate` gives.

    Parameters
    ----------
    cells : list of bytes, length K
        Each run's cell (any widths).
    lengths : sequence of int, length K
        Each run's number of cells.
    prefix : bytes
        Bytes before the first run (a ``.npy`` header).
    """
    pieces = [_block(prefix)] if prefix else []
    crc = zlib.crc32(prefix)
    size = len(prefix)
    cache: dict[tuple[bytes, int], tuple[bytes, bytes]] = {}
    for cell, n in zip(cells, np.asarray(lengths).tolist(), strict=True):
        size += n * len(cell)
        packed, raws = _repeat_blocks(cell, n, cache)
        pieces += packed
        for raw in raws:
            crc = zlib.crc32(raw, crc)
    pieces.append(_FINAL_BLOCK)
    return pieces, crc, size
