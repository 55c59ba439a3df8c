"""Option types, parsing and the query options shared by the commands."""

from __future__ import annotations

import dataclasses
import functools
import inspect
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:  # the library loads when a command runs, not for --help
    from cablewec.model.robot import Robot

from cablewec._base.numbers import read_float, read_int
from cablewec.model.query_spec import QueryOptions
from cablewec.solvers.choice import SMALL_JOB_LPS


def whole_number(flag: str, *, minimum: int | None = None):
    """The ``parser`` of an integer option: its text read strictly (:func:`read_int`: ASCII
    digits only; typer's own reading takes ``1_0`` and ``1.0``), at least ``minimum``."""
    def parse(value):
        if isinstance(value, str):
            try:
                value = read_int(value)
            except ValueError:
                raise typer.BadParameter(f"expected a whole number, got {value!r}",
                                         param_hint=f"'{flag}'") from None
        if minimum is not None and value < minimum:
            raise typer.BadParameter(f"must be at least {minimum}, got {value}",
                                     param_hint=f"'{flag}'")
        return value
    return parse


def decimal_number(flag: str):
    """The ``parser`` of a number option: its text read strictly (:func:`read_float`: plain
    decimal notation, ASCII only), finite."""
    def parse(value):
        if isinstance(value, str):
            try:
                value = read_float(value)
            except ValueError:
                raise typer.BadParameter(f"expected a number, got {value!r}",
                                         param_hint=f"'{flag}'") from None
            if value != value or value in (float("inf"), float("-inf")):
                raise typer.BadParameter(f"expected a finite number, got {value}",
                                         param_hint=f"'{flag}'")
        return value
    return parse


RobotArg = Annotated[Path, typer.Argument(
    help="Robot file (TOML), e.g. examples/planar_crossed.toml", show_default=False,
    metavar="ROBOT_FILE")]
PoseOpt = Annotated[str, typer.Option("--pose", help="Pose: planar p,q[,angle]; spatial "
                                      "x,y,z[,rx,ry,rz] (m, degrees; the platform frame's "
                                      "origin); or a name from the robot file's [poses].",
                                      allow_dash=True, metavar="POSE")]
EulerOpt = Annotated[str | None, typer.Option(
    "--euler", help="Spatial: the Euler convention of the pose's angles: three axes, upper case "
    "intrinsic (XYZ = Rx Ry Rz, CASPR's SPATIAL_EULER_XYZ), lower case extrinsic; default xyz "
    "(Rz Ry Rx). Results report angles in the default convention.", metavar="SEQ",
    show_default=False)]
QuatOpt = Annotated[str | None, typer.Option(
    "--quat", help="Spatial: the orientation as a quaternion w,x,y,z (normalised); --pose then "
    "gives x,y,z only.", allow_dash=True, metavar="W,X,Y,Z", show_default=False)]
DirectionOpt = Annotated[str | None, typer.Option(
    "--direction", "-d", help="Direction of interest: +x, -y, ...; components like 1,0,0; planar "
    "angle in degrees; spatial rotation as 9 numbers or rz:-90. Default +x.", allow_dash=True,
    metavar="D")]
TorqueOpt = Annotated[bool, typer.Option("--torque", help="Maximise the torque about d "
                                         "(planar: about the plane's normal) instead of the "
                                         "force along d.")]
FixOpt = Annotated[list[str] | None, typer.Option(
    "--fix", help="Fix a component: NAME=VALUE (default: every non-objective component at 0).",
    metavar="NAME=VALUE")]
BoundOpt = Annotated[list[str] | None, typer.Option(
    "--bound", help="Bound a component: NAME=LO:HI (either side may be empty).",
    metavar="NAME=LO:HI")]
FreeOpt = Annotated[list[str] | None, typer.Option("--free", help="Leave a component free: NAME.",
                                                   metavar="NAME")]
TensionOpt = Annotated[str | None, typer.Option("--tension", help="Tension bounds LO:HI (N) for "
                                                "every cable, overriding the file's.",
                                                metavar="LO:HI")]
ExtWrenchOpt = Annotated[str | None, typer.Option(
    "--external-wrench", help="Extra external wrench, comma-separated world components "
    "(planar f_p,f_q,t; spatial fx,fy,fz,tx,ty,tz).", allow_dash=True, metavar="W")]
SolverOpt = Annotated[str, typer.Option(
    "--solver", metavar="auto|engine|highs",
    help=f"auto (the exact engine; a job of at most {SMALL_JOB_LPS} LPs goes to HiGHS whole, "
    "sooner than the engine starts), engine (the engine at every size) or highs (the reference "
    "LP, one HiGHS solve per case).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object.")]
LoseOpt = Annotated[int, typer.Option(
    "--lose", parser=whole_number("--lose"),
    help="Cable failure: the worst case over every set of K cables lost (K = 1 or "
    "2; their columns removed from W), and which set it is (1-based cable numbers); ties go "
    "to the lowest set. 0: the intact robot.", metavar="K")]
WorkersOpt = Annotated[int | None, typer.Option(
    "--workers", min=1, parser=whole_number("--workers", minimum=1),
    help="Compute the chunks in a pool of N local processes (one kernel "
    "thread each). Default: in this process, whose kernels already use every core. See "
    "docs/distributed.md.", show_default=False, metavar="N")]
SchedulerOpt = Annotated[str | None, typer.Option(
    "--scheduler", help="Compute the chunks on the workers of a running Dask scheduler "
    "(tcp://HOST:PORT; needs cablewec[distributed]), or 'local' for a Dask cluster of "
    "--workers processes here. Same results, byte for byte.", show_default=False,
    metavar="ADDRESS")]

# options of the figure commands (plot, workspace, compare)
OutsOpt = Annotated[list[Path] | None, typer.Option(
    "--out", "-o", help="Write a figure (.png, .svg, .pdf) and/or the data behind it (.csv, "
    ".npz, .nc, .mat), by suffix, atomically; repeat for several files.", show_default=False,
    metavar="FILE")]
GridSpecOpt = Annotated[list[str] | None, typer.Option(
    "--grid", "-g", help="A gridded pose coordinate AXIS=START:STOP:COUNT; repeat per axis "
    "(default: the anchors' box, --count points per axis; spatial: x, y and --slices "
    "horizontal slices).", show_default=False, metavar="AXIS=START:STOP:COUNT")]
CountOpt = Annotated[int, typer.Option("--count", min=2, parser=whole_number("--count", minimum=2),
                                       help="Points per axis of the default grid.",
                                       metavar="N")]
SlicesOpt = Annotated[int, typer.Option("--slices", min=1,
                                        parser=whole_number("--slices", minimum=1),
                                        help="Spatial default grid: number of horizontal "
                                        "slices.", metavar="K")]
PosesOpt = Annotated[Path | None, typer.Option(
    "--poses", help="Instead of --grid: a CSV file of poses (a trajectory, a point cloud), "
    "evaluated in file order. Header naming the columns: the position (x,y,z; planar the "
    "plane's two), optionally angle / rx,ry,rz (degrees, in the --euler convention) or "
    "qw,qx,qy,qz; coordinates not given come from --pose. Output adds a 'pose' index column.",
    show_default=False, metavar="FILE.csv")]
BasePoseOpt = Annotated[str | None, typer.Option(
    "--pose", help="Base pose of the grid (the fixed orientation, and the coordinates not "
    "gridded): planar p,q[,angle]; spatial x,y,z[,rx,ry,rz] (m, degrees).", allow_dash=True,
    metavar="POSE")]
WorkspaceOpt = Annotated[str, typer.Option(
    "--workspace", "-w", help="Where the map is evaluated: sew (wrench closure), sfw (static "
    "equilibrium within the tension bounds) or grid (everywhere).", metavar="sew|sfw|grid")]


def pose_from(robot: Robot, pose: str, euler: str | None = None, quat: str | None = None):
    """``--pose`` (with ``--euler`` / ``--quat``) as a pose ``(pose_dim,)`` in radians."""
    from cablewec.model.pose import parse_pose

    return parse_pose(robot, pose, euler=euler, quat=quat)[0]


def robot_from(path: Path) -> Robot:
    from cablewec.io.robot_file import load_robot

    return load_robot(path)


def grid_for(robot, grid: list[str] | None, count: int, slices: int, pose: str | None):
    """The grid of a command: the ``--grid`` specs, or the default over the anchors' box."""
    from cablewec.analyses.grid import parse_grid
    from cablewec.analyses.workspace import default_grid

    if grid:
        return parse_grid(robot, grid, pose)
    return default_grid(robot, count=count, slices=slices, base_pose=pose)


def poses_for(robot, grid: list[str] | None, poses: Path | None, count: int, slices: int,
              pose: str | None, euler: str | None):
    """The poses of a command that takes a grid or a poses file: ``--poses FILE.csv`` (a
    :class:`~cablewec.analyses.pose_list.PoseList`, angles in the ``--euler`` convention, the
    coordinates it does not give from ``--pose``), else :func:`grid_for`."""
    from cablewec.analyses.pose_list import check_pose_source, read_pose_list

    check_pose_source(grid_given=bool(grid), poses=poses, euler=euler)
    if poses is None:
        return grid_for(robot, grid, count, slices, pose)
    base = None if pose is None else pose_from(robot, pose)
    return read_pose_list(robot, poses, euler=euler, base=base)


def no_figures_of_pose_lists(figs: list[Path], poses: Path | None) -> None:
    """Refuse figure outputs of a command over a poses file (they draw grids), before work."""
    if poses is not None and figs:
        from cablewec._base.errors import CablewecError

        raise CablewecError(f"{figs[0]}: a figure is drawn over a grid; with --poses write the "
                            f"data (.csv, .npz, .mat, .nc, .zarr)", field="--out")


#: The placeholder default of a command's :class:`QueryOptions` parameter.
QUERY_DEFAULTS = QueryOptions()

_QUERY_OPTION_TYPES = {"direction": DirectionOpt, "torque": TorqueOpt, "fix": FixOpt,
                       "bound": BoundOpt, "free": FreeOpt, "tension": TensionOpt,
                       "external_wrench": ExtWrenchOpt}


def query_options(*names: str):
    """Give a command the query options ``names`` (default all), declared once here.

    The command has one parameter annotated :class:`QueryOptions`; in its place (so the options
    keep their place in ``--help``) the command line gets the options, in the order of
    :class:`QueryOptions`, and the command is called with them gathered into that parameter.
    """
    order = [f.name for f in dataclasses.fields(QueryOptions)]
    unknown = sorted(set(names) - set(order))
    if unknown:
        raise ValueError(f"unknown query options {unknown}")
    chosen = [n for n in order if n in names] if names else order
    defaults = {f.name: f.default for f in dataclasses.fields(QueryOptions)}

    def add(command):
        sig = inspect.signature(command, eval_str=True)
        (slot,) = [p.name for p in sig.parameters.values() if p.annotation is QueryOptions]
        params = []
        for p in sig.parameters.values():
            if p.name == slot:
                params += [inspect.Parameter(n, p.kind, default=defaults[n],
                                             annotation=_QUERY_OPTION_TYPES[n]) for n in chosen]
            else:
                params.append(p)

        @functools.wraps(command)
        def run(**kwargs):
            opts = QueryOptions(**{n: kwargs.pop(n) for n in chosen})
            return command(**kwargs, **{slot: opts})

        run.__signature__ = sig.replace(parameters=params)
        run.__annotations__ = {p.name: p.annotation for p in params}
        return run

    return add


def fmt(v: float | None, digits: int = 6, none: str = "none") -> str:
    """A number in a printed summary: ``digits`` significant digits, ``none`` for no value."""
    return none if v is None else f"{v:.{digits}g}"


def sets_text(worst_sets: list[dict], count: int = 4) -> str:
    """The most frequent worst lost sets (``cable_loss.set_counts``) as ``3 (323), 2 5 (6)``."""
    return ", ".join(f"{' '.join(map(str, w['lost']))} ({w['count']})"
                     for w in worst_sets[:count])


def print_json(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, allow_nan=False) + "\n")
