"""How people write numbers: the one parser of numbers typed on the command line.

Python's ``float()`` reads ``"1_0"`` as 10, ``"١"`` (Arabic-Indic one) and ``"１"`` (fullwidth
one) as 1 and ``3`` after an em space (U+2003) as 3; a person who typed ``1_0`` made a typo,
not a ten. :func:`read_float` accepts plain decimal notation only -- an optional sign, ASCII
digits ``0-9`` with an optional decimal point (``.5`` and ``5.`` included), an optional exponent
(``1e5``) -- and the words ``inf`` / ``infinity`` / ``nan`` (whose callers decide whether they are
allowed), with ASCII blanks around it and nothing else. Every text cablewec reads as a number
goes through :func:`read_float` or :func:`read_int` (the command line's options and specs,
poses files, CASPR files, texts given to the Python API).
"""

from __future__ import annotations

import re

# [0-9], not \d: \d is any Unicode decimal digit (and str.strip() any Unicode space)
_INTEGER = re.compile(r"[+-]?[0-9]+")
_NUMBER = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
                     r"|inf|infinity|nan)", re.IGNORECASE)
#: The blanks allowed around a number: ASCII only.
BLANKS = " \t\n\r\f\v"


def _stripped(text) -> str:
    if not isinstance(text, str):
        raise ValueError(f"not a number: {text!r} is not text")
    return text.strip(BLANKS)


def read_float(text: str) -> float:
    """The number written as ``text`` (surrounding blanks ignored).

    Raises
    ------
    ValueError
        If ``text`` is not a plain decimal number (``1_0``, ``0x10``, ``1,5``, ``""``, ``"١"``,
        ``"１"``, ``"²"``) or not text at all.

    Examples
    --------
    >>> read_float(" -2.5e3 "), read_float("+.5")
    (-2500.0, 0.5)
    >>> read_float("1_0")
    Traceback (most recent call last):
    ...
    ValueError: not a number: '1_0'
    """
    t = _stripped(text)
    if not _NUMBER.fullmatch(t):
        raise ValueError(f"not a number: {text!r}")
    return float(t)


def read_fraction(text: str):
    """The exact value (a :class:`fractions.Fraction`) of the finite decimal written as
    ``text``, as :func:`read_float` reads it (``inf`` / ``nan`` are refused).

    >>> read_fraction(" -0.93 ")
    Fraction(-93, 100)
    """
    from fractions import Fraction

    t = _stripped(text)
    if not _NUMBER.fullmatch(t) or t.lstrip("+-")[:1].isalpha():
        raise ValueError(f"not a finite decimal number: {text!r}")
    return Fraction(t)


def read_int(text: str) -> int:
    """The whole number written as ``text`` (digits with an optional sign; ``1_0`` is refused).

    Examples
    --------
    >>> read_int(" 41 ")
    41
    """
    t = _stripped(text)
    if not _INTEGER.fullmatch(t):
        raise ValueError(f"not a whole number: {text!r}")
    return int(t)
