"""Direction-free indices built on the WEC (paper section 3.1, Fig. 4b-c): the minimum force (or
torque) guaranteed along every direction, the maximum over directions, and isotropy.

With every wrench component but the objective fixed at 0 (the paper's default query, Eq. 4-5),
``WEC_d`` is the largest force the cables can exert along the unit direction ``d``. Over all
directions:

* ``min_d WEC_d`` -- the **minimum guaranteed** force (Fig. 4b): whatever the direction, at least
  this much can be exerted (negative when even equilibrium, zero force, is out of reach along some
  direction: the pose is then outside the Statically Feasible Workspace);
* ``max_d WEC_d`` -- the largest force along any direction;
* **isotropy** ``min_d WEC_d / max_d WEC_d`` (Fig. 4c): 1 when the robot can push equally hard
  everywhere, 0 when some direction gets nothing.

Method: ``"exact"`` asks :mod:`cablewec.solvers.extremes` (``min_wec`` / ``max_wec``: the
exact optimum over the continuum of directions, from the available-wrench zonotope);
``"sweep"`` evaluates the WEC along a dense set of directions (planar: every ``step`` degrees;
spatial: ``count`` Fibonacci directions) and returns the smallest and largest of those exact
values -- the sampled minimum is an upper bound of the true one. ``"auto"`` uses ``"exact"``
unless the robot has more facet pairs than the exact method enumerates (``MAX_FACETS``), else
``"sweep"``; the result says which (``method``). A pose at which some direction's query is
infeasible (no tensions give a pure force along it) has status ``infeasible``: nothing is
guaranteed there.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec.analyses.directions import sphere_directions, step_directions
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR, STATUSES
from cablewec.model.direction import frames_from_directions, planar_frames
from cablewec.model.pose import as_poses
from cablewec.model.query import make_query
from cablewec.model.robot import Robot

METHODS = ("auto", "exact", "sweep")


def exact_fits(robot: Robot, tension=None) -> bool:
    """Can the exact extremes enumerate this robot's facets (at most ``MAX_FACETS`` pairs)?"""
    from cablewec.solvers.engine import facet_count

    t_min = robot.t_min if tension is None else np.broadcast_to(tension[0], (robot.m,))
    t_max = robot.t_max if tension is None else np.broadcast_to(tension[1], (robot.m,))
    return facet_count(t_min, t_max, robot.n) <= tol.MAX_FACETS


@dataclass(frozen=True)
class DirectionExtremes:
    """The smallest and largest WEC over all directions, at each pose.

    Attributes
    ----------
    objective : {"force", "torque"}
    min_value, max_value : ndarray, shape (P,)
        ``min_d WEC_d`` and ``max_d WEC_d`` (N or N·m); NaN unless ``status`` is optimal.
    min_direction, max_direction : ndarray, shape (P, dim)
        Unit directions achieving them (planar torque: ``(P, 1)`` holding the sign +-1 of the
        axis normal to the plane).
    status : ndarray of int8, shape (P,)
    method : {"exact", "sweep"}
    directions : int
        Number of directions swept (0 for exact).
    poses : ndarray, shape (P, pose_dim)
    unit : str
    min_exact, max_exact : bool
        Whether the minimum / maximum is exact over the continuum of directions (False: the best
        of the sampled directions; :func:`cablewec.solvers.extremes.max_wec` samples spatial
        maxima).
    """

    objective: str
    min_value: np.ndarray
    max_value: np.ndarray
    min_direction: np.ndarray
    max_direction: np.ndarray
    status: np.ndarray
    method: str
    directions: int
    poses: np.ndarray
    unit: str
    min_exact: bool = False
    max_exact: bool = False

    @property
    def isotropy(self) -> np.ndarray:
        """``min_value / max_value`` (NaN where undefined or ``max_value <= 0``), shape (P,)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self.min_value / self.max_value
        return np.where(self.max_value > 0, out, np.nan)

    def to_dict(self) -> dict:
        ok = self.status == OPTIMAL

        def stats(a):
            v = a[ok & np.isfinite(a)]
            return ({"min": float(v.min()), "max": float(v.max()), "mean": float(v.mean())}
                    if v.size else {"min": None, "max": None, "mean": None})

        return {
            "objective": self.objective,
            "method": self.method,
            "directions": int(self.directions),
            "min_exact": bool(self.min_exact),
            "max_exact": bool(self.max_exact),
            "poses": int(self.status.size),
            "status_counts": {s.value: int(np.sum(self.status == i))
                              for i, s in enumerate(STATUSES)},
            "unit": self.unit,
            "min_guaranteed": stats(self.min_value),
            "max_over_directions": stats(self.max_value),
            "isotropy": stats(self.isotropy),
        }


def sweep_frames(robot: Robot, *, objective: str = "force", step: float = 1.0,
                 count: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """Direction frames ``(D, n, n)`` and directions ``(D, dim)`` (planar torque ``(2, 1)``) of a
    dense sweep: planar forces every ``step`` degrees, spatial ``count`` sphere directions."""
    if robot.planar:
        if objective == "torque":
            return (np.stack([planar_frames([0.0], 1.0)[0], planar_frames([0.0], -1.0)[0]]),
                    np.array([[1.0], [-1.0]]))
        ang = np.radians(step_directions(step))
        return planar_frames(ang), np.column_stack([np.cos(ang), np.sin(ang)])
    d = sphere_directions(int(count))
    return frames_from_directions(robot, d), d


def _sweep(robot, poses, query, frames, dirs, solver, progress):
    batch = evaluate(robot, poses, query, directions=frames, solver=solver, progress=progress)
    v, st = batch.values, batch.status
    P = poses.shape[0]
    status = np.full(P, OPTIMAL, dtype=np.int8)
    status[np.any(st != OPTIMAL, axis=1)] = INFEASIBLE
    status[np.any(st == INVALID_POSE, axis=1)] = INVALID_POSE
    bad = np.any(~np.isin(st, (OPTIMAL, INFEASIBLE, INVALID_POSE)), axis=1)
    status[bad & (status == INFEASIBLE)] = SOLVER_ERROR
    ok = status == OPTIMAL
    vv = np.where(np.isfinite(v), v, np.inf)
    i_min = np.argmin(vv, axis=1)
    i_max = np.argmax(np.where(np.isfinite(v), v, -np.inf), axis=1)
    rows = np.arange(P)
    vmin = np.where(ok, v[rows, i_min], np.nan)
    vmax = np.where(ok, v[rows, i_max], np.nan)
    dmin = np.where(ok[:, None], dirs[i_min], np.nan)
    dmax = np.where(ok[:, None], dirs[i_max], np.nan)
    return vmin, vmax, dmin, dmax, status


def _exact(robot, poses, objective, tension, extra):
    from cablewec.solvers import extremes

    lo = extremes.min_wec(robot, poses, objective=objective, tension=tension, extra_wrench=extra)
    hi = extremes.max_wec(robot, poses, objective=objective, tension=tension, extra_wrench=extra)
    status = np.asarray(lo.status, np.int8).copy()
    status[np.asarray(hi.status) != OPTIMAL] = np.asarray(hi.status)[
        np.asarray(hi.status) != OPTIMAL]
    ok = status == OPTIMAL
    vmin = np.where(ok, np.asarray(lo.value, float), np.nan)
    vmax = np.where(ok, np.asarray(hi.value, float), np.nan)
    k = 1 if (robot.planar and objective == "torque") else robot.dim

    def rows(a):  # (P, k) even for P = 0 (an empty workspace)
        return np.asarray(a, float).reshape(len(ok), k)

    dmin = np.where(ok[:, None], rows(lo.direction), np.nan)
    dmax = np.where(ok[:, None], rows(hi.direction), np.nan)
    return vmin, vmax, dmin, dmax, status, bool(lo.exact), bool(hi.exact)


def direction_extremes(robot: Robot, poses, *, objective: str = "force", tension=None,
                       extra_wrench=None, method: str = "auto", step: float = 1.0,
                       count: int = 2000, solver: str = "auto",
                       progress: Callable[[int, int], None] | None = None) -> DirectionExtremes:
    """``min_d WEC_d`` and ``max_d WEC_d`` over every direction d, every other component at 0.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim)
        Poses, angles in radians.
    objective : {"force", "torque"}
    tension : (t_min, t_max), optional
        Tension bounds (scalars or (m,)); default the robot's.
    extra_wrench : array_like, shape (n,), optional
    method : {"auto", "exact", "sweep"}
        See the module docstring.
    step : float
        Planar sweep step in degrees (must divide 360). Default 1 degree, as in the paper.
    count : int
        Spatial sweep: number of directions on the sphere.
    solver : {"auto", "engine", "highs"}
        For the sweep: the engine or the per-LP HiGHS reference.
    progress : callable(done, total), optional

    Returns
    -------
    DirectionExtremes
        ``min_value (P,)``, ``max_value (P,)``, their directions, ``isotropy (P,)``, status.

    Examples
    --------
    Four cables pulling along +-x, +-y on a point platform, tensions 0..10 N: one cable gives
    10 N along an axis, two give ``10 sqrt(2)`` along a diagonal.

    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1], [0, -1]],
    ...           attachments=[[0, 0]] * 4, t_min=0, t_max=10)
    >>> e = direction_extremes(r, [[0, 0, 0]], method="sweep", step=45)
    >>> round(float(e.min_value[0]), 9), round(float(e.max_value[0]), 9)
    (10.0, 14.142135624)
    """
    if method not in METHODS:
        raise CablewecError(f"method must be one of {', '.join(METHODS)}, got {method!r}",
                            field="method")
    if objective not in ("force", "torque"):
        raise CablewecError(f"objective must be 'force' or 'torque', got {objective!r}",
                            field="objective")
    poses = as_poses(robot, poses)
    query = make_query(robot, objective=objective, tension=tension, extra_wrench=extra_wrench)
    tens = (query.t_min, query.t_max)
    if method == "auto":
        method = "exact" if exact_fits(robot, tens) else "sweep"
    if method == "exact":
        vmin, vmax, dmin, dmax, status, ex_lo, ex_hi = _exact(robot, poses, objective, tens,
                                                              query.extra_wrench)
        ndir = 0
    else:
        frames, dirs = sweep_frames(robot, objective=objective, step=step, count=count)
        vmin, vmax, dmin, dmax, status = _sweep(robot, poses, query, frames, dirs, solver,
                                                progress)
        ndir = frames.shape[0]
        ex_lo = ex_hi = False
    for a in (vmin, vmax, dmin, dmax, status, poses):
        a.setflags(write=False)
    return DirectionExtremes(objective=objective, min_value=vmin, max_value=vmax,
                             min_direction=dmin, max_direction=dmax, status=status,
                             method=method, directions=ndir, poses=poses, unit=query.unit,
                             min_exact=ex_lo, max_exact=ex_hi)


def min_guaranteed(robot: Robot, poses, **kwargs) -> np.ndarray:
    """``min_d WEC_d`` at each pose, shape (P,) (Fig. 4b).

    Keywords as :func:`direction_extremes`.
    """
    return direction_extremes(robot, poses, **kwargs).min_value


def isotropy(robot: Robot, poses, **kwargs) -> np.ndarray:
    """``min_d WEC_d / max_d WEC_d`` at each pose, shape (P,) (Fig. 4c)."""
    return direction_extremes(robot, poses, **kwargs).isotropy


# -- index maps over a workspace (Fig. 4b-d) -------------------------------------------------------
@dataclass(frozen=True, eq=False)
class IndexMaps:
    """Direction-free indices over the poses of a workspace (paper Fig. 4b-d).

    Attributes
    ----------
    workspace : Workspace
    extremes : DirectionExtremes
        At the workspace poses only (``P_ws`` of them, in grid C order).
    tension_factor : TensionFactor
        At the same poses.
    min_value, max_value, isotropy, tf : ndarray, shape ``grid.shape``
        NaN outside the workspace or where undefined.
    """

    workspace: object
    extremes: DirectionExtremes
    tension_factor: object
    min_value: np.ndarray
    max_value: np.ndarray
    isotropy: np.ndarray
    tf: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """Columns: gridded coordinates, ``in_workspace``, ``min_wec``, ``max_wec``,
        ``isotropy``, ``tension_factor``."""
        cols = dict(self.workspace.grid.coordinates())
        cols["in_workspace"] = self.workspace.mask.ravel().copy()
        cols["min_wec"] = self.min_value.ravel().copy()
        cols["max_wec"] = self.max_value.ravel().copy()
        cols["isotropy"] = self.isotropy.ravel().copy()
        cols["tension_factor"] = self.tf.ravel().copy()
        return cols

    def to_dict(self) -> dict:
        d = self.extremes.to_dict()
        d["workspace"] = self.workspace.kind
        d["workspace_points"] = int(self.workspace.mask.sum())
        d["workspace_size"] = self.workspace.size
        d["grid"] = self.workspace.grid.to_dict()
        d["tension_factor"] = self.tension_factor.to_dict()
        return d


def index_maps(robot: Robot, ws, *, objective: str = "force", tension=None, extra_wrench=None,
               method: str = "auto", step: float = 1.0, count: int = 2000,
               tf_bounded: bool = False, solver: str = "auto",
               progress: Callable[[int, int], None] | None = None) -> IndexMaps:
    """Minimum guaranteed WEC, maximum over directions, isotropy and Tension Factor over the poses
    of a workspace (only those are evaluated).

    Parameters
    ----------
    robot : Robot
    ws : Workspace
        From :func:`cablewec.analyses.workspace.workspace`.
    objective, tension, extra_wrench, method, step, count, solver
        As :func:`direction_extremes`.
    tf_bounded : bool
        Tension Factor within the tension bounds (True) or over all equilibria with
        ``tau >= 0`` (False, default: for ``w_e = 0`` Pham et al.'s TF of a pose in wrench
        closure; see :mod:`cablewec.analyses.tension_factor`).
    progress : callable(done, total), optional

    Returns
    -------
    IndexMaps
    """
    from cablewec.analyses.tension_factor import tension_factor

    grid = ws.grid
    flat = ws.mask.ravel()
    poses = grid.poses()[flat]

    def part(k):
        if progress is None:
            return None
        return lambda d, t: progress(int((k + d / max(t, 1)) * 1000), 2000)

    ext = direction_extremes(robot, poses, objective=objective, tension=tension,
                             extra_wrench=extra_wrench, method=method, step=step, count=count,
                             solver=solver, progress=part(0))
    tf = tension_factor(robot, poses, tension=tension, extra_wrench=extra_wrench,
                        bounded=tf_bounded, solver=solver, progress=part(1))

    def scatter(v):
        out = np.full(grid.size, np.nan)
        out[flat] = v
        return out.reshape(grid.shape)

    if progress is not None:
        progress(2000, 2000)
    return IndexMaps(workspace=ws, extremes=ext, tension_factor=tf,
                     min_value=scatter(ext.min_value), max_value=scatter(ext.max_value),
                     isotropy=scatter(ext.isotropy), tf=scatter(tf.value))
