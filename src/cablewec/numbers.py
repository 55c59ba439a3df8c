"""How people write numbers: the one parser of numbers typed on the command line.

Python's ``float()`` reads ``"1_0"`` as 10 and ``" 3 "`` as 3; a person who typed ``1_0`` made a
typo, not a ten. :func:`read_float` accepts plain decimal notation only -- an optional sign,
digits with an optional decimal point, an optional exponent -- and the words ``inf`` /
``infinity`` / ``nan`` (whose callers decide whether they are allowed).
"""

from __future__ import annotations

import re

_INTEGER = re.compile(r"[+-]?\d+")
_NUMBER = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf|infinity|nan)",
                     re.IGNORECASE)


def read_float(text: str) -> float:
    """The number written as ``text`` (surrounding blanks ignored).

    Raises
    ------
    ValueError
        If ``text`` is not a plain decimal number (``1_0``, ``0x10``, ``1,5``, ``""``).

    Examples
    --------
    >>> read_float(" -2.5e3 "), read_float("+.5")
    (-2500.0, 0.5)
    >>> read_float("1_0")
    Traceback (most recent call last):
    ...
    ValueError: not a number: '1_0'
    """
    t = str(text).strip()
    if not _NUMBER.fullmatch(t):
        raise ValueError(f"not a number: {text!r}")
    return float(t)


def read_int(text: str) -> int:
    """The whole number written as ``text`` (digits with an optional sign; ``1_0`` is refused).

    Examples
    --------
    >>> read_int(" 41 ")
    41
    """
    t = str(text).strip()
    if not _INTEGER.fullmatch(t):
        raise ValueError(f"not a whole number: {text!r}")
    return int(t)
