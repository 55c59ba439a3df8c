"""The checks of the Python API's arguments: each refuses a value of the wrong kind with one
:class:`~cablewec._base.errors.CablewecError` line naming the parameter and what it expects.

Every public function (``cw.wec``, ``cw.map`` ... ``cw.evaluate``, ``cw.make_query``, the readers
and writers, the results' ``plot``) checks its arguments with these, so that a wrong type is
never a ``TypeError`` from deep inside (pathlib, numpy, a comparison). The rules:

* a whole number is an ``int`` (or a numpy integer), never a ``bool`` nor a ``float``;
* a number is a real number (not a ``bool``), or text in plain decimal notation
  (:mod:`cablewec._base.numbers`: ``"1_0"``, ``"１"`` are refused);
* a flag is a ``bool`` (or a numpy bool);
* names are one ``str`` (one name: ``"topology"``, never its letters) or a sequence of them;
* an array of numbers has numbers (or plain decimal texts) for elements, not ``bool``, ``None``
  or nested sequences of other lengths.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Mapping
from numbers import Integral, Real

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.numbers import read_float


def describe(value) -> str:
    """A value in a message: its type, and a short ``repr`` for small values."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    r = repr(value)
    if len(r) > 40:
        r = r[:37] + "..."
    return f"{type(value).__name__} {r}"


def fail(name: str, message: str, source: str | None = None):
    raise CablewecError(message, field=name, source=source)


def integer(value, name: str, *, minimum: int | None = None, maximum: int | None = None,
            optional: bool = False) -> int | None:
    """``value`` as an int (None too if ``optional``), within ``[minimum, maximum]``."""
    if value is None and optional:
        return None
    if isinstance(value, bool | np.bool_) or not isinstance(value, Integral):
        fail(name, f"{name} must be a whole number (int), got {describe(value)}")
    v = int(value)
    if minimum is not None and v < minimum:
        fail(name, f"{name} must be at least {minimum}, got {v}")
    if maximum is not None and v > maximum:
        fail(name, f"{name} must be at most {maximum}, got {v}")
    return v


def real(value, name: str, *, finite: bool | None = True, optional: bool = False,
         what: str | None = None) -> float | None:
    """``value`` as a float: a real number, or text in plain decimal notation. ``finite``: True
    refuses NaN and +-inf, False NaN only, None neither (the caller checks). ``what`` names it
    in the message (default ``name``)."""
    what = what or name
    if value is None and optional:
        return None
    if isinstance(value, str):
        try:
            v = read_float(value)
        except ValueError:
            fail(name, f"{what} must be a number, got {value!r}")
    elif isinstance(value, bool | np.bool_) or not isinstance(value, Real):
        fail(name, f"{what} must be a number, got {describe(value)}")
    else:
        v = float(value)
    if finite is not None and (math.isnan(v) or (finite and math.isinf(v))):
        fail(name, f"{what} must be a {'finite ' if finite else ''}number, got {v}")
    return v


def boolean(value, name: str) -> bool:
    """``value`` as a bool: True or False (not 0 / 1, not text)."""
    if not isinstance(value, bool | np.bool_):
        fail(name, f"{name} must be True or False, got {describe(value)}")
    return bool(value)


def text(value, name: str, *, optional: bool = False, choices: Iterable[str] | None = None
         ) -> str | None:
    """``value`` as a str (None too if ``optional``), one of ``choices`` if given."""
    if value is None and optional:
        return None
    if not isinstance(value, str):
        expected = f"one of {', '.join(map(repr, choices))}" if choices else "text (str)"
        fail(name, f"{name} must be {expected}, got {describe(value)}")
    if choices is not None and value not in tuple(choices):
        fail(name, f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def names(value, name: str, *, optional: bool = True) -> tuple[str, ...] | None:
    """Names: one ``str`` (a single name), or a sequence of them (None: none given)."""
    if value is None and optional:
        return None
    if isinstance(value, str):
        return (value,)
    if isinstance(value, Iterable) and not isinstance(value, Mapping | bytes):
        try:
            items = tuple(value)
        except TypeError:  # a 0-d array
            items = (value,)
        for v in items:
            if not isinstance(v, str):
                fail(name, f"{name} must be a name or a list of names (str), got an item "
                           f"{describe(v)}")
        return tuple(str(v) for v in items)
    fail(name, f"{name} must be a name or a list of names (str), got {describe(value)}")


def mapping(value, name: str, *, texts: bool = False):
    """A mapping (None: none given); with ``texts`` also a text or a list of texts (the
    command line's ``NAME=VALUE`` form), returned as given."""
    if value is None or isinstance(value, Mapping):
        if isinstance(value, Mapping):
            for k in value:
                if not isinstance(k, str):
                    fail(name, f"the keys of {name} are component names (str), got "
                               f"{describe(k)}")
        return value
    if texts and (isinstance(value, str) or (isinstance(value, list | tuple)
                                             and all(isinstance(v, str) for v in value))):
        return value
    how = " or NAME=... texts" if texts else ""
    fail(name, f"{name} must be a mapping of component names{how}, got {describe(value)}")


def pair(value, name: str, what: str) -> tuple:
    """Two values ``(a, b)`` given as a sequence (a list, tuple or array of length 2)."""
    if not isinstance(value, str | bytes | Mapping | set) and isinstance(value, Iterable):
        try:
            items = tuple(value)
        except TypeError:  # a 0-d array
            items = ()
        if len(items) == 2:
            return items
    fail(name, f"{what}, got {describe(value)}")


def callback(value, name: str = "progress") -> Callable | None:
    """A callable (None: none)."""
    if value is not None and not callable(value):
        fail(name, f"{name} must be a callable(done, total) or None, got {describe(value)}")
    return value


def path(value, name: str, what: str = "file"):
    """A path: text or an ``os.PathLike`` (not empty)."""
    if not isinstance(value, str | os.PathLike) or (isinstance(value, str) and not value):
        fail(name, f"{name} must be the path of a {what}, got {describe(value)}")
    return value


def floats(value, name: str, *, finite: bool | None = True, what: str | None = None
           ) -> np.ndarray:
    """``value`` as an array of floats: numbers (or plain decimal texts), not bools, ``None``,
    complex numbers or ragged nesting. ``finite``: True refuses NaN and +-inf, False NaN only,
    None neither (the caller checks)."""
    what = what or name
    if isinstance(value, bytes):
        fail(name, f"{what} must be numbers, got the bytes {value!r}")
    if isinstance(value, Mapping | set):
        fail(name, f"{what} must be numbers, got {describe(value)}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        fail(name, f"{what} must be numbers (a sequence of equal-length rows), got "
                   f"{describe(value)}")
    kind = arr.dtype.kind  # a text (one number) is a 0-d array of kind U
    if kind in "iuf":
        out = arr.astype(float, copy=False)
    elif kind in "UO":
        flat = []
        for v in arr.ravel():
            if isinstance(v, str):
                try:
                    flat.append(read_float(v))
                except ValueError:
                    fail(name, f"{what} must be numbers, got {v!r}")
            elif isinstance(v, Real) and not isinstance(v, bool | np.bool_):
                flat.append(float(v))
            else:
                fail(name, f"{what} must be numbers, got an element {describe(v)}")
        out = np.array(flat, float).reshape(arr.shape)
    else:
        fail(name, f"{what} must be real numbers, got {arr.dtype} values")
    bad = (np.isnan(out) | (np.isinf(out) if finite else False)) if finite is not None else False
    if np.any(bad):
        fail(name, f"{what} must be {'finite ' if finite else ''}numbers, got "
                   f"{float(out[bad].flat[0])}")
    return out


def instance(value, cls: type, name: str, how: str = ""):
    """``value`` if it is a ``cls`` (e.g. a :class:`~cablewec.model.robot.Robot`), else the one-line
    error naming ``name`` and, in ``how``, how one is made (``"cablewec.load_robot(path)"``).
    The class comes from the caller, so this module imports nothing above the base."""
    if not isinstance(value, cls):
        fail(name, f"{name} must be a {cls.__name__}" + (f" ({how})" if how else "")
             + f", got {describe(value)}")
    return value
