"""The engine's speed on a robot with swivel pulleys (docs/pulleys.md): WEC per second on
examples/spatial_8.toml and examples/spatial_8_pulleys.toml (the same robot with 5 cm pulleys),
the same poses and queries, best of three runs after a warm-up; the exact minimum over all
directions too. Usage: ``python benchmarks/bench_pulleys.py [--poses 20000]``."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cablewec import evaluate, load_robot, make_query
from cablewec.solvers.extremes import min_wec

ROOT = Path(__file__).resolve().parents[1]


def best_pair(fa, fb, repeat=5) -> tuple[float, float]:
    """Best times of ``fa`` and ``fb``, run in turn (the machine's load hits both alike)."""
    fa()
    fb()
    ta, tb = [], []
    for _ in range(repeat):
        for f, t in ((fa, ta), (fb, tb)):
            t0 = time.perf_counter()
            f()
            t.append(time.perf_counter() - t0)
    return min(ta), min(tb)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=20000)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    P = args.poses
    poses = np.column_stack([rng.uniform(-0.4, 0.4, (P, 3)), rng.uniform(-0.1, 0.1, (P, 3))])
    robots = {"point anchors": load_robot(ROOT / "examples/spatial_8.toml"),
              "pulleys": load_robot(ROOT / "examples/spatial_8_pulleys.toml")}
    dirs = rng.normal(size=(100, 3))

    def cases(robot):
        fixed = make_query(robot, direction="+z")
        bounded = make_query(robot, direction="+x", bound={"f_o2": (-1.0, 1.0)})
        return {
            "all fixed, +z": (lambda: evaluate(robot, poses, fixed, solver="engine"), P),
            "f_o2 bounded, +x": (lambda: evaluate(robot, poses, bounded, solver="engine"), P),
            "100 directions": (lambda: evaluate(robot, poses[:P // 50], fixed, directions=dirs,
                                                solver="engine"), (P // 50) * 100),
            "exact min, all directions": (lambda: min_wec(robot, poses[:P // 10]), P // 10),
        }

    point, pulley = (cases(robots[k]) for k in ("point anchors", "pulleys"))
    print(f"{'case':28s} {'point anchors':>14s} {'pulleys':>14s} {'ratio':>7s}   (WEC/s)")
    for name, (fa, lps) in point.items():
        ta, tb = best_pair(fa, pulley[name][0])
        print(f"{name:28s} {lps / ta:14.3g} {lps / tb:14.3g} {ta / tb:7.2f}")


if __name__ == "__main__":
    main()
