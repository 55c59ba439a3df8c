"""MATLAB 5 data elements of table columns, built without ``scipy.io.savemat`` (``.mat`` files).

A MAT 5 file is a 128-byte header and a sequence of independent data elements, one per variable
(The MathWorks, "MAT-File Format", 2019). ``savemat`` builds each element in memory (a text
column as a character matrix: padded, transposed, encoded), then deflates it at zlib's default
level on one core. Here the two column kinds of a map are built directly, with the element bytes
``savemat(..., oned_as="column")`` writes for them, uncompressed:

* a float64 column ``(R,)`` -- an ``R x 1`` double matrix, its data the column's own bytes;
* a text column of ASCII labels (a :class:`~cablewec.io.output.Categorical`, or a unicode
  array as its distinct values and their indices) -- an ``R x w`` char matrix, each label padded
  with spaces to the text's width, characters column by column (UTF-8).

Any other column (and the metadata) goes through ``savemat``. An element is then stored, or
compressed (``miCOMPRESSED``: a zlib stream of the element) by :mod:`cablewec.io.deflate`,
columns side by side. ``tests/test_deflate.py`` checks the elements against ``savemat``'s own,
byte for byte, and the files against ``loadmat``.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from .deflate import ZLIB_WORTH, deflate, shrink_ratio

_miINT8, _miINT32, _miUINT32, _miDOUBLE, _miMATRIX, _miCOMPRESSED, _miUTF8 = 1, 5, 6, 9, 14, 15, 16
_mxCHAR_CLASS, _mxDOUBLE_CLASS = 4, 6


def _sub(mdtype: int, data) -> list:
    """One sub-element: its tag and data (padded to 8 bytes), or the small format (tag and data
    in 8 bytes) for at most 4 bytes, as ``savemat`` chooses."""
    n = memoryview(data).nbytes
    if n <= 4:
        return [struct.pack("<HH", mdtype, n) + bytes(data).ljust(4, b"\0")]
    return [struct.pack("<II", mdtype, n), data, b"\0" * (-n % 8)]


def _matrix(name: str, mclass: int, shape: tuple[int, int], mdtype: int,
            data: memoryview) -> tuple[bytes, memoryview, bytes]:
    """A whole ``miMATRIX`` element (tag, array flags, dimensions, name, real part) as the
    bytes before the data, the data, the bytes after it."""
    body = [struct.pack("<IIII", _miUINT32, 8, mclass, 0)]
    body += _sub(_miINT32, struct.pack("<ii", *shape))
    body += _sub(_miINT8, name.encode("latin1"))
    if data.nbytes <= 4:  # a short text of few rows: the small format, as savemat writes it
        body += _sub(mdtype, data)
        data = memoryview(b"")
    else:
        body.append(struct.pack("<II", mdtype, data.nbytes))
    tail = b"\0" * (-data.nbytes % 8)
    size = sum(memoryview(p).nbytes for p in body) + data.nbytes + len(tail)
    return b"".join([struct.pack("<II", _miMATRIX, size), *body]), data, tail


def column_element(name: str, col, labels=None, *,
                   width: int | None = None) -> tuple[bytes, memoryview, bytes] | None:
    """The uncompressed element of one column (``head + data + tail``), or None when ``savemat``
    has to build it.

    Parameters
    ----------
    name : str
        The variable's name (ASCII, as the table's column names are).
    col : ndarray, shape (R,)
        A float64 column, or (with ``labels``) a categorical column's codes.
    labels : sequence of str, optional
        The categorical column's labels.
    width : int, optional
        The text's width in characters (a unicode array's own, at least the longest label's);
        by default the longest label's.
    """
    if labels is None:
        arr = np.asarray(col)
        if arr.dtype != np.float64 or arr.ndim != 1 or arr.size == 0:
            return None
        arr = np.ascontiguousarray(arr)
        return _matrix(name, _mxDOUBLE_CLASS, (arr.size, 1), _miDOUBLE,
                       memoryview(arr.view(np.uint8)))
    codes = np.asarray(col)
    if (codes.ndim != 1 or codes.size == 0 or not labels
            or not all(s.isascii() and "\0" not in s for s in labels)
            or not any(labels[k] for k in np.unique(codes).tolist())):
        return None  # savemat's cases: empty, all-empty text, other encodings
    width = max([len(s) for s in labels] + [width or 0])
    chars = np.frombuffer("".join(s.ljust(width) for s in labels).encode("ascii"),
                          np.uint8).reshape(len(labels), width)
    data = np.ascontiguousarray(chars.T[:, codes])  # character j of every row, then j + 1
    return _matrix(name, _mxCHAR_CLASS, (codes.size, width), _miUTF8,
                   memoryview(data.reshape(-1)))


def compressed(element: tuple[bytes, memoryview, bytes]) -> list:
    """An element as ``miCOMPRESSED`` (a zlib stream of it, level 1) where zlib shrinks a sample
    of its data at least ``ZLIB_WORTH`` times, else the element as it is: pieces to join."""
    head, data, tail = element
    if shrink_ratio(data) < ZLIB_WORTH:
        return [head, data, tail]
    pieces, adler, _ = deflate(data, prefix=head, suffix=tail, check=zlib.adler32)
    stream = [b"\x78\x01", *pieces, struct.pack(">I", adler)]
    return [struct.pack("<II", _miCOMPRESSED, sum(memoryview(p).nbytes for p in stream)),
            *stream]
