"""``cablewec compare``: several robot files, one query, one grid, side by side (Fig. 3, 6)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from cablewec.cli.app import app
from cablewec.cli.common import (
    QUERY_DEFAULTS,
    BasePoseOpt,
    CountOpt,
    EulerOpt,
    GridSpecOpt,
    JsonOpt,
    OutsOpt,
    PosesOpt,
    QueryOptions,
    SolverOpt,
    WorkspaceOpt,
    fmt,
    no_figures_of_pose_lists,
    print_json,
    query_options,
    robot_from,
)
from cablewec.cli.outputs import figure_from, split_outs, write_outputs
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

RobotsArg = Annotated[list[Path], typer.Argument(
    help="Robot files (TOML) of one model (and plane), e.g. examples/planar_straight.toml "
    "examples/planar_crossed.toml", show_default=False, metavar="ROBOT_FILE...")]
TableOpt = Annotated[list[Path] | None, typer.Option(
    "--table", help="Write the comparison table (one row per robot) to FILE (.csv, .npz, .nc, "
    ".mat); repeatable.", show_default=False, metavar="FILE")]


def table_columns(rows: list[dict]) -> dict:
    import numpy as np

    def num(key):
        return np.array([np.nan if r[key] is None else r[key] for r in rows], float)

    return {"robot": np.array([r["robot"] for r in rows]),
            "workspace": np.array([r["workspace"] for r in rows]),
            "workspace_points": np.array([r["workspace_points"] for r in rows]),
            "workspace_size": num("workspace_size"), "feasible": np.array(
                [r["feasible"] for r in rows]),
            "wec_min": num("wec_min"), "wec_mean": num("wec_mean"), "wec_max": num("wec_max")}


@app.command("compare")
@query_options()
def compare_command(
    robot_files: RobotsArg,
    grid: GridSpecOpt = None,
    poses: PosesOpt = None,
    count: CountOpt = 81,
    pose: BasePoseOpt = None,
    euler: EulerOpt = None,
    workspace: WorkspaceOpt = "sew",
    query_opts: QueryOptions = QUERY_DEFAULTS,
    solver: SolverOpt = "auto",
    out: OutsOpt = None,
    table: TableOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """Analyse several robots with one query over one grid: each robot's workspace and the WEC
    over it, drawn side by side on one colour scale, with a table of workspace size and the
    WEC's min / mean / max over each workspace (paper figures 3 and 6).

    --out: a figure and/or the data of every map (long table: robot index, coordinates,
    in_workspace, wec, status, solver); --table: the comparison table. With --poses FILE.csv
    instead of a grid, every robot along the same list of poses (a trajectory), in file order:
    the table counts the poses inside each workspace (no size) and gives the WEC's min / mean /
    max over them; data only, no figure.

    Examples:

    \b
      cablewec compare examples/planar_straight.toml examples/planar_crossed.toml --torque \\
          -o tz.png
      cablewec compare examples/suspended_*.toml -w sfw --bound f_o=0:5 \\
          -g x=-1:1:81 -g z=-1:1:81 -o fig6.png --table fig6.csv
      cablewec compare examples/spatial_8.toml examples/spatial_8_pulleys.toml \\
          -w sfw --poses traj.csv -d +z --table along.csv
    """
    from cablewec._base.atomic import output_transaction
    from cablewec.analyses.compare import MAP_STATUS_NAMES, compare
    from cablewec.io.output import check_outputs, write_table
    from cablewec.plots.figures import comparison_size, draw_comparison

    robots = [robot_from(p) for p in robot_files]
    spec = query_opts.spec()
    inputs = list(robot_files) + ([poses] if poses is not None else [])
    table = list(table or [])
    if table:  # data files; distinct from every --out, from each other and from the robots
        check_outputs(table, inputs=inputs, what="table")
    figs, tables = split_outs(list(out or []) + table, inputs)
    tables = [t for t in tables if t not in table]
    no_figures_of_pose_lists(figs, poses)
    with interruptible():
        with progress_bar("compare", progress) as cb:
            comp = compare(robots, query=spec, grid=grid, count=count, base_pose=pose,
                           workspace_kind=workspace, solver=solver, progress=cb, poses=poses,
                           euler=euler)

        with output_transaction():
            figure = figure_from(lambda fig: draw_comparison(fig, comp),
                                 size=comparison_size(comp))
            written = write_outputs(figs, tables, figure,
                                    comp.columns, meta=comp.meta(),
                                    categories={"status": MAP_STATUS_NAMES},
                                    dataset=lambda: comp.to_xarray(labels=False))
            for t in table:
                write_table(t, table_columns(comp.rows()), meta=comp.meta())
                written.append(str(t))
    d = comp.to_dict()
    if json_out:
        out_d = dict(d)
        out_d["written"] = written
        print_json(out_d)
        return
    from rich.console import Console
    from rich.table import Table

    con = Console(highlight=False, soft_wrap=True, width=160)
    t = Table(show_header=True, header_style="bold", box=None)
    unit = comp.unit
    for col in ("robot", "workspace", "points", "size", f"WEC min ({unit})",
                f"mean ({unit})", f"max ({unit})"):
        t.add_column(col, justify="left" if col == "robot" else "right", no_wrap=True)
    for r in comp.rows():
        t.add_row(r["robot"], r["workspace"], str(r["workspace_points"]),
                  "-" if r["workspace_size"] is None
                  else f"{r['workspace_size']:.4g} {r['workspace_size_unit']}",
                  *(fmt(r[k], 5, none="-") for k in ("wec_min", "wec_mean", "wec_max")))
    con.print(t)
    for w in written:
        con.print(f"written: {w}")
