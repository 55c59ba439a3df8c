"""Benchmark: a planar WEC map computed in this process, in a local pool of 2 processes
(``--workers 2``) and on a 2-worker Dask LocalCluster (``--scheduler``), beside a per-LP HiGHS
loop on a sample.

The map is the crossed planar robot's (paper section 3.1), the WEC along +y, over an ``N x N``
grid of ``x, y``. Each way computes the same chunks (``--chunk`` poses each) and must give the
same bytes (checked). The in-process engine already runs its kernels on every core (numba
threads), so the pool and the cluster can only win where that engine leaves cores idle; what they
add here is start-up (spawning the processes, loading the compiled kernels in each) and moving
each chunk's arrays back. Start-up is timed apart: the pool and the cluster are started, and their
kernels loaded by one small map, before the timed one.

Run:  python benchmarks/bench_distribute.py [--side 501] [--chunk 65536] [--sample 2000]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cablewec import load_robot
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.wec_map import wec_map
from cablewec.evaluation.distribute import runner
from cablewec.evaluation.evaluate import evaluate
from cablewec.model.query import make_query

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _timed(robot, grid, query, chunk, r):
    t0 = time.perf_counter()
    m = wec_map(robot, grid, query, chunk_size=chunk, runner=r, solver="engine")
    return time.perf_counter() - t0, m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=501)
    ap.add_argument("--chunk", type=int, default=65536)
    ap.add_argument("--sample", type=int, default=2000)
    a = ap.parse_args()
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    query = make_query(robot, direction="+y")
    grid = parse_grid(robot, [f"x=-1:1:{a.side}", f"y=-1:1:{a.side}"])
    small = parse_grid(robot, ["x=-1:1:3", "y=-1:1:3"])
    wec_map(robot, small, query, solver="engine")  # loads the kernels here
    serial, ref = _timed(robot, grid, query, a.chunk, None)
    n = grid.size
    print(f"map, planar crossed, {n} poses ({a.side} x {a.side}), chunks of {a.chunk}")
    print(f"  in this process   {serial:7.2f} s  ({1e6 * serial / n:.2f} us per pose)")
    for label, kw in (("--workers 2      ", {"workers": 2}),
                      ("Dask LocalCluster", {"scheduler": "local", "workers": 2})):
        t0 = time.perf_counter()
        with runner(**kw) as r:
            # start, load the kernels in every worker (9 chunks of 1 pose)
            wec_map(robot, small, query, solver="engine", runner=r, chunk_size=1)
            start = time.perf_counter() - t0
            secs, m = _timed(robot, grid, query, a.chunk, r)
        same = all(getattr(m.batch, k).tobytes() == getattr(ref.batch, k).tobytes()
                   for k in ("values", "status", "solver"))
        print(f"  {label} {secs:7.2f} s  ({secs / serial:.2f} x in-process time; start-up "
              f"{start:.2f} s apart; same bytes: {same})")
        assert same
    rng = np.random.default_rng(5)
    pick = rng.choice(n, size=min(a.sample, n), replace=False)
    poses = grid.poses()[pick]
    t0 = time.perf_counter()
    evaluate(robot, poses, query, solver="highs")
    per_lp = (time.perf_counter() - t0) / poses.shape[0]
    print(f"  HiGHS loop on {poses.shape[0]} sampled poses: {1e6 * per_lp:.0f} us per LP -> "
          f"{per_lp * n:.0f} s for the map, {per_lp * n / serial:.0f} x the in-process engine")


if __name__ == "__main__":
    main()
