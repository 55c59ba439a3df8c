"""The query as people write it -- command-line texts or Python values -- turned into the keyword
arguments of :func:`cablewec.model.query.make_query`.

One reader for both front ends: the command line passes its option texts (``--fix f_o=0``,
``--bound f_o=0:5``, ``--tension 5:100``, ``--external-wrench 0,-49,0``); the Python API
(:mod:`cablewec.api`) passes the same texts or Python values (``fix={"f_o": 0}``,
``bound={"f_o": (0, 5)}``, ``tension=(5, 100)``, ``external_wrench=[0, -49, 0]``).
Errors name the library's parameter (``fix``, ``bound``, ``tension``, ``extra_wrench``); the
command line prints its flag instead (:mod:`cablewec.cli.flags`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

from cablewec._base.errors import CablewecError
from cablewec._base.numbers import BLANKS

if TYPE_CHECKING:
    from cablewec.model.query import Query
    from cablewec.model.robot import Robot


def _float(text: str, label: str, allow_inf: bool = False) -> float:
    from cablewec._base.numbers import read_float

    try:
        v = read_float(text)
    except ValueError:
        raise CablewecError(f"expected a number, got {text!r}", field=label) from None
    if math.isnan(v) or (not allow_inf and math.isinf(v)):
        raise CablewecError(f"expected a finite number, got {text!r}", field=label)
    return v


def parse_range(text: str, label: str) -> tuple[float, float]:
    """``LO:HI`` with either side empty (infinite)."""
    if ":" not in text:
        raise CablewecError(f"expected LO:HI, got {text!r}", field=label)
    a, _, b = text.partition(":")
    lo = -math.inf if a.strip(BLANKS) == "" else _float(a, label, allow_inf=True)
    hi = math.inf if b.strip(BLANKS) == "" else _float(b, label, allow_inf=True)
    if lo > hi:
        raise CablewecError(f"lower bound {lo} > upper bound {hi}", field=label)
    return lo, hi


def parse_assignments(items: list[str] | None, label: str) -> list[tuple[str, str]]:
    """``NAME=VALUE`` texts as ``(name, value text)`` pairs."""
    out = []
    for it in items or []:
        if not isinstance(it, str):
            raise CablewecError(f"expected NAME=VALUE text or a mapping, got {it!r}", field=label)
        name, eq, val = it.partition("=")
        if not eq or not name.strip():
            raise CablewecError(f"expected NAME=VALUE, got {it!r}", field=label)
        out.append((name.strip(), val.strip(BLANKS)))
    return out


def parse_vector(text: str, label: str) -> list[float]:
    """Comma-separated numbers."""
    return [_float(v, label) for v in text.split(",")]


def tension_pair(value) -> tuple:
    """Tension bounds given as numbers: the pair ``(t_min, t_max)``, each a number or one per
    cable."""
    from cablewec._base import arguments  # numpy: not at the command line's start-up

    return arguments.pair(value, "tension", "tension bounds are (t_min, t_max), each a number "
                                            "or one per cable, or 'LO:HI'")


def _texts(items) -> list:
    """One text or a sequence of them, as a list."""
    return [items] if isinstance(items, str) else list(items or [])


@dataclasses.dataclass(frozen=True)
class QueryOptions:
    """The query options of a command or an API call, as given.

    Attributes
    ----------
    direction : str, array_like or None
        As :func:`cablewec.model.query.make_query` (text as on the command line, degrees).
    torque : bool
        Maximise the torque about d instead of the force along d.
    fix : list of "NAME=VALUE" texts, or mapping name -> value
    bound : list of "NAME=LO:HI" texts (either side may be empty), or mapping name -> (lo, hi)
        where ``lo`` / ``hi`` may also be given together as one ``"LO:HI"`` text.
    free : list of names, or one name
    tension : "LO:HI" text, or (t_min, t_max) (scalars or one per cable, N)
    external_wrench : comma-separated text, or array_like (n,), world axes
    """

    direction: object = None
    torque: bool = False
    fix: object = None
    bound: object = None
    free: object = None
    tension: object = None
    external_wrench: object = None

    def _fixes(self) -> dict:
        from cablewec._base import arguments

        arguments.mapping(self.fix, "fix", texts=True)
        if isinstance(self.fix, Mapping):
            return dict(self.fix)
        return {k: _float(v, "fix") for k, v in self._pairs(self.fix, "fix", "--fix")}

    def _bounds(self) -> dict:
        from cablewec._base import arguments

        arguments.mapping(self.bound, "bound", texts=True)
        if isinstance(self.bound, Mapping):
            return {k: (parse_range(v, "bound") if isinstance(v, str) else v)
                    for k, v in self.bound.items()}
        return {k: parse_range(v, "bound")
                for k, v in self._pairs(self.bound, "bound", "--bound")}

    @staticmethod
    def _pairs(items, label: str, how: str) -> list[tuple[str, str]]:
        # make_query refuses a component given to two options; one given twice to the same
        # option would be lost in its mapping, so that is refused here
        pairs = parse_assignments(_texts(items), label)
        names = [k for k, _ in pairs]
        for i, k in enumerate(names):
            if k in names[:i]:
                raise CablewecError(f"component '{k}' is given twice ({how} and {how})",
                                    field=label)
        return pairs

    def spec(self) -> dict:
        """The keyword arguments of :func:`cablewec.model.query.make_query` (``tension`` and
        ``extra_wrench`` only when given), validated as far as they go without a robot."""
        from cablewec._base import arguments

        torque = arguments.boolean(self.torque, "torque")
        fixes = self._fixes()
        bounds = self._bounds()
        spec: dict = {"objective": "torque" if torque else "force",
                      "direction": self.direction, "fix": fixes, "bound": bounds,
                      "free": [f.strip() for f in arguments.names(self.free, "free") or ()]}
        tension = self.tension_bounds()
        if tension is not None:
            spec["tension"] = tension
        extra = self.extra_wrench()
        if extra is not None:
            spec["extra_wrench"] = extra
        return spec

    def query(self, robot: Robot) -> Query:
        """The query for ``robot``."""
        from cablewec.model.query import make_query

        return make_query(robot, **self.spec())

    def tension_bounds(self) -> tuple | None:
        """``LO:HI`` (both finite) or ``(t_min, t_max)`` as given, or None."""
        if self.tension is None:
            return None
        if not isinstance(self.tension, str):
            return tension_pair(self.tension)
        lo, hi = parse_range(self.tension, "tension")
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise CablewecError("tension bounds must be finite", field="tension")
        return lo, hi

    def extra_wrench(self) -> list[float] | None:
        """The extra external wrench as numbers, or None."""
        w = self.external_wrench
        if w is None or (isinstance(w, str) and not w):
            return None
        if isinstance(w, str):
            return parse_vector(w, "extra_wrench")
        return w
