"""Floats as text for CSV cells: the shortest decimal that reads back to the same double, fast.

Python's ``repr(float)`` writes that text (the shortest round-trip digits, the closest to the
double where several are as short; exponent notation below 1e-4 and from 1e16 on), but at one
call per value a 10^6-row map column is slow. orjson formats a whole float64 array in C, many
times faster (docs/performance.md), with the same digits (the shortest round-trip decimal closest
to the double is unique, and both produce it) and, from version 3.10 on, the same notation
everywhere except

* ``0 < |x| < 1e-4``, where orjson writes ``0.00001`` and repr ``1e-05``, and
* NaN and infinities, which orjson writes as ``null`` (a CSV cell holds ``""`` for NaN and
  repr's ``inf`` / ``-inf``).

Those cells are written by repr. Whether the installed orjson writes repr's notation is checked
once per process against repr on probe values that cover every notation (older versions write
``1e30`` for repr's ``1e+30``); where it does not, or orjson is missing, every cell is written by
repr: slower, the same bytes. ``tests/test_float_text.py`` compares both paths with repr on
millions of doubles of every exponent.
"""

from __future__ import annotations

import functools

import numpy as np

#: Below this magnitude (and above 0) repr switches to exponent notation and orjson does not.
_REPR_EXPONENT_BELOW = 1e-4

#: One value of each notation repr uses: integers, fixed point, exponent notation with both
#: signs and one, two and three exponent digits, the bounds of each, zero of both signs.
_PROBES = np.array([
    0.0, -0.0, 1.0, -2.5, 100.0, 0.1, 0.0001, 0.00012345, 123456.789, 1e15, 9999999999999998.0,
    1e16, 1.5e16, -1.2345678901234568e17, 1e22, 7.950057324676988e30, 1.7976931348623157e308,
    2.2250738585072014e-308, 5e-324, 1.5e-300, 2.5e-05, 1e-07, 0.30000000000000004,
])


@functools.cache
def orjson_agrees() -> bool:
    """Does the installed orjson write repr's text for the probe values (outside its two
    exceptions)? Checked once per process."""
    try:
        import orjson
    except ImportError:
        return False
    probes = _PROBES[(np.abs(_PROBES) >= _REPR_EXPONENT_BELOW) | (_PROBES == 0)]
    ours = orjson.dumps(probes, option=orjson.OPT_SERIALIZE_NUMPY)
    return ours == ("[" + ",".join(repr(v) for v in probes.tolist()) + "]").encode()


def repr_cells(values: np.ndarray) -> np.ndarray:
    """``repr`` of each float, NaN as an empty cell: a fixed-width byte array ``(R,)``."""
    return np.array([b"" if v != v else repr(v).encode() for v in np.asarray(values).tolist()],
                    dtype=bytes)


def float_cells(values: np.ndarray) -> np.ndarray:
    """The CSV text of a float column: a fixed-width byte array ``(R,)``, NUL-padded, each cell
    ``repr(v)`` (the shortest text that reads back to ``v``), NaN as an empty cell.

    Examples
    --------
    >>> float_cells(np.array([0.1, 1e-05, np.nan, 1e16, -2.0])).tolist()
    [b'0.1', b'1e-05', b'', b'1e+16', b'-2.0']
    """
    arr = np.ascontiguousarray(values, dtype=np.float64)
    R = arr.shape[0]
    if R == 0 or not orjson_agrees():
        return repr_cells(arr)
    import orjson

    text = np.frombuffer(orjson.dumps(arr, option=orjson.OPT_SERIALIZE_NUMPY), np.uint8)
    seps = np.flatnonzero(text == ord(","))  # text is b"[c0,c1,...]"
    starts = np.empty(R, np.int64)
    starts[0] = 1
    starts[1:] = seps + 1
    lengths = np.empty(R, np.int64)
    lengths[:-1] = seps - starts[:-1]
    lengths[-1] = text.size - 1 - starts[-1]
    width = int(lengths.max())
    text = np.concatenate([text, np.zeros(width, np.uint8)])  # so starts + j stays inside
    out = np.empty((R, width), np.uint8)
    for j in range(width):  # byte j of every cell at once; NUL past a cell's end
        byte = text[starts + j]
        byte[lengths <= j] = 0
        out[:, j] = byte
    cells = out.view(f"S{width}").reshape(R)
    with np.errstate(invalid="ignore"):
        special = ~np.isfinite(arr) | ((np.abs(arr) < _REPR_EXPONENT_BELOW) & (arr != 0))
    if special.any():
        idx = np.flatnonzero(special)
        fixed = repr_cells(arr[idx])
        cells = cells.astype(f"S{max(width, fixed.dtype.itemsize, 1)}")
        cells[idx] = fixed
    return cells
