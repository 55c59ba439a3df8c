"""``cablewec plot point|map|polar|index``: the figures of paper section 3 and their data.

Every subcommand takes ``--out`` once or more: a figure (``.png``, ``.svg``, ``.pdf``) and/or the
data it shows (``.csv``, ``.npz``, ``.nc``, ``.mat``, as ``cablewec map``), chosen by suffix and
written atomically. ``--json`` prints the analysis' ``to_dict()`` (plus ``written``).
"""

from __future__ import annotations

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
    PoseOpt,
    PosesOpt,
    QuatOpt,
    QueryOptions,
    RobotArg,
    SlicesOpt,
    SolverOpt,
    WorkspaceOpt,
    decimal_number,
    fmt,
    grid_for,
    no_figures_of_pose_lists,
    pose_from,
    poses_for,
    query_options,
    robot_from,
    whole_number,
)
from cablewec.cli.outputs import (
    emit,
    empty_note,
    figure_from,
    show_or_note,
    split_outs,
    write_outputs,
)
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

plot_app = typer.Typer(
    name="plot", help="Figures of paper section 3: point, map, polar, index (PNG/SVG/PDF, plus "
    "the data behind them).", no_args_is_help=True, add_completion=False,
    rich_markup_mode=None)
app.add_typer(plot_app, name="plot")

# -- point ---------------------------------------------------------------------------------------
@plot_app.command("point")
@query_options()
def point_command(
    robot_file: RobotArg,
    pose: PoseOpt,
    euler: EulerOpt = None,
    quat: QuatOpt = None,
    query_opts: QueryOptions = QUERY_DEFAULTS,
    workspace: Annotated[str | None, typer.Option(
        "--workspace", "-w", help="Also draw this workspace's outline (sew or sfw), computed "
        "on the default grid.", metavar="sew|sfw")] = None,
    count: CountOpt = 81,
    solver: SolverOpt = "auto",
    out: OutsOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """The point figure: the robot at --pose, each cable's optimal tension as an arrow along
    it, the WEC as an arrow (force) or arc (torque); paper figures 3a, 6 and 8, left.

    --json prints the result of 'cablewec wec' (plus written). Data columns: cable, anchor_*,
    attachment_*, tension, t_min, t_max, wec, status.

    Examples:

    \b
      cablewec plot point examples/planar_crossed.toml --pose -0.2,0.2 -w sew -o p.png
      cablewec plot point examples/suspended_4.toml --pose -0.2,0.2 --bound f_o=0:5 -o p.svg
      cablewec plot point examples/spatial_8.toml --pose 0.2,0.4,0 -d rz:-90 -o p.png
    """
    from cablewec._base.errors import CablewecError
    from cablewec.analyses.compare import point_columns
    from cablewec.analyses.workspace import default_grid
    from cablewec.analyses.workspace import workspace as ws_fn
    from cablewec.evaluation.evaluate import wec
    from cablewec.plots.figures import draw_point

    robot = robot_from(robot_file)
    p = pose_from(robot, pose, euler, quat)
    q = query_opts.query(robot)
    figs, tables = split_outs(out, [robot_file])
    res = wec(robot, p, q, solver=solver)
    outlines = None
    if workspace is not None:
        if not robot.planar:
            raise CablewecError("workspace outlines are drawn on planar point figures only",
                                field="--workspace")
        with interruptible(), progress_bar("workspace", progress) as cb:
            ws = ws_fn(robot, default_grid(robot, count=count, base_pose=p), kind=workspace,
                       tension=(q.t_min, q.t_max), extra_wrench=q.extra_wrench, solver=solver,
                       progress=cb)
        outlines = ws

    def draw(fig):
        draw_point(fig, robot, p, q, res, outlines=outlines)

    figure = figure_from(draw)
    written = write_outputs(figs, tables, figure, lambda: point_columns(robot, res, q),
                            meta={"analysis": "point", "robot": robot.to_dict(),
                                  "result": res.to_dict()})
    text = (f"{robot.name}: WEC {fmt(res.value)} {res.unit} ({res.status.value}) at "
            f"({', '.join(f'{v:g}' for v in res.pose)})")
    emit(res.to_dict(), written, json_out, text)
    show_or_note(figs, tables, figure, json_out)


# -- map -----------------------------------------------------------------------------------------
def map_text(d: dict) -> str:
    w = d["wec"]
    return (f"{d['robot']}: WEC over the {d['workspace_name']} ({d['workspace_points']} grid "
            f"points, {d['workspace_size']:.4g} {d['workspace_size_unit']}); feasible "
            f"{d['feasible']}\nWEC min {fmt(w['min'])}, mean {fmt(w['mean'])}, max "
            f"{fmt(w['max'])} {d['unit']}; {d['by_highs']} answered by HiGHS")


@plot_app.command("map")
@query_options()
def plot_map_command(
    robot_file: RobotArg,
    grid: GridSpecOpt = None,
    count: CountOpt = 81,
    slices: SlicesOpt = 3,
    pose: BasePoseOpt = None,
    workspace: WorkspaceOpt = "sew",
    query_opts: QueryOptions = QUERY_DEFAULTS,
    style: Annotated[str, typer.Option("--style", help="Spatial slices: 3d (stacked, as Fig. 8) "
                                       "or panels (side by side).", metavar="3d|panels")] = "3d",
    solver: SolverOpt = "auto",
    out: OutsOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """A WEC map over a workspace as labelled isolines; paper figures 3b-d, 6 and 8, right.

    The WEC is evaluated only at the grid poses inside --workspace (the tension bounds and
    external wrench of the query also define the SFW). Data columns: the gridded coordinates,
    in_workspace, wec, status (outside = not evaluated), solver.

    Examples:

    \b
      cablewec plot map examples/planar_crossed.toml --torque -o crossed_tz.png
      cablewec plot map examples/suspended_4.toml -w sfw --bound f_o=0:5 \\
          -g x=-1:1:81 -g z=-1:1:81 -o s4.png -o s4.csv
      cablewec plot map examples/spatial_8.toml -d rz:-90 --count 41 -o s8.png
    """
    from cablewec._base.errors import CablewecError
    from cablewec.analyses.compare import MAP_STATUS_NAMES, pick_workspace, workspace_map
    from cablewec.plots.figures import STYLES, draw_map

    robot = robot_from(robot_file)
    q = query_opts.query(robot)
    g = grid_for(robot, grid, count, slices, pose)
    figs, tables = split_outs(out, [robot_file])
    if style not in STYLES:
        raise CablewecError(f"style must be 3d or panels, got {style!r}", field="--style")
    with interruptible():
        with progress_bar("workspace", progress) as cb:
            ws = pick_workspace(robot, g, workspace, tension=(q.t_min, q.t_max),
                                extra_wrench=q.extra_wrench, solver=solver, progress=cb)
        empty_note(ws, robot)
        with progress_bar("map", progress) as cb:
            wm = workspace_map(robot, q, ws, solver=solver, progress=cb)

        figure = figure_from(lambda fig: draw_map(fig, wm, style))
        written = write_outputs(figs, tables, figure, wm.columns, meta=wm.meta(),
                                categories={"status": MAP_STATUS_NAMES},
                                dataset=lambda: wm.to_xarray(labels=False))
    d = wm.to_dict()
    emit(d, written, json_out, map_text(d))
    show_or_note(figs, tables, figure, json_out)


# -- polar ---------------------------------------------------------------------------------------
@plot_app.command("polar")
@query_options("torque", "fix", "bound", "free", "tension", "external_wrench")
def polar_command(
    robot_file: RobotArg,
    pose: PoseOpt,
    euler: EulerOpt = None,
    quat: QuatOpt = None,
    step: Annotated[float | None, typer.Option(
        "--step", parser=decimal_number("--step"),
        help="Planar: angle step in degrees, dividing 360 (default 1).",
        show_default=False, metavar="DEG")] = None,
    directions: Annotated[int | None, typer.Option(
        "--directions", "-n", parser=whole_number("--directions"),
        help="Spatial: number of directions over the sphere (default "
        "1000).", show_default=False, metavar="N")] = None,
    query_opts: QueryOptions = QUERY_DEFAULTS,
    solver: SolverOpt = "auto",
    out: OutsOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """The WEC along every direction at --pose, to scale around it, maximum and minimum marked;
    paper figure 4a. Spatial robots: the surface of the WEC over the sphere of directions.

    --json prints the sweep of 'cablewec sweep' (plus written); data columns as 'sweep'.

    Examples:

    \b
      cablewec plot polar examples/planar_crossed.toml --pose -0.3,-0.3 -o polar.png
      cablewec plot polar examples/spatial_8.toml --pose 0.2,0.4,0 -n 800 -o polar3d.png
    """
    from cablewec.analyses.sweep import STATUS_NAMES, wec_sweep
    from cablewec.plots.figures import draw_polar

    robot = robot_from(robot_file)
    p = pose_from(robot, pose, euler, quat)
    q = query_opts.query(robot)
    figs, tables = split_outs(out, [robot_file])
    with interruptible():
        with progress_bar("polar", progress) as cb:
            sw = wec_sweep(robot, p, q, step_deg=step, count=directions, solver=solver,
                           progress=cb)

        figure = figure_from(lambda fig: draw_polar(fig, sw))
        written = write_outputs(figs, tables, figure, sw.columns, meta=sw.meta(),
                                categories={"status": STATUS_NAMES},
                                dataset=lambda: sw.to_xarray(labels=False))
    d = sw.to_dict()
    lo, hi = d["sampled_min"], d["sampled_max"]
    text = (f"{robot.name}: WEC along {d['directions']} directions; min "
            f"{fmt(lo and lo['value'])}, max {fmt(hi and hi['value'])} {d['unit']}")
    if d["exact_min"] is not None:
        text += f"; exact min {fmt(d['exact_min']['value'])}"
    emit(d, written, json_out, text)
    show_or_note(figs, tables, figure, json_out)


# -- index ---------------------------------------------------------------------------------------
@plot_app.command("index")
@query_options("torque", "tension", "external_wrench")
def index_command(
    robot_file: RobotArg,
    index: Annotated[str, typer.Option(
        "--index", "-i", help="min (minimum guaranteed WEC over directions, Fig. 4b), isotropy "
        "(min / max, Fig. 4c), tf (Tension Factor, Fig. 4d), max, or all (four panels).",
        metavar="min|isotropy|tf|max|all")] = "all",
    grid: GridSpecOpt = None,
    poses: PosesOpt = None,
    count: CountOpt = 81,
    pose: BasePoseOpt = None,
    workspace: WorkspaceOpt = "sew",
    query_opts: QueryOptions = QUERY_DEFAULTS,
    method: Annotated[str, typer.Option(
        "--method", help="Extremes over directions: auto (exact when cablewec.solvers.extremes is "
        "available, else sweep), exact, or sweep.", metavar="auto|exact|sweep")] = "auto",
    step: Annotated[float, typer.Option("--step", parser=decimal_number("--step"),
                                        help="Sweep step in degrees (planar).",
                                        metavar="DEG")] = 1.0,
    tf_bounded: Annotated[bool, typer.Option(
        "--tf-bounded/--tf-unbounded", help="Tension Factor over equilibria within the tension "
        "bounds, or over all with tau >= 0 (default; Pham et al.'s TF when w_e = 0).")] = False,
    solver: SolverOpt = "auto",
    out: OutsOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """Index maps over a workspace: the minimum force guaranteed along every direction,
    isotropy (its ratio to the maximum over directions) and the Tension Factor; paper figures
    4b-d.

    Every wrench component but the objective is fixed at 0 (the paper's query). Data columns:
    the gridded coordinates, in_workspace, min_wec, max_wec, isotropy, tension_factor. With
    --poses FILE.csv instead of a grid: the indices at each pose of the file (a trajectory), in
    file order, as data (pose index first); no figure.

    Examples:

    \b
      cablewec plot index examples/planar_crossed.toml -o fig4.png -o fig4.csv
      cablewec plot index examples/planar_crossed.toml -i tf --count 61 -o tf.svg
    """
    from cablewec._base.errors import CablewecError
    from cablewec.analyses.compare import pick_workspace
    from cablewec.analyses.indices import index_maps
    from cablewec.plots.indices import INDICES, plot_index_map

    robot = robot_from(robot_file)
    if not robot.planar:
        raise CablewecError("index maps are drawn for planar robots (use 'cablewec sweep' or "
                            "the library for spatial extremes)", field="robot")
    if index not in (*INDICES, "all"):
        raise CablewecError(f"index must be one of {', '.join(INDICES)}, all; got {index!r}",
                            field="--index")
    q = query_opts.query(robot)
    g = poses_for(robot, grid, poses, count, 1, pose, None)
    figs, tables = split_outs(out, [robot_file] + ([poses] if poses else []))
    no_figures_of_pose_lists(figs, poses)
    with interruptible():
        with progress_bar("workspace", progress) as cb:
            ws = pick_workspace(robot, g, workspace, tension=(q.t_min, q.t_max),
                                extra_wrench=q.extra_wrench, solver=solver, progress=cb)
        empty_note(ws, robot)
        with progress_bar("indices", progress) as cb:
            im = index_maps(robot, ws, objective=q.objective, tension=(q.t_min, q.t_max),
                            extra_wrench=q.extra_wrench, method=method, step=step,
                            tf_bounded=tf_bounded, solver=solver, progress=cb)

        def draw(fig):
            which = ("min", "isotropy", "tf", "max") if index == "all" else (index,)
            for k, w in enumerate(which):
                ax = fig.add_subplot(2, 2, k + 1) if len(which) > 1 else fig.add_subplot(1, 1, 1)
                plot_index_map(im, w, robot=robot, ax=ax)

        figure = figure_from(draw, size=None if index != "all" else (11, 10))
        written = write_outputs(figs, tables, figure, im.columns,
                                meta={"analysis": "index_maps", "robot": robot.to_dict(),
                                      "summary": im.to_dict()})
    d = im.to_dict()
    text = (f"{robot.name}: indices over the {ws.kind.upper()} ({d['workspace_points']} "
            f"points), method {d['method']}\nminimum guaranteed {d['unit']}: "
            f"{fmt(d['min_guaranteed']['min'])}..{fmt(d['min_guaranteed']['max'])}; "
            f"isotropy {fmt(d['isotropy']['min'])}..{fmt(d['isotropy']['max'])}; TF "
            f"{fmt(d['tension_factor']['min'])}..{fmt(d['tension_factor']['max'])}")
    emit(d, written, json_out, text)
    show_or_note(figs, tables, figure, json_out)
