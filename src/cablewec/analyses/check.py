"""Checking a robot against a task: can it exert what the task requires wherever it must work?

For each requirement of a :class:`~cablewec.model.task.Task` (a WEC query, Eq. 7, over a direction
set,
and a required minimum) and each point of its region, the value checked is

* a listed direction set: ``min over d of WEC(d)`` (each an LP of Eq. 7);
* ``all``: the exact minimum over every direction (:func:`cablewec.solvers.extremes.min_wec`,
  the minimum guaranteed force of the paper's Fig. 4b);
* ``plane:xy``: the exact minimum over every direction of that world plane
  (``min_wec(..., plane=...)``);

and with several orientations the smallest over them; with cable failure (``lose``) the worst
case over every set of ``lose`` lost cables (:mod:`cablewec.model.cable_loss`). A point *meets* a
requirement when that value is a number (status optimal everywhere it was taken) and at least
the minimum; the *capable workspace* is the set of points that meet every requirement, and the
verdict is "pass" when its fraction of the region is at least the task's
``required_fraction`` (default 1: everywhere).

Where some direction, orientation or lost set makes the query infeasible, the point has that
status and no value: it does not meet the requirement, and the requirement's minimum over the
region is None, reported at the first such point.

:func:`requirement_values` is the per-pose kernel (any chunk of poses, any order: map chunks can
be farmed out); :func:`check` runs it over a task's region and returns a :class:`CheckResult`
whose margins are arrays (for an optimiser calling ``check(robot, task)`` on candidates).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.views import provided
from cablewec.evaluation.result import BY_ENGINE, BY_HIGHS, OPTIMAL, STATUSES, worst_of
from cablewec.model.pose import as_poses, pose_to_degrees
from cablewec.model.robot import Robot
from cablewec.model.task import Requirement, Task

#: Poses per chunk of a check (memory and progress go by chunk).
DEFAULT_CHECK_CHUNK = 65536
#: Memory a check keeps per pose (the poses, 48 B spatial) and per pose and requirement (value,
#: status, direction, lost set, solver, the orientation reduction's copies: about 120 B).
BYTES_PER_POSE = 64
BYTES_PER_POSE_REQUIREMENT = 160
STATUS_NAMES = tuple(s.value for s in STATUSES)


# -- the region --------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RegionPoses:
    """The points of a task's region and the poses evaluated there.

    Attributes
    ----------
    poses : ndarray, shape (N, O, pose_dim)
        Point i at orientation o, radians. The grid's points come first (C order over its
        axes, the first slowest), then the poses file's rows in file order.
    grid : Grid or None
        The grid part (its first ``grid.size`` points).
    pose_list : PoseList or None
        The poses file part.
    """

    poses: np.ndarray
    grid: object = None
    pose_list: object = None

    @property
    def size(self) -> int:
        return int(self.poses.shape[0])

    @property
    def grid_size(self) -> int:
        return 0 if self.grid is None else int(self.grid.size)


def region_poses(robot: Robot, task: Task) -> RegionPoses:
    """The region of ``task`` for ``robot``: grid points and / or file poses at each
    orientation (checked against the robot's axes)."""
    from cablewec.analyses.grid import parse_grid
    from cablewec.analyses.pose_list import read_pose_list

    reg = task.region
    src = task.source
    orients = np.radians(reg.orientations)
    O, dim = orients.shape[0], robot.dim

    def at_orientations(points: np.ndarray, own_angles: bool) -> np.ndarray:
        out = np.repeat(points[:, None, :], O, axis=1)
        if not own_angles:
            out[:, :, dim:] = orients[None]
        return out

    parts = []
    grid = plist = None
    if reg.grid:
        for axis, *_ in reg.grid:
            if axis not in robot.axis_names:
                raise CablewecError(f"axis '{axis}' is not a position axis of this robot "
                                    f"({', '.join(robot.axis_names)})", source=src,
                                    field=f"region.grid.{axis}")
        try:
            grid = parse_grid(robot, reg.grid_specs())
        except CablewecError as e:
            raise CablewecError(e.message, source=src, field="region.grid") from None
        parts.append(at_orientations(grid.poses(), False))
    if reg.poses is not None:
        plist = read_pose_list(robot, reg.poses, euler=reg.euler)
        own_angles = len(plist.names) > dim
        if own_angles and O > 1:
            raise CablewecError(f"{reg.poses} gives each pose's orientation: give one "
                                f"orientation or none", source=src, field="region.orientation")
        parts.append(at_orientations(plist.poses(), own_angles))
    poses = np.concatenate(parts, axis=0)
    poses.setflags(write=False)
    return RegionPoses(poses=poses, grid=grid, pose_list=plist)


# -- one requirement over poses ------------------------------------------------------------------
def check_requirement(robot: Robot, req: Requirement, *, source: str | None = None):
    """Validate ``req`` for ``robot`` before any work: its query (and each listed direction)."""
    from cablewec.analyses.sweep import is_paper_default

    q = req.query(robot, None if req.mode != "list" else req.directions[0], source=source)
    if req.mode == "list":
        for d in req.directions[1:]:
            req.query(robot, d, source=source)
    elif not is_paper_default(q):
        raise CablewecError(f"{req.name!r}: directions = {req.directions!r} is the exact minimum "
                            f"over every direction, defined for the paper's form of the query "
                            f"only (every component but the objective fixed at 0); list the "
                            f"directions to check a query with bounded, free or non-zero fixed "
                            f"components", source=source, field=f"{req.field}.directions")
    return q


def requirement_values(robot: Robot, req: Requirement, poses, *, lose: int = 0,
                       solver: str = "auto"):
    """The value a requirement checks at each pose: the smallest WEC over its directions (and
    over every set of ``lose`` lost cables).

    Parameters
    ----------
    robot : Robot
    req : Requirement
    poses : array_like, shape (P, pose_dim)
        Radians; any chunk of poses, in any order.
    lose : int
        Cables lost (0, 1 or 2).
    solver : {"auto", "engine", "highs"}
        For listed directions (``all`` / ``plane`` are the exact facet method whatever it is).

    Returns
    -------
    values : ndarray, shape (P,)
        NaN where not optimal.
    status : ndarray of int8, shape (P,)
    direction : ndarray, shape (P, k)
        The worst direction (world axes; ``plane``: the plane's two axes; planar torque ``all``:
        +-1 about the normal); NaN where not optimal.
    lost : ndarray of int, shape (P, lose), or None
        The worst lost set's cables (1-based).
    solver : ndarray of int8, shape (P,)
        Who answered the worst case (``cablewec.evaluation.result.SOLVERS``).
    """
    from cablewec.model.cable_loss import check_lose, lost_sets, query_without, without_cables

    poses = as_poses(robot, poses)
    P = poses.shape[0]
    q = check_requirement(robot, req)
    k = check_lose(lose, robot.m)
    if req.mode == "list":
        from cablewec.evaluation.evaluate import evaluate
        from cablewec.model.direction import frame_direction

        frames = np.stack([req.query(robot, d).frame for d in req.directions])
        b = evaluate(robot, poses, q, directions=frames, solver=solver, lose=k)
        values, status, idx = worst_of(b.values.T, b.status.T)
        rows = np.arange(P)
        dirs = np.array([frame_direction(robot, T) for T in frames])
        direction = dirs[idx]
        lost = None if b.lost is None else b.lost[rows, idx]
        who = b.solver[rows, idx]
    else:
        from cablewec.solvers.extremes import min_wec

        sets = lost_sets(robot.m, k) if k else np.zeros((1, 0), dtype=np.int64)
        extra = q.extra_wrench if np.any(q.extra_wrench) else None
        found = []
        for s in sets:
            rs, qs = (robot, q) if not k else (without_cables(robot, s), query_without(q, s))
            found.append(min_wec(rs, poses, objective=req.objective,
                                 tension=(qs.t_min, qs.t_max), extra_wrench=extra,
                                 plane=req.plane))
        values, status, idx = worst_of(np.stack([f.value for f in found]),
                                       np.stack([f.status for f in found]))
        direction = np.stack([f.direction for f in found])[idx, np.arange(P)]
        lost = sets[idx] + 1 if k else None
        who = np.full(P, BY_ENGINE, dtype=np.int8)
    direction = np.where((status == OPTIMAL)[:, None], direction, np.nan)
    return values, status, direction, lost, who


# -- results -------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RequirementCheck:
    """One requirement over the region's points ``(N,)`` (worst over the orientations).

    Attributes
    ----------
    requirement : Requirement
    values : ndarray, shape (N,)
        The value checked (N or N·m); NaN where not optimal.
    status : ndarray of int8, shape (N,)
    orientation : ndarray of int, shape (N,)
        The worst orientation (index into the task's orientations).
    direction : ndarray, shape (N, k)
        The worst direction (see :func:`requirement_values`).
    lost : ndarray of int, shape (N, K), or None
        The worst lost set (1-based), with cable failure.
    solver : ndarray of int8, shape (N,)
    """

    requirement: Requirement
    values: np.ndarray
    status: np.ndarray
    orientation: np.ndarray
    direction: np.ndarray
    lost: np.ndarray | None
    solver: np.ndarray

    @property
    def met(self) -> np.ndarray:
        """``(N,)``: optimal and at least the required minimum."""
        return (self.status == OPTIMAL) & (np.nan_to_num(self.values, nan=-np.inf)
                                           >= self.requirement.minimum)

    @property
    def margin(self) -> np.ndarray:
        """``values - min`` ``(N,)`` in the requirement's unit; NaN where not optimal."""
        return self.values - self.requirement.minimum

    @property
    def relative_margin(self) -> np.ndarray:
        """The margin as a fraction of the required minimum (in the unit when the minimum is
        0); ``-inf`` where not optimal (the requirement cannot be met there)."""
        m = self.requirement.minimum
        rel = self.margin / abs(m) if m != 0 else self.margin
        return np.where(self.status == OPTIMAL, rel, -np.inf)

    @property
    def fraction_met(self) -> float:
        return float(np.mean(self.met)) if self.met.size else 0.0

    def worst_point(self) -> int:
        """The point of the minimum: the first not optimal, else the smallest value (first of
        ties, :func:`cablewec.evaluation.result.worst_of`)."""
        _, _, idx = worst_of(self.values, self.status)
        return int(idx)


@dataclass(frozen=True, eq=False)
class CheckResult:
    """A robot checked against a task (:func:`check`).

    Attributes
    ----------
    task : Task
    robot : Robot
    region : RegionPoses
    requirements : tuple of RequirementCheck
    lose : int
        Cables lost (the fault-tolerant check when > 0).
    seconds : float
    """

    task: Task
    robot: Robot
    region: RegionPoses
    requirements: tuple[RequirementCheck, ...]
    lose: int = 0
    seconds: float = field(default=0.0, compare=False)

    @property
    def capable(self) -> np.ndarray:
        """``(N,)``: the points meeting every requirement."""
        out = np.ones(self.region.size, dtype=bool)
        for r in self.requirements:
            out &= r.met
        return out

    @property
    def capable_fraction(self) -> float:
        return float(np.mean(self.capable)) if self.region.size else 0.0

    @property
    def margins(self) -> np.ndarray:
        """``(R, N)``: each requirement's ``value - min`` (its unit; NaN where not optimal)."""
        return np.stack([r.margin for r in self.requirements])

    @property
    def worst_margin(self) -> np.ndarray:
        """``(N,)``: the smallest relative margin over the requirements
        (:attr:`RequirementCheck.relative_margin`; ``-inf`` where one is not optimal)."""
        return np.min(np.stack([r.relative_margin for r in self.requirements]), axis=0)

    @property
    def verdict(self) -> str:
        return "pass" if self.capable_fraction >= self.task.required_fraction else "fail"

    def point_pose(self, i: int, orientation: int = 0) -> list[float]:
        """Point ``i`` at an orientation, as people read it (m, degrees)."""
        p = self.region.poses[i, orientation][None]
        return pose_to_degrees(self.robot, p)[0].tolist()

    def capable_measure(self) -> dict | None:
        """The capable part of the grid's box: ``{"value", "of", "unit"}`` (the box's length /
        area / volume times the fraction of the grid's points that are capable), or None."""
        box, dim = self.task.region.measure()
        g = self.region.grid_size
        if box is None or dim == 0 or g == 0:
            return None
        frac = float(np.mean(self.capable[:g]))
        unit = "m" if dim == 1 else f"m^{dim}"
        return {"value": frac * box, "of": box, "unit": unit,
                "what": ("length", "area", "volume")[dim - 1]}

    def _requirement_dict(self, r: RequirementCheck) -> dict:
        i = r.worst_point()
        ok = bool(np.all(r.status == OPTIMAL))
        st = STATUS_NAMES[int(r.status[i])]
        d = {**r.requirement.to_dict(),
             "min_value": float(r.values[i]) if ok else None,
             "argmin_pose": self.point_pose(i, int(r.orientation[i])),
             "argmin_point": i,
             "status": st,
             "direction": (None if r.status[i] != OPTIMAL
                           else (r.direction[i] + 0.0).tolist()),
             "fraction_met": r.fraction_met,
             "met": bool(np.all(r.met)),
             "status_counts": {s: int(np.sum(r.status == j)) for j, s in enumerate(STATUS_NAMES)},
             "by_highs": int(np.sum(r.solver == BY_HIGHS))}
        if r.lost is not None:
            from cablewec.model.cable_loss import set_counts

            d["lost"] = r.lost[i].tolist()
            d["worst_sets"] = set_counts(r.lost)
        return d

    def to_dict(self) -> dict:
        reg = self.region
        return {
            "task": self.task.name, "robot": self.robot.name, "lose": int(self.lose),
            "verdict": self.verdict,
            "capable_fraction": self.capable_fraction,
            "required_fraction": self.task.required_fraction,
            "capable_points": int(np.sum(self.capable)), "points": reg.size,
            "orientations": int(reg.poses.shape[1]),
            "capable_measure": self.capable_measure(),
            "requirements": [self._requirement_dict(r) for r in self.requirements],
            "region": {"grid": None if reg.grid is None else reg.grid.to_dict(),
                       "poses_file": None if reg.pose_list is None else reg.pose_list.source,
                       "orientations_deg": self.task.region.orientations.tolist()},
            "seconds": float(self.seconds),
        }

    def columns(self) -> dict[str, np.ndarray]:
        """One row per point: ``point``, the position (m), then per requirement ``j`` (1-based,
        names in the metadata) ``rj_value``, ``rj_status``, ``rj_margin`` (and ``rj_lost``),
        then ``worst_margin`` (relative, -inf where a requirement is not optimal) and
        ``capable``."""
        from cablewec.model.cable_loss import set_labels

        pos = self.region.poses[:, 0, :self.robot.dim]
        cols: dict[str, np.ndarray] = {"point": np.arange(self.region.size)}
        for j, name in enumerate(self.robot.axis_names):
            cols[name] = pos[:, j]
        for j, r in enumerate(self.requirements, start=1):
            cols[f"r{j}_value"] = r.values
            cols[f"r{j}_status"] = np.array(STATUS_NAMES, dtype=str)[r.status]
            cols[f"r{j}_margin"] = r.margin
            if r.lost is not None:
                cols[f"r{j}_lost"] = set_labels(r.lost)
        cols["worst_margin"] = self.worst_margin
        cols["capable"] = self.capable.astype(np.int8)
        return cols

    def meta(self) -> dict:
        """Deterministic metadata for output files (no timings)."""
        return {"analysis": "check", "task": self.task.to_dict(), "robot": self.robot.to_dict(),
                "lose": int(self.lose),
                "requirements": {f"r{j}": r.requirement.name
                                 for j, r in enumerate(self.requirements, start=1)}}

    def to_xarray(self, *, labels: bool = True):
        """The per-point arrays as a Dataset over the region's grid axes (``point`` for a
        region with a poses file), requirements along ``requirement``
        (:func:`cablewec.io.labelled.check_dataset`)."""
        check_dataset = provided("check_dataset")

        return check_dataset(self, labels=labels)

    def to_pandas(self):
        """One row per point: the columns of ``cablewec check -o FILE.csv``, indexed by the grid
        axes (:func:`cablewec.io.labelled.check_frame`)."""
        check_frame = provided("check_frame")

        return check_frame(self)

    def plot(self):
        """The figure of ``cablewec check -o fig.png``: the capable workspace over the map of
        the worst margin (:func:`cablewec.plots.check.draw_check`)."""
        draw_check = provided("draw_check")
        make_figure = provided("make_figure")

        return make_figure(lambda fig: draw_check(fig, self))


# -- the check -----------------------------------------------------------------------------------
def _check_size(robot: Robot, task: Task) -> None:
    """Refuse a grid region that would not fit in memory, before it is built."""
    from cablewec._base.resources import check_memory

    reg = task.region
    points = math.prod(n for *_, n in reg.grid) if reg.grid else 0
    poses = points * reg.orientations.shape[0]
    need = poses * (BYTES_PER_POSE + BYTES_PER_POSE_REQUIREMENT * len(task.requirements))
    try:
        check_memory(need, f"checking {poses} poses", field="region.grid",
                     hint="use a coarser grid or split the region into several task files")
    except CablewecError as e:
        raise CablewecError(e.message, source=task.source, field=e.field) from None



def check(robot: Robot, task: Task, *, lose: int = 0, solver: str = "auto",
          progress: Callable[[int, int], None] | None = None,
          chunk_size: int = DEFAULT_CHECK_CHUNK, runner=None) -> CheckResult:
    """Check ``robot`` against ``task``: each requirement over the region, the capable
    workspace, the verdict.

    Parameters
    ----------
    robot : Robot
    task : Task
        From :func:`cablewec.io.task_file.load_task`.
    lose : int
        Cable failure: 1 or 2, every value is the worst case over every set of that many cables
        lost (:mod:`cablewec.model.cable_loss`); 0 (default) the intact robot.
    solver : {"auto", "engine", "highs"}
        Who answers the LPs of listed directions (``"auto"`` decides once per requirement, by
        its number of LPs); ``all`` / ``plane`` requirements are answered by the exact facet
        method.
    progress : callable(done, total), optional
        Called after each chunk of poses of each requirement.
    chunk_size : int
        Poses per chunk.
    runner : cablewec.evaluation.distribute.Runner, optional
        Where the chunks (of every requirement, one stream) are computed
        (:func:`cablewec.evaluation.distribute.runner`); None: in this process. The result is the
        same
        whichever computes it.

    Returns
    -------
    CheckResult
    """
    from cablewec.model.cable_loss import check_lose
    from cablewec.solvers.choice import check_solver, resolve

    t0 = time.perf_counter()
    check_solver(solver)
    task.check_robot(robot)
    k = check_lose(lose, robot.m)
    for req in task.requirements:
        check_requirement(robot, req, source=task.source)
    _check_size(robot, task)
    region = region_poses(robot, task)
    N, O = region.poses.shape[:2]
    flat = region.poses.reshape(N * O, -1)
    P = flat.shape[0]
    total = P * len(task.requirements)
    chunk = max(1, int(chunk_size))
    sets = math.comb(robot.m, k)
    reqs = task.requirements
    who = [resolve(solver, P * (len(r.directions) if r.mode == "list" else 1) * sets)
           for r in reqs]  # once per requirement, here: the workers get the choice made
    bounds = [(ri, start, min(P, start + chunk)) for ri in range(len(reqs))
              for start in range(0, P, chunk)]

    def compute(item):
        ri, poses = item
        return requirement_values(robot, reqs[ri], poses, lose=k, solver=who[ri])

    items = ((ri, flat[start:stop]) for ri, start, stop in bounds)
    computed = runner.imap(compute, items) if runner is not None else map(compute, items)
    done: list[list] = [[] for _ in reqs]
    try:
        for (ri, _, stop), part in zip(bounds, computed, strict=True):
            done[ri].append(part)
            if progress is not None:
                progress(ri * P + stop, total)
    finally:
        if runner is not None:
            computed.close()
    results = []
    for req, parts in zip(reqs, done, strict=True):
        values = np.concatenate([p[0] for p in parts]).reshape(N, O)
        status = np.concatenate([p[1] for p in parts]).reshape(N, O)
        direction = np.concatenate([p[2] for p in parts]).reshape(N, O, -1)
        lost = None if k == 0 else np.concatenate([p[3] for p in parts]).reshape(N, O, k)
        solvers = np.concatenate([p[4] for p in parts]).reshape(N, O)
        v, s, oi = worst_of(values.T, status.T)
        rows = np.arange(N)
        results.append(RequirementCheck(
            requirement=req, values=v, status=s, orientation=oi,
            direction=direction[rows, oi], lost=None if lost is None else lost[rows, oi],
            solver=solvers[rows, oi]))
    return CheckResult(task=task, robot=robot, region=region, requirements=tuple(results),
                       lose=k, seconds=time.perf_counter() - t0)
