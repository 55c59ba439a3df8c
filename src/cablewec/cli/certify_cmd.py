"""``cablewec certify``: boxes of poses proven / refuted / undecided for ``WEC >= --min``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from cablewec.cli.app import app
from cablewec.cli.common import (
    QUERY_DEFAULTS,
    BasePoseOpt,
    JsonOpt,
    QueryOptions,
    RobotArg,
    SolverOpt,
    decimal_number,
    query_options,
    robot_from,
    whole_number,
)
from cablewec.cli.outputs import emit, figure_from, write_outputs
from cablewec.cli.progress import ProgressOpt, interruptible, progress_bar

RegionOpt = Annotated[list[str] | None, typer.Option(
    "--grid", "-g", help="A pose coordinate's range AXIS=LO:HI (m; angles angle/rx/ry/rz in "
    "degrees). Repeat per axis; the other coordinates come from --pose.", show_default=False,
    metavar="AXIS=LO:HI")]
MinOpt = Annotated[float, typer.Option(
    "--min", parser=decimal_number("--min"), help="The bound to certify: WEC >= VALUE (N, or "
    "N m with --torque).", metavar="VALUE", show_default=False)]
DepthOpt = Annotated[int | None, typer.Option(
    "--depth", parser=whole_number("--depth", minimum=0),
    help="Bisections allowed (at most 64; a level tests at most 2e6 "
    "boxes). Default: refine until the undecided boxes are below 1% of the region or the time "
    "limit.", show_default=False, metavar="N")]
ToleranceOpt = Annotated[float | None, typer.Option(
    "--tolerance", parser=decimal_number("--tolerance"),
    help="Do not split boxes whose every side is at most T (m, degrees); the "
    "depth is then what T takes (refused past 64 bisections).", show_default=False,
    metavar="T")]
TimeLimitOpt = Annotated[float | None, typer.Option(
    "--time-limit", parser=decimal_number("--time-limit"),
    help="Start no level of bisections that would end past S seconds (default "
    "60 without --depth and --tolerance, else none).", show_default=False, metavar="S")]
SamplesOpt = Annotated[int | None, typer.Option(
    "--samples", parser=whole_number("--samples", minimum=0),
    help="Points per axis of the sampled estimate (WEC on a grid over the region; "
    "0: none). Default 201 for two axes, 41 for three, 15 for four or more.",
    show_default=False, metavar="N")]
BoxOutOpt = Annotated[list[Path] | None, typer.Option(
    "--out", "-o", help="Write the boxes (.json: axes and boxes {lo, hi, verdict}; .csv/.npz/"
    ".mat: AXIS_lo, AXIS_hi, verdict columns) and/or the figure (.png/.svg/.pdf), by suffix, "
    "atomically; repeatable.", show_default=False, metavar="FILE")]

BOX_SUFFIXES = (".json", ".csv", ".npz", ".mat")


def _default_samples(k: int) -> int:
    return {1: 1001, 2: 201, 3: 41}.get(k, 15)


def text_summary(d: dict) -> str:
    meas, frac, cnt = d["measures"], d["fractions"], d["boxes"]
    u = d["measure_unit"]
    lines = [f"{d['robot']}: WEC >= {d['min_value']:g} {d['unit']} over "
             + ", ".join(f"{n} {a['lo']:g}..{a['hi']:g}" for n, a in d["region"].items())]
    for k in ("proven", "refuted", "undecided"):
        lines.append(f"{k:9s} {meas[k]:.6g} {u} ({100 * frac[k]:.2f}%, {cnt[k]} boxes)")
    s = d.get("sampled")
    if s:
        lines.append(f"sampled   {s['measure']:.6g} {u} ({100 * s['fraction']:.2f}% of "
                     f"{s['points']} grid poses have WEC >= {d['min_value']:g})")
    lines.append(f"{d['boxes_tested']} boxes tested, depth {d['depth']}, {d['seconds']:.3g} s; "
                 f"stopped by: {d['stopped']}")
    return "\n".join(lines)


@app.command("certify")
@query_options("direction", "torque", "fix", "tension", "external_wrench")
def certify_command(
    robot_file: RobotArg,
    grid: RegionOpt = None,
    pose: BasePoseOpt = None,
    min_value: MinOpt = ...,
    query_opts: QueryOptions = QUERY_DEFAULTS,
    depth: DepthOpt = None,
    tolerance: ToleranceOpt = None,
    time_limit: TimeLimitOpt = None,
    samples: SamplesOpt = None,
    solver: SolverOpt = "auto",
    out: BoxOutOpt = None,
    json_out: JsonOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """Prove or refute WEC >= --min over whole boxes of poses (interval enclosures with outward
    rounding in a branch and prune loop); boxes at the depth, size or time limit stay
    undecided, and the summary says which limit stopped it.

    Covers the paper-default query: every component but the objective fixed (--fix may change
    the fixed values). docs/certify.md has the argument.

    Examples:

    \b
      cablewec certify examples/planar_crossed.toml -g x=-1:1 -g y=-1:1 --direction +x \\
          --min 100 --depth 20 -o boxes.json -o boxes.png
      cablewec certify examples/spatial_8.toml -g x=-0.8:0.8 -g y=-0.8:0.8 -g z=-0.8:0.8 \\
          --direction +z --min 5 --json
    """
    from cablewec._base.atomic import atomic_write_bytes
    from cablewec._base.errors import CablewecError
    from cablewec.analyses.certify import certify, parse_region
    from cablewec.io.output import check_outputs
    from cablewec.plots import FIGURE_SUFFIXES
    from cablewec.plots.certify import draw_certify

    paths = check_outputs(out or [], inputs=[robot_file],
                          suffixes=FIGURE_SUFFIXES + BOX_SUFFIXES)
    figs = [p for p in paths if p.suffix.lower() in FIGURE_SUFFIXES]
    jsons = [p for p in paths if p.suffix.lower() == ".json"]
    tables = [p for p in paths if p not in figs and p not in jsons]
    robot = robot_from(robot_file)
    region = parse_region(robot, grid or [], pose)
    if figs and len(region.names) < 2:
        raise CablewecError("a figure needs at least two --grid axes", field="--out")
    query = query_opts.query(robot)
    n_samples = _default_samples(len(region.names)) if samples is None else samples
    with interruptible():
        with progress_bar("certify", progress) as cb:
            res = certify(robot, region=region, query=query, min_value=min_value, depth=depth,
                          tolerance=tolerance, samples=n_samples or None, solver=solver,
                          time_limit=time_limit, progress=cb)
        from cablewec._base.atomic import output_transaction

        d = res.to_dict()
        with output_transaction():
            for p in jsons:
                atomic_write_bytes(p, (json.dumps(res.boxes(), allow_nan=False) + "\n")
                                   .encode())
            written = [str(p) for p in jsons]
            written += write_outputs(figs, tables, figure_from(lambda fig: draw_certify(fig, res),
                                                               (6.4 * (1 if len(region.names) < 3
                                                                       else 3), 5.0)),
                                     res.columns, meta={"analysis": "certify", "summary": d})
    emit(d, written, json_out, text_summary(d))
