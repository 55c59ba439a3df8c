"""``cablewec map``: the WEC over a grid of poses (paper Fig. 3, 6, 8)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from cablewec._base.resources import MAP_CHUNK as DEFAULT_MAP_CHUNK
from cablewec.cli.app import app
from cablewec.cli.common import (
    QUERY_DEFAULTS,
    EulerOpt,
    JsonOpt,
    LoseOpt,
    PosesOpt,
    QuatOpt,
    QueryOptions,
    RobotArg,
    SchedulerOpt,
    SolverOpt,
    WorkersOpt,
    fmt,
    pose_from,
    query_options,
    robot_from,
    sets_text,
    whole_number,
)
from cablewec.cli.outputs import report
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

GridOpt = Annotated[list[str] | None, typer.Option(
    "--grid", "-g", help="A gridded pose coordinate AXIS=START:STOP:COUNT (ends included; "
    "angles angle/rx/ry/rz in degrees). Repeat for each axis; the first varies slowest.",
    show_default=False, metavar="AXIS=START:STOP:COUNT")]
BasePoseOpt = Annotated[str | None, typer.Option(
    "--pose", help="Base pose for the coordinates not gridded: planar p,q[,angle]; spatial "
    "x,y,z[,rx,ry,rz] (m, degrees), or a name from the robot file's [poses]. Default all 0.",
    allow_dash=True, metavar="POSE")]
OutOpt = Annotated[list[Path] | None, typer.Option(
    "--out", "-o", help="Write the map to FILE, atomically: .csv, .npz, .mat one row per pose; "
    ".nc (CF NetCDF) or .zarr (a Zarr directory store) one dimension per grid axis (--poses: "
    "per pose). Repeat for several formats (all are written, or none is replaced).",
    show_default=False, metavar="FILE")]
ResumeOpt = Annotated[bool, typer.Option(
    "--resume", help="Checkpoint finished chunks in FILE.partial/ and resume from it if present "
    "(same robot file, query, grid and solver); needs --out (the first one).")]
ChunkOpt = Annotated[int | None, typer.Option(
    "--chunk", min=1, parser=whole_number("--chunk", minimum=1),
    help=f"Poses per chunk (default {DEFAULT_MAP_CHUNK}).", show_default=False,
    metavar="N")]


def summary_text(d: dict, robot_name: str) -> str:
    """Human-readable summary of a map's :meth:`WecMap.to_dict` (plus ``out``)."""
    g = d["grid"]
    axes = (", ".join(f"{n} {a['start']:g}..{a['stop']:g} ({a['count']})"
                      for n, a in g["axes"].items()) if "axes" in g
            else f"from {g['poses_file']}, in file order")
    counts = ", ".join(f"{k} {v}" for k, v in d["status_counts"].items() if v)
    lines = [
        f"{robot_name}: WEC map over {g['points']} poses ({axes})"
        + (f", worst case over every set of {d['lose']} lost cable{'s' if d['lose'] > 1 else ''}"
           if d.get("lose") else ""),
        f"feasible {d['feasible']} of {d['count']} ({counts})",
        f"WEC min {fmt(d['min'])}, max {fmt(d['max'])}, mean {fmt(d['mean'])} {d['unit']}",
        *([f"worst lost set (poses): {sets_text(d['worst_sets'])}"]
          if d.get("worst_sets") else []),
        f"{d['seconds']:.3g} s, {d['by_highs']} answered by HiGHS"
        + (f", {d['resumed_chunks']} chunks resumed" if d.get("resumed_chunks") else ""),
    ]
    lines += [f"written: {w}" for w in d.get("written") or ([d["out"]] if d.get("out") else [])]
    return "\n".join(lines) + "\n"


@app.command("map")
@query_options()
def map_command(
    robot_file: RobotArg,
    grid: GridOpt = None,
    poses: PosesOpt = None,
    pose: BasePoseOpt = None,
    euler: EulerOpt = None,
    quat: QuatOpt = None,
    query_opts: QueryOptions = QUERY_DEFAULTS,
    solver: SolverOpt = "auto",
    lose: LoseOpt = 0,
    out: OutOpt = None,
    json_out: JsonOpt = False,
    resume: ResumeOpt = False,
    chunk: ChunkOpt = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    progress: ProgressOpt = None,
) -> None:
    """The WEC of one query at every pose of a grid (a WEC map, paper Fig. 3, 6, 8).

    The query is that of 'cablewec wec'; --out writes columns: the position coordinates, any
    gridded angle, wec (empty where not optimal), status and solver. With --poses FILE.csv
    instead of --grid the poses of the file are evaluated in its order; the columns are then
    pose (the 0-based index in the file), the position, the angles (if the file gives an
    orientation; degrees, the default convention Rz Ry Rx), wec, status and solver. With
    --lose K each pose gets the worst case over every K cables lost, and a 'lost' column (the
    worst set's cables, 1-based). Without
    --out a summary is printed (--json: as JSON). Ctrl-C or SIGTERM leaves no partial file;
    with --resume the finished chunks are kept in FILE.partial/ and a rerun with --resume
    continues from them.

    Examples:

    \b
      cablewec map examples/planar_crossed.toml --grid x=-0.8:0.8:81 --grid y=-0.8:0.8:81 \\
          --out crossed_map.csv
      cablewec map examples/suspended_4.toml -g x=-0.9:0.9:91 -g z=-0.9:0.9:91 \\
          --bound f_o=0:5 --json
      cablewec map examples/spatial_8.toml -g x=-0.5:0.5:21 -g y=-0.5:0.5:21 \\
          --pose 0,0,0 --direction -y --out spatial_map.nc --resume
      cablewec map examples/spatial_8.toml --poses trajectory.csv --euler XYZ \\
          --out trajectory_wec.csv
      cablewec map examples/spatial_8.toml -g x=-0.5:0.5:21 -g y=-0.5:0.5:21 \\
          --direction +z --lose 1 --out lose1.csv
    """
    from cablewec._base.errors import CablewecError
    from cablewec.analyses.grid import parse_grid
    from cablewec.api import map as cw_map
    from cablewec.evaluation.runs import is_checkpoint, sidecar_path

    robot = robot_from(robot_file)
    q = query_opts.query(robot)
    if (grid is None) == (poses is None):
        raise CablewecError("give the poses either as a grid (--grid, repeated per axis) or as "
                            "a file (--poses FILE.csv)", field="--grid")
    base = None if pose is None else pose_from(robot, pose, None if poses else euler, quat)
    if poses is not None:
        from cablewec.analyses.pose_list import read_pose_list

        g = read_pose_list(robot, poses, euler=euler, base=base)
    else:
        g = parse_grid(robot, grid, base)
        if (euler or quat) and any(g.is_angle(n) for n in g.names):
            raise CablewecError("--euler and --quat give the orientation of --pose; a gridded "
                                "angle is in the default convention (rx, ry, rz: Rz Ry Rx)",
                                field="--euler" if euler else "--quat")
    outs = list(out or [])  # checked by cw.map, before any work
    if resume and not outs:
        raise CablewecError("--resume needs --out FILE (the checkpoint lives next to it)",
                            field="--resume")
    note = (f"finished chunks are kept in {sidecar_path(outs[0])}/; rerun with --resume to "
            f"continue" if resume else None)
    if outs and not resume and is_checkpoint(outs[0]):
        print(f"cablewec: note: {sidecar_path(outs[0])} is left from an interrupted run; use "
              f"--resume to continue it", file=sys.stderr)
    with interruptible(note), progress_bar("map", progress) as cb:
        m = cw_map(robot, g, q, solver=solver, progress=cb, lose=lose, out=outs, resume=resume,
                   workers=workers, scheduler=scheduler, chunk=chunk, keep=bool(outs))
    report(m.to_dict(), outs, robot, json_out, summary_text)
