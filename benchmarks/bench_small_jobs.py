"""Where HiGHS stops beating the engine: the small-job threshold of ``solver="auto"``.

``solver="auto"`` answers a job of at most ``SMALL_JOB_LPS`` LPs with HiGHS whole
(:mod:`cablewec.solvers.choice`), because in a fresh process HiGHS finishes a small job before the
engine's compiled code has loaded. This times, as real processes (the installed ``cablewec``
script, as a user types it), one ``cablewec wec`` and ``cablewec map`` over N poses (one
direction: N LPs) with ``--solver highs`` and with ``--solver engine``, medians of ``--repeat``
runs (the two solvers in turn, so the machine's load hits both alike), on three example robots
(planar and spatial, all else fixed, and the bounded Eq. 9 query), and prints the break-even::

    python benchmarks/bench_small_jobs.py [--repeat 3] [--sizes 1,50,100,200,400,800,1600]

The kernels' cache must be warm (``python -m cablewec.warmup``, run by the install; run here
first unless ``--no-warmup``): the threshold is for the installed product, not a first compile.
The result and the command are recorded in ``docs/small_jobs.md``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples"

#: (label, robot file, the map's grid flags for N poses, the query's flags).
CASES = [
    ("planar +x", "planar_crossed.toml", lambda n: ["-g", f"x=-0.4:0.4:{n}", "--pose", "0,0.1,0"],
     ["--direction", "+x"]),
    ("spatial -y", "spatial_8.toml", lambda n: ["-g", f"x=-0.4:0.4:{n}", "--pose", "0,0.1,0"],
     ["--direction", "-y"]),
    ("Eq. 9 bounded", "suspended_4.toml", lambda n: ["-g", f"x=-0.6:0.6:{n}", "--pose",
                                                     "0,0.2,0"],
     ["--direction", "+x", "--bound", "f_o=0:5"]),
]


def exe() -> list[str]:
    """The installed ``cablewec`` script (what a user runs), else ``python -m cablewec``."""
    found = shutil.which("cablewec")
    return [found] if found else [sys.executable, "-m", "cablewec"]


def command(case, n: int, solver: str) -> list[str]:
    _, robot, grid, query = case
    if n == 1:  # one LP: the wec command at the grid's first pose
        pose = grid(2)[3]
        return [*exe(), "wec", str(EX / robot), "--pose", pose, *query, "--solver", solver]
    return [*exe(), "map", str(EX / robot), *grid(n), *query, "--solver", solver]


def seconds(argv: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=dict(os.environ))
    return time.perf_counter() - t0


def crossover(sizes, highs, engine) -> float | None:
    """The size at which the engine's time falls below HiGHS's, interpolated linearly between
    the measured sizes on either side (None if HiGHS is faster at every size measured)."""
    diff = [h - e for h, e in zip(highs, engine, strict=True)]  # > 0: the engine is faster
    for i in range(1, len(sizes)):
        if diff[i] > 0 >= diff[i - 1]:
            a, b = sizes[i - 1], sizes[i]
            return a + (b - a) * (-diff[i - 1]) / (diff[i] - diff[i - 1])
    return float(sizes[0]) if diff and diff[0] > 0 else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sizes", default="1,50,100,200,400,800,1600",
                    help="LPs per job (1: one cablewec wec; N > 1: a map over N poses)")
    ap.add_argument("--no-warmup", action="store_true")
    a = ap.parse_args(argv)
    sizes = [int(s) for s in a.sizes.split(",")]
    if not a.no_warmup:
        subprocess.run([sys.executable, "-m", "cablewec.warmup", "--quiet"], check=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"small jobs: {os.cpu_count()} cores, load {load:.2f}, medians of {a.repeat} runs "
          f"(real processes: {' '.join(exe())})")
    print(f"{'case':14s} {'LPs':>6s} {'highs s':>8s} {'engine s':>9s} {'faster':>7s}")
    found = []
    for case in CASES:
        highs, engine = [], []
        for n in sizes:
            seconds(command(case, n, "highs"))  # the page cache and imports, once
            th, te = [], []
            for _ in range(a.repeat):
                th.append(seconds(command(case, n, "highs")))
                te.append(seconds(command(case, n, "engine")))
            highs.append(statistics.median(th))
            engine.append(statistics.median(te))
            print(f"{case[0]:14s} {n:6d} {highs[-1]:8.3f} {engine[-1]:9.3f} "
                  f"{'highs' if highs[-1] <= engine[-1] else 'engine':>7s}", flush=True)
        x = crossover(sizes, highs, engine)
        found.append(x)
        print(f"{case[0]:14s} break-even: "
              + (f"about {x:.0f} LPs" if x is not None else f"beyond {sizes[-1]} LPs"))
    from cablewec.solvers.choice import SMALL_JOB_LPS

    known = [x for x in found if x is not None]
    if known:
        print(f"smallest break-even over the cases: about {min(known):.0f} LPs "
              f"(SMALL_JOB_LPS = {SMALL_JOB_LPS} now)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
