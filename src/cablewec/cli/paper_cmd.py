"""``cablewec paper``: regenerate every figure of the paper's section 3 from ``examples/``."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from cablewec.cli.app import app
from cablewec.cli.common import JsonOpt, SolverOpt, print_json, whole_number
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar


@app.command("paper")
def paper_command(
    out: Annotated[Path, typer.Option(
        "--out", "-o", help="Directory for the figures (figKEY.png), their data (figKEY.csv) "
        "and index.md; created if missing (its parent must exist).", show_default=False,
        metavar="DIR")],
    grid: Annotated[int, typer.Option(
        "--grid", "-g", min=5, parser=whole_number("--grid", minimum=5),
        help="Points per axis of the planar maps and workspaces "
        "(coarse runs: e.g. 21).", metavar="N")] = 101,
    spatial_grid: Annotated[int | None, typer.Option(
        "--spatial-grid", min=5, parser=whole_number("--spatial-grid", minimum=5),
        help="Points per axis (x, y) of the spatial slices (default "
        "min(N, 61)).", show_default=False, metavar="N")] = None,
    examples: Annotated[Path | None, typer.Option(
        "--examples", help="Directory of the example robots (default ./examples, else the "
        "repository's).", show_default=False, metavar="DIR")] = None,
    only: Annotated[list[str] | None, typer.Option(
        "--only", help="Regenerate only this figure group (3, 4, 6 or 8); repeat for several.",
        show_default=False, metavar="GROUP")] = None,
    solver: SolverOpt = "auto",
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """Regenerate every figure of the paper's section 3 (3a-d, 4a-d, 6a-d, 8a-c) from the robots
    in examples/: a PNG per figure beside the CSV data behind it, and index.md listing each with
    the paper's caption, the query used, and the numbers behind what the paper says it shows
    (with the places where they disagree).

    Examples:

    \b
      cablewec paper --out paper_figures
      cablewec paper --out /tmp/coarse --grid 21 --json
    """
    from cablewec.paper import regenerate

    with interruptible():
        with progress_bar("paper figures", progress) as cb:
            run = regenerate(out, examples=examples, grid=grid, spatial_grid=spatial_grid,
                             solver=solver, only=tuple(only) if only else None, progress=cb)
    if json_out:
        print_json(run.to_dict())
        return
    w = sys.stdout.write
    w(f"{len(run.figures)} figures in {run.out_dir} ({run.seconds:.1f} s); index: {run.index}\n")
    for f in run.figures:
        marks = [c.agrees for c in f.checks]
        verdict = ("disagrees" if False in marks else "agrees" if True in marks else "reported")
        w(f"  fig{f.key}: {f.panel} [{verdict}]\n")
    for key, c in run.disagreements:
        w(f"disagreement, Fig. {key}: {c.claim}: {c.found}\n")
