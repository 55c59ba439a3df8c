"""Writing a 10^6-row map: seconds and rows per second per format (issue 15, item 3).

    python benchmarks/bench_writers.py [--count 1001] [--repeat 3]

The table is the one ``cablewec map examples/planar_crossed.toml -g x=-1:1:1001 -g
y=-1:1:1001 --out m.EXT`` writes (computed once by the engine; its columns and categories as the
CLI builds them), written to a temporary directory in each format through
``io.output.write_table`` (the CLI's writer: atomic, fsynced; ``.nc`` here is the flat table
over ``row``, the CLI's map is the gridded data set). Printed: the median time, rows/s beside
the target (CSV 3e6, NPZ / NetCDF / .mat 1e7), the file size, and for CSV whether the fast float
text equals the ``repr`` path byte for byte (the same file either way).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

TARGETS = {".csv": 3e6, ".npz": 1e7, ".nc": 1e7, ".mat": 1e7}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=1001, help="points per axis")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    from cablewec.analyses.grid import parse_grid
    from cablewec.analyses.wec_map import STATUS_NAMES, wec_map
    from cablewec.evaluation.result import SOLVERS
    from cablewec.io import float_text
    from cablewec.io.output import write_table
    from cablewec.io.robot_file import load_robot
    from cablewec.model.query import make_query

    robot = load_robot(ROOT / "examples" / "planar_crossed.toml")
    axis = f"=-1:1:{args.count}"
    grid = parse_grid(robot, ["x" + axis, "y" + axis])
    m = wec_map(robot, grid, make_query(robot, direction="+x"), solver="engine")
    cols, meta = m.columns(categorical=True), m.meta()
    categories = {"status": STATUS_NAMES, "solver": SOLVERS}
    rows = len(next(iter(cols.values())))
    print(f"{rows} rows, columns {', '.join(cols)}; fast CSV floats: "
          f"{float_text.orjson_agrees()}")
    print(f"{'format':>7} {'median s':>9} {'rows/s':>10} {'target':>8} {'met':>4} {'MB':>7}")
    with tempfile.TemporaryDirectory() as tmp:
        for suffix, target in TARGETS.items():
            path = Path(tmp) / f"m{suffix}"
            times = []
            for _ in range(args.repeat):
                t = time.perf_counter()
                write_table(path, cols, meta=meta, categories=categories)
                times.append(time.perf_counter() - t)
            dt = statistics.median(times)
            print(f"{suffix:>7} {dt:9.3f} {rows / dt:10.3g} {target:8.0e} "
                  f"{'yes' if rows / dt >= target else 'no':>4} {path.stat().st_size / 1e6:7.1f}")
        fast = (Path(tmp) / "m.csv").read_bytes()
        float_text.orjson_agrees = lambda: False  # every cell by repr: the old writer's text
        write_table(Path(tmp) / "r.csv", cols, meta=meta)
        print("CSV same bytes as the repr path:", fast == (Path(tmp) / "r.csv").read_bytes())


if __name__ == "__main__":
    main()
