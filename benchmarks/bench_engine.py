"""Benchmark: the exact engine (``evaluate(..., solver="engine")``) against a per-LP HiGHS loop.

Every case runs both on identical inputs in this one process (the engine after a warm-up, so JIT
compilation is not counted) and prints throughput, the ratio to HiGHS, the worst disagreement on
the HiGHS sample (relative and absolute, and status mismatches), how many cases the engine handed
to HiGHS, and whether the issue's target is met. The streaming case runs in a fresh subprocess to
measure its peak resident memory.

    python benchmarks/bench_engine.py            # full run (about a minute)
    python benchmarks/bench_engine.py --quick    # smaller samples

Speed depends on the machine being otherwise idle: the load average is printed first.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from cablewec import evaluate, load_robot, make_query
from cablewec.evaluation.result import BY_HIGHS, OPTIMAL
from cablewec.solvers.extremes import min_wec, sphere_samples

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples"
ROWS = []


def workspace_poses(robot, P, rng, half=0.6):
    if robot.planar:
        return np.column_stack([rng.uniform(-half, half, (P, 2)), np.zeros(P)])
    return np.column_stack([rng.uniform(-half, half, (P, 3)), np.zeros((P, 3))])


def best_time(fn, reps):
    ts = []
    out = None
    for _ in range(reps):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return min(ts), out


def disagreement(a, b):
    """Worst relative and absolute difference where both are optimal, and status mismatches."""
    mism = int(np.sum(a.status != b.status))
    ok = (a.status == OPTIMAL) & (b.status == OPTIMAL)
    if not ok.any():
        return 0.0, 0.0, mism
    d = np.abs(a.values[ok] - b.values[ok])
    rel = d / np.maximum(np.abs(b.values[ok]), 1e-300)
    return float(np.max(np.where(np.abs(b.values[ok]) > 1.0, rel, 0.0))), float(d.max()), mism


def report(name, count, seconds, highs_per_lp, dis, handed, target_rate=None, target_ratio=None,
           target_seconds=None):
    rate = count / seconds
    ratio = (1.0 / highs_per_lp) and rate * highs_per_lp
    met = []
    if target_rate is not None:
        met.append(rate >= target_rate)
    if target_ratio is not None:
        met.append(ratio >= target_ratio)
    if target_seconds is not None:
        met.append(seconds <= target_seconds)
    tgt = ", ".join(filter(None, [
        f">= {target_rate:.0e}/s" if target_rate else "",
        f">= {target_ratio:g}x" if target_ratio else "",
        f"< {target_seconds * 1e3:g} ms" if target_seconds else ""]))
    ok = "MET" if all(met) else "NOT MET"
    print(f"{name}\n    {count} WEC in {seconds * 1e3:.2f} ms: {rate:.3e} WEC/s; HiGHS "
          f"{highs_per_lp * 1e3:.3f} ms/LP; ratio {ratio:.0f}x\n    worst disagreement rel "
          f"{dis[0]:.1e} abs {dis[1]:.1e}, status mismatches {dis[2]}; handed to HiGHS "
          f"{handed}\n    target {tgt}: {ok}", flush=True)
    ROWS.append((name, rate, ratio, dis, ok))


def case_map(label, path, direction, P, nh, rng, target_rate, target_ratio, **qargs):
    robot = load_robot(EX / path)
    q = make_query(robot, direction=direction, **qargs)
    poses = workspace_poses(robot, P, rng)
    evaluate(robot, poses[:2000], q, solver="engine")  # warm-up (compilation, threads)
    secs, batch = best_time(lambda: evaluate(robot, poses, q, solver="engine"), 3)
    t = time.perf_counter()
    ref = evaluate(robot, poses[:nh], q, solver="highs")
    per_lp = (time.perf_counter() - t) / nh
    sub = evaluate(robot, poses[:nh], q, solver="engine")
    report(label, P, secs, per_lp, disagreement(sub, ref), int(np.sum(batch.solver == BY_HIGHS)),
           target_rate, target_ratio)


def case_directions(label, path, pose, D, nh, target_seconds, rng):
    """One pose, D directions given as people give them (planar angles, spatial vectors)."""
    robot = load_robot(EX / path)
    q = make_query(robot)
    pose = np.asarray([pose], float)
    dirs = (np.radians(np.arange(D) * (360.0 / D)) if robot.planar else sphere_samples(D))
    evaluate(robot, pose, q, directions=dirs, solver="engine")
    secs, batch = best_time(lambda: evaluate(robot, pose, q, directions=dirs, solver="engine"),
                            200)
    t = time.perf_counter()
    ref = evaluate(robot, pose, q, directions=dirs[:nh], solver="highs")
    per_lp = (time.perf_counter() - t) / nh
    sub = evaluate(robot, pose, q, directions=dirs[:nh], solver="engine")
    report(label, D, secs, per_lp, disagreement(sub, ref), int(np.sum(batch.solver == BY_HIGHS)),
           target_seconds=target_seconds)


def case_min_wec(P, nh, rng):
    robot = load_robot(EX / "spatial_8.toml")
    poses = workspace_poses(robot, P, rng, half=0.5)
    min_wec(robot, poses[:100])
    secs, res = best_time(lambda: min_wec(robot, poses), 3)
    # check: the HiGHS WEC along the reported direction equals the minimum
    q = make_query(robot)
    ok = np.flatnonzero(res.status == OPTIMAL)[:nh]
    t = time.perf_counter()
    att = np.array([evaluate(robot, poses[p:p + 1], q, directions=res.direction[p:p + 1],
                             solver="highs").values[0, 0] for p in ok])
    per_lp = (time.perf_counter() - t) / max(len(ok), 1)
    d = np.abs(att - res.value[ok])
    rel = float(np.max(d / np.abs(res.value[ok]))) if ok.size else 0.0
    rate = P / secs
    met = "MET" if rate >= 2e4 else "NOT MET"
    print(f"min over all directions, spatial 8 (exact)\n    {P} poses in {secs * 1e3:.1f} ms: "
          f"{rate:.3e} poses/s (HiGHS has no equivalent; one LP along the result's direction: "
          f"{per_lp * 1e3:.3f} ms)\n    attained by HiGHS along the direction: worst rel "
          f"{rel:.1e} abs {float(d.max()) if d.size else 0.0:.1e} over {ok.size} poses\n"
          f"    target >= 2e4 poses/s: {met}", flush=True)
    ROWS.append(("min_wec spatial 8", rate, None, (rel, 0, 0), met))


STREAM = r"""
import resource, sys, time
import numpy as np
from cablewec import load_robot, make_query
from cablewec import evaluate
P = int(sys.argv[1])
robot = load_robot(sys.argv[2])
q = make_query(robot)
side = int(np.ceil(np.sqrt(P)))
g = np.linspace(-0.8, 0.8, side)
poses = np.empty((P, 3))
poses[:, 0] = np.repeat(g, side)[:P]
poses[:, 1] = np.tile(g, side)[:P]
poses[:, 2] = 0.0
evaluate(robot, poses[:1000], q, solver="engine")
t = time.perf_counter()
b = evaluate(robot, poses, q, chunk_size=65536, solver="engine")
dt = time.perf_counter() - t
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
print(f"{dt:.3f} {rss:.1f} {int((b.status == 0).sum())}")
"""


def case_stream(P):
    out = subprocess.run([sys.executable, "-c", STREAM, str(P), str(EX / "planar_crossed.toml")],
                         capture_output=True, text=True, check=True).stdout.split()
    dt, rss, nopt = float(out[0]), float(out[1]), int(out[2])
    met = "MET" if rss < 1024 else "NOT MET"
    print(f"stream a {P:.0e}-pose planar map (chunked evaluate, fresh process)\n    {dt:.1f} s "
          f"({P / dt:.3e} WEC/s), {nopt} optimal; peak RSS {rss:.0f} MiB (poses "
          f"{P * 24 / 2**20:.0f} MiB + values/status {P * 10 / 2**20:.0f} MiB of it)\n"
          f"    target peak < 1 GiB: {met}", flush=True)
    ROWS.append(("stream 1e7 planar", P / dt, None, (0, 0, 0), met))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller samples")
    ap.add_argument("--highs", type=int, default=None, help="LPs in each HiGHS sample")
    ap.add_argument("--no-stream", action="store_true", help="skip the 1e7-pose streaming case")
    a = ap.parse_args(argv)
    k = 10 if a.quick else 1
    nh = a.highs or (300 if a.quick else 600)
    rng = np.random.default_rng(0)
    from numba import get_num_threads
    print(f"cores {os.cpu_count()}, numba threads {get_num_threads()}, load average "
          f"{os.getloadavg()[0]:.2f} (speed figures need an idle machine)\n")
    case_map("planar 4 cables crossed, one direction (+x), all else fixed", "planar_crossed.toml",
             "+x", 2_000_000 // k, nh, rng, 2e6, 2000)
    case_map("spatial 8 cables, one direction (rz:-90, paper Fig. 8a), all else fixed",
             "spatial_8.toml", "rz:-90", 600_000 // k, nh, rng, 3e5, 300)
    case_map("suspended 4 cables, Eq. 9 (bound f_o=0:5, t fixed 0)", "suspended_4.toml", "+x",
             2_000_000 // k, nh, rng, 1e6, None, bound={"f_o": (0.0, 5.0)})
    case_directions("one planar pose (crossed, P(-0.3,-0.3)), 360 directions",
                    "planar_crossed.toml", [-0.3, -0.3, 0.0], 360, 360, 1e-3, rng)
    case_directions("one spatial pose (8 cables, P(0.2,0.4,0)), 1000 directions",
                    "spatial_8.toml", [0.2, 0.4, 0.0, 0, 0, 0], 1000, nh, 1e-3, rng)
    case_min_wec(100_000 // k, min(nh, 200), rng)
    if not a.no_stream:
        case_stream(10_000_000 // (10 if a.quick else 1))
    print(f"\nload average at the end {os.getloadavg()[0]:.2f}")
    failed = [r[0] for r in ROWS if r[4] != "MET"]
    print("all targets met" if not failed else "targets not met: " + "; ".join(failed))


if __name__ == "__main__":
    main()
