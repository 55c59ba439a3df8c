"""Benchmark: layout search (``cablewec optimise``, issue 13 targets).

* Exhaustive topology search of the paper's spatial 8-cable robot -- all 8! = 40320
  cable-to-anchor assignments -- over a 10^3-pose task (``examples/tasks/spatial_8_topology.toml``:
  1 N along every direction over a 0.6 m cube): target <= 10 min on 2 cores; also on a 2-worker
  Dask ``LocalCluster`` when ``distributed`` is installed (``--cluster``).
* Beside it, what a per-layout HiGHS loop would take: the engine's time to score one layout
  everywhere, and a HiGHS LP loop over 100 sampled directions per pose for one layout on a sample
  of poses (an upper bound of the exact all-direction minimum, which HiGHS cannot compute),
  extrapolated to 40320 layouts x 1000 poses.
* Planar topology for a torque requirement, straight start: the best found vs the crossed layout.
* Suspended anchors (CMA-ES, ``examples/tasks/suspended_anchors.toml``): best vs start vs the best
  of 200 random layouts drawn in the same boxes.

Run:  python benchmarks/bench_optimise.py [--cluster] [--skip-spatial]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cablewec import load_robot, load_task
from cablewec.analyses.check import check, region_poses
from cablewec.analyses.directions import sphere_directions
from cablewec.analyses.layout_score import LayoutScorer
from cablewec.analyses.optimise import optimise
from cablewec.evaluation.evaluate import evaluate
from cablewec.model.query import make_query

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TASKS = EXAMPLES / "tasks"


def spatial(cluster: bool) -> None:
    robot = load_robot(EXAMPLES / "spatial_8.toml")
    task = load_task(TASKS / "spatial_8_topology.toml")
    space = task.design.resolve(robot)
    check(robot, task)  # the kernels loaded once
    t0 = time.perf_counter()
    res = optimise(robot, task, space)
    secs = time.perf_counter() - t0
    t = res.topologies
    print(f"spatial 8 cables, exhaustive topology, {t['count']} assignments x "
          f"{res.best_check.region.size} poses: {secs:.1f} s (target <= 600 s: "
          f"{'met' if secs <= 600 else 'NOT met'}); {t['evaluated']} scored everywhere, "
          f"{t['pruned']} skipped by their bound")
    print(f"  start worst margin {float(np.min(res.start_check.worst_margin)):.6g}, best "
          f"{float(np.min(res.best_check.worst_margin)):.6g}, anchor order "
          f"{[i + 1 for i in res.best_candidate.order]}")
    sc = LayoutScorer(task, region_poses(robot, task).poses, objective="margin")
    t0 = time.perf_counter()
    sc.score(robot)
    one = time.perf_counter() - t0
    print(f"  one layout scored everywhere by the engine: {1e3 * one:.1f} ms -> "
          f"{one * t['count']:.0f} s for all without the bound")
    rng = np.random.default_rng(5)
    pick = rng.choice(res.best_check.region.size, size=5, replace=False)
    poses = res.best_check.region.poses[pick, 0]
    t0 = time.perf_counter()
    evaluate(robot, poses, make_query(robot), directions=sphere_directions(100), solver="highs")
    per_pose = (time.perf_counter() - t0) / poses.shape[0]
    loop = per_pose * res.best_check.region.size * t["count"]
    print(f"  HiGHS loop, 100 sampled directions per pose: {1e3 * per_pose:.0f} ms per pose -> "
          f"{loop / 86400:.1f} days for every layout everywhere; ratio {loop / secs:.0f}x")
    if cluster:
        try:
            from distributed import Client, LocalCluster

            from cablewec.evaluation.distribute import runner
        except ImportError as e:
            print(f"  (no 2-worker cluster: {e})")
            return
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None) as lc, Client(lc):
            with runner(scheduler=lc.scheduler_address) as r:
                t0 = time.perf_counter()
                again = optimise(robot, task, space, runner=r)
                cs = time.perf_counter() - t0
        same = all(np.array_equal(v, again.history[k], equal_nan=v.dtype.kind == "f")
                   for k, v in res.history.items())
        print(f"  on a 2-worker LocalCluster: {cs:.1f} s ({secs / cs:.2f}x in-process); "
              f"history identical: {same}")


def planar() -> None:
    straight = load_robot(EXAMPLES / "planar_straight.toml")
    crossed = load_robot(EXAMPLES / "planar_crossed.toml")
    task = load_task(TASKS / "planar_topology.toml")
    t0 = time.perf_counter()
    res = optimise(straight, task, task.design.resolve(straight))
    secs = time.perf_counter() - t0
    c = float(np.min(check(crossed, task).worst_margin))
    b = float(np.min(res.best_check.worst_margin))
    print(f"planar topology (torque and force), from straight: best worst margin {b:.6g}, "
          f"crossed {c:.6g}, start {float(np.min(res.start_check.worst_margin)):.6g} "
          f"({'at least as good as crossed' if b >= c - 1e-9 * abs(c) else 'WORSE than crossed'})"
          f"; {secs:.1f} s")


def suspended() -> None:
    robot = load_robot(EXAMPLES / "suspended_3a.toml")
    task = load_task(TASKS / "suspended_anchors.toml")
    space = task.design.resolve(robot)
    t0 = time.perf_counter()
    res = optimise(robot, task, space)
    secs = time.perf_counter() - t0
    sc = LayoutScorer(task, region_poses(robot, task).poses, objective="margin")
    rng = np.random.default_rng(2024)
    rand = max(sc.score(space.decode(robot, rng.uniform(0, 1, space.dimension))).score
               for _ in range(200))
    print(f"suspended 3 cables, anchors by CMA-ES ({res.evaluations} evaluations, {secs:.1f} s):"
          f" best {res.best_score:.6g}, start {res.start_score:.6g}, best of 200 random "
          f"{rand:.6g} ({'beats both' if res.best_score > max(rand, res.start_score) else 'NO'})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cluster", action="store_true", help="also on a 2-worker LocalCluster")
    ap.add_argument("--skip-spatial", action="store_true")
    a = ap.parse_args()
    planar()
    suspended()
    if not a.skip_spatial:
        spatial(a.cluster)


if __name__ == "__main__":
    main()
