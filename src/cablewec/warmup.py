"""Compile every kernel a command can need, once, into numba's on-disk cache (issue 15).

``pip install -e .`` runs this at the end of the install (``build_support/backend.py``), so that
the first command a user types loads compiled code instead of waiting for the compiler; it can be
run again by hand, e.g. after pointing ``NUMBA_CACHE_DIR`` somewhere new or on a read-only
install whose cache lives in a user directory::

    python -m cablewec.warmup            # minutes when the cache is empty; seconds when warm

How long it takes, measured: docs/startup.md.

It runs small jobs of every kind through the engine (``solver="engine"``), one per compiled
signature: the paper-default queries (planar fused, spatial, one pose with many directions, many
poses with one), the bounded and free queries of the tiny-LP simplex (and its ``m < n`` route),
with and without tensions, the exact extremes over all directions (planar and spatial, force and
torque), a robot with pulleys (wrench matrices given), and the statically feasible
workspace. The kernels are compiled from the argument types
alone (``_kernels.entry`` makes every input C-contiguous and writable), so these few calls cover
what any robot file and command line reach; ``tests/test_warmup.py`` checks that the README's
commands compile nothing new afterwards.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np


def _robots():
    """A planar 4-cable robot, planar suspended ones with 2 cables (m < n) and 4 cables under
    gravity, and a spatial 8-cable robot, shaped like the paper's and written here so that the
    warm-up does not depend on the examples folder (absent from a wheel install)."""
    from cablewec.model.robot import Robot

    crossed = Robot(model="planar", plane="xy", anchors=[[-1, -1], [1, -1], [1, 1], [-1, 1]],
                    attachments=[[0.2, -0.1], [-0.2, -0.1], [-0.2, 0.1], [0.2, 0.1]],
                    t_min=5, t_max=100)
    susp2 = Robot(model="planar", plane="xz", anchors=[[-1, 1], [1, 1]],
                  attachments=[[0, 0], [0, 0]], t_min=1, t_max=100, mass=1.0, gravity=9.81)
    susp4 = Robot(model="planar", plane="xz", anchors=[[-1, 1], [1, 1], [-1, 1], [1, 1]],
                  attachments=[[-0.1, 0.05], [0.1, 0.05], [-0.1, -0.05], [0.1, -0.05]],
                  t_min=1, t_max=100, mass=1.0, gravity=9.81)
    a = [[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1],
         [-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1]]
    b = [[0.1 * x for x in p] for p in a]
    spatial = Robot(model="spatial", anchors=a, attachments=b, t_min=5, t_max=100)
    return crossed, susp2, susp4, spatial


def jobs():
    """``(label, callable)`` pairs, each a small job that compiles (or loads) some kernels."""
    from cablewec.analyses.workspace import membership
    from cablewec.evaluation.evaluate import evaluate
    from cablewec.model.query import make_query
    from cablewec.solvers.extremes import max_wec, min_wec

    crossed, susp2, susp4, spatial = _robots()
    rng = np.random.default_rng(0)

    def poses(robot, P):
        if robot.planar:
            return np.column_stack([rng.uniform(-0.3, 0.3, (P, 2)), np.zeros(P)])
        return np.column_stack([rng.uniform(-0.3, 0.3, (P, 3)), np.zeros((P, 3))])

    def run(robot, query, P, D=None, tensions=False):
        dirs = None
        if D is not None:
            ang = np.linspace(0, 2 * np.pi, D, endpoint=False)
            dirs = (np.column_stack([np.cos(ang), np.sin(ang)]) if robot.planar else
                    np.column_stack([np.cos(ang), np.sin(ang), 0.3 * np.ones(D)]))
        return lambda: evaluate(robot, poses(robot, P), query, directions=dirs, solver="engine",
                                tensions=tensions)

    out = []
    for robot in (crossed, spatial):
        kind = "planar" if robot.planar else "spatial"
        for objective in ("force", "torque"):
            q = make_query(robot, objective=objective)
            out += [(f"{kind} {objective}, many poses", run(robot, q, 64)),
                    (f"{kind} {objective}, tensions", run(robot, q, 2, tensions=True)),
                    (f"{kind} {objective}, many directions", run(robot, q, 1, 64))]
            out += [(f"{kind} {objective}, exact minimum",
                     lambda r=robot, o=objective: min_wec(r, poses(r, 4), objective=o)),
                    (f"{kind} {objective}, exact maximum",
                     lambda r=robot, o=objective: max_wec(r, poses(r, 4), objective=o))]
        free = "t" if robot.planar else "t_o1"
        bq = make_query(robot, bound={"f_o" if robot.planar else "f_o1": (0.0, 5.0)})
        fq = make_query(robot, free=[free])
        out += [(f"{kind} bounded", run(robot, bq, 64)),
                (f"{kind} bounded, tensions", run(robot, bq, 2, tensions=True)),
                (f"{kind} bounded, many directions", run(robot, bq, 1, 64)),
                (f"{kind} free", run(robot, fq, 64))]
    # A robot with pulleys hands the engine its wrench matrices (as the engine's retries do):
    # the tiny LP then rotates given W's into the direction frame (frame_rows_batch) instead
    # of building them from the poses. One signature whatever the robot.
    axes = np.zeros((spatial.m, 3))
    axes[:, 2] = 1.0
    pulleyed = dataclasses.replace(spatial, pulley_radius=0.05, pulley_axis=axes)
    out += [("spatial with pulleys, bounded",
             run(pulleyed, make_query(pulleyed, bound={"f_o1": (0.0, 5.0)}), 16))]
    for robot in (susp2, susp4):
        q9 = make_query(robot, bound={"f_o": (0.0, 5.0)})
        out += [(f"suspended {robot.m} Eq. 9", run(robot, q9, 64)),
                (f"suspended {robot.m} Eq. 9, tensions", run(robot, q9, 2, tensions=True)),
                (f"suspended {robot.m} torque free", run(robot, make_query(robot, free=["t"]), 64)),
                (f"suspended {robot.m} statically feasible workspace",
                 lambda r=robot: membership(r, poses(r, 64), kind="sfw", solver="engine"))]
    return out


def warm(*, verbose: bool = True) -> float:
    """Run every job of :func:`jobs`; returns the seconds taken."""
    t0 = time.perf_counter()
    todo = jobs()
    for i, (label, job) in enumerate(todo, 1):
        t = time.perf_counter()
        job()
        if verbose:
            print(f"cablewec warm-up {i:2d}/{len(todo)} {label}: {time.perf_counter() - t:.1f} s",
                  file=sys.stderr, flush=True)
    return time.perf_counter() - t0


def main() -> int:
    seconds = warm(verbose="--quiet" not in sys.argv[1:])
    print(f"cablewec warm-up: compiled kernels cached in {seconds:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
