"""Bounded reading of input files: every file cablewec reads as input goes through
:func:`read_input_bytes`, which never reads more than its limit plus one byte.

A regular file whose size is over the limit is refused before any of it is read; anything else
(a character device such as ``/dev/zero``, a FIFO, a pipe from ``<(...)``) is read in pieces up
to the limit, a FIFO without a writer reads as empty instead of waiting for one, and one whose
writer sends nothing for :data:`IDLE_SECONDS` is refused rather than waited for forever.
"""

from __future__ import annotations

import os
import select
import stat

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError

#: Bytes read at a time from a file that is not a regular file.
PIECE = 2**20
#: Seconds a FIFO or pipe may send nothing before the read gives up.
IDLE_SECONDS = 60.0


def _size_text(n: int) -> str:
    return f"{n / 2**20:g} MB" if n >= 2**20 else f"{n} bytes"


def read_input_bytes(path, what: str, *, limit: int | None = None) -> bytes:
    """The bytes of input file ``path`` (``what`` it should be, e.g. "a robot file"), at most
    ``limit`` of them (default :data:`cablewec._base.tolerances.MAX_INPUT_BYTES`).

    Raises
    ------
    CablewecError
        One line naming the file: it does not exist, is a directory, cannot be read, is larger
        than the limit, or sent nothing for :data:`IDLE_SECONDS`.
    """
    src = str(path)
    limit = tol.MAX_INPUT_BYTES if limit is None else int(limit)
    too_big = CablewecError(f"larger than {_size_text(limit)}, the most cablewec reads of "
                            f"{what}; refused", source=src)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)  # non-blocking: a FIFO without a writer does not wait
    except FileNotFoundError:
        raise CablewecError("no such file", source=src) from None
    except IsADirectoryError:
        raise CablewecError(f"is a directory, not {what}", source=src) from None
    except OSError as e:
        raise CablewecError(f"cannot read: {e.strerror}", source=src) from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise CablewecError(f"is a directory, not {what}", source=src)
        regular = stat.S_ISREG(st.st_mode)
        if regular:
            if st.st_size > limit:
                raise too_big
            if hasattr(os, "set_blocking"):
                os.set_blocking(fd, True)
        pieces, got = [], 0
        while got <= limit:
            try:
                piece = os.read(fd, min(PIECE, limit + 1 - got))
            except BlockingIOError:  # a FIFO or pipe whose writer has sent nothing yet
                _wait_readable(fd, src, what)
                continue
            if not piece:  # the end (a FIFO without a writer: at once)
                break
            pieces.append(piece)
            got += len(piece)
        if got > limit:
            raise too_big
        return b"".join(pieces)
    except OSError as e:
        raise CablewecError(f"cannot read: {e.strerror}", source=src) from None
    finally:
        os.close(fd)


def _wait_readable(fd: int, src: str, what: str) -> None:
    """Wait until ``fd`` has data or its writer has gone, at most :data:`IDLE_SECONDS`."""
    if hasattr(select, "poll"):
        poll = select.poll()
        poll.register(fd, select.POLLIN | select.POLLPRI)
        ready = poll.poll(IDLE_SECONDS * 1000)
    else:  # pragma: no cover (Windows: no non-blocking files)
        ready = select.select([fd], [], [], IDLE_SECONDS)[0]
    if not ready:
        raise CablewecError(f"sent nothing for {IDLE_SECONDS:g} s; not {what} (a FIFO or "
                            f"device nobody writes to?)", source=src)


def read_text(path, what: str) -> str:
    """The UTF-8 text of an input file (``what`` it should be, e.g. "a robot file"), a
    :class:`CablewecError` naming the file if it cannot be read."""
    src = str(path)
    raw = read_input_bytes(path, what)  # bounded: never more than the input limit
    try:
        return raw.decode("utf-8-sig")  # a byte-order mark (as some Windows editors write) is
    except UnicodeDecodeError as e:     # not part of the text
        raise CablewecError(f"not UTF-8 text (byte {e.start})", source=src) from None
