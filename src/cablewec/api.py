"""The Python API: the commands of the command line as functions (``import cablewec as cw``).

======================  ==========================  ===========================================
function                command                     returns
======================  ==========================  ===========================================
:func:`wec`             ``cablewec wec``            :class:`~cablewec.evaluation.result.WecResult`
:func:`map`             ``cablewec map`` / ``plot   :class:`~cablewec.analyses.compare.
                        map``                       WorkspaceMap`
:func:`sweep`           ``cablewec sweep``          :class:`~cablewec.analyses.sweep.WecSweep`
:func:`workspace`       ``cablewec workspace``      :class:`~cablewec.analyses.workspace.
                                                    Workspace`
:func:`compare`         ``cablewec compare``        :class:`~cablewec.analyses.compare.
                                                    Comparison`
:func:`check`           ``cablewec check``          :class:`~cablewec.analyses.check.
                                                    CheckResult`
:func:`optimise`        ``cablewec optimise``       :class:`~cablewec.analyses.optimise.
                                                    OptimiseResult`
======================  ==========================  ===========================================

One argument order everywhere: the robot (a :class:`~cablewec.model.robot.Robot` or the path of its
TOML file), then the pose or the grid, then the query -- a :class:`~cablewec.model.query.Query`, or
keywords named after the command line's flags (``direction``, ``torque``, ``fix``, ``bound``,
``free``, ``tension``, ``external_wrench``) -- then the options (``solver`` ...).

**Angles.** ``degrees=True`` (the default, as on the command line): every angle given as a
number -- pose angles, gridded angle axes, a planar direction angle, the sweep's step -- is in
degrees. With ``degrees=False`` they are radians, and a magnitude above 2 pi warns
(:class:`~cablewec._base.errors.AngleWarning`: it looks like degrees). Text is always read as on the
command line, in degrees (``pose="-0.2,0.2,30"``, ``grid=["angle=0:90:4"]``,
``direction="rz:-90"``). Results give angles in degrees (poses, grid coordinates, directions).

Every result has ``to_dict()``, ``to_xarray()``, ``to_pandas()`` and ``plot()`` (the figure of
the matching ``cablewec plot`` command).
"""

from __future__ import annotations

import glob
import math
import os
import sys
import warnings
from collections.abc import Callable, Mapping, Sequence
from numbers import Real

import numpy as np

from cablewec._base import arguments
from cablewec._base.errors import AngleWarning, CablewecError
from cablewec.model.query_spec import QueryOptions

__all__ = ["check", "compare", "map", "optimise", "sweep", "wec", "workspace"]

_QUERY_DOC = """\
    query : Query, optional
        A query built for this robot (:func:`cablewec.make_query`); or give it by the keywords
        below (not both).
    direction : str or array_like, optional
        The direction d, as ``--direction``: ``"+x"``, ``"-y"``, ``"1,1"``, ``"rz:-90"``
        (degrees) ...; a vector ``(dim,)``; a frame ``(n, n)``; planar also an angle (a number,
        in degrees unless ``degrees=False``). Default ``+x``.
    torque : bool
        Maximise the torque about d (planar: about the plane's normal), not the force along d.
    fix : mapping name -> value, or list of "NAME=VALUE"
        Components held at a value (default: every other component at 0).
    bound : mapping name -> (lo, hi), or list of "NAME=LO:HI"
        Components kept within bounds (``-inf`` / ``inf`` or an empty side: one-sided).
    free : str or list of str
        Components left free.
    tension : (t_min, t_max) or "LO:HI"
        Tension bounds (N; scalars or one per cable), overriding the robot's.
    external_wrench : array_like (n,) or "a,b,c"
        Extra external wrench, world axes (planar ``f_p, f_q, t``)."""

_GRID_DOC = """\
    grid : mapping, str, list of str or Grid, optional
        The gridded pose coordinates: ``{"x": (-1, 1, 41), "y": (-1, 1, 41)}`` (start, stop,
        count; ends included; the first axis varies slowest), or the ``--grid`` texts
        ``["x=-1:1:41", "y=-1:1:41"]``, or a :class:`~cablewec.analyses.grid.Grid`. Default:
        the frame anchors' box, ``count`` points per axis (spatial: x, y and ``slices``
        horizontal slices z).
    pose : str or array_like, optional
        Base pose: the coordinates not gridded (the orientation), as ``--pose`` text or numbers
        ``(pose_dim,)`` (m; angles per ``degrees``). Default all 0.
    poses : path-like or array_like, optional
        Instead of ``grid``: a CSV file of poses, evaluated in file order (``--poses``,
        :mod:`cablewec.analyses.pose_list`); the coordinates it does not give come from
        ``pose``. Or the poses as an array ``(P, pose_dim)`` (or ``(P, dim)``, the positions),
        in the units of the file: m, angles in degrees unless ``degrees=False`` (in the
        ``euler`` convention). Results are then over a ``pose`` dimension (no workspace size or
        outline).
    euler : str, optional
        The Euler convention of the poses file's angle columns (``--euler``)."""

_DEGREES_DOC = """\
    degrees : bool
        Angles given as numbers are in degrees (default, as on the command line); False:
        radians (a magnitude above 2 pi warns, :class:`~cablewec._base.errors.AngleWarning`)."""


def _doc(func):
    func.__doc__ = (func.__doc__.replace("{query}", _QUERY_DOC).replace("{grid}", _GRID_DOC)
                    .replace("{degrees}", _DEGREES_DOC))
    return func


# -- inputs --------------------------------------------------------------------------------------
def _robot(robot):
    """A Robot, or one loaded from a TOML path."""
    from cablewec.io.robot_file import load_robot
    from cablewec.model.robot import Robot

    return _loaded(robot, Robot, load_robot, "robot", "robot file")


def _loaded(value, kind: type, load, field: str, what: str):
    """``value`` if it is a ``kind``, else ``load(value)`` for a path; refused otherwise."""
    if isinstance(value, kind):
        return value
    if isinstance(value, str | os.PathLike):
        return load(value)
    raise CablewecError(f"{field} must be a {kind.__name__} or the path of a {what} (TOML), got "
                        f"{type(value).__name__}", field=field)


def _outside_level() -> int:
    """The ``stacklevel`` of the first caller outside this package (the user's line)."""
    frame, level = sys._getframe(1), 1
    while frame is not None and frame.f_globals.get("__name__", "").startswith("cablewec"):
        frame, level = frame.f_back, level + 1
    return level


def check_radians(values, what: str) -> None:
    """Warn (:class:`AngleWarning`, at the caller's line outside cablewec) when an angle read
    as radians exceeds 2 pi in magnitude: it was probably meant in degrees."""
    a = np.abs(np.asarray(values, float))
    a = a[np.isfinite(a)]
    if a.size and float(a.max()) > 2 * math.pi:
        warnings.warn(f"{what}: {float(a.max()):g} is read as radians (degrees=False) but is "
                      f"more than 2 pi; if it is in degrees, pass degrees=True", AngleWarning,
                      stacklevel=_outside_level())


def _pose(robot, pose, degrees: bool, label: str = "pose") -> np.ndarray:
    """One pose ``(pose_dim,)`` in radians: ``--pose`` text (degrees) or numbers (missing
    trailing angles 0; angles in degrees unless ``degrees=False``)."""
    from cablewec.model.pose import as_poses, parse_pose

    if isinstance(pose, str):
        return parse_pose(robot, pose)[0]
    arr = as_poses(robot, pose)
    if arr.shape[0] != 1:
        raise CablewecError(f"{label} is one pose, got {arr.shape[0]}", field=label)
    out = arr[0].copy()
    if degrees:
        out[robot.dim:] = np.radians(out[robot.dim:])
    else:
        check_radians(out[robot.dim:], f"{label} angles")
    return out


def _spec_text(robot, name: str, value, degrees: bool) -> str:
    """``AXIS=START:STOP:COUNT`` from a mapping entry ``name: (start, stop, count)``."""
    start, stop, count = _triple(value, f"grid axis {name!r} is (start, stop, count)")
    start = arguments.real(start, "grid", what=f"START of grid axis {name!r}")
    stop = arguments.real(stop, "grid", what=f"STOP of grid axis {name!r}")
    if isinstance(count, bool) or not isinstance(count, int | np.integer):
        raise CablewecError(f"COUNT of grid axis {name!r} must be a whole number, got "
                            f"{count!r}", field="grid")
    if not degrees and str(name).lower() in robot.pose_names[robot.dim:]:
        check_radians([start, stop], f"grid axis {name!r}")
        start, stop = math.degrees(start), math.degrees(stop)
    return f"{name}={start!r}:{stop!r}:{int(count)}"


def _triple(value, what: str) -> tuple:
    if not isinstance(value, str | bytes | Mapping) and isinstance(value, Sequence | np.ndarray):
        items = tuple(value) if np.ndim(value) == 1 else ()
        if len(items) == 3:
            return items
    raise CablewecError(f"{what}, got {arguments.describe(value)}", field="grid")


def _grid_specs(robot, grid, degrees: bool) -> list[str] | None:
    """The ``--grid`` texts of a grid given as a mapping, text(s) or a Grid (None: default)."""
    from cablewec.analyses.grid import Grid

    if grid is None:
        return None
    if isinstance(grid, Grid):
        if grid.pose_names != robot.pose_names:
            raise CablewecError(f"the grid is over {', '.join(grid.pose_names)}, not this "
                                f"robot's pose ({', '.join(robot.pose_names)})", field="grid")
        return [f"{n}={float(a[0])!r}:{float(a[-1])!r}:{a.size}"
                for n, a in zip(grid.names, grid.axes, strict=True)]
    if isinstance(grid, Mapping):
        return [_spec_text(robot, k, v, degrees) for k, v in grid.items()]
    if isinstance(grid, str):
        return [grid]
    if isinstance(grid, Sequence) and all(isinstance(s, str) for s in grid):
        return list(grid)
    raise CablewecError(f"grid must be a mapping like {{'x': (-1, 1, 41)}}, AXIS=START:STOP:COUNT "
                        f"texts or a Grid, got {type(grid).__name__}", field="grid")


def _base(robot, grid, pose, degrees: bool):
    """The base pose for :func:`~cablewec.analyses.grid.parse_grid`: text as given, numbers in
    radians; a Grid given without ``pose`` keeps its own."""
    from cablewec.analyses.grid import Grid

    if pose is None:
        return np.array(grid.base) if isinstance(grid, Grid) else None
    return pose if isinstance(pose, str) else _pose(robot, pose, degrees, "pose")


def _grid(robot, grid, pose, *, count: int, slices: int, degrees: bool, poses=None,
          euler: str | None = None):
    from cablewec.analyses.grid import Grid, base_pose_of, parse_grid
    from cablewec.analyses.pose_list import PoseList, check_pose_source, read_pose_list
    from cablewec.analyses.workspace import default_grid

    if isinstance(grid, Grid | PoseList) and pose is None and poses is None:
        if grid.pose_names != robot.pose_names:  # a grid already built: used as it is
            raise CablewecError(f"the grid is over {', '.join(grid.pose_names)}, not this "
                                f"robot's pose ({', '.join(robot.pose_names)})", field="grid")
        return grid
    check_pose_source(grid_given=grid is not None, poses=poses, euler=euler)
    if poses is not None:
        return read_pose_list(robot, _pose_source(robot, poses, degrees), euler=euler,
                              base=base_pose_of(robot, _base(robot, None, pose, degrees)))
    specs = _grid_specs(robot, grid, degrees)
    base = _base(robot, grid, pose, degrees)
    if specs is None:
        return default_grid(robot, count=count, slices=slices, base_pose=base)
    return parse_grid(robot, specs, base)


def _pose_source(robot, poses, degrees: bool):
    """``poses`` as :func:`~cablewec.analyses.pose_list.read_pose_list` takes it: a path as
    given, an array with its angles in degrees (the file's units)."""
    if isinstance(poses, str | os.PathLike):
        return poses
    arr = arguments.floats(poses, "poses", what="pose values")
    if not degrees and arr.ndim == 2 and arr.shape[1] > robot.dim:
        check_radians(arr[:, robot.dim:], "poses angles")
        arr = arr.copy()
        arr[:, robot.dim:] = np.degrees(arr[:, robot.dim:])
    return arr


def _common(*, solver, degrees=True, lose=0, progress=None, count=None, slices=None,
            euler=None):
    """The options most commands share, each of its type (one line naming it otherwise)."""
    arguments.text(solver, "solver")
    arguments.boolean(degrees, "degrees")
    arguments.integer(lose, "lose", minimum=0)
    arguments.callback(progress)
    arguments.integer(count, "count", optional=True)
    arguments.integer(slices, "slices", optional=True)
    arguments.text(euler, "euler", optional=True)


def _options(robot, direction=None, *, degrees: bool, **opts) -> QueryOptions:
    """The query keywords; a planar direction given as a number is an angle (per ``degrees``)
    and becomes its frame."""
    if isinstance(direction, Real) and not isinstance(direction, bool) and robot.planar:
        from cablewec.model.direction import planar_frames

        angle = float(direction)
        if degrees:
            angle = math.radians(angle)
        else:
            check_radians(angle, "direction angle")
        direction = planar_frames([angle])[0]
    return QueryOptions(direction=direction, **opts)


def _query(robot, query, degrees: bool, **opts):
    """A :class:`Query` for ``robot``: the one given, or one built from the keywords."""
    from cablewec.model.query import Query

    given = [k for k, v in opts.items()
             if not (v is None or v is False or (isinstance(v, str | list | tuple | dict)
                                                 and len(v) == 0))]
    if query is None:
        return _options(robot, degrees=degrees, **opts).query(robot)
    if not isinstance(query, Query):
        raise CablewecError(f"query must be a Query (cablewec.make_query) or None, got "
                            f"{type(query).__name__}; give the query options as keywords",
                            field="query")
    if given:
        raise CablewecError(f"give a Query or the query keywords, not both (got "
                            f"{', '.join(sorted(given))} too)", field="query")
    return query


# -- the commands --------------------------------------------------------------------------------
@_doc
def wec(robot, pose, query=None, *, direction=None, torque: bool = False, fix=None, bound=None,
        free=None, tension=None, external_wrench=None, solver: str = "auto",
        degrees: bool = True, lose: int = 0):
    """The WEC at one pose, with the cable tensions that achieve it (``cablewec wec``, Eq. 7).

    Parameters
    ----------
    robot : Robot or path
        A :class:`~cablewec.model.robot.Robot` or the path of its TOML file.
    pose : str or array_like, shape (pose_dim,), (dim,) or (1, pose_dim)
        ``--pose`` text or numbers: planar ``p, q[, angle]``, spatial ``x, y, z[, rx, ry, rz]``
        (m; angles in degrees unless ``degrees=False``; missing angles 0).
{query}
    solver : {"auto", "engine", "highs"}
        ``"auto"``: the exact engine, except that a small job (at most
        :data:`~cablewec.solvers.choice.SMALL_JOB_LPS` LPs in all) goes to HiGHS whole;
        ``"engine"``: the engine at every size (HiGHS only for the cases it cannot certify,
        marked in the result's ``solver``); ``"highs"``: the reference LP (HiGHS) everywhere.
{degrees}
    lose : int
        Cable failure (``--lose``): 1 or 2, the smallest WEC over every set of that many cables
        lost, the set in ``lost`` (:mod:`cablewec.model.cable_loss`); 0 (default) the intact robot.

    Returns
    -------
    WecResult
        ``value`` (N or N·m; None unless optimal), ``status``, ``tensions`` (m,), ``pose``
        (degrees); ``to_xarray()``, ``to_pandas()``, ``plot()``.

    Examples
    --------
    >>> import cablewec as cw
    >>> res = cw.wec("examples/planar_crossed.toml", [-0.2, 0.2], direction="+x")
    >>> res.status.value, round(res.value, 3)
    ('optimal', 137.0)
    """
    from cablewec.evaluation.evaluate import wec as wec_at

    _common(solver=solver, degrees=degrees, lose=lose)
    r = _robot(robot)
    p = _pose(r, pose, degrees)
    q = _query(r, query, degrees, direction=direction, torque=torque, fix=fix, bound=bound,
               free=free, tension=tension, external_wrench=external_wrench)
    return wec_at(r, p, q, solver=solver, lose=lose)


@_doc
def map(robot, grid=None, query=None, *, pose=None, poses=None, euler: str | None = None,
        workspace: str = "grid", count: int = 81, slices: int = 3, direction=None,
        torque: bool = False, fix=None, bound=None, free=None, tension=None,
        external_wrench=None, solver: str = "auto", degrees: bool = True,
        progress: Callable[[int, int], None] | None = None, lose: int = 0, out=None,
        resume: bool = False, workers: int | None = None, scheduler: str | None = None,
        chunk: int | None = None, keep: bool = True):
    """The WEC of one query at every pose of a grid (``cablewec map``; with ``workspace``, over
    a workspace as ``cablewec plot map``), paper Fig. 3, 6, 8.

    Parameters
    ----------
    robot : Robot or path
{grid}
{query}
    workspace : {"grid", "sew", "sfw"}
        Where the WEC is evaluated: every grid pose (default), or only inside the Static
        Equilibrium / Statically Feasible Workspace (the query's tension bounds and external
        wrench define the SFW); the other poses have the status ``"outside"``.
    count, slices : int
        Points per axis (and spatial slices) of the default grid.
    solver : {"auto", "engine", "highs"}
        As in :func:`wec`.
{degrees}
    progress : callable(done, total), optional
    lose : int
        Cable failure (``cablewec map --lose``): 1 or 2, the worst case over every set of that
        many cables lost at each pose (``workspace="grid"`` only); the result is then a
        :class:`~cablewec.analyses.wec_map.WecMap` whose ``batch.lost`` ``(P, 1, lose)`` names
        the worst set's cables.
    out : path or list of paths, optional
        Write the map (``cablewec map --out``: .csv, .npz, .mat, .nc, .zarr by suffix), every
        file or none, atomically; ``workspace="grid"`` only.
    resume : bool
        Keep finished chunks in ``OUT.partial/`` and continue from them (``--resume``; needs
        ``out``).
    workers : int, optional
        Local processes to compute the chunks in (``--workers``); default this process.
    scheduler : str, optional
        A Dask scheduler's address, or ``"local"`` (``--scheduler``).
    chunk : int, optional
        Poses per chunk (``--chunk``).
    keep : bool
        Keep every pose's value (default). False: only the summary (``to_dict()``), in memory
        that does not grow with the grid, as ``cablewec map`` without ``--out``; a map with
        ``out`` always keeps them.

    Over the whole grid (``workspace="grid"``, the default) the map is the command line's: a
    :class:`~cablewec.analyses.wec_map.WecMap`; over a workspace, a
    :class:`~cablewec.analyses.compare.WorkspaceMap` (``in_workspace``, ``status`` ``"outside"``
    beyond it). ``lose``, ``out``, ``resume``, ``workers``, ``scheduler`` and ``chunk`` need the
    whole grid.

    Returns
    -------
    WecMap or WorkspaceMap
        ``values`` and ``status`` codes of shape ``grid.shape`` (index ``[i, j]``: i-th value
        of the first axis, j-th of the second), ``status_labels`` (text); ``to_xarray()``
        (dimensions named after the grid axes), ``to_pandas()``, ``plot()``.

    Examples
    --------
    >>> import cablewec as cw
    >>> m = cw.map("examples/planar_crossed.toml", {"x": (-0.5, 0.5, 3), "y": (-0.5, 0.5, 3)})
    >>> m.values.shape, str(m.status_labels[1, 1])
    ((3, 3), 'optimal')
    """
    from cablewec.analyses.compare import pick_workspace, workspace_map

    _common(solver=solver, degrees=degrees, lose=lose, progress=progress, count=count,
            slices=slices, euler=euler)
    arguments.text(workspace, "workspace")
    r = _robot(robot)
    q = _query(r, query, degrees, direction=direction, torque=torque, fix=fix, bound=bound,
               free=free, tension=tension, external_wrench=external_wrench)
    g = _grid(r, grid, pose, count=count, slices=slices, degrees=degrees, poses=poses,
              euler=euler)
    run = {"lose": lose, "out": out, "resume": resume, "workers": workers,
           "scheduler": scheduler, "chunk": chunk}
    given = [k for k, v in run.items() if v not in (None, 0, False, [], ())]
    if workspace == "grid" or given:
        if workspace != "grid":
            raise CablewecError(f"with {given[0]}, the map is over the whole grid "
                                f"(workspace='grid')", field="workspace")
        return _run_map(r, g, q, solver=solver, progress=progress, keep=keep, **run)
    ws = pick_workspace(r, g, workspace, tension=(q.t_min, q.t_max),
                        extra_wrench=q.extra_wrench, solver=solver, progress=progress)
    return workspace_map(r, q, ws, solver=solver, progress=progress)


def _run_map(robot, grid, query, *, solver: str, progress, lose: int, out, resume: bool,
             workers, scheduler, chunk, keep: bool):
    """The map of ``cablewec map``: chunked (checkpointed with ``resume``), in a runner, its
    outputs written all or none; a :class:`~cablewec.analyses.wec_map.WecMap`."""
    from cablewec._base.resources import MAP_CHUNK, check_memory
    from cablewec.analyses.pose_list import PoseList
    from cablewec.analyses.wec_map import STATUS_NAMES, WRITTEN_BYTES_PER_POSE, wec_map
    from cablewec.evaluation.distribute import runner
    from cablewec.evaluation.result import SOLVERS
    from cablewec.evaluation.runs import Checkpoint, file_digest, fingerprint
    from cablewec.io.output import check_outputs
    from cablewec.outputs import write_outputs

    arguments.boolean(resume, "resume")
    arguments.boolean(keep, "keep")
    if chunk is not None:
        chunk = arguments.integer(chunk, "chunk")
        if chunk < 1:
            raise CablewecError(f"chunk must be at least 1, got {chunk}", field="chunk")
    paths = [] if out is None else [out] if isinstance(out, str | os.PathLike) else list(out)
    poses_file = (grid.source if isinstance(grid, PoseList) and os.path.isfile(grid.source)
                  else None)
    inputs = [p for p in (robot.source, poses_file) if p is not None and os.path.isfile(p)]
    outs = check_outputs(paths, inputs=inputs)
    if outs:
        check_memory(grid.size * WRITTEN_BYTES_PER_POSE, f"writing a map of {grid.size} poses",
                     field="grid", hint="use a coarser grid or split it (without out a map "
                     "of any size streams: only its summary is kept)")
    if resume and not outs:
        raise CablewecError("resume needs an output file (the checkpoint lives next to it)",
                            field="resume")
    with runner(scheduler=scheduler, workers=workers) as work:
        checkpoint = None
        if resume:
            key = {"analysis": "map", "query": query.to_dict(), "grid": grid.to_dict(),
                   "grid_base": grid.base.tolist(), "solver": solver}
            if robot.source is not None and os.path.isfile(robot.source):
                key["robot_file_sha256"] = file_digest(robot.source)
            else:
                key["robot_sha256"] = fingerprint(robot.to_dict())
            if lose:
                key["lose"] = lose
            if isinstance(grid, PoseList):
                key["poses_file_sha256"] = (file_digest(poses_file) if poses_file else
                                            fingerprint({"poses": grid.poses_deg.tolist()}))
            else:
                key["grid_axes"] = {n: a.tolist() for n, a in zip(grid.names, grid.axes,
                                                                   strict=True)}
            checkpoint = Checkpoint.open(outs[0], inputs=key, total=grid.size, chunk_size=chunk,
                                         default_chunk=MAP_CHUNK)
        try:
            m = wec_map(robot, grid, query, solver=solver, progress=progress,
                        chunk_size=MAP_CHUNK if chunk is None else chunk,
                        checkpoint=checkpoint, keep=keep or bool(outs), lose=lose,
                        runner=work)
            write_outputs([], outs, None, lambda: m.columns(categorical=True), meta=m.meta(),
                          categories={"status": STATUS_NAMES, "solver": SOLVERS},
                          dataset=lambda: m.to_xarray(labels=False))
            if checkpoint is not None:
                checkpoint.remove()
        finally:
            if checkpoint is not None:
                checkpoint.release()
    return m


@_doc
def sweep(robot, pose, query=None, *, step: float | None = None, directions: int | None = None,
          torque: bool = False, fix=None, bound=None, free=None, tension=None,
          external_wrench=None, solver: str = "auto", exact: bool = True, degrees: bool = True,
          progress: Callable[[int, int], None] | None = None, lose: int = 0):
    """The WEC of one query along every direction at one pose (``cablewec sweep``, paper
    Fig. 4a), with the exact minimum over all directions for the paper's default query.

    Parameters
    ----------
    robot : Robot or path
    pose : str or array_like, shape (pose_dim,)
        As :func:`wec`.
{query}
        (Its direction is not used: every direction is swept.)
    step : float, optional
        Planar: the angle step (default 1 degree), dividing 360 degrees.
    directions : int, optional
        Spatial: the number of directions spread over the sphere (default 1000).
    solver : {"auto", "engine", "highs"}
        As in :func:`wec`.
    exact : bool
        Also compute the exact minimum over all directions (paper-default query only).
{degrees}
    progress : callable(done, total), optional
    lose : int
        Cable failure: the worst case over every set of ``lose`` (1 or 2) cables lost.

    Returns
    -------
    WecSweep
        ``values`` and ``status`` ``(D,)``, ``directions`` (planar: degrees ``(D,)``; spatial:
        unit vectors ``(D, 3)``), ``exact_min``; ``to_xarray()``, ``to_pandas()``, ``plot()``.
    """
    from cablewec.analyses.sweep import wec_sweep

    _common(solver=solver, degrees=degrees, lose=lose, progress=progress)
    step = arguments.real(step, "step", optional=True)
    arguments.integer(directions, "directions", minimum=1, optional=True)
    arguments.boolean(exact, "exact")
    r = _robot(robot)
    p = _pose(r, pose, degrees)
    q = _query(r, query, degrees, torque=torque, fix=fix, bound=bound, free=free,
               tension=tension, external_wrench=external_wrench)
    if step is not None and not degrees:
        check_radians(step, "step")
        step = math.degrees(float(step))
    return wec_sweep(r, p, q, step_deg=step, count=directions, solver=solver, exact=exact,
                     progress=progress, lose=lose)


@_doc
def workspace(robot, grid=None, *, kind: str = "sew", pose=None, poses=None,
              euler: str | None = None, count: int = 101, slices: int = 3, tension=None,
              external_wrench=None, solver: str = "auto", degrees: bool = True,
              progress: Callable[[int, int], None] | None = None):
    """The Static Equilibrium (SEW) or Statically Feasible Workspace (SFW) over a grid at a
    fixed orientation (``cablewec workspace``; definitions in ``docs/analyses.md``).

    Parameters
    ----------
    robot : Robot or path
{grid}
    kind : {"sew", "sfw"}
        Wrench closure (``S tau = 0`` with every ``tau > 0``), or static equilibrium against
        the external wrench with tensions within bounds.
    count, slices : int
        Points per axis (and spatial slices) of the default grid.
    tension : (t_min, t_max) or "LO:HI"
        SFW: tension bounds (N) overriding the robot's.
    external_wrench : array_like (n,) or "a,b,c"
        SFW: extra external wrench, world axes.
    solver : {"auto", "engine", "highs"}
        As in :func:`wec`.
{degrees}
    progress : callable(done, total), optional

    Returns
    -------
    Workspace
        ``mask`` of shape ``grid.shape``, ``size`` and ``unit``, ``outline()``;
        ``to_xarray()``, ``to_pandas()``, ``plot()``.
    """
    from cablewec.analyses.workspace import workspace as workspace_of

    _common(solver=solver, degrees=degrees, progress=progress, count=count, slices=slices,
            euler=euler)
    arguments.text(kind, "kind")
    r = _robot(robot)
    opts = QueryOptions(tension=tension, external_wrench=external_wrench)
    from cablewec.model.query import tension_bounds

    tension_bounds(r, opts.tension_bounds())
    g = _grid(r, grid, pose, count=count, slices=slices, degrees=degrees, poses=poses,
              euler=euler)
    return workspace_of(r, g, kind=kind, tension=opts.tension_bounds(),
                        extra_wrench=opts.extra_wrench(), solver=solver, progress=progress)


def _robots(robots) -> list:
    if isinstance(robots, str | os.PathLike):
        paths = sorted(glob.glob(str(robots)))
        if not paths:
            raise CablewecError(f"no robot file matches {str(robots)!r}", field="robots")
        robots = paths
    try:
        items = list(robots)
    except TypeError:
        raise CablewecError("robots is a list of Robots or robot file paths, or a glob pattern "
                            "such as 'examples/suspended_*.toml'", field="robots") from None
    return [_robot(r) for r in items]


@_doc
def compare(robots, grid=None, *, pose=None, poses=None, euler: str | None = None,
            workspace: str = "sew", count: int = 81,
            direction=None, torque: bool = False, fix=None, bound=None, free=None,
            tension=None, external_wrench=None, solver: str = "auto", degrees: bool = True,
            progress: Callable[[int, int], None] | None = None):
    """Several robots, one query, one grid: each robot's workspace and the WEC over it, on one
    colour scale (``cablewec compare``, paper Fig. 3 and 6).

    Parameters
    ----------
    robots : list of Robot or paths, or a glob pattern
        Of one model (and plane), e.g. ``"examples/suspended_*.toml"`` (sorted).
{grid}
        Default: the union of the robots' anchor boxes.
{query}
        (Keywords only: the query is built for each robot.)
    workspace : {"sew", "sfw", "grid"}
        Where each map is evaluated.
    count : int
        Points per axis of the default grid.
    solver : {"auto", "engine", "highs"}
        As in :func:`wec`.
{degrees}
    progress : callable(done, total), optional

    Returns
    -------
    Comparison
        ``maps`` (a :class:`WorkspaceMap` per robot), ``rows()`` (the comparison table);
        ``to_xarray()`` (dimensions ``robot`` and the grid axes), ``to_pandas(table=...)``,
        ``plot()``.
    """
    from cablewec.analyses.compare import compare as compare_robots

    _common(solver=solver, degrees=degrees, progress=progress, count=count, euler=euler)
    arguments.text(workspace, "workspace")
    rs = _robots(robots)
    if not rs:
        raise CablewecError("compare needs at least one robot", field="robots")
    spec = _options(rs[0], direction, degrees=degrees, torque=torque, fix=fix, bound=bound,
                    free=free, tension=tension, external_wrench=external_wrench).spec()
    specs = _grid_specs(rs[0], grid, degrees)
    base = _base(rs[0], grid, pose, degrees)
    if poses is not None:
        poses = _pose_source(rs[0], poses, degrees)
    return compare_robots(rs, query=spec, grid=specs, count=count, base_pose=base,
                          workspace_kind=workspace, solver=solver, progress=progress,
                          poses=poses, euler=euler)


def check(robot, task, *, lose: int = 0, solver: str = "auto",
          progress: Callable[[int, int], None] | None = None):
    """A robot checked against a task file (``cablewec check``, issue 13): each requirement's
    minimum over the region and where it is attained, the fraction of the region meeting it,
    the capable workspace, the verdict.

    Parameters
    ----------
    robot : Robot or path
    task : Task or path
        A :class:`~cablewec.model.task.Task` or the path of its TOML file (``docs/tasks.md``).
    lose : int
        Cable failure: 1 or 2, every value is the worst case over every set of that many cables
        lost (:mod:`cablewec.model.cable_loss`); 0 (default) the intact robot.
    solver : {"auto", "engine", "highs"}
        For requirements with listed directions (``all`` / ``plane`` are exact facet methods).
    progress : callable(done, total), optional

    Returns
    -------
    CheckResult
        ``verdict``, ``capable`` ``(N,)``, ``capable_fraction``, ``margins`` ``(R, N)``,
        ``worst_margin`` ``(N,)``, ``requirements`` (per requirement ``values``, ``status``,
        ``lost`` ...); ``to_dict()``, ``columns()``, ``plot()``.

    Examples
    --------
    >>> import cablewec as cw
    >>> res = cw.check("examples/spatial_8.toml", "examples/tasks/spatial_pick_place.toml")
    >>> res.verdict, round(res.capable_fraction, 3)
    ('fail', 0.692)
    """
    from cablewec.analyses.check import check as check_task

    _common(solver=solver, lose=lose, progress=progress)
    return check_task(_robot(robot), _task(task), lose=lose, solver=solver, progress=progress)


def _task(task):
    """A :class:`~cablewec.model.task.Task`, or one read from the path of its file."""
    from cablewec.io.task_file import load_task
    from cablewec.model.task import Task

    return _loaded(task, Task, load_task, "task", "task file")


def optimise(robot, task, *, vary: Sequence[str] | None = None, objective: str | None = None,
             lose: int | None = None, method: str | None = None, budget: int | None = None,
             seed: int | None = None, solver: str = "auto", runner=None,
             progress: Callable[[int, int], None] | None = None):
    """Search the layout of ``robot`` for ``task`` (``cablewec optimise``, issue 13): what the
    task file's ``[design]`` table names (anchors and attachments in their boxes, the
    cable-to-anchor topology, t_max), maximising the worst margin or the capable fraction
    (:mod:`cablewec.analyses.optimise`).

    Parameters
    ----------
    robot : Robot or path
        The start layout.
    task : Task or path
        With a ``[design]`` table, or ``vary`` given.
    vary, objective, lose, method, budget, seed
        Override the task file's ``[design]`` entries (:mod:`cablewec.model.design`); ``vary`` is
        one
        name (``"topology"``) or a list of them.
    solver : {"auto", "engine", "highs"}
    runner : cablewec.evaluation.distribute.Runner, optional
        Where the batches of candidates run (default: this process).
    progress : callable(done, total), optional

    Returns
    -------
    OptimiseResult
        ``best`` (a Robot), ``best_check`` / ``start_check`` (CheckResult), ``history``,
        ``to_dict()``, ``columns()``.

    Examples
    --------
    >>> import cablewec as cw
    >>> res = cw.optimise("examples/planar_straight.toml",
    ...                   "examples/tasks/planar_topology.toml")
    >>> res.status.value, [i + 1 for i in res.best_candidate.order]
    ('improved', [2, 1, 4, 3])
    """
    from cablewec.analyses.optimise import optimise as run
    from cablewec.model.design import task_design

    arguments.text(solver, "solver")
    arguments.callback(progress)
    vary = arguments.names(vary, "vary")
    arguments.text(objective, "objective", optional=True)
    arguments.integer(lose, "lose", minimum=0, optional=True)
    arguments.text(method, "method", optional=True)
    arguments.integer(budget, "budget", minimum=1, optional=True)
    arguments.integer(seed, "seed", minimum=0, optional=True)
    if runner is not None:
        from cablewec.evaluation.distribute import Runner

        if not isinstance(runner, Runner):
            raise CablewecError(f"runner must be a cablewec.evaluation.distribute.Runner or None, "
                                f"got {arguments.describe(runner)}", field="runner")
    r, t = _robot(robot), _task(task)
    space = task_design(t).with_overrides(vary=vary, objective=objective, lose=lose,
                                          method=method, budget=budget, seed=seed).resolve(r)
    return run(r, t, space, runner=runner, progress=progress, solver=solver)
