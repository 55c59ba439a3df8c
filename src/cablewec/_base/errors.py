"""Errors cablewec raises for input it refuses. Each carries a one-line message for people."""

from __future__ import annotations


class CablewecError(ValueError):
    """Bad input: a malformed robot file, a wrong vector, an impossible query.

    The message is one line that names the file (when there is one), the field and the problem.
    The command-line tool prints it and exits with status :attr:`exit_code`.
    """

    exit_code = 2

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        # one line whatever it quotes (the repr of an array spans lines)
        self.message = " ".join(line.strip() for line in str(message).splitlines()) \
            if "\n" in str(message) else message
        super().__init__(self.render())

    def render(self, field: str | None = None) -> str:
        """The one-line message, the field named ``field`` if given (the command line names
        the library's parameters by their flags: ``fix`` -> ``--fix``)."""
        parts = []
        if self.source:
            parts.append(str(self.source))
        name = field or self.field
        if name:
            parts.append(f"field '{name}'")
        prefix = ": ".join(parts)
        return f"{prefix}: {self.message}" if prefix else self.message


class InvalidPoseError(CablewecError):
    """A pose at which the robot is not defined (a cable of zero length)."""


class WriteError(CablewecError):
    """An output could not be written (read-only file system, full disk, no permission).

    The message names the path and the operating system's error. The command-line tool prints it
    and exits with status 1; every earlier output is intact and no temporary file is left.
    """

    exit_code = 1


class CablewecWarning(UserWarning):
    """Input cablewec accepts but that is probably not what was meant."""


class AngleWarning(CablewecWarning):
    """An angle read as radians (``degrees=False``) is larger than 2 pi in magnitude: it was
    probably given in degrees."""
