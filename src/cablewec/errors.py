"""Errors cablewec raises for input it refuses. Each carries a one-line message for people."""

from __future__ import annotations


class CablewecError(ValueError):
    """Bad input: a malformed robot file, a wrong vector, an impossible query.

    The message is one line that names the file (when there is one), the field and the problem.
    The command-line tool prints it and exits with status 2.
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        parts = []
        if source:
            parts.append(str(source))
        if field:
            parts.append(f"field '{field}'")
        prefix = ": ".join(parts)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class InvalidPoseError(CablewecError):
    """A pose at which the robot is not defined (a cable of zero length)."""


class WriteError(CablewecError):
    """An output could not be written (read-only file system, full disk, no permission).

    The message names the path and the operating system's error. The command-line tool prints it
    and exits with status 1; every earlier output is intact and no temporary file is left.
    """

    exit_code = 1
