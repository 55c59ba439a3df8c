"""Benchmark: sizes, times and memory of the engine (the table of ``docs/limits.md``).

Engine time per LP against a per-LP HiGHS loop on the same inputs, for generic robots with 2 to
32 cables (all-fixed and mixed queries, one direction and 20), the share of cases handed to HiGHS
and the disagreements on the HiGHS sample; then the memory of one ``evaluate`` call (growth of
the peak RSS, a fresh process each). The robots and queries are drawn by the generators of
``tests/adversarial_cases.py`` (fixed seeds).

    python benchmarks/bench_limits.py            # a few minutes

Speed depends on the machine being otherwise idle.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import _paths  # noqa: F401  (the repository root on sys.path: benchmarks/_paths.py says why)
import numpy as np

from cablewec._base import tolerances as tol
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import BY_HIGHS, OPTIMAL
from cablewec.model.query import rotate_rows
from cablewec.model.wrench_matrix import wrench_matrix
from cablewec.solvers.highs import solve_frame_lp
from tests import adversarial_cases as A

ROOT = Path(__file__).resolve().parents[1]

_MEMORY_PROBE = """
import sys, time
import numpy as np
from tests import adversarial_cases as A  # run with the repository root as the working directory
from cablewec.evaluation.evaluate import evaluate
planar, m, P, kind = {planar!r}, {m!r}, {P!r}, {kind!r}
rng = np.random.default_rng(m)
robot, _ = A._finish_robot(rng, planar, *A._layout(rng, planar, m, 1.0),
                           tension=(np.ones(m), 50 * np.ones(m)), gravity=False)
q, _ = A._query(rng, robot, kind=kind)
poses = A._random_poses(rng, robot, P, 1.0)
evaluate(robot, poses[:8], q, solver="engine")  # compile / load the kernels

def rss(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) / 1024.0

with open("/proc/self/clear_refs", "w") as f:  # reset the peak (VmHWM) to the current RSS
    f.write("5")
before = rss("VmRSS:")
t0 = time.perf_counter()
b = evaluate(robot, poses, q, solver="engine")
dt = time.perf_counter() - t0
print(dt, rss("VmHWM:") - before, int(np.sum(b.solver == 1)))
"""


def limits(highs_sample: int = 60) -> str:
    """Engine time per LP against a per-LP HiGHS loop on the same inputs, for 2 .. 32 cables,
    the share handed to HiGHS, and the memory of one chunk of poses (a fresh process each)."""
    lines = ["engine vs per-LP HiGHS loop on the same inputs, generic robots; 'differ' counts "
             "status or value disagreements on the HiGHS sample",
             f"{'model':8s} {'m':>3s} {'query':6s} {'dirs':>4s} {'poses':>6s} "
             f"{'engine us/LP':>13s} {'HiGHS us/LP':>12s} {'ratio':>7s} {'to HiGHS':>9s} "
             f"{'differ':>6s}"]
    runs = [(planar, m, kind, 1) for planar in (True, False)
            for m in (2, 3, 4, 6, 8, 12, 16, 20, 24, 32) for kind in ("zero", "mixed")]
    runs += [(False, m, "zero", 20) for m in (8, 16, 24, 32)]
    for planar, m, kind, D in runs:
        n = 3 if planar else 6
        if kind == "zero" and m < n:
            continue
        rng = np.random.default_rng(1000 * planar + m + D)
        robot, _ = A._finish_robot(rng, planar, *A._layout(rng, planar, m, 1.0),
                                 tension=(np.ones(m), 50 * np.ones(m)), gravity=False)
        q, _ = A._query(rng, robot, kind=kind)
        P = (4000 if m <= 16 else 1000) // D
        poses = A._random_poses(rng, robot, P, 1.0)
        frames = A._random_frames(rng, robot, D)
        evaluate(robot, poses[:8], q, directions=frames, solver="engine")
        t0 = time.perf_counter()
        b = evaluate(robot, poses, q, directions=frames, solver="engine")
        te = (time.perf_counter() - t0) / (P * D)
        k = max(1, highs_sample // D)
        W = wrench_matrix(robot, poses[:k], extra_wrench=q.extra_wrench, strict=False)
        differ = 0
        t0 = time.perf_counter()
        for p in range(k):
            for d in range(D):
                st_, v, _ = solve_frame_lp(rotate_rows(frames[d], W[p]), q.kind, q.lo, q.hi,
                                           q.t_min, q.t_max)
                if st_ != b.status[p, d] or (st_ == OPTIMAL and abs(v - b.values[p, d]) > max(
                        tol.AGREEMENT_ATOL, tol.AGREEMENT_RTOL * abs(v))):
                    differ += 1
        th = (time.perf_counter() - t0) / (k * D)
        hand = float(np.mean(b.solver == BY_HIGHS))
        lines.append(f"{robot.model:8s} {m:3d} {kind:6s} {D:4d} {P:6d} {1e6 * te:13.1f} "
                     f"{1e6 * th:12.1f} {th / te:7.1f} {100 * hand:8.2f}% {differ:6d}")
    lines.append("memory of one evaluate() call (growth of the peak RSS, fresh process)")
    env = dict(os.environ)
    for planar, m, P, kind in ((False, 8, 65536, "zero"), (False, 16, 65536, "zero"),
                               (False, 16, 262144, "zero"), (False, 32, 65536, "zero"),
                               (False, 16, 65536, "mixed"), (True, 16, 65536, "zero")):
        code = _MEMORY_PROBE.format(planar=planar, m=m, P=P, kind=kind)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, timeout=1200, cwd=ROOT)  # "-c": the cwd is on sys.path
        if out.returncode != 0:
            lines.append(f"  {'planar' if planar else 'spatial'} m={m} P={P}: failed "
                         f"{out.stderr.strip().splitlines()[-1:]}")
            continue
        dt, mb, hand = out.stdout.split()
        lines.append(f"  {'planar' if planar else 'spatial':8s} m={m:2d} {kind:5s} P={P:6d}: "
                     f"{float(dt):6.2f} s, +{float(mb):7.1f} MiB, {hand} handed to HiGHS")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--highs", type=int, default=60, help="LPs in each HiGHS sample")
    a = ap.parse_args(argv)
    print(limits(a.highs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
