"""Option types and parsing shared by the commands."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated

import typer

from ..errors import CablewecError
from ..io.robot_file import load_robot
from ..numbers import read_float
from ..query import Query, make_query
from ..robot import Robot

RobotArg = Annotated[Path, typer.Argument(
    help="Robot file (TOML), e.g. examples/planar_crossed.toml", show_default=False,
    metavar="ROBOT_FILE")]
PoseOpt = Annotated[str, typer.Option("--pose", help="Pose: planar p,q[,angle]; spatial "
                                      "x,y,z[,rx,ry,rz] (m, degrees).", allow_dash=True,
                                      metavar="POSE")]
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


def robot_from(path: Path) -> Robot:
    return load_robot(path)


def _float(text: str, label: str, allow_inf: bool = False) -> float:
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


def query_from(robot: Robot, *, direction, torque, fix, bound, free, tension,
               external_wrench) -> Query:
    fixes = parse_assignments(fix, "--fix")
    bounds = parse_assignments(bound, "--bound")
    seen: dict[str, str] = {}
    for k, how in [(k, "--fix") for k, _ in fixes] + [(k, "--bound") for k, _ in bounds]:
        if k in seen:
            raise CablewecError(f"component '{k}' is given twice ({seen[k]} and {how})",
                                field=how)
        seen[k] = how
    fixd = {k: _float(v, "--fix") for k, v in fixes}
    boundd = {k: parse_range(v, "--bound") for k, v in bounds}
    t = None
    if tension is not None:
        lo, hi = parse_range(tension, "--tension")
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise CablewecError("tension bounds must be finite", field="--tension")
        t = (lo, hi)
    ext = parse_vector(external_wrench, "--external-wrench") if external_wrench else None
    return make_query(robot, objective="torque" if torque else "force", direction=direction,
                      fix=fixd, bound=boundd, free=[f.strip() for f in free or []], tension=t,
                      extra_wrench=ext)


def print_json(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, allow_nan=False) + "\n")
