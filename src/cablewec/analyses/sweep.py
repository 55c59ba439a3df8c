"""WEC sweeps: the WEC of one query along every direction at one pose (paper Fig. 4, polar plots).

For each direction d of a set (:mod:`cablewec.analyses.directions`) the direction frame ``T(d)``
is completed by the rule of :mod:`cablewec.model.direction` (Eq. 3) and the LP of Eq. 7 is solved::

    WEC(d) = max  c_Gamma(tau)
             s.t. A [tau; 1] = w~_R,   lo <= B [tau; 1] <= hi,   tau_min <= tau <= tau_max

with the rows of ``T(d).T @ W(pose)``. The sampled minimum over the directions is an upper bound of
the true minimum over all directions; for the paper's default query (every component but the
objective fixed at 0) the exact minimum comes from :func:`cablewec.solvers.extremes.min_wec`
(paper Fig. 4b: the minimum guaranteed force), up to its facet limit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.views import Labelled, provided
from cablewec.analyses.directions import sphere_directions, step_directions
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import OPTIMAL, STATUSES, WecBatch
from cablewec.evaluation.runs import run_chunks
from cablewec.model.pose import as_poses, pose_to_degrees
from cablewec.model.query import Kind, Query
from cablewec.model.robot import Robot
from cablewec.solvers.choice import resolve

#: Directions per chunk of a sweep (progress and interruption act per chunk).
DEFAULT_SWEEP_CHUNK = 256
DEFAULT_STEP_DEG = 1.0
DEFAULT_SPHERE_COUNT = 1000
STATUS_NAMES = tuple(s.value for s in STATUSES)


def is_paper_default(query: Query) -> bool:
    """True when every component but the objective is fixed at 0 (the paper's form of Eq. 7)."""
    fixed = query.kind == Kind.FIXED
    return bool(query.all_fixed and np.all(query.lo[fixed] == 0) and np.all(query.hi[fixed] == 0))


def _query_summary(query: Query) -> dict:
    d = query.to_dict()
    d.pop("direction", None)
    d.pop("frame", None)
    return d


def _status_text(s) -> str:
    if hasattr(s, "value") and isinstance(s.value, str):
        return s.value
    if isinstance(s, int | np.integer):
        return STATUS_NAMES[int(s)]
    return str(s)


@dataclass(frozen=True)
class WecSweep(Labelled):
    """The WEC of one query along a set of directions at one pose.

    Attributes
    ----------
    robot : Robot
    pose : ndarray, shape (pose_dim,)
        Angles in radians.
    query : Query
    directions : ndarray
        Planar: angles in degrees ``(D,)``; spatial: unit vectors ``(D, 3)``.
    batch : WecBatch
        values, status, solver ``(1, D)``.
    exact_min : dict or None
        ``{"value", "direction", "status"}`` (planar also ``"angle_deg"``) of the exact minimum
        over all directions, or None (see ``exact_note``).
    exact_note : str or None
        Why ``exact_min`` is None.
    lose : int
        Cable failure (:mod:`cablewec.model.cable_loss`): along each direction the worst case over
        every set of ``lose`` cables lost (``batch.lost``), and the exact minimum over all
        directions and sets (``exact_min["lost"]``); 0: the intact robot.
    """

    robot: Robot
    pose: np.ndarray
    query: Query
    directions: np.ndarray
    batch: WecBatch
    exact_min: dict | None = None
    exact_note: str | None = None
    lose: int = 0

    @property
    def values(self) -> np.ndarray:
        """WEC along each direction ``(D,)``; NaN where not optimal."""
        return self.batch.values[0]

    #: The status labels, ``status_categories[code]``.
    status_categories: ClassVar[tuple[str, ...]] = STATUS_NAMES

    @property
    def status(self) -> np.ndarray:
        """Status codes ``(D,)`` (as text: :attr:`status_labels`)."""
        return self.batch.status[0]

    @property
    def status_labels(self) -> np.ndarray:
        """Statuses as text (``"optimal"``, ``"infeasible"`` ...), shape ``(D,)``."""
        return np.array(STATUS_NAMES, dtype=str)[self.status]

    def to_xarray(self, *, labels: bool = True):
        """The sweep as an :class:`xarray.Dataset` (:func:`cablewec.io.labelled.sweep_dataset`,
        its :meth:`result_table`): ``wec``, (with cable failure) ``lost`` over ``(D,
        lost_cable)``, ``status``, ``solver`` over the directions ``(D,)`` -- planar dimension
        ``direction_angle`` (deg), spatial ``direction`` with coordinates ``dx, dy, dz``; the
        pose (degrees), the query and the exact minimum in the attributes.
        ``labels=False``: ``status`` / ``solver`` as ``int8`` codes with the CF ``flag_values``
        / ``flag_meanings``, the data set the ``.nc`` / ``.zarr`` outputs hold
        (:mod:`cablewec.io.gridded`)."""
        sweep_dataset = provided("sweep_dataset")

        return sweep_dataset(self, labels=labels)

    def plot(self):
        """The figure of ``cablewec plot polar``: the WEC along every direction drawn to scale
        around the pose, maximum and minimum marked (spatial: a surface over the sphere).

        Returns
        -------
        matplotlib.figure.Figure
        """
        draw_polar, make_figure = provided("draw_polar", "make_figure")

        return make_figure(lambda fig: draw_polar(fig, self))

    def _direction(self, j: int) -> dict:
        if self.robot.planar:
            a = float(self.directions[j])
            r = math.radians(a)
            return {"angle_deg": a, "direction": [math.cos(r), math.sin(r)]}
        return {"direction": self.directions[j].tolist()}

    def _extreme(self, which: str) -> dict | None:
        ok = np.flatnonzero(self.status == OPTIMAL)
        if ok.size == 0:
            return None
        v = self.values[ok]
        j = int(ok[np.argmin(v) if which == "min" else np.argmax(v)])
        out = {"value": float(self.values[j]), **self._direction(j)}
        if self.batch.lost is not None:
            out["lost"] = self.batch.lost[0, j].tolist()
        return out

    def result_table(self):
        """The sweep's one table (:func:`cablewec.io.labelled.sweep_table`), which every
        output format, :meth:`to_xarray` and ``to_pandas()`` take: planar
        ``direction_angle`` (deg), spatial ``dx, dy, dz``, then ``wec``, (with cable failure)
        ``lost`` (the worst set's cables, 1-based), ``status``, ``solver``."""
        sweep_table = provided("sweep_table")

        return sweep_table(self)

    def columns(self, *, categorical: bool = False) -> dict[str, np.ndarray]:
        """Table columns for :func:`cablewec.io.output.write_table`, one row per direction
        (:meth:`result_table`): planar ``direction_angle, wec, status, solver``; spatial
        ``dx, dy, dz, wec, status, solver``; with cable failure ``lost`` after ``wec`` (text
        ``"2 5"``)."""
        return self.result_table().columns(categorical=categorical)

    def meta(self) -> dict:
        """Deterministic metadata for output files (no timings)."""
        return {"analysis": "wec_sweep", "robot": self.robot.to_dict(),
                "pose": pose_to_degrees(self.robot, self.pose[None])[0].tolist(),
                "query": _query_summary(self.query), "unit": self.batch.unit,
                **({"lose": int(self.lose)} if self.lose else {})}

    def to_dict(self) -> dict:
        """Summary: :meth:`WecBatch.to_dict`, the sampled min and max with their directions, and
        the exact minimum over all directions (or None, with ``exact_min_note``)."""
        d = self.batch.to_dict()
        d["pose"] = pose_to_degrees(self.robot, self.pose[None])[0].tolist()
        d["query"] = _query_summary(self.query)
        d["sampled_min"] = self._extreme("min")
        d["sampled_max"] = self._extreme("max")
        d["exact_min"] = self.exact_min
        d["exact_min_note"] = self.exact_note
        if self.lose:
            d["lose"] = int(self.lose)
        return d


def _exact_min_lost(robot: Robot, pose: np.ndarray, query: Query,
                    lose: int) -> tuple[dict | None, str | None]:
    """The exact minimum over all directions and every set of ``lose`` cables lost: the worst
    of the sets' exact minima (:func:`cablewec.evaluation.result.worst_of`), its set in ``lost``."""
    from cablewec.evaluation.result import worst_of
    from cablewec.model.cable_loss import lost_sets, query_without, without_cables

    found = []
    for lost in lost_sets(robot.m, lose):
        ex, note = _exact_min(without_cables(robot, lost), pose, query_without(query, lost))
        if ex is None:
            return None, note
        found.append(ex)
    values = np.array([np.nan if e["value"] is None else e["value"] for e in found])
    status = np.array([STATUS_NAMES.index(e["status"]) for e in found], dtype=np.int8)
    _, _, idx = worst_of(values, status)
    out = dict(found[int(idx)])
    out["lost"] = (lost_sets(robot.m, lose)[int(idx)] + 1).tolist()
    return out, None


def _exact_min(robot: Robot, pose: np.ndarray, query: Query) -> tuple[dict | None, str | None]:
    if not is_paper_default(query):
        return None, ("the exact minimum applies only to the paper-default query (every "
                      "component but the objective fixed at 0)")
    from cablewec.solvers.extremes import min_wec

    same_t = (np.array_equal(query.t_min, robot.t_min)
              and np.array_equal(query.t_max, robot.t_max))
    tension = None if same_t else (query.t_min, query.t_max)
    extra = None if not np.any(query.extra_wrench) else query.extra_wrench
    try:
        res = min_wec(robot, pose[None], objective=query.objective, tension=tension,
                      extra_wrench=extra)
    except CablewecError as e:  # too many cables for the facet enumeration
        if e.field != "cables":
            raise
        return None, f"not computed: {e.message}; the sampled minimum is an upper bound of it"
    status = _status_text(np.asarray(res.status, dtype=object).ravel()[0])
    value = float(np.asarray(res.value, float).ravel()[0])
    direction = np.asarray(res.direction, float).reshape(1, -1)[0]
    out = {"value": value if math.isfinite(value) else None, "status": status}
    if not np.all(np.isfinite(direction)):
        out["direction"] = None
    else:
        out["direction"] = direction.tolist()
        if robot.planar and direction.size == 2:
            out["angle_deg"] = math.degrees(math.atan2(direction[1], direction[0])) % 360.0
    return out, None


def wec_sweep(robot: Robot, pose, query: Query, *, step_deg: float | None = None,
              count: int | None = None, solver: str = "auto",
              progress: Callable[[int, int], None] | None = None,
              chunk_size: int = DEFAULT_SWEEP_CHUNK, exact: bool = True,
              lose: int = 0) -> WecSweep:
    """The WEC of ``query`` along every direction of a set at one pose.

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (pose_dim,)
        Angles in radians.
    query : Query
        Its component roles (fixed / bounded / free) hold in every direction's frame; its own
        direction is not used.
    step_deg : float, optional
        Planar robots: angle step in degrees (default 1), directions ``0, step, ... < 360``.
    count : int, optional
        Spatial robots: number of directions spread over the sphere (default 1000).
    solver : {"auto", "engine", "highs"}
    progress : callable(done, total), optional
        Called after each chunk of directions.
    chunk_size : int
        Directions per chunk.
    exact : bool
        Also compute the exact minimum over all directions (paper-default query only).
    lose : int
        Cable failure: 1 or 2, the worst case over every set of that many cables lost
        (:mod:`cablewec.model.cable_loss`); 0 (default) the intact robot.

    Returns
    -------
    WecSweep
    """
    p = as_poses(robot, pose)
    if p.shape[0] != 1:
        raise CablewecError("a sweep is at one pose", field="pose")
    if robot.planar:
        if count is not None:
            raise CablewecError("a planar sweep takes an angle step (--step), not a number of "
                                "directions", field="count")
        dirs = step_directions(DEFAULT_STEP_DEG if step_deg is None else step_deg)
        lp_dirs = np.radians(dirs)
    else:
        if step_deg is not None:
            raise CablewecError("a spatial sweep takes a number of directions (--directions), "
                                "not an angle step", field="step_deg")
        dirs = sphere_directions(DEFAULT_SPHERE_COUNT if count is None else count)
        lp_dirs = dirs
    # once for the whole sweep, not per chunk; the exact minimum loads the compiled code anyway
    from cablewec.model.cable_loss import check_lose

    sets = math.comb(robot.m, check_lose(lose, robot.m))
    solver = resolve(solver, len(dirs) * sets,
                     compiled_anyway=exact and is_paper_default(query))
    t0 = time.perf_counter()

    def compute(start: int, stop: int) -> dict[str, np.ndarray]:
        b = evaluate(robot, p, query, directions=lp_dirs[start:stop], solver=solver, lose=lose)
        out = {"values": b.values[0], "status": b.status[0], "solver": b.solver[0],
               "frames": b.frames}
        if lose:
            out["lost"] = b.lost[0]
        return out

    run = run_chunks(len(dirs), compute, chunk_size=chunk_size, progress=progress)
    a = run.arrays
    batch = WecBatch(values=a["values"][None], status=a["status"][None].astype(np.int8),
                     solver=a["solver"][None].astype(np.int8), poses=p, frames=a["frames"],
                     unit=query.unit, seconds=time.perf_counter() - t0,
                     lost=a["lost"][None] if lose else None)
    if not exact:
        ex, note = None, "not requested"
    elif lose:
        ex, note = _exact_min_lost(robot, p[0], query, lose)
    else:
        ex, note = _exact_min(robot, p[0], query)
    return WecSweep(robot=robot, pose=p[0], query=query, directions=dirs, batch=batch,
                    exact_min=ex, exact_note=note, lose=lose)
