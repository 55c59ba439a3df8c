"""``cablewec optimise``: search the layout for a task (anchors, attachments, topology, t_max;
issue 13)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from cablewec.cli.app import app
from cablewec.cli.check_cmd import TaskArg
from cablewec.cli.common import (
    JsonOpt,
    RobotArg,
    SchedulerOpt,
    SolverOpt,
    fmt,
    robot_from,
    whole_number,
)
from cablewec.cli.outputs import emit
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

BestOpt = Annotated[Path, typer.Option(
    "--out", "-o", help="The best layout's robot file (.toml). Beside it, unless named: "
    "STEM.history.csv, STEM.convergence.png, STEM.compare.png.", show_default=False,
    metavar="BEST.toml")]
VaryOpt = Annotated[str | None, typer.Option(
    "--vary", help="What to change, comma-separated: anchors, attachments, topology, t_max "
    "(default: the task file's design.vary).", show_default=False, metavar="LIST")]
ObjectiveOpt = Annotated[str | None, typer.Option(
    "--objective", help="margin (the worst relative margin over the region) or capable (the "
    "capable fraction); default the task file's, else margin.", show_default=False)]
MethodOpt = Annotated[str | None, typer.Option(
    "--method", help="cma (CMA-ES) or de (differential evolution) for anchors / attachments.",
    show_default=False)]
BudgetOpt = Annotated[int | None, typer.Option(
    "--budget", min=1, parser=whole_number("--budget", minimum=1),
    help="Evaluations of the continuous (or non-exhaustive topology) search "
    "(default the task file's, else 400).", show_default=False, metavar="N")]
SeedOpt = Annotated[int | None, typer.Option(
    "--seed", min=0, parser=whole_number("--seed", minimum=0),
    help="Seed of the search (default the task file's, else 0).",
    show_default=False)]
LoseDesignOpt = Annotated[int | None, typer.Option(
    "--lose", parser=whole_number("--lose"),
    help="Optimise the worst case over every set of K cables lost (0, 1, 2).",
    show_default=False, metavar="K")]
HistoryOpt = Annotated[Path | None, typer.Option(
    "--history", help="History of the evaluations (.csv, .npz, .mat).", show_default=False,
    metavar="FILE")]
ConvergenceOpt = Annotated[Path | None, typer.Option(
    "--convergence", help="Convergence figure (.png, .svg, .pdf).", show_default=False,
    metavar="FILE")]
CompareOpt = Annotated[Path | None, typer.Option(
    "--compare", help="Start-vs-best figure (.png, .svg, .pdf).", show_default=False,
    metavar="FILE")]
WorkersOpt = Annotated[int | None, typer.Option(
    "--workers", min=1, parser=whole_number("--workers", minimum=1),
    help="Score the candidates in a pool of N local processes (1: in this "
    "process). Default: a pool of one process per core for a search of at least 2e6 "
    "candidate-points, else this process.", show_default=False, metavar="N")]
ResumeOpt = Annotated[bool, typer.Option(
    "--resume", help="Keep finished batches in BEST.toml.partial/ and resume from it if "
    "present (same robot, task, design and seed).")]


def summary_text(d: dict) -> str:
    """Human-readable summary of :meth:`OptimiseResult.to_dict`."""
    lose = d["lose"]
    lines = [f"task {d['task']!r}, start {d['robot']!r}: vary {', '.join(d['vary'])}; "
             f"objective {d['objective']}"
             + (f", any {lose} cable{'s' if lose > 1 else ''} lost" if lose else "")]
    t = d["topologies"]
    if t:
        how = "all" if t["exhaustive"] else "searched"
        lines.append(f"topologies: {t['count']} ({how}; {t['evaluated']} scored everywhere, "
                     f"{t['pruned']} skipped by their bound)")
    on = d["ran_on"]
    where = ("" if on["kind"] == "serial" else
             f" on {on['workers']} local processes" if on["kind"] == "processes" else
             f" on a Dask cluster ({on['workers']} workers)")
    lines.append(f"{d['evaluations']} evaluations in {d['seconds']:.3g} s{where}"
                 + (f", {d['resumed_batches']} batches resumed" if d["resumed_batches"] else ""))
    for name in ("start", "best"):
        L = d[name]
        worst = ("-inf (infeasible somewhere)" if L["worst_margin"] is None
                 else fmt(L["worst_margin"], 6))
        lines.append(f"{name}: worst margin {worst}, capable "
                     f"{100 * L['capable_fraction']:.1f} %, {L['verdict'].upper()}"
                     + (f", anchor order {' '.join(map(str, L['anchor_order']))}"
                        if name == "best" and t else ""))
    s = d["t_max_sizing"]
    if s:
        lines.append({"sized": f"t_max: {fmt(s['t_max'], 8)} N, the smallest that passes",
                      "lowest_passes": f"t_max: {fmt(s['t_max'], 8)} N, the range's low end "
                                       f"passes",
                      "range_too_small": "t_max: the task fails even at the range's top"}
                     [s["status"]])
    lines.append(f"status: {d['status']}")
    return "\n".join(lines) + "\n"


def _design(task, vary, objective, method, budget, seed, lose):
    from cablewec._base.errors import CablewecError
    from cablewec.model.design import METHODS, OBJECTIVES, VARIABLES, task_design

    names = None if vary is None else [v.strip() for v in vary.split(",") if v.strip()]
    for flag, given, allowed in (("--vary", names or (), VARIABLES),
                                 ("--objective", (objective,) if objective else (), OBJECTIVES),
                                 ("--method", (method,) if method else (), METHODS)):
        for v in given:
            if v not in allowed:
                raise CablewecError(f"unknown {flag[2:]} {v!r}: one of {', '.join(allowed)}",
                                    field=flag)
    return task_design(task).with_overrides(vary=names, objective=objective, method=method,
                                            budget=budget, seed=seed, lose=lose)


@app.command("optimise", short_help="Search the layout for a task: anchors, attachments, "
             "topology, t_max.")
def optimise_command(
    robot_file: RobotArg,
    task_file: TaskArg,
    out: BestOpt,
    vary: VaryOpt = None,
    objective: ObjectiveOpt = None,
    lose: LoseDesignOpt = None,
    method: MethodOpt = None,
    budget: BudgetOpt = None,
    seed: SeedOpt = None,
    history: HistoryOpt = None,
    convergence: ConvergenceOpt = None,
    compare: CompareOpt = None,
    resume: ResumeOpt = False,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    solver: SolverOpt = "auto",
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """Search the layout of a robot for a task file: what its [design] table (or --vary) names
    -- anchors and attachments within their boxes, the cable-to-anchor topology (every one when
    there are at most 100000), t_max (the smallest that passes) -- maximising the worst margin
    or the capable fraction, seeded and reproducible. Writes the best robot file, the history
    of the evaluations, a convergence figure and a start-vs-best figure, all or none. Exit 0
    whatever the outcome.

    Examples:

    \b
      cablewec optimise examples/planar_straight.toml \\
          examples/tasks/planar_topology.toml --out best_planar.toml
      cablewec optimise examples/suspended_3a.toml \\
          examples/tasks/suspended_anchors.toml --out best_s3.toml --json
    """
    from cablewec._base.atomic import output_transaction
    from cablewec._base.errors import CablewecError
    from cablewec.analyses.optimise import default_workers, expected_evaluations, optimise
    from cablewec.evaluation.distribute import runner
    from cablewec.evaluation.runs import Checkpoint, file_digest, is_checkpoint, sidecar_path
    from cablewec.io.output import SUFFIXES, check_outputs
    from cablewec.io.robot_toml import write_robot
    from cablewec.io.task_file import load_task
    from cablewec.plots import FIGURE_SUFFIXES

    robot = robot_from(robot_file)
    task = load_task(task_file)
    space = _design(task, vary, objective, method, budget, seed, lose).resolve(robot)
    stem = out.with_suffix("")
    history = history or Path(f"{stem}.history.csv")
    convergence = convergence or Path(f"{stem}.convergence.png")
    compare = compare or Path(f"{stem}.compare.png")
    inputs = [robot_file, task_file] + ([task.region.poses] if task.region.poses else [])
    check_outputs([out], inputs=inputs, suffixes=(".toml",))
    tables = check_outputs([history], inputs=inputs,
                           suffixes=tuple(s for s in SUFFIXES if s in (".csv", ".npz", ".mat")),
                           what="history")
    figs = check_outputs([convergence, compare], inputs=inputs, suffixes=FIGURE_SUFFIXES,
                         what="figure")
    if len({Path(p).resolve() for p in [out, *tables, *figs]}) != 4:
        raise CablewecError("--out, --history, --convergence and --compare must name four "
                            "different files", field="--out")
    note = (f"finished batches are kept in {sidecar_path(out)}/; rerun with --resume to "
            f"continue" if resume else None)
    with interruptible(note):
        checkpoint = None
        if resume:
            keys = {"analysis": "optimise", "robot_file_sha256": file_digest(robot_file),
                    "task_file_sha256": file_digest(task_file), "solver": solver,
                    "vary": list(space.vary), "objective": space.objective,
                    "lose": space.lose, "method": space.method, "budget": space.budget,
                    "seed": space.seed}
            if task.region.poses:
                keys["poses_file_sha256"] = file_digest(task.region.poses)
            checkpoint = Checkpoint.open(out, inputs=keys,
                                         total=expected_evaluations(robot, space),
                                         chunk_size=1, default_chunk=1)
        elif is_checkpoint(out):
            print(f"cablewec: note: {sidecar_path(out)} is left from an interrupted run; use "
                  f"--resume to continue it", file=sys.stderr)
        if scheduler is None and workers is None:
            workers = default_workers(robot, task, space)
        try:
            with runner(scheduler=scheduler, workers=workers) as work, \
                    progress_bar("optimise", progress) as cb:
                res = optimise(robot, task, space, checkpoint=checkpoint, progress=cb,
                               solver=solver, runner=None if work.kind == "serial" else work)
            written = _write(res, out, tables[0], figs, write_robot, output_transaction)
            if checkpoint is not None:
                checkpoint.remove()
        finally:
            if checkpoint is not None:
                checkpoint.release()
    d = res.to_dict()
    emit(d, written, json_out, summary_text(d))


def _write(res, out, table, figs, write_robot, output_transaction) -> list[str]:
    from cablewec.io.output import write_table
    from cablewec.plots import save_figure

    header = [f"The best layout cablewec optimise found for {res.task.name!r}",
              f"(start: {res.start.name or 'robot'}; vary {', '.join(res.space.vary)}; "
              f"objective {res.space.objective}; seed {res.space.seed}).",
              f"Worst margin {float(min(res.best_check.worst_margin)):.9g}, capable "
              f"{100 * res.best_check.capable_fraction:.4g} %, {res.best_check.verdict}."]
    with output_transaction():
        write_robot(res.best, out, header=header)
        write_table(table, res.columns(), meta=res.meta())
        save_figure(res.plot("convergence"), figs[0])
        save_figure(res.plot("compare"), figs[1])
    return [str(out), str(table), *map(str, figs)]
