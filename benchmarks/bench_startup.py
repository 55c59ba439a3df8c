"""What a user waits for: README commands as real processes, after install and warm (issue 15).

    python benchmarks/bench_startup.py [--repeat 3] [--empty] [--quick]

Each command runs as a fresh process (the installed ``cablewec`` script, as a user types it):

* **installed** -- the first run after ``pip install -e`` (whose last step, the kernels' warm-up
  ``python -m cablewec.warmup``, fills numba's cache beside the sources): the benchmark runs the
  warm-up first, then each command once with that cache;
* **warm** -- the median of ``--repeat`` further runs;
* **empty** (``--empty``, minutes) -- an empty numba cache (``NUMBA_CACHE_DIR`` pointed at a new
  directory), as without the warm-up (a wheel install, a new ``NUMBA_CACHE_DIR``); and the time
  the warm-up itself takes into an empty cache, the install's extra cost.

Printed per command beside the issue's targets (cold = installed). For the two big maps the
end-to-end ratio to a per-LP HiGHS loop on the same poses is printed too, for the loop through
``scipy.optimize.linprog`` (the reference the standard names; the targets are for it) and through
cablewec's own HiGHS route (highspy, about 3x faster per LP): HiGHS is timed on a seeded sample
of the poses (``HIGHS_SAMPLE``) and its per-LP time multiplied by the number of poses (a loop
over all 10^6 poses would take half an hour).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples"
#: Poses of each big map's HiGHS sample.
HIGHS_SAMPLE = 400

#: (label, arguments, cold target s, warm target s); None: no target for that column.
COMMANDS = [
    ("--help", ["--help"], None, 0.25),
    ("wec planar", ["wec", EX / "planar_crossed.toml", "--pose", "-0.2,0.2", "--direction",
                    "+x"], 2.0, 0.5),
    ("wec Eq. 9 (bounded)", ["wec", EX / "suspended_4.toml", "--pose", "-0.2,0.2",
                             "--direction", "+x", "--bound", "f_o=0:5"], 2.0, 0.5),
    ("wec spatial torque", ["wec", EX / "spatial_8.toml", "--pose", "0.2,0.4,0", "--direction",
                            "-y", "--torque", "--json"], 2.0, 0.5),
    ("map spatial 21x21", ["map", EX / "spatial_8.toml", "-g", "x=-.5:.5:21", "-g",
                           "y=-.5:.5:21", "--pose", "0,0,0", "--direction", "-y"], 4.0, None),
    ("sweep spatial 1000", ["sweep", EX / "spatial_8.toml", "--pose", "0.2,0.4,0",
                            "--directions", "1000", "--json"], 4.0, None),
    ("workspace sfw 101x101", ["workspace", EX / "suspended_2.toml", "--kind", "sfw", "-g",
                               "x=-1:1:101", "-g", "z=-1:1:101"], 4.0, None),
    ("map planar 1001^2 csv", ["map", EX / "planar_crossed.toml", "-g", "x=-1:1:1001", "-g",
                               "y=-1:1:1001", "--out", "OUT/m.csv"], 4.0, 1.5),
    ("map spatial 101^2x21 csv", ["map", EX / "spatial_8.toml", "-g", "x=-.5:.5:101", "-g",
                                  "y=-.5:.5:101", "-g", "z=-.5:.5:21", "--direction", "-y",
                                  "--out", "OUT/s.csv"], None, None),
    ("paper --out DIR", ["paper", "--out", "OUT/paper"], 45.0, 20.0),
]
RATIOS = {"map planar 1001^2 csv": (EX / "planar_crossed.toml", "+x", (1001, 1001), (300, 500)),
          "map spatial 101^2x21 csv": (EX / "spatial_8.toml", "-y", (101, 101, 21), (100, 200))}


def exe() -> list[str]:
    found = shutil.which("cablewec")
    return [found] if found else [sys.executable, "-m", "cablewec"]


def run(args, cache: Path | None, out: Path) -> float:
    """Seconds of one command as a fresh process; ``cache`` None: the package's own cache."""
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("NUMBA_CACHE_DIR", None)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    argv = [*exe(), *[str(a).replace("OUT", str(out)) for a in args]]
    t0 = time.perf_counter()
    r = subprocess.run(argv, env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"failed: {' '.join(argv)}\n{r.stderr}")
    return dt


def warm_up(cache: Path | None) -> float:
    """Seconds of ``python -m cablewec.warmup`` (what ``pip install -e`` runs last)."""
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cablewec.warmup", "--quiet"], env=env, check=True,
                   capture_output=True)
    return time.perf_counter() - t0


def highs_per_lp(robot_file: Path, direction: str, shape, *, via: str) -> float:
    """Seconds per LP of a per-LP HiGHS loop on a seeded sample of the map's poses: cablewec's
    HiGHS route (``via="highspy"``, what ``--solver highs`` runs), or the same LPs through
    ``scipy.optimize.linprog(method="highs")`` (``via="linprog"``, the reference the project's
    standard names, as the earlier sessions measured)."""
    import cablewec as cw
    from cablewec.analyses.grid import parse_grid
    from cablewec.solvers import highs

    robot = cw.load_robot(robot_file)
    names = ("x", "y", "z")[: len(shape)]
    lim = 1.0 if robot.planar else 0.5
    g = parse_grid(robot, [f"{n}=-{lim}:{lim}:{k}" for n, k in zip(names, shape, strict=True)])
    idx = np.random.default_rng(0).choice(g.size, HIGHS_SAMPLE, replace=False)
    poses = np.vstack([g.pose_chunk(int(i), int(i) + 1) for i in np.sort(idx)])
    q = cw.make_query(robot, direction=direction)
    own = highs._linprog
    if via == "linprog":  # cablewec's one HiGHS call made by scipy's linprog, same options
        from scipy.optimize import linprog

        from cablewec._base import tolerances as tol

        def call(c, *, bounds, **kw):
            return linprog(c, bounds=bounds, method="highs", options=dict(tol.HIGHS_OPTIONS), **kw)

        highs._linprog = call
    try:
        t0 = time.perf_counter()
        cw.evaluate(robot, poses, q, solver="highs")
        return (time.perf_counter() - t0) / HIGHS_SAMPLE
    finally:
        highs._linprog = own


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--empty", action="store_true",
                    help="also time each command with an empty compile cache (minutes)")
    ap.add_argument("--quick", action="store_true", help="skip the two big maps")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"cablewec start-up, {os.cpu_count()} cores, load {load:.2f}, {args.repeat} runs "
          f"each, medians (command: {' '.join(exe())})")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        if args.empty:
            print(f"warm-up into an empty cache (the install's extra time): "
                  f"{warm_up(Path(tmp) / 'warm-up'):.0f} s")
        print(f"warm-up of the package's cache (as the install leaves it): {warm_up(None):.1f} s")
        print(f"{'command':28s} {'empty s':>8s} {'installed s':>11s} {'target':>7s} "
              f"{'warm s':>8s} {'target':>7s}")
        out = Path(tmp) / "out"
        out.mkdir()
        for label, cmd, cold_t, warm_t in COMMANDS:
            if args.quick and label in RATIOS:
                continue
            empty = (run(cmd, Path(tmp) / f"empty-{label}".replace(" ", "_"), out)
                     if args.empty else float("nan"))
            first = run(cmd, None, out)
            w = statistics.median(run(cmd, None, out) for _ in range(args.repeat))
            results[label] = (first, w)

            def t(x):
                return "--" if x is None else f"<={x:g}"

            print(f"{label:28s} {empty:8.2f} {first:11.2f} {t(cold_t):>7s} {w:8.2f} "
                  f"{t(warm_t):>7s}", flush=True)
    for label, (robot_file, direction, shape, targets) in RATIOS.items():
        if label not in results:
            continue
        c, w = results[label]
        for via in ("linprog", "highspy"):
            per_lp = highs_per_lp(robot_file, direction, shape, via=via)
            total = per_lp * int(np.prod(shape))
            print(f"end to end vs a per-LP HiGHS loop ({via}), {label}: {per_lp * 1e6:.0f} us/LP "
                  f"({total:.0f} s for {int(np.prod(shape))} poses); ratio installed "
                  f"{total / c:.0f}x (target >= {targets[0]}x), warm {total / w:.0f}x "
                  f"(target >= {targets[1]}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
