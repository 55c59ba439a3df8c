"""``cablewec sweep``: the WEC along every direction at one pose (paper Fig. 4)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from cablewec.cli.app import app
from cablewec.cli.common import (
    QUERY_DEFAULTS,
    EulerOpt,
    JsonOpt,
    LoseOpt,
    PoseOpt,
    QuatOpt,
    QueryOptions,
    RobotArg,
    SolverOpt,
    decimal_number,
    fmt,
    pose_from,
    query_options,
    robot_from,
    whole_number,
)
from cablewec.cli.outputs import once, report
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

StepOpt = Annotated[float | None, typer.Option(
    "--step", parser=decimal_number("--step"), help="Planar: angle step in degrees, dividing "
    "360 (default 1).", show_default=False, metavar="DEG")]
CountOpt = Annotated[int | None, typer.Option(
    "--directions", "-n", parser=whole_number("--directions"),
    help="Spatial: number of directions spread evenly over the sphere "
    "(default 1000).", show_default=False, metavar="N")]
OutOpt = Annotated[list[Path] | None, typer.Option(
    "--out", "-o", help="Write one row per direction to FILE (.csv, .npz, .mat, .nc or .zarr), "
    "atomically; repeat for several formats (all are written, or none is replaced).",
    show_default=False, metavar="FILE")]


def _where(e: dict | None) -> str:
    if e is None or e.get("direction") is None:
        return ""
    if e.get("lost") is not None:
        lost = dict(e)
        cables = lost.pop("lost")
        return (f"{_where(lost)}, cable{'s' if len(cables) > 1 else ''} "
                f"{' and '.join(map(str, cables))} lost")
    if "angle_deg" in e:
        return f" at {e['angle_deg']:g} deg"
    return " along (" + ", ".join(f"{x:.4g}" for x in e["direction"]) + ")"


def _value(entry: dict | None, unit: str) -> str:
    """A value with its unit, or "none" (no feasible direction) without one."""
    text = fmt(entry and entry["value"])
    return text if text == "none" else f"{text} {unit}"


def summary_text(d: dict, robot_name: str) -> str:
    """Human-readable summary of a sweep's :meth:`WecSweep.to_dict` (plus ``out``)."""
    u = d["unit"]
    lo, hi, ex = d["sampled_min"], d["sampled_max"], d["exact_min"]
    lines = [
        f"{robot_name}: WEC sweep over {d['directions']} directions at pose "
        f"({', '.join(f'{v:g}' for v in d['pose'])})",
        f"feasible {d['feasible']} of {d['count']}",
        f"sampled min {_value(lo, u)}{_where(lo)}, max {_value(hi, u)}{_where(hi)}",
    ]
    if ex is not None:
        lines.append(f"exact min over all directions {_value(ex, u)}{_where(ex)} "
                     f"({ex['status']})")
    else:
        lines.append(f"exact min: none ({d['exact_min_note']})")
    lines.append(f"{d['seconds']:.3g} s, {d['by_highs']} answered by HiGHS")
    lines += [f"written: {w}" for w in d.get("written") or ([d["out"]] if d.get("out") else [])]
    return "\n".join(lines) + "\n"


@app.command("sweep")
@query_options("torque", "fix", "bound", "free", "tension", "external_wrench")
def sweep_command(
    robot_file: RobotArg,
    pose: PoseOpt,
    euler: EulerOpt = None,
    quat: QuatOpt = None,
    step: StepOpt = None,
    count: CountOpt = None,
    query_opts: QueryOptions = QUERY_DEFAULTS,
    solver: SolverOpt = "auto",
    lose: LoseOpt = 0,
    out: OutOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """The WEC of one query along every direction at one pose (paper Fig. 4).

    Planar robots: every --step degrees from +p toward +q; --out columns direction_angle
    (deg), wec, status, solver. Spatial robots: --directions N directions spread evenly over
    the sphere; columns dx, dy, dz, wec, status, solver. The summary gives the sampled min and
    max and, for the paper's default query (every other component fixed at 0), the exact
    minimum over all directions. With --lose K every value is the worst case over every K
    cables lost (column lost, after wec: which ones, 1-based). Every format holds the same
    columns (.nc / .zarr: lost over (direction, lost_cable)).

    Examples:

    \b
      cablewec sweep examples/planar_crossed.toml --pose -0.2,0.2 --step 1 --out polar.csv
      cablewec sweep examples/spatial_8.toml --pose 0.2,0.4,0 --directions 2000 --json
      cablewec sweep examples/planar_crossed.toml --pose 0,0 --step 5 --lose 1
    """
    from cablewec._base.atomic import output_transaction
    from cablewec.analyses.sweep import STATUS_NAMES, wec_sweep
    from cablewec.io.output import check_outputs, write_table
    robot = robot_from(robot_file)
    p = pose_from(robot, pose, euler, quat)[None]
    q = query_opts.query(robot)
    outs = check_outputs(out or [], inputs=[robot_file])
    with interruptible():
        with progress_bar("sweep", progress) as cb:
            s = wec_sweep(robot, p[0], q, step_deg=step, count=count, solver=solver,
                          progress=cb, lose=lose)
        with output_transaction():
            ds = once(lambda: s.to_xarray(labels=False))
            for target in outs:
                write_table(target, s.columns(), meta=s.meta(),
                            categories={"status": STATUS_NAMES}, dataset=ds)
    report(s.to_dict(), outs, robot, json_out, summary_text)
