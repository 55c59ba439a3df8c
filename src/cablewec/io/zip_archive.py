"""A zip archive (PKWARE APPNOTE 6.3) written from members compressed beforehand: NPZ files.

``zipfile`` compresses each member itself, one after the other, on one core; here a member comes
as its compressed pieces, CRC-32 and sizes (:mod:`cablewec.io.deflate`, or stored as it is), so
columns are compressed side by side and a column of repeated cells is never built. The archive
is what ``zipfile`` writes for the same members, but for the deflate streams: local headers
with the sizes and CRC up front (no data descriptors), one fixed time stamp (1980-01-01), mode
0644, and ZIP64 records wherever a size or offset passes 4 GiB or the members number 65535 or
more. ``zipfile`` and ``numpy.load`` read it back (``tests/test_deflate.py``, with ZIP64 forced).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import BinaryIO

#: Sizes and offsets from here on get ZIP64 records (the 32-bit fields then hold ``_MAX32``);
#: a test lowers it to write every record as ZIP64.
ZIP64_FROM = 0xFFFFFFFF
_MAX32 = 0xFFFFFFFF
_STORED, _DEFLATED = 0, 8
#: DOS date of 1980-01-01 (the time is 00:00:00): the one time stamp of every member.
_DOS_DATE = (0 << 9) | (1 << 5) | 1
_EXTERNAL_ATTR = 0o644 << 16


@dataclass(frozen=True)
class Member:
    """One file of the archive: ``name``, its data as ``pieces`` (compressed with raw deflate
    when ``deflated``, else the bytes themselves), the CRC-32 and length of the uncompressed
    data."""

    name: str
    pieces: list
    crc: int
    size: int
    deflated: bool


def _zip64_extra(*values: int) -> bytes:
    return struct.pack(f"<HH{len(values)}Q", 0x0001, 8 * len(values), *values)


def write_zip(f: BinaryIO, members: list[Member]) -> None:
    """Write ``members`` to the binary file ``f`` (at its current position, taken as offset 0)
    as a zip archive."""
    central = []
    offset = 0
    for m in members:
        name = m.name.encode("utf-8")
        csize = sum(memoryview(p).nbytes for p in m.pieces)
        big = m.size >= ZIP64_FROM or csize >= ZIP64_FROM
        version = 45 if big else 20
        method = _DEFLATED if m.deflated else _STORED
        flags = 0 if m.name.isascii() else 0x800  # bit 11: the name is UTF-8
        extra = _zip64_extra(m.size, csize) if big else b""
        f.write(struct.pack("<IHHHHHIIIHH", 0x04034B50, version, flags, method, 0, _DOS_DATE,
                            m.crc, _MAX32 if big else csize,
                            _MAX32 if big else m.size, len(name), len(extra)))
        f.write(name)
        f.write(extra)
        for p in m.pieces:
            f.write(p)
        central.append((m, name, csize, offset, method, flags))
        offset += 30 + len(name) + len(extra) + csize
    cd_start = offset
    for m, name, csize, at, method, flags in central:
        fields = (m.size, csize, at)  # each one past ZIP64_FROM moves to the ZIP64 extra field
        wide = [v for v in fields if v >= ZIP64_FROM]
        sizes = [_MAX32 if v >= ZIP64_FROM else v for v in fields]
        extra = _zip64_extra(*wide) if wide else b""
        version = 45 if wide else 20
        record = struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, (3 << 8) | version, version,
                             flags, method, 0, _DOS_DATE, m.crc,
                             sizes[1], sizes[0], len(name), len(extra), 0, 0, 0, _EXTERNAL_ATTR,
                             sizes[2])
        f.write(record)
        f.write(name)
        f.write(extra)
        offset += len(record) + len(name) + len(extra)
    cd_size = offset - cd_start
    count = len(members)
    zip64 = count >= 0xFFFF or cd_start >= ZIP64_FROM or cd_size >= ZIP64_FROM
    if zip64:
        f.write(struct.pack("<IQHHIIQQQQ", 0x06064B50, 44, (3 << 8) | 45, 45, 0, 0, count,
                            count, cd_size, cd_start))
        f.write(struct.pack("<IIQI", 0x07064B50, 0, offset, 1))
    n16 = 0xFFFF if zip64 else count
    f.write(struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, n16, n16, _MAX32 if zip64 else cd_size,
                        _MAX32 if zip64 else cd_start, 0))
