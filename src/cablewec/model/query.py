"""The WEC query of Eq. 4-7: objective, fixed / bounded / free components, tension bounds.

In the direction frame ``T`` (Eq. 3) the total wrench has components ``c = T.T @ W @ [tau; 1]``.
One component is the objective ``Gamma`` (``f_d`` for a force, ``t_d`` -- planar ``t`` -- for a
torque); each other component is

* **fixed** -- a row of ``A``: ``c_j = w~_R,j`` (default: every other component fixed at 0);
* **bounded** -- a row of ``B``: ``lo_j <= c_j <= hi_j`` (either side may be infinite);
* **free** -- unconstrained.

The LP solved is Eq. 7::

    WEC = max  c_Gamma(tau)
          s.t. A [tau; 1] = w~_R,   lo <= B [tau; 1] <= hi,   tau_min <= tau <= tau_max

The number k of fixed components must satisfy ``k <= min(n - 1, m - 1)`` (paper, after Eq. 7).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from cablewec._base import arguments
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec.model.direction import (
    check_frame,
    component_names,
    frame_direction,
    parse_direction,
    spatial_frames,
)
from cablewec.model.robot import Robot


class Kind:
    """Role of a direction-frame component in the query: the codes of :attr:`Query.kind`.

    Plain ints, not an ``IntEnum``: numpy looks up ``__array_ufunc__`` (and the like) on the type
    of every scalar that is not a builtin, an enum's failed lookup runs Python code
    (``EnumType.__getattr__``), and numpy drops whatever that code raises, a KeyboardInterrupt
    too: a Ctrl-C arriving during ``kind == Kind.FIXED`` was lost and the command ran on (a new
    user's trial: 1 HiGHS map in 10-20; ``tests/test_interrupt.py``).
    """

    OBJECTIVE = 0
    FIXED = 1
    BOUNDED = 2
    FREE = 3


OBJECTIVES = ("force", "torque")


@dataclass(frozen=True, eq=False)
class Query:
    """A validated WEC query for one robot (use :func:`make_query`).

    Attributes
    ----------
    objective : {"force", "torque"}
    frame : ndarray, shape (n, n)
        Direction frame T (columns: frame axes in world components).
    kind : ndarray of int, shape (n,)
        :class:`Kind` of each frame component.
    lo, hi : ndarray, shape (n,)
        Fixed value (``lo == hi``) or bounds of each component; NaN for objective and free.
    t_min, t_max : ndarray, shape (m,)
        Tension bounds for this query (N).
    extra_wrench : ndarray, shape (n,)
        Wrench added to the robot's external wrench (world axes, at the centre of mass).
    names : tuple of str
        Component names.
    """

    objective: str
    frame: np.ndarray
    kind: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    t_min: np.ndarray
    t_max: np.ndarray
    extra_wrench: np.ndarray
    names: tuple[str, ...]

    @property
    def objective_index(self) -> int:
        return int(np.flatnonzero(self.kind == Kind.OBJECTIVE)[0])

    @property
    def k(self) -> int:
        """Number of fixed components (rows of A)."""
        return int(np.sum(self.kind == Kind.FIXED))

    @property
    def unit(self) -> str:
        return "N" if self.objective == "force" else "N·m"

    @property
    def all_fixed(self) -> bool:
        """True when every component but the objective is fixed (the paper's default form)."""
        return self.k == len(self.kind) - 1

    def with_frame(self, frame: np.ndarray) -> Query:
        """The same query in another direction frame ``(n, n)``."""
        return Query(self.objective, np.asarray(frame, float), self.kind, self.lo, self.hi,
                     self.t_min, self.t_max, self.extra_wrench, self.names)

    def to_dict(self) -> dict:
        comps = {}
        for j, name in enumerate(self.names):
            kd = int(self.kind[j])
            if kd == Kind.FIXED:
                comps[name] = {"fixed": float(self.lo[j]) + 0.0}
            elif kd == Kind.BOUNDED:
                comps[name] = {"bounded": [_num(self.lo[j]), _num(self.hi[j])]}
            elif kd == Kind.FREE:
                comps[name] = "free"
            else:
                comps[name] = "objective"
        dim = 2 if len(self.names) == 3 else 3
        return {
            "objective": self.objective,
            "direction": (self.frame[:dim, 0] + 0.0).tolist(),  # + 0.0: no -0.0 in output
            "frame": (self.frame + 0.0).tolist(),
            "components": comps,
            "tension_min": self.t_min.tolist(),
            "tension_max": self.t_max.tolist(),
            "extra_wrench": self.extra_wrench.tolist(),
        }


def _num(x: float):
    return None if not math.isfinite(x) else float(x) + 0.0


def _as_float(val, what: str, label: str) -> float:
    """A number, or text in plain decimal notation (:mod:`cablewec._base.numbers`); +-inf
    allowed."""
    return arguments.real(val, label, finite=None, what=what)


def _limit(values, what: str, label: str) -> None:
    """Refuse finite numbers beyond ``MAX_INPUT_MAGNITUDE`` (they overflow the solvers' ranges;
    an infinite bound means no bound and is left alone)."""
    arr = np.atleast_1d(np.asarray(values, float))
    big = np.isfinite(arr) & (np.abs(arr) > tol.MAX_INPUT_MAGNITUDE)
    if np.any(big):
        raise CablewecError(f"{what} must be at most {tol.MAX_INPUT_MAGNITUDE:g} in magnitude, "
                            f"got {float(arr[big][0]):g}", field=label)


def _check_name(robot: Robot, name: str, label: str) -> int:
    names = component_names(robot)
    if name in names:
        return names.index(name)
    close = difflib.get_close_matches(name, names, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    raise CablewecError(f"unknown component '{name}' for a {robot.model} robot (components: "
                        f"{' '.join(names)}){hint}", field=label)


def tension_bounds(robot: Robot, tension) -> tuple[np.ndarray, np.ndarray]:
    """``(t_min, t_max)`` ``(m,)`` each: the robot's (``tension`` None), or ``tension`` =
    ``(t_min, t_max)`` (each a number or one per cable) checked."""
    if tension is None:
        t_min, t_max = robot.t_min, robot.t_max
    else:
        lo_t, hi_t = arguments.pair(tension, "tension", "tension bounds are (t_min, t_max), "
                                               "each a number or one per cable, or 'LO:HI'")
        lo_t = arguments.floats(lo_t, "tension", what="tension bounds")
        hi_t = arguments.floats(hi_t, "tension", what="tension bounds")
        try:
            t_min = np.broadcast_to(lo_t, (robot.m,)).copy()
            t_max = np.broadcast_to(hi_t, (robot.m,)).copy()
        except ValueError:
            raise CablewecError(f"tension bounds are (t_min, t_max), each a number or one per "
                                f"cable ({robot.m})", field="tension") from None
        if not (np.all(np.isfinite(t_min)) and np.all(np.isfinite(t_max))):
            raise CablewecError("tension bounds must be finite numbers", field="tension")
        _limit(np.concatenate([t_min, t_max]), "tension bounds", "tension")
        if np.any(t_min < 0):
            raise CablewecError("tension min must be >= 0", field="tension")
        if np.any(t_min > t_max):
            raise CablewecError("tension min > max", field="tension")
    return t_min, t_max


def make_query(robot: Robot, *, objective: str = "force", direction=None,
               fix: Mapping[str, float] | None = None,
               bound: Mapping[str, tuple[float, float]] | None = None,
               free: Iterable[str] = (), tension: tuple | None = None,
               extra_wrench=None) -> Query:
    """Build and validate a WEC query (Eq. 7).

    Parameters
    ----------
    robot : Robot
    objective : {"force", "torque"}
        Maximise the force along d (``f_d``) or the torque about d (``t_d``; planar ``t``).
    direction : str, ndarray or None
        A direction as :func:`cablewec.model.direction.parse_direction` reads it, a direction vector
        ``(dim,)``, a frame ``(n, n)`` or (spatial) a rotation ``R = [d o1 o2]`` ``(3, 3)``.
        Default ``+x`` (planar torque: positive normal).
    fix : mapping name -> value
        Components held at a value (default: every component not bounded or free, at 0).
    bound : mapping name -> (lo, hi)
        Components kept within ``[lo, hi]``; use ``-inf`` / ``inf`` for a one-sided bound.
    free : iterable of names
        Components left unconstrained.
    tension : (t_min, t_max) or None
        Tension bounds for this query (scalars or shape (m,)); default the robot's.
    extra_wrench : array_like, shape (n,), optional
        Wrench added to the robot's external wrench, world axes.

    Examples
    --------
    The paper's Eq. 9 (suspended planar robot): maximise f_x, torque fixed at 0, 0 <= f_z <= 5.

    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xz", anchors=[[-1, 1], [1, 1]],
    ...           attachments=[[-0.2, 0.1], [0.2, 0.1]], t_min=5, t_max=100, mass=5)
    >>> q = make_query(r, direction="+x", bound={"f_o": (0, 5)})
    >>> q.k, q.names
    (1, ('f_d', 'f_o', 't'))
    """
    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    if not isinstance(objective, str) or objective not in OBJECTIVES:
        raise CablewecError(f"objective must be 'force' or 'torque', got {objective!r}",
                            field="objective")
    arguments.mapping(fix, "fix")
    arguments.mapping(bound, "bound")
    free = arguments.names(free, "free") or ()
    names = component_names(robot)
    n = robot.n
    if direction is None or isinstance(direction, str):
        T = parse_direction(robot, direction, torque=objective == "torque")
    else:
        try:
            arr = arguments.floats(direction, "direction", finite=None)
        except CablewecError:
            raise CablewecError(f"cannot read {arguments.describe(direction)} as a direction",
                                field="direction") from None
        if arr.shape == (n, n):
            T = check_frame(robot, arr)
        elif not robot.planar and arr.shape == (3, 3):  # a rotation R = [d o1 o2]
            T = check_frame(robot, spatial_frames(arr)[0])
        else:
            from cablewec.model.direction import frames_from_directions
            T = frames_from_directions(robot, arr.reshape(1, -1))[0]
    obj = 0 if objective == "force" else (2 if robot.planar else 3)
    kind = np.full(n, Kind.FIXED, dtype=np.int8)
    kind[obj] = Kind.OBJECTIVE
    lo = np.zeros(n)
    hi = np.zeros(n)
    lo[obj] = hi[obj] = np.nan
    seen: dict[int, str] = {}

    def claim(name: str, how: str) -> int:
        j = _check_name(robot, name, how)
        if j == obj:
            done = {"fix": "fixed", "bound": "bounded", "free": "free"}[how]
            raise CablewecError(f"'{name}' is the objective of this query; it cannot also be "
                                f"{done}", field=how)
        if j in seen:
            raise CablewecError(f"component '{name}' is given twice (in {seen[j]} and in {how})",
                                field=how)
        seen[j] = how
        return j

    for name, val in (fix or {}).items():
        j = claim(name, "fix")
        v = _as_float(val, f"fixed value of '{name}'", "fix")
        if not math.isfinite(v):
            raise CablewecError(f"fixed value of '{name}' must be finite, got {val}",
                                field="fix")
        _limit(v, f"fixed value of '{name}'", "fix")
        lo[j] = hi[j] = v
    for name, pair in (bound or {}).items():
        a, b = arguments.pair(pair, "bound", f"bounds of '{name}' are (lo, hi)")
        j = claim(name, "bound")
        a = _as_float(a, f"lower bound of '{name}'", "bound")
        b = _as_float(b, f"upper bound of '{name}'", "bound")
        if math.isnan(a) or math.isnan(b):
            raise CablewecError(f"bounds of '{name}' must be numbers", field="bound")
        if a == math.inf or b == -math.inf:
            raise CablewecError(f"bounds of '{name}' ({a:g}, {b:g}) admit no value: the lower "
                                f"bound must be below +inf and the upper above -inf",
                                field="bound")
        _limit([a, b], f"bounds of '{name}'", "bound")
        if a > b:
            raise CablewecError(f"bounds of '{name}': lower {a} > upper {b}", field="bound")
        if a == b and math.isfinite(a):
            raise CablewecError(f"bounds of '{name}' are equal ({a}); use --fix {name}={a}",
                                field="bound")
        kind[j] = Kind.BOUNDED if (math.isfinite(a) or math.isfinite(b)) else Kind.FREE
        lo[j], hi[j] = (a, b) if kind[j] == Kind.BOUNDED else (np.nan, np.nan)
    for name in free:
        j = claim(name, "free")
        kind[j] = Kind.FREE
        lo[j] = hi[j] = np.nan

    k = int(np.sum(kind == Kind.FIXED))
    kmax = min(n - 1, robot.m - 1)
    if k > kmax:
        fixed = [names[j] for j in range(n) if kind[j] == Kind.FIXED]
        raise CablewecError(
            f"{k} fixed components ({' '.join(fixed)}) but at most min(n-1, m-1) = {kmax} can "
            f"be fixed for n={n} dofs and m={robot.m} cables (paper, Eq. 7): bound some of them "
            f"instead, e.g. --bound {fixed[-1]}=-1:1, or leave them --free", field="query")

    t_min, t_max = tension_bounds(robot, tension)
    try:
        ext = np.zeros(n) if extra_wrench is None else arguments.floats(
            extra_wrench, "extra_wrench", finite=None).ravel()
    except CablewecError:
        raise CablewecError(f"cannot read {arguments.describe(extra_wrench)} as a wrench",
                            field="extra_wrench") from None
    if ext.shape != (n,):
        raise CablewecError(f"the extra external wrench has {n} components for a {robot.model} "
                            f"robot, got {ext.size}", field="extra_wrench")
    if not np.all(np.isfinite(ext)):
        raise CablewecError("external wrench values must be finite", field="extra_wrench")
    _limit(ext, "external wrench values", "extra_wrench")
    for a in (T, kind, lo, hi, t_min, t_max, ext):
        a.setflags(write=False)
    return Query(objective, T, kind, lo, hi, t_min, t_max, ext, names)


def equilibrium_query(robot: Robot, *, tension=None, extra_wrench=None) -> Query:
    """The force along +x with every other component fixed at 0, for any number of cables.

    Static feasibility (the SFW) asks whether ``S tau + w_e = 0`` has tensions within bounds:
    0 must lie between this LP's minimum and maximum. It is the paper's default query but
    without the rule ``k <= min(n - 1, m - 1)`` (after Eq. 7), which keeps a *WEC* query
    meaningful; an under-actuated robot (m < n) is statically feasible only where its n - 1
    fixed rows happen to be consistent, which is exactly what the SFW must find.
    """
    free = list(component_names(robot)[1:])
    q = make_query(robot, objective="force", free=free, tension=tension,
                   extra_wrench=extra_wrench)
    kind = np.full(robot.n, Kind.FIXED, dtype=np.int8)
    kind[0] = Kind.OBJECTIVE
    lo = np.zeros(robot.n)
    lo[0] = np.nan
    hi = lo.copy()
    for a in (kind, lo, hi):
        a.setflags(write=False)
    return Query(q.objective, q.frame, kind, lo, hi, q.t_min, q.t_max, q.extra_wrench, q.names)


def frame_rows(W: np.ndarray, query: Query) -> np.ndarray:
    """Rows of Eq. 3, ``T.T @ W``: the wrench matrix in the direction frame, ``(P, n, m + 1)``.

    An entry within ``FRAME_ROW_NOISE_ULPS`` of its rounding bound ``eps * (|T|.T @ |W|)`` is an
    exact zero of the geometry and is returned as 0 (the compiled frame rows of
    :mod:`cablewec._kernels.geometry` apply the same rule): two cables along d have no component
    along o, and a row that is zero for every tension must stay ``0 = v``, not become a binding
    constraint once scaled (issue 9).

    Examples
    --------
    Two collinear cables along y, d = +y (the torque left free: two cables allow one fixed
    component): the ``f_o`` row is exactly zero.

    >>> from cablewec.model.robot import Robot
    >>> from cablewec.model.wrench_matrix import wrench_matrix
    >>> r = Robot(model="planar", plane="xy", anchors=[[0, -1], [0, 1]],
    ...           attachments=[[0, 0], [0, 0]], t_min=1, t_max=10)
    >>> q = make_query(r, direction="+y", free=["t"])
    >>> frame_rows(wrench_matrix(r, [0, 0.3, 0]), q)[0].tolist()
    [[-1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    """
    return rotate_rows(query.frame, W)


def frame_noise() -> float:
    """The factor of the exact-zero rule of the frame rows: an entry at most this times
    ``sum_j |T_ji| |W_jk|`` is 0 (``FRAME_ROW_NOISE_ULPS`` units of the double's epsilon)."""
    return tol.FRAME_ROW_NOISE_ULPS * float(np.finfo(float).eps)


def rotate_rows(T: np.ndarray, W: np.ndarray) -> np.ndarray:
    """``T.T @ W`` for a frame ``T`` ``(n, n)`` and wrench matrices ``W`` ``(P, n, m + 1)`` (or
    one, ``(n, m + 1)``), with the exact zeros of :func:`frame_rows`."""
    T = np.asarray(T, float)
    W = np.asarray(W, float)
    M = np.einsum("ji,...jk->...ik", T, W)
    noise = frame_noise() * np.einsum("ji,...jk->...ik", np.abs(T), np.abs(W))
    return np.where(np.abs(M) <= noise, 0.0, M)


def query_direction(robot: Robot, query: Query) -> np.ndarray:
    """The direction of interest d in world coordinates, shape ``(dim,)``."""
    return frame_direction(robot, query.frame)
