"""``cablewec check``: a robot against a task file -- each requirement over the region, the
capable workspace, the verdict (issue 13)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from cablewec.cli.app import app
from cablewec.cli.common import (
    JsonOpt,
    LoseOpt,
    OutsOpt,
    RobotArg,
    SchedulerOpt,
    SolverOpt,
    WorkersOpt,
    fmt,
    robot_from,
    sets_text,
)
from cablewec.cli.outputs import emit, figure_from, split_outs, write_outputs
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

TaskArg = Annotated[Path, typer.Argument(
    help="Task file (TOML): region, orientations, requirements; see docs/tasks.md.",
    show_default=False, metavar="TASK_FILE")]


def _pose_text(pose: list[float]) -> str:
    return "(" + ", ".join(f"{v:.4g}" for v in pose) + ")"


def summary_text(d: dict) -> str:
    """Human-readable summary of :meth:`CheckResult.to_dict`."""
    lose = d["lose"]
    head = (f"task {d['task']!r} on {d['robot']!r}: {d['points']} points x "
            f"{d['orientations']} orientation{'s' if d['orientations'] > 1 else ''}")
    if lose:
        head += f", worst case over every set of {lose} lost cable{'s' if lose > 1 else ''}"
    lines = [head]
    for r in d["requirements"]:
        where = _pose_text(r["argmin_pose"])
        worst = (f"{fmt(r['min_value'], 8)} {r['unit']}" if r["min_value"] is not None
                 else f"none ({r['status']})")
        lost = f", cables {' '.join(map(str, r['lost']))} lost" if r.get("lost") else ""
        dirs = r["directions"]
        dirs = dirs if isinstance(dirs, str) else ", ".join(map(str, dirs))
        lines.append(f"  {r['name']}: need {fmt(r['min'])} {r['unit']} ({dirs}); "
                     f"worst {worst} at {where}{lost}; met at "
                     f"{100 * r['fraction_met']:.1f} % of the points")
        if r.get("worst_sets"):
            lines.append(f"    worst lost set (points): {sets_text(r['worst_sets'])}")
    cm = d["capable_measure"]
    size = (f", {cm['what']} {fmt(cm['value'], 4)} of {fmt(cm['of'], 4)} {cm['unit']}"
            if cm else "")
    lines.append(f"capable workspace: {100 * d['capable_fraction']:.1f} % of the points"
                 f"{size}")
    lines.append(f"verdict: {d['verdict'].upper()} (required: "
                 f"{100 * d['required_fraction']:.4g} % capable)")
    return "\n".join(lines) + "\n"


@app.command("check", short_help="A robot against a task file: capable workspace, verdict.")
def check_command(
    robot_file: RobotArg,
    task_file: TaskArg,
    lose: LoseOpt = 0,
    solver: SolverOpt = "auto",
    out: OutsOpt = None,
    json_out: JsonOpt = False,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    progress: ProgressOpt = None,
) -> None:
    """Check a robot against a task: for each requirement its minimum over the region and where
    it is attained, the fraction of the region that meets it; the capable workspace (every
    requirement met) and its area or volume; the verdict. Exit status 0 whatever the verdict.

    --out takes a figure (.png, .svg, .pdf: the capable workspace over the map of the worst
    margin) and/or data (.csv, .npz, .mat: one row per point). --lose K: every value is the
    worst case over every set of K cables lost, with the set.

    Examples:

    \b
      cablewec check examples/spatial_8.toml \\
          examples/tasks/spatial_pick_place.toml
      cablewec check examples/suspended_4.toml \\
          examples/tasks/suspended_push.toml \\
          --lose 1 -o capable.png -o capable.csv --json
    """
    from cablewec.analyses.check import check
    from cablewec.evaluation.distribute import runner
    from cablewec.io.task_file import load_task

    robot = robot_from(robot_file)
    task = load_task(task_file)
    inputs = [robot_file, task_file] + ([task.region.poses] if task.region.poses else [])
    figs, tables = split_outs(out, inputs=inputs)
    for t in tables:
        if t.suffix.lower() in (".nc", ".zarr"):
            from cablewec._base.errors import CablewecError

            raise CablewecError(f"{t}: a check writes .csv, .npz or .mat data (one row per "
                                f"point), not a gridded data set", field="--out")
    with interruptible():
        with runner(scheduler=scheduler, workers=workers) as work, \
                progress_bar("check", progress) as cb:
            res = check(robot, task, lose=lose, solver=solver, progress=cb, runner=work)
        written = write_outputs(figs, tables, figure_from(lambda fig: _draw(fig, res)),
                                res.columns, meta=res.meta())
    emit(res.to_dict(), written, json_out, summary_text(res.to_dict()))


def _draw(fig, res) -> None:
    from cablewec.plots.check import draw_check

    draw_check(fig, res)
