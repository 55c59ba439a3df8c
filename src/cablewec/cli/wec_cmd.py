"""``cablewec wec``: the WEC at one pose."""

from __future__ import annotations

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
    fmt,
    pose_from,
    print_json,
    query_options,
    robot_from,
)

#: Significant digits printed: the printed number is the computed one to better than 1e-9
#: relative.
DIGITS = 10


@app.command("wec", short_help="The WEC at one pose, with the cable tensions that achieve it.")
@query_options()
def wec_command(
    robot_file: RobotArg,
    pose: PoseOpt,
    euler: EulerOpt = None,
    quat: QuatOpt = None,
    query_opts: QueryOptions = QUERY_DEFAULTS,
    solver: SolverOpt = "auto",
    lose: LoseOpt = 0,
    json_out: JsonOpt = False,
) -> None:
    """The WEC at one pose, with the cable tensions that achieve it (Eq. 7).

    Every component but the objective is fixed at 0 unless --fix, --bound or --free say otherwise.
    Components: planar f_d f_o t; spatial f_d f_o1 f_o2 t_d t_o1 t_o2.

    Examples:

    \b
      cablewec wec examples/planar_crossed.toml --pose -0.2,0.2 --direction +x
      cablewec wec examples/suspended_4.toml --pose -0.2,0.2 --bound f_o=0:5 \\
          --json
      cablewec wec examples/spatial_8.toml --pose 0.2,0.4,0 --direction rz:-90 \\
          --torque
      cablewec wec examples/spatial_8.toml --pose 0,0,0,10,20,0 --euler XYZ
      cablewec wec examples/spatial_8.toml --pose 0,0,0 --quat 0.9659,0,0,0.2588
      cablewec wec examples/planar_crossed.toml --pose P --direction +x
      cablewec wec examples/spatial_8.toml --pose 0.2,0.4,0 --direction +z \\
          --lose 1 --json
    """
    from cablewec.evaluation.evaluate import wec
    from cablewec.model.robot import PLANE_AXES

    robot = robot_from(robot_file)
    p = pose_from(robot, pose, euler, quat)
    q = query_opts.query(robot)
    res = wec(robot, p, q, solver=solver, lose=lose)
    if json_out:
        print_json(res.to_dict())
        return
    import numpy as np
    from rich.console import Console
    from rich.table import Table

    con = Console(highlight=False, soft_wrap=True, markup=False)  # names may hold [brackets]
    poses = ", ".join(f"{n}={v:g}" for n, v in zip(robot.pose_names, res.pose, strict=True))
    d = np.round(q.frame[: robot.dim, 0], 6) + 0.0
    what = ("force along d" if q.objective == "force"
            else "torque about d" if not robot.planar
            else f"torque about {'-' if q.frame[2, 2] < 0 else '+'}"
                 f"{'xyz'[PLANE_AXES[robot.plane][2]]}, the plane's normal")
    con.print(f"{robot.name}  [{robot.model}{', plane ' + robot.plane if robot.planar else ''}]")
    con.print(f"pose: {poses} (deg)   d = ({', '.join(f'{x:g}' for x in d)})")
    if res.lost is not None:
        many = len(res.lost) > 1
        con.print(f"worst case over every set of {lose} lost cable{'s' if many else ''} (of "
                  f"{robot.m}): cable{'s' if many else ''} {' and '.join(map(str, res.lost))}"
                  f" lost (a lost cable carries 0 N)")
    if res.value is None:
        con.print(f"WEC ({what}): none -- status {res.status.value}: no cable tensions within "
                  f"bounds satisfy the query")
    else:
        con.print(f"WEC ({what}): {fmt(res.value, DIGITS)} {res.unit}   status {res.status.value}, "
                  f"solver {res.solver}")
    if res.singular:
        con.print(f"note: singular pose: the structure matrix has rank {res.rank} < "
                  f"{min(robot.n, robot.m)}")
    elif res.underactuated:
        con.print(f"note: underactuated robot ({robot.m} cables for {robot.n} dofs)")
    if res.tensions is not None:
        t = Table(show_header=True, header_style="bold", box=None)
        for col in ("cable", "anchor", "attachment", "tension (N)", "bounds (N)"):
            t.add_column(col, justify="right")
        for i in range(robot.m):
            t.add_row(str(i + 1), "(" + ", ".join(f"{x:g}" for x in robot.anchors[i]) + ")",
                      "(" + ", ".join(f"{x:g}" for x in robot.attachments[i]) + ")",
                      "lost" if res.lost and i + 1 in res.lost else fmt(res.tensions[i], DIGITS),
                      f"{q.t_min[i]:g}..{q.t_max[i]:g}")
        con.print(t)
        comps = "  ".join(f"{n}={fmt(v + 0.0, DIGITS)}" for n, v in
                          zip(q.names, np.round(res.components, 12), strict=True))
        con.print(f"wrench in the direction frame: {comps}")
