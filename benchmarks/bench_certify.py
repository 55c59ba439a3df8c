"""Certified WEC over boxes (``cablewec certify``, issue 14): the targets, measured.

* planar crossed robot, +x, ``--min 100`` over x, y in [-1, 1] at angle 0: proven area against
  the area of the 1001 x 1001 map (engine), and the time of the branch and prune;
* spatial 8-cable robot, +z, ``--min 5`` over x, y, z in [-0.8, 0.8], level: proven volume
  against the 101^3 sampled volume; and with ``rz=-5:5`` added.

The measured run of ``docs/certify.md``: ``python benchmarks/bench_certify.py --planar-depth 20
--spatial-depth 21 --rz-depth 18`` (the defaults; about 7 minutes in all on 2 shared cores).
``--skip-spatial`` / ``--skip-rz`` leave parts out. Prints one line per case, with the issue's
target where there is one (proven within 2% / 5% of the sampled measure in 30 s / 300 s).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from cablewec import load_robot, make_query
from cablewec.analyses.certify import certify, parse_region, sample_region

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def case(name, robot_file, direction, v, specs, depth, samples, target=None):
    robot = load_robot(EXAMPLES / robot_file)
    query = make_query(robot, direction=direction)
    region = parse_region(robot, specs)
    t0 = time.perf_counter()
    res = certify(robot, region=region, query=query, min_value=v, depth=depth)
    wall = time.perf_counter() - t0
    m = res.measures()
    s, _, _ = sample_region(robot, region, query, v, samples, solver="engine")
    rel = (s["measure"] - m["proven"]) / s["measure"] if s["measure"] else float("nan")
    print(f"{name}: depth {depth}: proven {m['proven']:.6g}, refuted {m['refuted']:.6g}, "
          f"undecided {m['undecided']:.6g} {res.measure_unit}; sampled ({samples}^"
          f"{len(specs)} poses, engine) {s['measure']:.6g}: proven is {100 * rel:.2f}% below; "
          f"{res.boxes_tested} boxes tested in {wall:.1f} s (sampling {s['seconds']:.1f} s)"
          + ("" if target is None else
             f"; target {100 * target[0]:g}% in {target[1]:g} s: "
             + ("met" if rel <= target[0] and wall <= target[1] else "not met")),
          flush=True)
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planar-depth", type=int, default=20)
    ap.add_argument("--spatial-depth", type=int, default=21)
    ap.add_argument("--rz-depth", type=int, default=18)
    ap.add_argument("--skip-spatial", action="store_true")
    ap.add_argument("--skip-rz", action="store_true")
    a = ap.parse_args()
    case("planar crossed +x >= 100 N", "planar_crossed.toml", "+x", 100.0,
         ["x=-1:1", "y=-1:1"], a.planar_depth, 1001, target=(0.02, 30.0))
    if not a.skip_spatial:
        case("spatial 8 +z >= 5 N", "spatial_8.toml", "+z", 5.0,
             ["x=-0.8:0.8", "y=-0.8:0.8", "z=-0.8:0.8"], a.spatial_depth, 101,
             target=(0.05, 300.0))
    if not a.skip_rz:
        case("spatial 8 +z >= 5 N, rz in [-5, 5] deg", "spatial_8.toml", "+z", 5.0,
             ["x=-0.8:0.8", "y=-0.8:0.8", "z=-0.8:0.8", "rz=-5:5"], a.rz_depth, 31)


if __name__ == "__main__":
    main()
