"""Results as labelled data: :class:`xarray.Dataset` and :class:`pandas.DataFrame`.

Every result's ``.to_xarray()`` and ``.to_pandas()`` is built here; xarray and pandas are
imported only when one is called. Conventions:

* maps and workspaces have one dimension per grid axis, named after it (``x``, ``y``, ``z``,
  ``angle`` ...), with the axis values as coordinates (``units``: ``m`` or ``degree``); the pose
  coordinates not gridded are scalar coordinates (their base-pose value). ``values[i, j]`` of a
  result is ``ds.wec.sel(x=axes[0][i], y=axes[1][j])``. A map over a list of poses
  (:class:`~cablewec.analyses.pose_list.PoseList`) is not a grid: its dimension is ``pose`` (the
  index in the file) and its coordinates are variables over ``pose``;
* ``status`` and ``solver`` are text labels (``"optimal"``, ``"infeasible"`` ... ``"outside"``);
  their ``categories`` attribute lists every label, and :func:`frame` makes them pandas
  categoricals with those categories. With ``labels=False`` (what the ``.nc`` and ``.zarr``
  files hold, :mod:`cablewec.io.gridded`) they are ``int8`` codes with the CF attributes
  ``flag_values`` / ``flag_meanings`` instead;
* a map, a workspace and a sweep define their columns once, as a :class:`Table`
  (:func:`map_table`, :func:`workspace_table`, :func:`sweep_table`): their flat files
  (``columns()``), their data set and ``to_pandas()`` are all made from it, so that no format
  holds a column another lacks; a set-valued column (``lost``, cable failure) is ``(...,
  lost_cable)`` in the data set and the text ``"2 5"`` in the flat tables and DataFrames;
* attributes are plain numbers and text (NetCDF-safe): ``Conventions`` (``CF-1.8``), the
  robot's name and its whole definition as JSON text (``robot_definition``), the objective, the
  unit, and the query and grid as JSON text (``json.loads(ds.attrs["query"])``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from cablewec._base.extras import require
from cablewec.analyses.grid import is_pose_list


def _json(obj) -> str:
    return json.dumps(obj, allow_nan=False)


def _labels(names, codes) -> np.ndarray:
    return np.array(names, dtype=str)[np.asarray(codes)]


def _categorical(names) -> dict:
    return {"categories": " ".join(names)}


def flag_variable(dims, codes, names, labels: bool, long_name: str) -> tuple:
    """A coded variable: text labels with a ``categories`` attribute (``labels``), or ``int8``
    codes ``names[code]`` with the CF ``flag_values`` / ``flag_meanings``."""
    from cablewec._base import arguments
    from cablewec.io.columns import code_dtype, flag_attrs

    if arguments.boolean(labels, "labels"):
        return (dims, _labels(names, codes), {**_categorical(names), "long_name": long_name})
    dtype = code_dtype(len(names))
    return (dims, np.asarray(codes).astype(dtype),
            {"long_name": long_name, **flag_attrs(names, dtype)})


#: The trailing dimension of a set-valued variable: the cables of the worst lost set
#: (:mod:`cablewec.model.cable_loss`, ``--lose``), 1-based cable numbers.
LOST_DIM = "lost_cable"


@dataclass(frozen=True, eq=False)
class Column:
    """One column of a result's :class:`Table`.

    Attributes
    ----------
    values : ndarray
        One value per row ``(R,)``, rows in C order over the table's shape; a set-valued
        column (``cells``) ``(R, K)``.
    attrs : dict
        The data set variable's attributes (``units``, ``long_name``).
    flags : tuple of str, optional
        A coded column: ``values`` are codes, ``flags[code]`` their text (status, solver):
        text in the flat formats and ``to_xarray()``, ``int8`` CF flags in ``.nc`` / ``.zarr``.
    cells : str, optional
        A set-valued column: the name of its trailing dimension in the data set
        (:data:`LOST_DIM`); in the flat formats and ``to_pandas()`` the text ``"2 5"``.
    """

    values: np.ndarray
    attrs: dict = field(default_factory=dict)
    flags: tuple[str, ...] | None = None
    cells: str | None = None


@dataclass(frozen=True, eq=False)
class Table:
    """A result's table, defined once: the flat formats (``.csv``, ``.npz``, ``.mat``:
    :meth:`columns`), the data set (``.nc``, ``.zarr``, ``to_xarray()``: :meth:`dataset`)
    and ``to_pandas()`` (:func:`frame` of that data set) all take it, so no format can hold
    a column another lacks.

    Attributes
    ----------
    dims : tuple of str
        The rows' dimensions in the data set (grid axes, ``pose``, ``direction_angle`` ...).
    shape : tuple of int
        Their sizes; the rows are the points of this shape in C order.
    coords : dict
        The data set's coordinates, ``name -> (dims, values, attrs)``: one per dimension,
        over the dimensions, or scalar.
    row_coords : tuple of str
        The coordinates that are columns of the flat formats, in order (a scalar one repeated).
    data : dict of str to Column
        The data columns, in order.
    attrs : dict
        The data set's global attributes.
    """

    dims: tuple[str, ...]
    shape: tuple[int, ...]
    coords: dict
    row_coords: tuple[str, ...]
    data: dict
    attrs: dict = field(default_factory=dict)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def _coordinate(self, name: str) -> np.ndarray:
        dims, values, *_ = self.coords[name]
        dims = (dims,) if isinstance(dims, str) else tuple(dims)
        values = np.asarray(values)
        if dims == ():
            return np.full(self.size, values[()])
        if dims == self.dims:
            return values.reshape(-1)
        (dim,) = dims  # a dimension's coordinate, repeated over the others
        shape = [1] * len(self.dims)
        shape[self.dims.index(dim)] = -1
        return np.broadcast_to(values.reshape(shape), self.shape).reshape(-1)

    def columns(self, *, categorical: bool = False) -> dict[str, np.ndarray]:
        """The flat table for :func:`cablewec.io.output.write_table`: :attr:`row_coords`,
        then every data column; coded columns as text (``categorical``: as
        :class:`cablewec.io.columns.Categorical`, written the same and faster), set-valued
        ones as text ``"2 5"``."""
        from cablewec.io.columns import Categorical

        cols = {name: self._coordinate(name) for name in self.row_coords}
        for name, c in self.data.items():
            if c.cells is not None:
                from cablewec.model.cable_loss import set_labels

                cols[name] = set_labels(c.values)
            elif c.flags is not None:
                codes = np.asarray(c.values)
                cols[name] = (Categorical(codes, tuple(c.flags)) if categorical
                              else _labels(c.flags, codes))
            else:
                cols[name] = np.asarray(c.values)
        return cols

    def dataset(self, *, labels: bool = True):
        """The table as an :class:`xarray.Dataset` over :attr:`dims` (``labels=False``:
        coded columns as CF flags, what ``.nc`` / ``.zarr`` hold)."""
        xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

        data = {}
        for name, c in self.data.items():
            v = np.asarray(c.values)
            if c.cells is not None:
                data[name] = (self.dims + (c.cells,), v.reshape(self.shape + v.shape[-1:]),
                              dict(c.attrs))
            elif c.flags is not None:
                data[name] = flag_variable(self.dims, v.reshape(self.shape), c.flags, labels,
                                           c.attrs.get("long_name", name))
            else:
                data[name] = (self.dims, v.reshape(self.shape), dict(c.attrs))
        return xr.Dataset(data, coords=self.coords, attrs=dict(self.attrs))


def lost_column(lost) -> Column:
    """The worst lost set's cables ``(R, K)`` (1-based) as a set-valued column ``lost``."""
    return Column(np.asarray(lost).astype(np.int16),
                  {"long_name": "cables lost in the worst case (1-based cable numbers)"},
                  cells=LOST_DIM)


def _axis_attrs(grid, name: str) -> dict:
    angle = grid.is_angle(name)
    attrs = {"units": "degree" if angle else "m",
             "long_name": f"platform {'angle' if angle else 'position'} {name}"}
    if not angle:
        attrs["axis"] = name.upper()
    return attrs


def grid_dims(grid) -> tuple[str, ...]:
    """The dimensions of data over ``grid``: its axes, or ``("pose",)`` for a pose list."""
    return ("pose",) if is_pose_list(grid) else tuple(grid.names)


def grid_coords(grid) -> dict:
    """Coordinates of a grid: one per gridded axis, and a scalar one per pose coordinate not
    gridded (its base-pose value; angles in degrees). A pose list: ``pose`` (the index in its
    file) and its coordinates over ``pose``."""
    if is_pose_list(grid):
        cols = grid.coordinates()
        coords = {"pose": ("pose", np.asarray(cols.pop("pose"), np.int32),
                           {"long_name": "index of the pose in its file"})}
        for n, v in cols.items():
            attrs = _axis_attrs(grid, n)
            attrs.pop("axis", None)
            coords[n] = ("pose", np.asarray(v, float), attrs)
    else:
        coords = {n: (n, np.asarray(a, float), _axis_attrs(grid, n))
                  for n, a in zip(grid.names, grid.axes, strict=True)}
    for j, n in enumerate(grid.pose_names):
        if n not in coords:
            v = float(np.degrees(grid.base[j]) if j >= grid.dim else grid.base[j]) + 0.0
            coords[n] = ((), v, _axis_attrs(grid, n))
    return coords


#: CF conventions the data sets (and so the ``.nc`` / ``.zarr`` files) follow.
CONVENTIONS = "CF-1.8"
REFERENCE = ("Boschetti G., Trevisani A. (2018), Cable robot performance evaluation by wrench "
             "exertion capability, Robotics 7(2):15")


def cf_attrs(title: str) -> dict:
    """The global attributes every data set starts with: ``Conventions``, ``title``,
    ``source`` (cablewec and its version), ``references``."""
    from cablewec import __version__

    return {"Conventions": CONVENTIONS, "title": title, "source": f"cablewec {__version__}",
            "references": REFERENCE}


def _robot_attrs(robot) -> dict:
    d = {"robot": robot.name, "robot_definition": _json(robot.to_dict()), "model": robot.model}
    if robot.planar:
        d["plane"] = robot.plane
    if robot.source:
        d["robot_file"] = str(robot.source)
    return d


def _query_attrs(query) -> dict:
    q = query.to_dict()
    return {"objective": q["objective"], "unit": query.unit, "direction": q["direction"],
            "query": _json(q)}


def _row_coords(grid, coords: dict, *, positions: bool) -> tuple[str, ...]:
    """The coordinates a grid's flat table has as columns: every one over the rows, in the
    order of ``grid.coordinates()``; ``positions``: in pose order instead, with the positions
    not gridded (scalar coordinates) repeated as well."""
    over_rows = [n for n, c in coords.items() if c[0] != ()]  # dims: a name, or ()
    if not positions:
        return tuple(over_rows)
    names = ["pose"] if "pose" in over_rows else []
    names += [n for j, n in enumerate(grid.pose_names)
              if n in over_rows or (j < grid.dim and n in coords)]
    return tuple(names)


def map_table(wmap) -> Table:
    """The table of a WEC map (:class:`~cablewec.analyses.wec_map.WecMap` or
    :class:`~cablewec.analyses.compare.WorkspaceMap`), one row per pose of its grid: the
    pose coordinates, then (over a workspace) ``in_workspace``, ``wec`` (NaN where not optimal
    or outside the workspace), (with cable failure) ``lost``, ``status``, ``solver``. A
    :class:`~cablewec.analyses.wec_map.WecMap` evaluates the whole grid: it has no
    ``in_workspace``, and its flat table repeats the positions not gridded."""
    g = wmap.grid
    coords = grid_coords(g)
    size = math.prod(g.shape)
    what = "force along d" if wmap.query.objective == "force" else "torque about d"
    whole = not wmap.workspace_column
    data = {}
    if not whole:
        data["in_workspace"] = Column(np.asarray(wmap.workspace.mask, bool).reshape(-1),
                                      {"long_name": f"in the {wmap.workspace.kind} workspace"})
    data["wec"] = Column(np.asarray(wmap.values, float).reshape(-1),
                         {"units": wmap.unit, "long_name": f"WEC ({what})"})
    lost = getattr(wmap, "lost_grid", None)
    if lost is not None:  # cable failure: the worst set's cables at each pose
        data["lost"] = lost_column(lost.reshape(size, lost.shape[-1]))
    data["status"] = Column(np.asarray(wmap.status).reshape(-1),
                            {"long_name": "status of the WEC linear program"},
                            flags=tuple(wmap.status_categories))
    data["solver"] = Column(np.asarray(wmap.solver_codes).reshape(-1),
                            {"long_name": "solver that answered"}, flags=tuple(_solver_names()))
    attrs = {**cf_attrs(f"WEC map of {wmap.robot.name}, {what}"),
             "analysis": wmap.meta()["analysis"], **_robot_attrs(wmap.robot),
             **_query_attrs(wmap.query), "workspace": wmap.workspace.kind,
             "grid": _json(g.to_dict())}
    return Table(dims=grid_dims(g), shape=tuple(g.shape), coords=coords,
                 row_coords=_row_coords(g, coords, positions=whole), data=data, attrs=attrs)


def map_dataset(wmap, *, labels: bool = True):
    """A WEC map as a Dataset over the grid's axes: its :func:`map_table`; ``labels=False``:
    statuses and solvers as CF flag codes."""
    return map_table(wmap).dataset(labels=labels)


def _solver_names():
    from cablewec.evaluation.result import SOLVERS

    return SOLVERS


def workspace_dataset(ws, *, labels: bool = True):
    """A :class:`~cablewec.analyses.workspace.Workspace` as a Dataset over the grid's axes:
    ``inside`` and ``solver`` (``labels=False``: CF flag codes); its size, unit and kind in the
    attributes."""
    return workspace_table(ws).dataset(labels=labels)


def workspace_table(ws) -> Table:
    """The table of a :class:`~cablewec.analyses.workspace.Workspace`, one row per pose of its
    grid: the gridded coordinates, ``inside``, ``solver``; its size, unit and kind in the
    attributes."""
    from cablewec.analyses.workspace import KIND_NAMES

    g = ws.grid
    coords = grid_coords(g)
    data = {"inside": Column(np.asarray(ws.mask, bool).reshape(-1),
                             {"long_name": f"in the {KIND_NAMES[ws.kind]}"}),
            "solver": Column(np.asarray(ws.solver).reshape(-1),
                             {"long_name": "solver that answered"},
                             flags=tuple(_solver_names()))}
    attrs = {**cf_attrs(f"{KIND_NAMES[ws.kind]} of {ws.robot_name}"),
             "analysis": "workspace", "kind": ws.kind, "name": KIND_NAMES[ws.kind],
             **({} if ws.size is None else {"size": ws.size, "size_unit": ws.unit}),
             "grid": _json(g.to_dict())}  # (a pose list has no size)
    if ws.robot is not None:
        attrs = {**attrs, **_robot_attrs(ws.robot)}
    else:
        attrs["robot"] = ws.robot_name
    if ws.kind == "sfw" and ws.tension:
        attrs["tension_min"] = np.asarray(ws.tension[0], float).tolist()
        attrs["tension_max"] = np.asarray(ws.tension[1], float).tolist()
    return Table(dims=grid_dims(g), shape=tuple(g.shape), coords=coords,
                 row_coords=_row_coords(g, coords, positions=False), data=data, attrs=attrs)


def sweep_dataset(sw, *, labels: bool = True):
    """A :class:`~cablewec.analyses.sweep.WecSweep` as a Dataset over its directions: its
    :func:`sweep_table` (``labels=False``: CF flag codes)."""
    return sweep_table(sw).dataset(labels=labels)


def sweep_table(sw) -> Table:
    """The table of a :class:`~cablewec.analyses.sweep.WecSweep`, one row per direction:
    planar ``direction_angle`` (deg, the dimension), spatial ``dx, dy, dz`` (over the
    dimension ``direction``), then ``wec``, (with cable failure) ``lost`` (the worst set's
    cables, 1-based), ``status``, ``solver``; the pose and the exact minimum in the
    attributes."""
    from cablewec.model.pose import pose_to_degrees

    robot = sw.robot
    d = np.asarray(sw.directions, float)
    if robot.planar:
        dim = "direction_angle"
        coords = {dim: (dim, d, {"units": "degree",
                                 "long_name": "direction angle from +p toward +q"})}
    else:
        dim = "direction"
        coords = {f"d{a}": (dim, d[:, k], {"units": "1", "long_name": f"direction {a}"})
                  for k, a in enumerate("xyz")}
    data = {"wec": Column(np.asarray(sw.values, float), {"units": sw.batch.unit,
                                                          "long_name": "WEC"})}
    if sw.batch.lost is not None:
        data["lost"] = lost_column(sw.batch.lost[0])
    data["status"] = Column(np.asarray(sw.status), {"long_name": "status of the WEC linear "
                                                                 "program"},
                            flags=tuple(sw.status_categories))
    data["solver"] = Column(np.asarray(sw.batch.solver[0]), {"long_name": "solver that answered"},
                            flags=tuple(_solver_names()))
    attrs = {**cf_attrs(f"WEC of {robot.name} over all directions"),
             "analysis": "wec_sweep", **_robot_attrs(robot), **_query_attrs(sw.query),
             "pose": pose_to_degrees(robot, sw.pose[None])[0].tolist(),
             "pose_names": " ".join(robot.pose_names),
             "exact_min": _json(sw.exact_min), "exact_min_note": sw.exact_note or ""}
    if sw.lose:
        attrs["lose"] = int(sw.lose)
    attrs.pop("direction")  # every direction is swept; the query's own is not used
    return Table(dims=(dim,), shape=(d.shape[0],), coords=coords, row_coords=tuple(coords),
                 data=data, attrs=attrs)


def _wrench_axes(robot, n: int) -> tuple[str, ...]:
    if n == 6:
        return ("f_x", "f_y", "f_z", "t_x", "t_y", "t_z")
    if robot is None:
        return ("f_p", "f_q", "t")
    return ("f_x", "f_y", "t_z") if robot.plane == "xy" else ("f_x", "f_z", "t_y")


def point_dataset(res):
    """A :class:`~cablewec.evaluation.result.WecResult` as a Dataset: ``wec`` and ``status``
    (scalars),
    ``tensions``, ``t_min``, ``t_max`` over ``cable`` (1..m), ``components`` over
    ``component`` (the direction frame's names), ``wrench`` over ``wrench_axis`` (world);
    with cable failure ``lost`` over :data:`LOST_DIM` (the worst set's cables, 1-based)."""
    xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

    from cablewec.evaluation.result import STATUSES

    m, n = res.m, res.n
    nan_m, nan_n = np.full(m, np.nan), np.full(n, np.nan)
    q = res.query
    data = {
        "wec": ((), np.nan if res.value is None else float(res.value), {"units": res.unit}),
        "status": ((), res.status.value, _categorical([s.value for s in STATUSES])),
        "tensions": (("cable",), nan_m if res.tensions is None else res.tensions,
                     {"units": "N", "long_name": "optimal cable tensions"}),
        "t_min": (("cable",), np.asarray(q["tension_min"], float), {"units": "N"}),
        "t_max": (("cable",), np.asarray(q["tension_max"], float), {"units": "N"}),
        "components": (("component",), nan_n if res.components is None else res.components,
                       {"long_name": "wrench in the direction frame"}),
        "wrench": (("wrench_axis",), nan_n if res.wrench is None else res.wrench,
                   {"long_name": "total wrench on the platform, world axes"}),
    }
    if res.lost is not None:  # cable failure: the worst set's cables, as in a map or sweep
        data["lost"] = ((LOST_DIM,), lost_column(res.lost).values, lost_column(res.lost).attrs)
    coords = {"cable": ("cable", np.arange(1, m + 1)), "component": ("component", list(res.names)),
              "wrench_axis": ("wrench_axis", list(_wrench_axes(res.robot, n)))}
    pose_names = res.robot.pose_names if res.robot is not None else ()
    attrs = {"analysis": "wec", "objective": res.objective, "unit": res.unit,
             "pose": np.asarray(res.pose, float).tolist(), "pose_names": " ".join(pose_names),
             "rank": int(res.rank), "singular": int(res.singular), "solver": res.solver,
             "direction": q["direction"], "query": _json(q)}
    if res.robot is not None:
        attrs = {**_robot_attrs(res.robot), **attrs}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def comparison_dataset(comp, *, labels: bool = True):
    """A :class:`~cablewec.analyses.compare.Comparison` as a Dataset over ``robot`` and the
    grid's axes: the maps' ``wec``, ``status``, ``solver``, ``in_workspace``, and per robot
    the table of ``compare --table`` (``workspace_points``, ``workspace_size``, ``feasible``,
    ``wec_min``, ``wec_mean``, ``wec_max``); ``labels=False``: CF flag codes."""
    xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

    maps = [map_dataset(m, labels=labels) for m in comp.maps]
    names = [m.robot.name for m in comp.maps]
    label = names if len(set(names)) == len(names) else [f"{i + 1}: {n}"
                                                         for i, n in enumerate(names)]
    per_map = ["wec", "status", "solver", "in_workspace"]
    ds = xr.concat([d[per_map] for d in maps], dim="robot", combine_attrs="drop_conflicts")
    ds = ds.assign_coords(robot=("robot", label))
    rows = comp.rows()
    for key in ("workspace_points", "workspace_size", "feasible", "wec_min", "wec_mean",
                "wec_max"):
        vals = np.array([np.nan if r[key] is None else r[key] for r in rows])
        ds[key] = ("robot", vals, {"units": comp.unit} if key.startswith("wec") else {})
    if rows[0]["workspace_size_unit"] is not None:  # None: over a pose list, no size
        ds["workspace_size"].attrs["units"] = rows[0]["workspace_size_unit"]
    ds = ds.assign_coords(robot_file=("robot", [str(m.robot.source or "") for m in comp.maps]))
    ds.attrs = {**cf_attrs(f"WEC maps of {', '.join(label)}"), "analysis": "compare",
                "unit": comp.unit, "workspace": comp.maps[0].workspace.kind,
                "objective": comp.maps[0].query.objective, "query": _json(comp.spec),
                "grid": maps[0].attrs["grid"]}
    return ds


def _check_layout(chk) -> tuple[tuple[str, ...], tuple[int, ...], dict]:
    """The dimensions, shape and coordinates of a check's points: the grid's axes when the
    region is a grid alone (its points are in C order over them), else ``point`` (the grid's
    points first, then the poses file's rows) with the position coordinates over it."""
    reg, robot = chk.region, chk.robot
    if reg.grid is not None and reg.pose_list is None:
        g = reg.grid
        coords = {n: (n, np.asarray(a, float), _axis_attrs(g, n))
                  for n, a in zip(g.names, g.axes, strict=True)}
        for j, n in enumerate(g.pose_names[:g.dim]):  # position axes not gridded: scalar
            if n not in coords:
                coords[n] = ((), float(g.base[j]) + 0.0, _axis_attrs(g, n))
        return tuple(g.names), tuple(len(a) for a in g.axes), coords
    pos = reg.poses[:, 0, :robot.dim]
    coords = {"point": ("point", np.arange(reg.size, dtype=np.int32),
                        {"long_name": "index of the point in the region (grid points first, "
                                      "then the poses file's rows)"})}
    for j, n in enumerate(robot.axis_names):
        coords[n] = ("point", pos[:, j] + 0.0, {"units": "m",
                                                "long_name": f"platform position {n}"})
    return ("point",), (reg.size,), coords


def check_dataset(chk, *, labels: bool = True):
    """A task check (:class:`~cablewec.analyses.check.CheckResult`) as a Dataset over the
    region's grid axes (a region with a poses file: over ``point``, :func:`_check_layout`).

    Per requirement (dimension ``requirement``, its names; coordinates ``minimum`` and
    ``unit``) and point: ``value`` (NaN where not optimal), ``margin`` (``value - minimum``),
    ``relative_margin`` (-inf where not optimal), ``status``, ``met``, ``orientation`` (the
    worst one's index into the task's orientations) and, with cable failure, ``lost`` (the worst
    set, 1-based, as text "2 5"). Per point: ``worst_margin`` and ``capable``. These are the
    arrays of the result (:attr:`CheckResult.margins` ...), the columns of ``cablewec check -o
    FILE.csv`` reshaped."""
    xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

    from cablewec.analyses.check import STATUS_NAMES
    from cablewec.model.cable_loss import set_labels

    dims, shape, coords = _check_layout(chk)
    reqs = chk.requirements
    rdims = ("requirement", *dims)

    def per_req(get) -> np.ndarray:
        return np.stack([np.asarray(get(r)).reshape(shape) for r in reqs])

    units = [r.requirement.unit for r in reqs]
    coords["requirement"] = ("requirement", np.array([r.requirement.name for r in reqs],
                                                     dtype=str))
    coords["minimum"] = ("requirement", np.array([r.requirement.minimum for r in reqs], float),
                         {"long_name": "required minimum (N or N m, see unit)"})
    coords["unit"] = ("requirement", np.array(units, dtype=str))
    unit_attr = {"units": units[0]} if len(set(units)) == 1 else {}
    data = {
        "value": (rdims, per_req(lambda r: r.values),
                  {**unit_attr, "long_name": "value checked (the worst over the requirement's "
                                             "directions and orientations)"}),
        "margin": (rdims, per_req(lambda r: r.margin),
                   {**unit_attr, "long_name": "value - minimum"}),
        "relative_margin": (rdims, per_req(lambda r: r.relative_margin),
                            {"long_name": "margin / |minimum| (-inf: not optimal)"}),
        "status": flag_variable(rdims, per_req(lambda r: r.status), STATUS_NAMES, labels,
                                "status of the worst case"),
        "met": (rdims, per_req(lambda r: r.met), {"long_name": "requirement met"}),
        "orientation": (rdims, per_req(lambda r: r.orientation).astype(np.int32),
                        {"long_name": "worst orientation (index into orientations_deg)"}),
        "worst_margin": (dims, np.asarray(chk.worst_margin).reshape(shape),
                         {"long_name": "smallest relative margin over the requirements"}),
        "capable": (dims, np.asarray(chk.capable).reshape(shape),
                    {"long_name": "every requirement met"}),
    }
    if all(r.lost is not None for r in reqs) and reqs:
        data["lost"] = (rdims, per_req(lambda r: set_labels(r.lost)),
                        {"long_name": "worst set of lost cables (1-based)"})
    ds = xr.Dataset(data, coords=coords)
    task = chk.task
    ds.attrs = {**cf_attrs(f"{task.name}: check of {chk.robot.name}"), "analysis": "check",
                **_robot_attrs(chk.robot), "task": task.name, "task_file": str(task.source),
                "task_definition": _json(task.to_dict()), "lose": int(chk.lose),
                "verdict": chk.verdict, "capable_fraction": chk.capable_fraction,
                "required_fraction": float(task.required_fraction),
                "orientations_deg": _json(task.region.orientations.tolist())}
    return ds


def check_frame(chk):
    """A check as a DataFrame, one row per point: indexed by the grid's axes (with ``point``,
    the row's number, as a column; a region with a poses file: by ``point``, the positions as
    columns), then the columns of ``cablewec check
    -o FILE.csv`` (``r1_value``, ``r1_status``, ``r1_margin`` (``r1_lost``) ... per requirement,
    named in ``attrs["requirements"]``; ``worst_margin``, ``capable``), statuses as
    categoricals -- built from :func:`check_dataset`."""
    pd = require("pandas", "to_pandas()")

    ds = check_dataset(chk)
    dims = ds.worst_margin.dims
    if dims == ("point",):
        index = pd.Index(ds.point.values, name="point")
        cols = {n: ds[n].values for n in chk.robot.axis_names}
    else:
        index = pd.MultiIndex.from_product([ds[n].values for n in dims], names=list(dims))
        cols = {"point": np.arange(chk.region.size)}  # the CSV's row number (C order)
    cats = ds.status.attrs["categories"].split(" ")
    for j in range(ds.sizes["requirement"]):
        one = ds.isel(requirement=j)
        cols[f"r{j + 1}_value"] = one.value.transpose(*dims).values.ravel()
        cols[f"r{j + 1}_status"] = pd.Categorical(one.status.transpose(*dims).values.ravel(),
                                                  categories=cats)
        cols[f"r{j + 1}_margin"] = one.margin.transpose(*dims).values.ravel()
        if "lost" in ds:
            cols[f"r{j + 1}_lost"] = one.lost.transpose(*dims).values.ravel()
    cols["worst_margin"] = ds.worst_margin.transpose(*dims).values.ravel()
    cols["capable"] = ds.capable.transpose(*dims).values.ravel()
    df = pd.DataFrame(cols, index=index)
    df.attrs = {**ds.attrs, "requirements": _json({f"r{j + 1}": str(n) for j, n in
                                                   enumerate(ds.requirement.values)})}
    return df


def history_dataset(res, *, labels: bool = True):
    """The history of a search (:class:`~cablewec.analyses.optimise.OptimiseResult`, one row
    per evaluation: what ``cablewec optimise`` writes as ``BEST.history.csv``) as a Dataset over
    the dimension ``evaluation`` (its coordinate: the CSV's ``eval``); ``stage`` as text (or CF
    flag codes with ``labels=False``)."""
    xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

    from cablewec.analyses.optimise import STAGES

    h = res.history
    dims = ("evaluation",)
    data = {}
    for k, v in h.items():
        if k == "eval":
            continue
        if k == "stage":
            codes = np.array([STAGES.index(s) for s in v], dtype=np.int8)
            data[k] = flag_variable(dims, codes, STAGES, labels, "stage of the search")
            continue
        attrs = {}
        if k == "t_max":
            attrs = {"units": "N", "long_name": "t_max of every cable (NaN: not varied)"}
        elif k not in ("anchor_order", "score", "worst_margin", "capable_fraction",
                       "infeasible_points", "complete", "best_score"):
            attrs = {"units": "m", "long_name": f"free coordinate {k}"}
        data[k] = (dims, np.asarray(v), attrs)
    coords = {"evaluation": ("evaluation", np.asarray(h["eval"]),
                             {"long_name": "evaluation, in the order of the search"})}
    ds = xr.Dataset(data, coords=coords)
    sp = res.space
    ds.attrs = {**cf_attrs(f"{res.task.name}: history of cablewec optimise"),
                "analysis": "optimise", **_robot_attrs(res.start), "task": res.task.name,
                "task_definition": _json(res.task.to_dict()), "vary": " ".join(sp.vary),
                "objective": sp.objective, "lose": int(sp.lose), "method": str(sp.method),
                "seed": int(sp.seed), "budget": int(sp.budget), "status": res.status.value,
                "start_score": float(res.start_score), "best_score": float(res.best_score)}
    return ds


def frame(ds, variables=None, *, keep=()):
    """``ds`` (or its ``variables``) as a DataFrame indexed by its dimensions (scalar coordinates,
    such as the base pose's, left out but those in ``keep``, repeated); variables with a
    ``categories`` attribute become categoricals, set-valued ones (:data:`LOST_DIM`) the text
    ``"2 5"`` of the flat tables; ``attrs`` are the Dataset's."""
    pd = require("pandas", "to_pandas()")

    sub = ds if variables is None else ds[list(variables)]
    sub = sub.drop_vars([c for c in sub.coords if sub[c].ndim == 0 and c not in keep])
    for name in [n for n in sub.data_vars if LOST_DIM in sub[n].dims]:
        from cablewec.model.cable_loss import (
            set_labels,  # a row's lost set as the flat tables' "2 5"
        )

        var = sub[name].transpose(..., LOST_DIM)
        sub[name] = (var.dims[:-1], set_labels(var.values), var.attrs)
    df = sub.to_dataframe()
    for name in df.columns:
        cats = ds[name].attrs.get("categories") if name in ds.variables else None
        if cats:
            df[name] = pd.Categorical(df[name], categories=cats.split(" "))
    df.attrs = dict(ds.attrs)
    return df


class Labelled:
    """Mixin of results with ``to_xarray()``: ``to_pandas()`` is that Dataset as a DataFrame
    (:func:`frame`; pandas imported only then)."""

    def to_pandas(self):
        """The result's :meth:`to_xarray` as a :class:`pandas.DataFrame`: one row per point of
        its dimensions (a MultiIndex over the grid axes for maps), ``status`` and ``solver`` as
        categoricals, ``attrs`` those of the Dataset. A result with a :class:`Table`
        (``result_table()``) has every column of its flat files (the index's among them)."""
        make = getattr(self, "result_table", None)
        if make is None:
            return frame(self.to_xarray())
        table = make()
        return frame(table.dataset(labels=True), keep=table.row_coords)
