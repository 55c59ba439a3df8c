"""Benchmark: the certified tiny-LP simplex (solvers/tiny_lp.py) against a per-LP HiGHS loop.

For each case, on the same wrench matrices in one run: LPs per second of the tiny-LP kernel (on the
full pose set and on the HiGHS subset), LPs per second of ``solve_frame_lp`` (HiGHS through scipy)
on the subset, their ratio, the worst disagreement on the subset (status mismatches and relative
value difference), and how many answers the kernel left uncertified.

Cases: the paper's Eq. 9 on ``suspended_4`` over a grid of poses; the spatial 8-cable robot with
every component but the objective fixed; the same robot with 2 bounded and 1 free component.

Run:  python benchmarks/bench_tiny_lp.py [--poses 250000] [--highs 2000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numba
import numpy as np

from cablewec import load_robot
from cablewec.evaluation.result import OPTIMAL
from cablewec.model.query import frame_rows, make_query
from cablewec.model.wrench_matrix import wrench_matrix
from cablewec.solvers.highs import solve_frame_lp
from cablewec.solvers.tiny_lp import solve_tiny_lps

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def planar_grid(count: int) -> np.ndarray:
    k = max(2, int(round(np.sqrt(count))))
    x = np.linspace(-0.95, 0.95, k)
    X, Z = np.meshgrid(x, x)
    return np.column_stack([X.ravel(), Z.ravel(), np.zeros(X.size)])


def spatial_poses(count: int, rng) -> np.ndarray:
    pos = rng.uniform(-0.6, 0.6, (count, 3))
    ang = rng.uniform(-0.3, 0.3, (count, 3))
    return np.column_stack([pos, ang])


def best_time(fn, repeat: int) -> tuple[float, float]:
    """Best wall time and best process CPU time (all threads) of ``repeat`` calls."""
    wall = cpu = np.inf
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def run_case(label: str, robot, poses: np.ndarray, query, n_highs: int, repeat: int) -> None:
    M = frame_rows(wrench_matrix(robot, poses), query)
    solve_tiny_lps(M[:8], query)  # warm-up (JIT compile or cache load)
    P = M.shape[0]
    t_full, c_full = best_time(lambda: solve_tiny_lps(M, query), repeat)
    res = solve_tiny_lps(M, query)
    sub = M[:n_highs]
    t_sub, _ = best_time(lambda: solve_tiny_lps(sub, query), repeat)
    t0, c0 = time.perf_counter(), time.process_time()
    ref = [solve_frame_lp(Mp, query.kind, query.lo, query.hi, query.t_min, query.t_max)
           for Mp in sub]
    t_highs, c_highs = time.perf_counter() - t0, time.process_time() - c0
    st = np.array([r[0] for r in ref])
    val = np.array([r[1] for r in ref])
    cert = res.certified[: sub.shape[0]]
    mine_st = res.status[: sub.shape[0]]
    mine_val = res.values[: sub.shape[0]]
    mismatch = int(np.sum(cert & (mine_st != st)))
    both = cert & (st == OPTIMAL) & (mine_st == OPTIMAL)
    rel = np.abs(mine_val[both] - val[both]) / np.maximum(np.abs(val[both]), 1.0)
    worst = float(rel.max()) if rel.size else 0.0
    rate_full = P / t_full
    rate_sub = sub.shape[0] / t_sub
    rate_highs = sub.shape[0] / t_highs
    print(f"\n{label}  (n={robot.n}, m={robot.m}, k={query.k} fixed)")
    print(f"  tiny-LP  {P:>9d} LPs  {rate_full:12.0f} LP/s   ({1e6 / rate_full:.3f} us/LP)")
    print(f"  tiny-LP  {sub.shape[0]:>9d} LPs  {rate_sub:12.0f} LP/s   (HiGHS subset)")
    print(f"  HiGHS    {sub.shape[0]:>9d} LPs  {rate_highs:12.0f} LP/s   "
          f"({1e3 / rate_highs:.3f} ms/LP)")
    print(f"  ratio tiny-LP / HiGHS: {rate_full / rate_highs:10.0f}x (full set), "
          f"{rate_sub / rate_highs:.0f}x (subset)")
    cpu_tiny, cpu_highs = 1e6 * c_full / P, 1e6 * c_highs / sub.shape[0]
    print(f"  CPU time per LP (all threads): tiny-LP {cpu_tiny:.3f} us, HiGHS {cpu_highs:.1f} us, "
          f"ratio {cpu_highs / cpu_tiny:.0f}x")
    print(f"  subset: optimal {int(np.sum(st == OPTIMAL))}, status mismatches {mismatch}, "
          f"worst relative value difference {worst:.2e}")
    print(f"  uncertified: {int(np.sum(~res.certified))} of {P} "
          f"({100 * np.mean(~res.certified):.4f} %)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=250_000, help="poses per case (tiny-LP)")
    ap.add_argument("--highs", type=int, default=2000, help="poses per case also run by HiGHS")
    ap.add_argument("--repeat", type=int, default=5, help="timing repeats (best is kept)")
    args = ap.parse_args()
    rng = np.random.default_rng(20180215)
    print(f"numba threads: {numba.get_num_threads()}, load average {os.getloadavg()[0]:.2f} "
          f"(other processes on the machine distort wall-clock rates; CPU times less so)")

    robot = load_robot(EXAMPLES / "suspended_4.toml")
    q = make_query(robot, direction="+x", bound={"f_o": (0, 5)})
    poses = planar_grid(args.poses)
    rng.shuffle(poses)  # the HiGHS subset samples the whole grid
    run_case("Eq. 9, suspended_4, grid of poses", robot, poses, q, args.highs, args.repeat)

    robot = load_robot(EXAMPLES / "spatial_8.toml")
    poses = spatial_poses(args.poses, rng)
    q = make_query(robot, direction="-y")
    run_case("spatial_8, force along -y, all else fixed at 0", robot, poses, q, args.highs,
             args.repeat)
    q = make_query(robot, direction="+z", fix={"t_d": 0.0, "t_o1": 0.0},
                   bound={"f_o1": (-2.0, 2.0), "f_o2": (-1.0, np.inf)}, free=["t_o2"])
    run_case("spatial_8, force along +z, 2 bounded + 1 free", robot, poses, q, args.highs,
             args.repeat)
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
