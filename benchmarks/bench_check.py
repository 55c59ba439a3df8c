"""Benchmark: ``check`` with 10^5 poses and one all-direction requirement on the paper's spatial
8-cable robot (issue 13 target: <= 10 s), beside a per-LP HiGHS loop on a sample.

The requirement is ``directions = "all"``: the exact minimum over every direction of the WEC
(every other component at 0), computed from the facets of the available wrench set -- no LP and
no direction sampling. HiGHS cannot compute that minimum; what a user of an LP loop does instead
is sample directions and take the smallest WEC (an upper bound of the exact minimum). The
benchmark times that loop (``--directions`` sampled on the sphere, one HiGHS LP each) on
``--sample`` poses, extrapolates it to the whole region, prints the ratio, and checks that no
sampled value is below the exact minimum (beyond 1e-9 relative).

Run:  python benchmarks/bench_check.py [--points 100000] [--sample 10] [--directions 100]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from cablewec import load_robot
from cablewec.analyses.check import check
from cablewec.analyses.directions import sphere_directions
from cablewec.evaluation.evaluate import evaluate
from cablewec.io.task_file import task_from_dict
from cablewec.model.query import make_query

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--sample", type=int, default=10)
    ap.add_argument("--directions", type=int, default=100)
    ap.add_argument("--lose", type=int, default=0)
    a = ap.parse_args()
    robot = load_robot(EXAMPLES / "spatial_8.toml")
    side = max(2, round((a.points / 10) ** 0.5))
    grid = {"x": [-0.5, 0.5, side], "y": [-0.5, 0.5, side], "z": [-0.45, 0.45, 10]}
    task = task_from_dict({"robot_kind": "spatial", "region": {"grid": grid}, "requirement": [
        {"name": "1 N along any direction", "directions": "all", "min": 1.0}]},
        source="<bench>")
    small = task_from_dict({"robot_kind": "spatial", "region": {"grid": {
        "x": [0.0, 0.0, 1]}}, "requirement": [{"name": "w", "directions": "all", "min": 1.0}]},
        source="<warm-up>")
    t0 = time.perf_counter()
    check(robot, small)  # loads the compiled kernels once
    warm = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = check(robot, task, lose=a.lose)
    secs = time.perf_counter() - t0
    n = res.region.size
    req = res.requirements[0]
    print(f"check, spatial 8 cables, {n} poses, one 'all' requirement"
          + (f", lose {a.lose}" if a.lose else "") + f": {secs:.2f} s "
          f"({1e6 * secs / n:.1f} us per pose; target <= 10 s for 1e5: "
          f"{'met' if secs * 1e5 / n <= 10 else 'NOT met'}); kernel load {warm:.2f} s")
    print(f"  capable {100 * res.capable_fraction:.1f} %, statuses "
          f"{np.bincount(req.status, minlength=4).tolist()} (optimal, infeasible, invalid, "
          f"error)")
    # the HiGHS loop a user would write: sampled directions, one LP each
    rng = np.random.default_rng(13)
    ok = np.flatnonzero(req.status == 0)
    pick = rng.choice(ok, size=min(a.sample, ok.size), replace=False)
    poses = res.region.poses[pick, 0]
    dirs = sphere_directions(a.directions)
    q = make_query(robot)
    t0 = time.perf_counter()
    b = evaluate(robot, poses, q, directions=dirs, solver="highs")
    hs = time.perf_counter() - t0
    per_pose = hs / poses.shape[0]
    sampled_min = np.nanmin(b.values, axis=1)
    exact = req.values[pick]
    below = np.max((exact - sampled_min) / np.maximum(1.0, np.abs(exact)))
    print(f"  HiGHS loop, {a.directions} sampled directions per pose, on {poses.shape[0]} "
          f"poses: {1e3 * per_pose:.0f} ms per pose -> {per_pose * n:.0f} s for the region; "
          f"ratio {per_pose * n / secs:.0f}x (and the sample is only an upper bound)")
    print(f"  sampled min - exact min over the sample: min {np.min(sampled_min - exact):.3g} N"
          f" (never below 0 beyond rounding: worst {max(below, 0.0):.1e} relative), mean gap "
          f"{np.mean(sampled_min - exact):.3g} N")
    assert below <= 1e-9, "a sampled direction is below the exact minimum"
    assert math.isfinite(secs)


if __name__ == "__main__":
    main()
