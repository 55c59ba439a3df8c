"""The words and symbols on the figures: the WEC's symbol as the paper writes it
(:math:`WEC^f_x`, :math:`WEC^t_{-y}`, paper section 2 after Eq. 7), the query in one line, units
-- all as matplotlib mathtext (``$...$``), so that nothing raw such as ``WEC_x^f`` or ``m^2``
reaches a title.
"""

from __future__ import annotations

import numpy as np

from cablewec.model.query import Kind, Query
from cablewec.model.robot import Robot

#: Unit strings as mathtext.
UNITS_TEX = {"m^2": r"m$^2$", "m^3": r"m$^3$", "N·m": r"N$\cdot$m"}

_TOL = 1e-9


def unit_tex(unit: str) -> str:
    """``unit`` with powers and products rendered (``"m^2"`` -> ``"m$^2$"``)."""
    return UNITS_TEX.get(unit, unit)


def _axis_name(vec: np.ndarray, names: tuple[str, ...]) -> str | None:
    """``"x"``, ``"-y"`` ... when ``vec`` is a world axis, else None."""
    k = int(np.argmax(np.abs(vec)))
    if abs(abs(float(vec[k])) - 1.0) > _TOL or np.sum(np.abs(vec) > _TOL) != 1:
        return None
    return ("-" if vec[k] < 0 else "") + names[k]


def direction_name(robot: Robot, query: Query) -> str:
    """The direction of interest as the paper writes it below WEC: an axis (``"x"``, ``"-y"``),
    or ``"d"`` when d is no world axis. Planar torque: the axis normal to the plane, signed by the
    frame (the torque is about it)."""
    if robot.planar:
        if query.objective == "torque":
            normal = {"xy": "z", "xz": "y"}.get(robot.plane, "n")
            return ("-" if float(query.frame[2, 2]) < 0 else "") + normal
        return _axis_name(np.asarray(query.frame[:2, 0], float), robot.axis_names) or "d"
    return _axis_name(np.asarray(query.frame[:3, 0], float), ("x", "y", "z")) or "d"


def wec_symbol(robot: Robot, query: Query) -> str:
    """:math:`\\mathrm{WEC}^{f}_{x}` (force) or :math:`\\mathrm{WEC}^{t}_{-y}` (torque) as
    mathtext."""
    sup = "f" if query.objective == "force" else "t"
    return rf"$\mathrm{{WEC}}^{{{sup}}}_{{{direction_name(robot, query)}}}$"


def component_tex(name: str) -> str:
    """A wrench component's name (``f_o1``, ``t_d``, ``t``) as mathtext."""
    head, _, tail = name.partition("_")
    return f"${head}_{{{tail}}}$" if tail else f"${head}$"


def _g(v: float) -> str:
    return f"{float(v) + 0.0:g}"


def query_text(query: Query) -> str:
    """The query in one line: the other components (fixed / bounded / free, in the direction
    frame, paper Eq. 6-7) and the tension bounds, e.g. ``f_o in [0, 5] N, t = 0; tension
    5..100 N``."""
    parts = []
    fixed = [j for j, k in enumerate(query.kind) if k == Kind.FIXED]
    if fixed and all(query.lo[j] == 0 for j in fixed) and len(fixed) > 1:
        parts.append("others = 0" if len(fixed) == len(query.kind) - 1 else
                      ", ".join(component_tex(query.names[j]) for j in fixed) + " = 0")
        fixed = []
    for j, name in enumerate(query.names):
        kd = int(query.kind[j])
        if kd == Kind.FIXED and j in fixed:
            parts.append(f"{component_tex(name)} = {_g(query.lo[j])}")
        elif kd == Kind.BOUNDED:
            lo, hi = query.lo[j], query.hi[j]
            lo_s = "-inf" if not np.isfinite(lo) else _g(lo)
            hi_s = "inf" if not np.isfinite(hi) else _g(hi)
            parts.append(rf"{component_tex(name)} $\in$ [{lo_s}, {hi_s}]")
        elif kd == Kind.FREE:
            parts.append(f"{component_tex(name)} free")
    t_lo, t_hi = np.asarray(query.t_min, float), np.asarray(query.t_max, float)
    if np.ptp(t_lo) == 0 and np.ptp(t_hi) == 0:
        tension = f"tension {_g(t_lo[0])}..{_g(t_hi[0])} N"
    else:
        tension = f"tension {_g(t_lo.min())}..{_g(t_hi.max())} N (per cable)"
    text = ", ".join(parts)
    if np.any(np.asarray(query.extra_wrench, float) != 0):
        text += ", extra wrench"
    return f"{text}; {tension}" if text else tension


def wec_label(robot: Robot, query: Query) -> str:
    """The colour bar's label: the symbol and its unit, e.g. ``WEC^f_x (N)``."""
    return f"{wec_symbol(robot, query)} ({unit_tex(query.unit)})"


def map_title(robot: Robot, query: Query, where: str) -> str:
    """A map's title: robot, the WEC's symbol and unit, where it is drawn (``"over the SEW"``),
    and the query on a second line."""
    return f"{robot.name}: {wec_label(robot, query)} {where}\n{query_text(query)}"
