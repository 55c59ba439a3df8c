"""``cablewec map`` and analyses.wec_map: values against an independent LP per pose (structure
matrix and LP of ``tests/oracles.py``), --json against the library's to_dict(), auto vs highs,
output columns, determinism across chunk sizes and thread counts, bad input."""

import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from cablewec import load_robot, make_query
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.wec_map import wec_map
from cablewec.cli import main
from cablewec.io.output import read_table
from tests.cases import EXAMPLES, ROOT
from tests.oracles import force_wec

CROSSED = str(EXAMPLES / "planar_crossed.toml")
SUSP4 = str(EXAMPLES / "suspended_4.toml")
SPATIAL = str(EXAMPLES / "spatial_8.toml")


def _run(capsys, args):
    rc = main(args)
    out = capsys.readouterr()
    return rc, out.out, out.err


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _close(a, b):
    return abs(a - b) <= 1e-9 * max(1.0, abs(b))


def test_crossed_map_matches_independent_lp(tmp_path, capsys):
    out = tmp_path / "m.csv"
    rc, stdout, err = _run(capsys, ["map", CROSSED, "--grid", "x=-0.6:0.6:5", "--grid",
                                    "y=-0.5:0.7:4", "--out", str(out), "--solver", "highs"])
    assert rc == 0 and err == ""
    assert "written:" in stdout and "20 poses" in stdout
    rows = _rows(out)
    assert list(rows[0]) == ["x", "y", "wec", "status", "solver"]
    assert len(rows) == 20
    robot = load_robot(CROSSED)
    # the spec's exact decimals (not linspace's -0.10000000000000003), written as typed
    xs, ys = [-0.6, -0.3, 0.0, 0.3, 0.6], [-0.5, -0.1, 0.3, 0.7]
    for k, r in enumerate(rows):
        i, j = divmod(k, 4)
        assert r["x"] == repr(xs[i]) and r["y"] == repr(ys[j])
        ref = force_wec(robot, [xs[i], ys[j], 0.0], [1.0, 0.0])
        assert r["status"] == "optimal" and r["solver"] == "highs"
        assert _close(float(r["wec"]), ref)


def test_bounded_suspended_map_has_empty_wec_where_infeasible(tmp_path, capsys):
    out = tmp_path / "m.csv"
    rc, _, _ = _run(capsys, ["map", SUSP4, "-g", "x=-0.95:0.95:7", "-g", "z=-0.9:0.9:5",
                             "--bound", "f_o=0:5", "--direction", "+x", "--out", str(out),
                             "--solver", "highs"])
    assert rc == 0
    rows = _rows(out)
    assert list(rows[0]) == ["x", "z", "wec", "status", "solver"]
    robot = load_robot(SUSP4)
    statuses = set()
    for r in rows:
        ref = force_wec(robot, [float(r["x"]), float(r["z"]), 0.0], [1.0, 0.0],
                        bound_o=(0.0, 5.0))
        statuses.add(r["status"])
        if ref is None:
            assert r["status"] == "infeasible" and r["wec"] == ""
        else:
            assert r["status"] == "optimal" and _close(float(r["wec"]), ref)
    assert statuses == {"optimal", "infeasible"}  # the grid crosses the workspace boundary


def test_gridded_angle_column_and_values(tmp_path, capsys):
    out = tmp_path / "m.csv"
    rc, _, _ = _run(capsys, ["map", CROSSED, "-g", "angle=-20:20:3", "-g", "x=-0.2:0.2:2",
                             "--pose", "0,0.1", "--direction", "30", "--out", str(out)])
    assert rc == 0
    rows = _rows(out)
    assert list(rows[0]) == ["x", "y", "angle", "wec", "status", "solver"]
    robot = load_robot(CROSSED)
    for r in rows:
        assert float(r["y"]) == 0.1
        d = math.radians(30)
        ref = force_wec(robot, [float(r["x"]), 0.1, math.radians(float(r["angle"]))],
                        [math.cos(d), math.sin(d)])
        assert _close(float(r["wec"]), ref)
    assert [float(r["angle"]) for r in rows] == [-20, -20, 0, 0, 20, 20]


def test_json_equals_library_to_dict(capsys):
    args = ["map", SUSP4, "-g", "x=-0.9:0.9:6", "-g", "z=-0.8:0.8:5", "--bound", "f_o=0:5",
            "--solver", "highs", "--json"]
    rc, stdout, err = _run(capsys, args)
    assert rc == 0 and err == ""
    got = json.loads(stdout)
    robot = load_robot(SUSP4)
    q = make_query(robot, bound={"f_o": (0, 5)})
    m = wec_map(robot, parse_grid(robot, ["x=-0.9:0.9:6", "z=-0.8:0.8:5"]), q, solver="highs")
    want = m.to_dict()
    for d in (got, want):
        d.pop("seconds")
    assert got.pop("out") is None and got.pop("robot") == robot.name
    assert got.pop("written") == []
    assert got == json.loads(json.dumps(want))
    assert got["count"] == 30 and 0 < got["feasible"] < 30
    v = m.values[np.isfinite(m.values)]
    assert got["min"] == v.min() and got["max"] == v.max()


def test_auto_and_highs_agree(capsys):
    vals = {}
    for solver in ("auto", "highs"):
        robot = load_robot(SPATIAL)
        g = parse_grid(robot, ["x=-0.4:0.4:3", "z=-0.3:0.3:3"], "0,0.2,0")
        m = wec_map(robot, g, make_query(robot, direction="-y"), solver=solver)
        vals[solver] = m
    a, h = vals["auto"].batch, vals["highs"].batch
    assert np.array_equal(a.status, h.status)
    ok = a.status == 0
    assert ok.any()
    assert np.all(np.abs(a.values[ok] - h.values[ok]) <= 1e-9 * np.maximum(1, np.abs(h.values[ok])))


def test_spatial_columns_and_formats_agree(tmp_path, capsys):
    base = ["map", SPATIAL, "-g", "x=-0.3:0.3:3", "-g", "rz=0:30:2", "--pose", "0,0.1,0.05",
            "--direction", "+z"]
    tables = {}
    for suffix in (".csv", ".npz", ".nc", ".mat"):
        out = tmp_path / f"m{suffix}"
        rc, _, _ = _run(capsys, [*base, "--out", str(out)])
        assert rc == 0
        tables[suffix] = read_table(out)
    t = tables[".csv"]
    assert list(t) == ["x", "y", "z", "rz", "wec", "status", "solver"]
    assert t["y"].tolist() == [0.1] * 6 and t["rz"].tolist() == [0, 30] * 3
    for suffix, other in tables.items():
        if suffix == ".nc":  # gridded: every pose coordinate besides (scalar: the base pose)
            assert set(other) - set(t) == {"rx", "ry"}
        else:
            assert list(other) == list(t), suffix
        for k in t:
            if t[k].dtype.kind == "f":
                assert np.array_equal(other[k], t[k], equal_nan=True), (suffix, k)
            else:
                assert other[k].tolist() == t[k].tolist(), (suffix, k)


def test_same_bytes_whatever_the_chunk_size(tmp_path, capsys):
    outs = []
    for chunk in ("1", "7", "1000"):
        out = tmp_path / f"m{chunk}.nc"
        rc, _, _ = _run(capsys, ["map", CROSSED, "-g", "x=-0.5:0.5:4", "-g", "y=-0.5:0.5:5",
                                 "--chunk", chunk, "--out", str(out)])
        assert rc == 0
        outs.append(out.read_bytes())
    assert outs[0] == outs[1] == outs[2]


def _cli(args, env=None):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([sys.executable, "-m", "cablewec.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, env=e, timeout=120)


def test_subprocess_json_and_thread_count_determinism(tmp_path):
    grid = ["-g", "x=-0.6:0.6:6", "-g", "z=-0.6:0.4:5"]
    files = []
    for threads in ("1", "2"):
        out = tmp_path / f"m{threads}.csv"
        r = _cli(["map", SUSP4, *grid, "--bound", "f_o=0:5", "--out", str(out), "--json"],
                 env={"NUMBA_NUM_THREADS": threads})
        assert r.returncode == 0, r.stderr
        assert r.stderr == ""  # no progress bar when stderr is not a terminal
        d = json.loads(r.stdout)
        assert d["count"] == 30 and d["out"] == str(out)
        files.append(out.read_bytes())
    assert files[0] == files[1]


def test_forced_progress_goes_to_stderr_only():
    r = _cli(["map", CROSSED, "-g", "x=-0.5:0.5:3", "--json", "--progress", "--chunk", "1"])
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["count"] == 3
    assert "map" in r.stderr and "3/3" in r.stderr


@pytest.mark.parametrize("extra, match", [
    (["-g", "q=0:1:3"], "unknown axis 'q'"),
    (["-g", "x=0:1:0"], "positive integer"),
    (["-g", "x=0:1:3", "--out", "m.xlsx"], "use one of .csv, .npz, .nc, .mat"),
    (["-g", "x=0:1:3", "--resume"], "--resume needs --out"),
    (["-g", "x=0:1:3", "--solver", "glpk"], "solver must be one of"),
    (["-g", "x=0:1:3", "--fix", "f_o=1", "--fix", "t=0", "--fix", "f_x=0"], "unknown component"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch, extra, match):
    monkeypatch.chdir(tmp_path)
    rc, stdout, err = _run(capsys, ["map", CROSSED, *extra])
    assert rc == 2 and stdout == ""
    assert err.count("\n") == 1 and match in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_missing_grid_is_a_usage_error(capsys):
    rc, _, err = _run(capsys, ["map", CROSSED])
    assert rc == 2 and "--grid" in err


def test_help_shows_a_worked_example(capsys):
    rc, text, _ = _run(capsys, ["map", "--help"])
    assert rc == 0
    assert "cablewec map examples/planar_crossed.toml --grid x=-0.8:0.8:81 --grid y=" in text
    assert "--resume" in text and "--chunk" in text and "--no-progress" in text
