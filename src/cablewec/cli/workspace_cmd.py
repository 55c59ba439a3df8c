"""``cablewec workspace``: the SEW or SFW of a robot over a grid (paper section 3)."""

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
    PosesOpt,
    QueryOptions,
    RobotArg,
    SlicesOpt,
    SolverOpt,
    no_figures_of_pose_lists,
    poses_for,
    query_options,
    robot_from,
)
from cablewec.cli.outputs import emit, empty_note, figure_from, split_outs, write_outputs
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

KindOpt = Annotated[str, typer.Option(
    "--kind", "-k", help="sew: Static Equilibrium Workspace (wrench closure: S tau = 0 with "
    "every tau > 0, rank S = n); sfw: Statically Feasible Workspace (S tau + w_e = 0 with "
    "tensions within bounds).", metavar="sew|sfw")]


def text_summary(d: dict) -> str:
    if d["size"] is None:  # a poses file: membership only
        lines = [f"{d['robot']}: {d['name']} ({d['kind']}): {d['inside']} of {d['points']} "
                 f"poses of {d['grid']['poses_file']} inside"]
    else:
        lines = [f"{d['robot']}: {d['name']} ({d['kind']}): {d['inside']} of {d['points']} "
                 f"grid points, size {d['size']:.6g} {d['size_unit']}"]
    if d.get("bounding_box"):
        lines.append("extent: " + ", ".join(f"{k} {a:g}..{b:g}"
                                            for k, (a, b) in d["bounding_box"].items()))
    if d.get("slice_sizes"):
        lines.append("slice areas (m^2): " + ", ".join(
            f"{d['slice_axis']}={z:g}: {a:.4g}" for z, a in zip(d["slices"], d["slice_sizes"],
                                                               strict=True)))
    lines.append(f"{d['by_highs']} poses answered by HiGHS")
    return "\n".join(lines)


@app.command("workspace")
@query_options("tension", "external_wrench")
def workspace_command(
    robot_file: RobotArg,
    kind: KindOpt = "sew",
    grid: GridSpecOpt = None,
    poses: PosesOpt = None,
    count: CountOpt = 101,
    slices: SlicesOpt = 3,
    pose: BasePoseOpt = None,
    euler: EulerOpt = None,
    query_opts: QueryOptions = QUERY_DEFAULTS,
    solver: SolverOpt = "auto",
    out: OutsOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """The Static Equilibrium Workspace (SEW) or Statically Feasible Workspace (SFW) over a grid
    at a fixed orientation: membership, area (volume), extent, outline.

    Membership is exact (an LP answer per pose); the size is the member count times the grid
    cell. --out: a figure (.png/.svg/.pdf) and/or data (.csv/.npz/.nc/.mat: the gridded
    coordinates and inside). With --poses FILE.csv instead of a grid, the membership of each
    pose of the file (a trajectory: does it stay inside?), in file order: data only (pose
    index, coordinates, inside), no size or outline.

    Examples:

    \b
      cablewec workspace examples/planar_crossed.toml --out sew.png
      cablewec workspace examples/suspended_4.toml --kind sfw -g x=-1:1:101 -g z=-1:1:101 --json
      cablewec workspace examples/spatial_8.toml --count 41 --slices 5 -o sew8.csv
      cablewec workspace examples/spatial_8.toml -k sfw --poses traj.csv \\
          -o inside.csv
    """
    from cablewec.analyses.workspace import workspace
    from cablewec.plots.figures import draw_workspace

    robot = robot_from(robot_file)
    g = poses_for(robot, grid, poses, count, slices, pose, euler)
    t = query_opts.tension_bounds()
    ext = query_opts.extra_wrench()
    figs, tables = split_outs(out, [robot_file] + ([poses] if poses else []))
    no_figures_of_pose_lists(figs, poses)
    with interruptible():
        with progress_bar("workspace", progress) as cb:
            ws = workspace(robot, g, kind=kind, tension=t, extra_wrench=ext, solver=solver,
                           progress=cb)
        empty_note(ws, robot)

        figure = figure_from(lambda fig: draw_workspace(fig, ws, robot, ext))
        written = write_outputs(figs, tables, figure, ws.table,
                                meta={"analysis": "workspace", "robot": robot.to_dict(),
                                      "summary": ws.to_dict()},
                                dataset=lambda: ws.to_xarray(labels=False))
    d = ws.to_dict()
    emit(d, written, json_out, text_summary(d))
