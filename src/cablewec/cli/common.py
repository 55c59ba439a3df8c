"""Option types, parsing and the query options shared by the commands."""

from __future__ import annotations

import dataclasses
import functools
import inspect
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:  # the library loads when a command runs, not for --help
    from ..query import Query
    from ..robot import Robot

from ..errors import CablewecError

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
SolverOpt = Annotated[str, typer.Option("--solver", help="auto (the exact engine) or highs (the "
                                        "reference LP, one HiGHS solve per case).",
                                        metavar="auto|highs")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object.")]

# options of the figure commands (plot, workspace, compare)
OutsOpt = Annotated[list[Path] | None, typer.Option(
    "--out", "-o", help="Write a figure (.png, .svg, .pdf) and/or the data behind it (.csv, "
    ".npz, .nc, .mat), by suffix, atomically; repeat for several files.", show_default=False,
    metavar="FILE")]
GridSpecOpt = Annotated[list[str] | None, typer.Option(
    "--grid", "-g", help="A gridded pose coordinate AXIS=START:STOP:COUNT; repeat per axis "
    "(default: the anchors' box, --count points per axis; spatial: x, y and --slices "
    "horizontal slices).", show_default=False, metavar="AXIS=START:STOP:COUNT")]
CountOpt = Annotated[int, typer.Option("--count", min=2, help="Points per axis of the default "
                                       "grid.", metavar="N")]
SlicesOpt = Annotated[int, typer.Option("--slices", min=1, help="Spatial default grid: number "
                                        "of horizontal slices.", metavar="K")]
BasePoseOpt = Annotated[str | None, typer.Option(
    "--pose", help="Base pose of the grid (the fixed orientation, and the coordinates not "
    "gridded): planar p,q[,angle]; spatial x,y,z[,rx,ry,rz] (m, degrees).", allow_dash=True,
    metavar="POSE")]
WorkspaceOpt = Annotated[str, typer.Option(
    "--workspace", "-w", help="Where the map is evaluated: sew (wrench closure), sfw (static "
    "equilibrium within the tension bounds) or grid (everywhere).", metavar="sew|sfw|grid")]


def pose_from(robot: Robot, pose: str, euler: str | None = None, quat: str | None = None):
    """``--pose`` (with ``--euler`` / ``--quat``) as a pose ``(pose_dim,)`` in radians."""
    from ..pose import parse_pose

    return parse_pose(robot, pose, euler=euler, quat=quat)[0]


def robot_from(path: Path) -> Robot:
    from ..io.robot_file import load_robot

    return load_robot(path)


def grid_for(robot, grid: list[str] | None, count: int, slices: int, pose: str | None):
    """The grid of a command: the ``--grid`` specs, or the default over the anchors' box."""
    from ..analyses.grid import parse_grid
    from ..analyses.workspace import default_grid

    if grid:
        return parse_grid(robot, grid, pose)
    return default_grid(robot, count=count, slices=slices, base_pose=pose)


def _float(text: str, label: str, allow_inf: bool = False) -> float:
    from ..numbers import read_float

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
    lo = -math.inf if a.strip() == "" else _float(a, label, allow_inf=True)
    hi = math.inf if b.strip() == "" else _float(b, label, allow_inf=True)
    if lo > hi:
        raise CablewecError(f"lower bound {lo} > upper bound {hi}", field=label)
    return lo, hi


def parse_assignments(items: list[str] | None, label: str) -> list[tuple[str, str]]:
    out = []
    for it in items or []:
        name, eq, val = it.partition("=")
        if not eq or not name.strip():
            raise CablewecError(f"expected NAME=VALUE, got {it!r}", field=label)
        out.append((name.strip(), val.strip()))
    return out


def parse_vector(text: str, label: str) -> list[float]:
    return [_float(v, label) for v in text.split(",")]


@dataclasses.dataclass(frozen=True)
class QueryOptions:
    """The query options of a command as typed (see :func:`query_options`); an option the command
    does not take keeps its default here."""

    direction: str | None = None
    torque: bool = False
    fix: list[str] | None = None
    bound: list[str] | None = None
    free: list[str] | None = None
    tension: str | None = None
    external_wrench: str | None = None

    def spec(self) -> dict:
        """The keyword arguments of :func:`cablewec.query.make_query` (``tension`` and
        ``extra_wrench`` only when given), validated as far as they go without a robot."""
        fixes = parse_assignments(self.fix, "--fix")
        bounds = parse_assignments(self.bound, "--bound")
        # make_query refuses a component given to two options; one given twice to the same
        # option would be lost in its mapping, so that is refused here
        for pairs, how in ((fixes, "--fix"), (bounds, "--bound")):
            names = [k for k, _ in pairs]
            for i, k in enumerate(names):
                if k in names[:i]:
                    raise CablewecError(f"component '{k}' is given twice ({how} and {how})",
                                        field=how)
        spec: dict = {"objective": "torque" if self.torque else "force",
                      "direction": self.direction,
                      "fix": {k: _float(v, "--fix") for k, v in fixes},
                      "bound": {k: parse_range(v, "--bound") for k, v in bounds},
                      "free": [f.strip() for f in self.free or []]}
        tension = self.tension_bounds()
        if tension is not None:
            spec["tension"] = tension
        extra = self.extra_wrench()
        if extra is not None:
            spec["extra_wrench"] = extra
        return spec

    def query(self, robot: Robot) -> Query:
        """The query for ``robot``."""
        from ..query import make_query

        return make_query(robot, **self.spec())

    def tension_bounds(self) -> tuple[float, float] | None:
        """``--tension LO:HI``, both finite, or None."""
        if self.tension is None:
            return None
        lo, hi = parse_range(self.tension, "--tension")
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise CablewecError("tension bounds must be finite", field="--tension")
        return lo, hi

    def extra_wrench(self) -> list[float] | None:
        """``--external-wrench`` as numbers, or None."""
        if not self.external_wrench:
            return None
        return parse_vector(self.external_wrench, "--external-wrench")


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


def print_json(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, allow_nan=False) + "\n")
