"""WEC maps over a workspace, and comparisons of several robots under one query (paper section 3,
Fig. 3 and 6).

A map over a workspace evaluates the WEC (Eq. 7) only at the grid poses inside the workspace the
user picks (:mod:`cablewec.analyses.workspace`: SEW, SFW, or the whole grid); the other poses have
no value and the status ``outside``. A comparison analyses several robot files with *one* query
(built per robot from the same specification, since a query is validated against its robot) over
one grid, and tabulates for each robot the workspace size and the WEC's min / mean / max over it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.views import Labelled, provided
from cablewec.analyses.grid import Grid, base_pose_of, parse_grid
from cablewec.analyses.pose_list import check_pose_source, no_figure_of, read_pose_list
from cablewec.analyses.wec_map import MapResult
from cablewec.analyses.workspace import KIND_NAMES, Workspace, anchor_box, whole_grid, workspace
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import BY_HIGHS, OPTIMAL, STATUSES
from cablewec.model.query import Query, make_query
from cablewec.model.robot import Robot

#: Status text of grid poses outside the workspace (not evaluated).
OUTSIDE = "outside"
MAP_STATUS_NAMES = (*(s.value for s in STATUSES), OUTSIDE)
OUTSIDE_CODE = len(STATUSES)
WORKSPACE_CHOICES = ("sew", "sfw", "grid")


def pick_workspace(robot: Robot, grid: Grid, kind: str, *, tension=None, extra_wrench=None,
                   solver: str = "auto", progress=None) -> Workspace:
    """:func:`workspace` for ``"sew"`` / ``"sfw"``, :func:`whole_grid` for ``"grid"``."""
    if kind not in WORKSPACE_CHOICES:
        raise CablewecError(f"workspace must be one of {', '.join(WORKSPACE_CHOICES)}, got "
                            f"{kind!r}", field="kind")
    if kind == "grid":
        return whole_grid(robot, grid)
    return workspace(robot, grid, kind=kind, tension=tension, extra_wrench=extra_wrench,
                     solver=solver, progress=progress)


def _stats(v: np.ndarray) -> dict:
    v = v[np.isfinite(v)]
    if not v.size:
        return {"min": None, "mean": None, "max": None}
    return {"min": float(v.min()), "mean": float(v.mean()), "max": float(v.max())}


@dataclass(frozen=True, eq=False)
class WorkspaceMap(MapResult):
    """The WEC of one query over the poses of a workspace.

    Attributes
    ----------
    robot : Robot
    query : Query
    workspace : Workspace
    values : ndarray, shape ``grid.shape``
        WEC (N or N·m); NaN outside the workspace or where not optimal.
    status : ndarray of int8, shape ``grid.shape``
        ``MAP_STATUS_NAMES[code]``: the result status codes, or ``OUTSIDE_CODE``.
    solver : ndarray of int8, shape ``grid.shape``
        ``result.SOLVERS`` codes (0 outside).
    seconds : float
    """

    robot: Robot
    query: Query
    workspace: Workspace
    values: np.ndarray
    status: np.ndarray
    solver: np.ndarray
    seconds: float = 0.0

    #: Status labels (:attr:`status_labels`): the result statuses, then ``"outside"``.
    status_categories: ClassVar[tuple[str, ...]] = MAP_STATUS_NAMES

    @property
    def grid(self) -> Grid:
        return self.workspace.grid

    @property
    def solver_codes(self) -> np.ndarray:
        return self.solver

    def columns(self, *, categorical: bool = False) -> dict[str, np.ndarray]:
        """Columns (:meth:`result_table`): gridded coordinates, ``in_workspace``, ``wec``,
        ``status``, ``solver``."""
        return self.result_table().columns(categorical=categorical)

    def meta(self) -> dict:
        return {"analysis": "workspace_map", "robot": self.robot.to_dict(),
                "query": self.query.to_dict(), "grid": self.grid.to_dict(),
                "workspace": self.workspace.kind, "unit": self.unit}

    def to_dict(self) -> dict:
        inside = self.workspace.mask
        st = self.status
        return {
            "robot": self.robot.name,
            "workspace": self.workspace.kind,
            "workspace_name": KIND_NAMES.get(self.workspace.kind, "whole grid"),
            "workspace_points": int(inside.sum()),
            "workspace_size": self.workspace.size,
            "workspace_size_unit": self.workspace.unit,
            "grid": self.grid.to_dict(),
            "query": self.query.to_dict(),
            "unit": self.unit,
            "feasible": int(np.sum(st == OPTIMAL)),
            "status_counts": {name: int(np.sum(st == i))
                              for i, name in enumerate(MAP_STATUS_NAMES)},
            "wec": _stats(self.values[inside]),
            "by_highs": int(np.sum(self.solver[inside] == BY_HIGHS)),
            "seconds": float(self.seconds),
        }


def workspace_map(robot: Robot, query: Query, ws: Workspace, *, solver: str = "auto",
                  progress: Callable[[int, int], None] | None = None) -> WorkspaceMap:
    """The WEC of ``query`` at the poses of ``ws`` (only those are evaluated).

    Parameters
    ----------
    robot : Robot
    query : Query
        Built for ``robot`` (:func:`cablewec.model.query.make_query`).
    ws : Workspace
        From :func:`cablewec.analyses.workspace.workspace` or :func:`whole_grid`.
    solver : {"auto", "engine", "highs"}
    progress : callable(done, total), optional

    Returns
    -------
    WorkspaceMap
        ``values`` / ``status`` of shape ``ws.grid.shape``.
    """
    grid = ws.grid
    if grid.pose_names != robot.pose_names:
        raise CablewecError(f"the grid is over {', '.join(grid.pose_names)}, not this robot's "
                            f"pose ({', '.join(robot.pose_names)})", field="grid")
    flat = ws.mask.ravel()
    values = np.full(grid.size, np.nan)
    status = np.full(grid.size, OUTSIDE_CODE, dtype=np.int8)
    who = np.zeros(grid.size, dtype=np.int8)
    seconds = 0.0
    if flat.any():
        b = evaluate(robot, grid.poses()[flat], query, solver=solver, progress=progress)
        values[flat], status[flat], who[flat] = b.values[:, 0], b.status[:, 0], b.solver[:, 0]
        seconds = b.seconds
    shape = grid.shape
    return WorkspaceMap(robot=robot, query=query, workspace=ws, values=values.reshape(shape),
                        status=status.reshape(shape), solver=who.reshape(shape),
                        seconds=seconds)


# -- comparisons ---------------------------------------------------------------------------------
QUERY_KEYS = ("objective", "direction", "fix", "bound", "free", "tension", "extra_wrench")


def _query_for(robot: Robot, spec: Mapping) -> Query:
    bad = [k for k in spec if k not in QUERY_KEYS]
    if bad:
        raise CablewecError(f"unknown query key {bad[0]!r} (keys: {', '.join(QUERY_KEYS)})",
                            field="query")
    return make_query(robot, **dict(spec))


def union_grid_specs(robots: Sequence[Robot], count: int, *, slices: int = 3) -> list[str]:
    """Grid specs over the union of the robots' anchor boxes (planar: both plane axes; spatial:
    x, y and ``slices`` horizontal slices inside the box)."""
    boxes = [anchor_box(r) for r in robots]
    r0 = robots[0]
    names = r0.axis_names
    lo = [min(b[j][0] for b in boxes) for j in range(r0.dim)]
    hi = [max(b[j][1] for b in boxes) for j in range(r0.dim)]
    specs = [f"{names[j]}={lo[j]!r}:{hi[j]!r}:{int(count)}" for j in range(2)]
    if not r0.planar:
        k = max(1, int(slices))
        zs = lo[2] + (hi[2] - lo[2]) * (np.arange(1, k + 1) / (k + 1))
        specs.append(f"z={float(zs[0])!r}:{float(zs[-1])!r}:{k}")
    return specs


@dataclass(frozen=True, eq=False)
class Comparison(Labelled):
    """Several robots, one query, one grid (or one list of poses): a :class:`WorkspaceMap`
    each.

    Attributes
    ----------
    maps : tuple of WorkspaceMap
    spec : dict
        The query specification shared by all robots.
    """

    maps: tuple[WorkspaceMap, ...]
    spec: dict

    @property
    def unit(self) -> str:
        return self.maps[0].unit

    def value_range(self) -> tuple[float, float] | None:
        """Smallest and largest WEC over all maps: one colour scale for all of them."""
        v = np.concatenate([m.values[np.isfinite(m.values)] for m in self.maps])
        return (float(v.min()), float(v.max())) if v.size else None

    def rows(self) -> list[dict]:
        """The comparison table: one row per robot."""
        out = []
        for m in self.maps:
            d = m.to_dict()
            out.append({"robot": m.robot.name, "source": m.robot.source,
                        "workspace": d["workspace"], "workspace_points": d["workspace_points"],
                        "workspace_size": d["workspace_size"],
                        "workspace_size_unit": d["workspace_size_unit"],
                        "feasible": d["feasible"], "wec_min": d["wec"]["min"],
                        "wec_mean": d["wec"]["mean"], "wec_max": d["wec"]["max"],
                        "unit": d["unit"]})
        return out

    def columns(self) -> dict[str, np.ndarray]:
        """Long table of all maps: ``robot`` (index from 1), then :meth:`WorkspaceMap.columns`."""
        parts = [m.columns() for m in self.maps]
        cols = {"robot": np.concatenate([np.full(m.grid.size, i + 1)
                                         for i, m in enumerate(self.maps)])}
        for k in parts[0]:
            cols[k] = np.concatenate([p[k] for p in parts])
        return cols

    def to_xarray(self, *, labels: bool = True):
        """The comparison as an :class:`xarray.Dataset` over ``robot`` (the robots' names) and
        the grid's axes (:func:`cablewec.io.labelled.comparison_dataset`): every map's ``wec``,
        ``status``, ``solver``, ``in_workspace`` ``(k, *grid.shape)``, and per robot ``(k,)``
        the table of :meth:`rows`.
        ``labels=False``: ``status`` / ``solver`` as ``int8`` codes with the CF ``flag_values``
        / ``flag_meanings``, the data set the ``.nc`` / ``.zarr`` outputs hold
        (:mod:`cablewec.io.gridded`)."""
        comparison_dataset = provided("comparison_dataset")

        return comparison_dataset(self, labels=labels)

    def to_pandas(self, *, table: bool = False):
        """The maps as one long DataFrame indexed by ``robot`` and the grid's axes (``status``
        and ``solver`` categorical), or with ``table=True`` the comparison table (one row per
        robot: workspace points and size, feasible poses, WEC min / mean / max)."""
        from cablewec._base import arguments
        frame = provided("frame")

        table = arguments.boolean(table, "table")
        ds = self.to_xarray()
        per_robot = [k for k, v in ds.data_vars.items() if v.dims == ("robot",)]
        if table:
            return frame(ds, per_robot)
        return frame(ds, [k for k in ds.data_vars if k not in per_robot])

    def plot(self):
        """The figure of ``cablewec compare --out``: the maps side by side on one colour scale
        and one set of levels.

        Returns
        -------
        matplotlib.figure.Figure
        """
        comparison_size, draw_comparison, make_figure = provided(
            "comparison_size", "draw_comparison", "make_figure")

        no_figure_of(self.maps[0].grid, "a comparison")
        return make_figure(lambda fig: draw_comparison(fig, self), comparison_size(self))

    def meta(self) -> dict:
        return {"analysis": "compare", "robots": [m.robot.to_dict() for m in self.maps],
                "queries": [m.query.to_dict() for m in self.maps],
                "grid": self.maps[0].grid.to_dict(), "workspace": self.maps[0].workspace.kind,
                "unit": self.unit}

    def to_dict(self) -> dict:
        rng = self.value_range()
        return {"robots": self.rows(), "unit": self.unit,
                "workspace": self.maps[0].workspace.kind,
                "grid": self.maps[0].grid.to_dict(),
                "colour_range": None if rng is None else list(rng),
                "maps": [m.to_dict() for m in self.maps]}


def compare(robots: Sequence[Robot], *, query: Mapping | None = None,
            grid: Sequence[str] | None = None, count: int = 81, base_pose=None,
            workspace_kind: str = "sew", solver: str = "auto",
            progress: Callable[[int, int], None] | None = None, poses=None,
            euler: str | None = None) -> Comparison:
    """Analyse several robots with one query over one grid (paper Fig. 3 and 6).

    Parameters
    ----------
    robots : sequence of Robot
        Of one model (and, planar, one plane): they share the grid.
    query : mapping, optional
        Keyword arguments of :func:`cablewec.model.query.make_query` (``objective``, ``direction``,
        ``fix``, ``bound``, ``free``, ``tension``, ``extra_wrench``); default the paper's query
        (force along +x, every other component at 0). ``tension`` and ``extra_wrench`` also
        define the SFW.
    grid : sequence of str, optional
        ``AXIS=START:STOP:COUNT`` specs; default the union of the anchor boxes, ``count`` points
        per axis (:func:`union_grid_specs`).
    count : int
        Points per axis of the default grid.
    base_pose : str or array, optional
        Base pose of the grid (orientation), as :func:`cablewec.analyses.grid.parse_grid`.
    workspace_kind : {"sew", "sfw", "grid"}
    solver : {"auto", "engine", "highs"}
    progress : callable(done, total), optional
        Over all robots (workspace and map of each).
    poses : path-like, optional
        Instead of a grid: a CSV file of poses (:mod:`cablewec.analyses.pose_list`; a
        trajectory), read for each robot and evaluated in file order, the coordinates it does
        not give from ``base_pose``. The table then counts the poses inside each robot's
        workspace (``workspace_size`` is None: points have no area) and gives the WEC's min /
        mean / max over them.
    euler : str, optional
        The Euler convention of the poses file's angle columns.

    Returns
    -------
    Comparison
    """
    robots = list(robots)
    if not robots:
        raise CablewecError("compare needs at least one robot file", field="robots")
    r0 = robots[0]
    for r in robots[1:]:
        if r.model != r0.model or r.plane != r0.plane:
            raise CablewecError(f"cannot compare a {r.model} robot"
                                f"{' in plane ' + r.plane if r.planar else ''} with a "
                                f"{r0.model} robot"
                                f"{' in plane ' + r0.plane if r0.planar else ''}: they need one "
                                f"grid", source=r.source, field="model")
    spec = dict(query or {})
    check_pose_source(grid_given=bool(grid), poses=poses, euler=euler)
    specs = None if poses is not None else (list(grid) if grid
                                            else union_grid_specs(robots, count))
    queries = [_query_for(r, spec) for r in robots]
    maps = []
    k = len(robots)
    for i, (r, q) in enumerate(zip(robots, queries, strict=True)):
        if poses is None:
            g = parse_grid(r, specs, base_pose)
        else:
            g = read_pose_list(r, poses, euler=euler, base=base_pose_of(r, base_pose))

        def sub(done, total, i=i, half=0):
            if progress is not None:
                progress(int(((2 * i + half) + done / max(total, 1)) * 1000), 2 * k * 1000)

        ws = pick_workspace(r, g, workspace_kind, tension=(q.t_min, q.t_max),
                            extra_wrench=q.extra_wrench, solver=solver,
                            progress=lambda d, t, s=sub: s(d, t, half=0))
        maps.append(workspace_map(r, q, ws, solver=solver,
                                  progress=lambda d, t, s=sub: s(d, t, half=1)))
    if progress is not None:
        progress(2 * k * 1000, 2 * k * 1000)
    return Comparison(maps=tuple(maps), spec=_spec_json(spec))


def _spec_json(spec: Mapping) -> dict:
    out = {}
    for k, v in spec.items():
        if isinstance(v, np.ndarray):
            v = v.tolist()
        elif isinstance(v, Mapping):
            v = {a: (list(b) if isinstance(b, tuple) else b) for a, b in v.items()}
        elif isinstance(v, tuple):
            v = [np.asarray(x).tolist() for x in v]
        out[k] = v
    return out


def point_columns(robot: Robot, res, query: Query) -> dict[str, np.ndarray]:
    """The data of a point figure, one row per cable: ``cable``, ``anchor_*``, ``attachment_*``
    (m), the optimal ``tension`` (N), ``t_min``, ``t_max``, and the ``wec`` and ``status`` of the
    :class:`~cablewec.evaluation.result.WecResult` ``res`` repeated on every row."""
    m = robot.m
    names = robot.axis_names
    cols: dict[str, np.ndarray] = {"cable": np.arange(1, m + 1)}
    for j, n in enumerate(names):
        cols[f"anchor_{n}"] = robot.anchors[:, j].astype(float)
    for j, n in enumerate(names):
        cols[f"attachment_{n}"] = robot.attachments[:, j].astype(float)
    cols["tension"] = (np.full(m, np.nan) if res.tensions is None
                       else np.asarray(res.tensions, float))
    cols["t_min"] = np.asarray(query.t_min, float)
    cols["t_max"] = np.asarray(query.t_max, float)
    cols["wec"] = np.full(m, np.nan if res.value is None else res.value)
    cols["status"] = np.full(m, res.status.value)
    return cols
