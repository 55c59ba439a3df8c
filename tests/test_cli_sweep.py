"""``cablewec sweep`` and analyses.sweep: values against an independent LP per direction
(structure matrix, frame completion and LP of ``tests/oracles.py``), columns, --json against
to_dict(), auto vs highs, the exact minimum (or its documented absence), bad input."""

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from cablewec import evaluate, load_robot, make_query
from cablewec.analyses.sweep import wec_sweep
from cablewec.cli import main
from tests.cases import EXAMPLES, ROOT
from tests.oracles import force_wec

CROSSED = str(EXAMPLES / "planar_crossed.toml")
SUSP4 = str(EXAMPLES / "suspended_4.toml")
SUSP3B = str(EXAMPLES / "suspended_3b.toml")
SPATIAL = str(EXAMPLES / "spatial_8.toml")


def planar_wec(robot, p, q, d_angle):
    """The WEC at (p, q), angle 0, along d_angle (rad), every other component 0."""
    return force_wec(robot, [p, q, 0.0], [math.cos(d_angle), math.sin(d_angle)])


def _run(capsys, args):
    rc = main(args)
    out = capsys.readouterr()
    return rc, out.out, out.err


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _close(a, b):
    return abs(a - b) <= 1e-9 * max(1.0, abs(b))


def test_planar_sweep_matches_independent_lp(tmp_path, capsys):
    out = tmp_path / "s.csv"
    rc, stdout, err = _run(capsys, ["sweep", CROSSED, "--pose", "-0.2,0.2", "--step", "30",
                                    "--out", str(out), "--solver", "highs"])
    assert rc == 0 and err == "" and "12 directions" in stdout
    rows = _rows(out)
    assert list(rows[0]) == ["direction_angle", "wec", "status", "solver"]
    assert [float(r["direction_angle"]) for r in rows] == list(range(0, 360, 30))
    robot = load_robot(CROSSED)
    for r in rows:
        ref = planar_wec(robot, -0.2, 0.2, math.radians(float(r["direction_angle"])))
        assert r["status"] == "optimal" and _close(float(r["wec"]), ref)


def test_suspended_sweep_has_infeasible_directions(tmp_path, capsys):
    out = tmp_path / "s.csv"
    rc, _, _ = _run(capsys, ["sweep", SUSP3B, "--pose", "-0.2,0.2", "--step", "45", "--out",
                             str(out)])
    assert rc == 0
    robot = load_robot(SUSP3B)
    seen = set()
    for r in _rows(out):
        ref = planar_wec(robot, -0.2, 0.2, math.radians(float(r["direction_angle"])))
        seen.add(r["status"])
        if ref is None:
            assert r["status"] == "infeasible" and r["wec"] == ""
        else:
            assert r["status"] == "optimal" and _close(float(r["wec"]), ref)
    assert seen == {"optimal", "infeasible"}


def test_spatial_sweep_matches_independent_lp(tmp_path, capsys):
    out = tmp_path / "s.csv"
    rc, _, _ = _run(capsys, ["sweep", SPATIAL, "--pose", "0.2,0.4,0", "--directions", "24",
                             "--out", str(out)])
    assert rc == 0
    rows = _rows(out)
    assert list(rows[0]) == ["dx", "dy", "dz", "wec", "status", "solver"]
    assert len(rows) == 24
    robot = load_robot(SPATIAL)
    for r in rows:
        d = np.array([float(r["dx"]), float(r["dy"]), float(r["dz"])])
        assert abs(np.linalg.norm(d) - 1) < 1e-12
        ref = force_wec(robot, [0.2, 0.4, 0.0, 0.0, 0.0, 0.0], d)
        if ref is None:
            assert r["status"] == "infeasible" and r["wec"] == ""
        else:
            assert r["status"] == "optimal" and _close(float(r["wec"]), ref)


def test_json_equals_library_and_reports_extremes(capsys):
    rc, stdout, _ = _run(capsys, ["sweep", CROSSED, "--pose", "-0.2,0.2", "--step", "5",
                                  "--json"])
    assert rc == 0
    got = json.loads(stdout)
    robot = load_robot(CROSSED)
    s = wec_sweep(robot, np.array([-0.2, 0.2, 0.0]), make_query(robot), step_deg=5)
    want = json.loads(json.dumps(s.to_dict()))
    for d in (got, want):
        d.pop("seconds")
    assert got.pop("out") is None and got.pop("robot") == robot.name
    assert got.pop("written") == []
    assert got == want
    v = s.values
    j_min, j_max = int(np.nanargmin(v)), int(np.nanargmax(v))
    assert got["sampled_min"]["value"] == v[j_min] == got["min"]
    assert got["sampled_min"]["angle_deg"] == 5 * j_min
    assert got["sampled_max"]["value"] == v[j_max] and got["sampled_max"]["angle_deg"] == 5 * j_max


def _has_extremes():
    try:
        from cablewec.solvers.extremes import min_wec  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.parametrize("robot_file, pose, opts", [
    (CROSSED, "-0.2,0.2", ["--step", "1"]),
    (SPATIAL, "0.2,0.4,0", ["--directions", "400"]),
])
def test_exact_minimum(capsys, robot_file, pose, opts):
    rc, stdout, _ = _run(capsys, ["sweep", robot_file, "--pose", pose, *opts, "--json"])
    assert rc == 0
    d = json.loads(stdout)
    if not _has_extremes():
        assert d["exact_min"] is None and "not available" in d["exact_min_note"]
        return
    ex = d["exact_min"]
    assert ex["status"] == "optimal" and d["exact_min_note"] is None
    assert ex["value"] <= d["sampled_min"]["value"] + 1e-9 * abs(ex["value"])
    robot = load_robot(robot_file)
    from cablewec.model.pose import parse_pose

    b = evaluate(robot, parse_pose(robot, pose), make_query(robot),
                 directions=np.array([ex["direction"]]), solver="highs")
    assert _close(float(b.values[0, 0]), ex["value"])  # the exact minimum is attained there


def test_exact_minimum_plumbing_with_a_stand_in_module(capsys, monkeypatch):
    """Arguments handed to cablewec.solvers.extremes.min_wec and how its answer is reported."""
    import types
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Fake:
        value: np.ndarray
        direction: np.ndarray
        status: np.ndarray

    seen = {}

    def min_wec(robot, poses, *, objective="force", tension=None, extra_wrench=None):
        seen.update(poses=np.array(poses), objective=objective, tension=tension,
                    extra=extra_wrench)
        return Fake(np.array([12.5]), np.array([[0.0, -1.0]]), np.array([0], np.int8))

    monkeypatch.setitem(sys.modules, "cablewec.solvers.extremes",
                        types.SimpleNamespace(min_wec=min_wec))
    rc, stdout, _ = _run(capsys, ["sweep", CROSSED, "--pose", "-0.2,0.2,90", "--step", "90",
                                  "--tension", "1:50", "--json"])
    assert rc == 0
    d = json.loads(stdout)
    assert d["exact_min"] == {"value": 12.5, "status": "optimal", "direction": [0.0, -1.0],
                              "angle_deg": 270.0}
    assert d["exact_min_note"] is None
    assert np.allclose(seen["poses"], [[-0.2, 0.2, math.pi / 2]]) and seen["objective"] == "force"
    assert [list(t) for t in seen["tension"]] == [[1.0] * 4, [50.0] * 4]
    assert seen["extra"] is None
    rc, stdout, _ = _run(capsys, ["sweep", CROSSED, "--pose", "0,0", "--step", "90",
                                  "--torque", "--external-wrench", "1,0,0", "--json"])
    assert rc == 0 and seen["objective"] == "torque" and seen["tension"] is None
    assert list(seen["extra"]) == [1.0, 0.0, 0.0]
    assert "angle_deg" in json.loads(stdout)["exact_min"]


def test_exact_minimum_only_for_the_paper_default_query(capsys):
    rc, stdout, _ = _run(capsys, ["sweep", SUSP4, "--pose", "-0.2,0.2", "--step", "10",
                                  "--bound", "f_o=0:5", "--json"])
    assert rc == 0
    d = json.loads(stdout)
    assert d["exact_min"] is None and "paper-default" in d["exact_min_note"]


def test_auto_and_highs_agree():
    robot = load_robot(SPATIAL)
    pose = np.array([0.1, -0.3, 0.2, 0, 0, 0])
    q = make_query(robot, bound={"t_o1": (-0.05, 0.05)}, free=["t_o2"])
    a = wec_sweep(robot, pose, q, count=30, solver="auto", exact=False)
    h = wec_sweep(robot, pose, q, count=30, solver="highs", exact=False)
    assert np.array_equal(a.status, h.status)
    ok = a.status == 0
    assert ok.any()
    assert np.all(np.abs(a.values[ok] - h.values[ok]) <= 1e-9 * np.maximum(1, np.abs(h.values[ok])))


@pytest.mark.parametrize("robot_file, extra, match", [
    (CROSSED, ["--step", "7"], "does not divide 360"),
    (CROSSED, ["--step", "0"], "must be > 0"),
    (CROSSED, ["--directions", "10"], "planar sweep takes an angle step"),
    (SPATIAL, ["--step", "10"], "spatial sweep takes a number of directions"),
    (SPATIAL, ["--directions", "0"], "between 1 and"),
    (CROSSED, ["--out", "s.txt"], "use one of .csv"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch, robot_file, extra,
                                          match):
    monkeypatch.chdir(tmp_path)
    pose = "0,0" if robot_file == CROSSED else "0,0,0"
    rc, stdout, err = _run(capsys, ["sweep", robot_file, "--pose", pose, *extra])
    assert rc == 2 and stdout == ""
    assert err.count("\n") == 1 and match in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_subprocess_sweep_writes_npz(tmp_path):
    out = tmp_path / "s.npz"
    r = subprocess.run([sys.executable, "-m", "cablewec.cli", "sweep", CROSSED, "--pose",
                        "-0.2,0.2", "--step", "90", "--out", str(out)], capture_output=True,
                       text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "written:" in r.stdout and r.stderr == ""
    with np.load(out) as z:
        assert z["direction_angle"].tolist() == [0, 90, 180, 270]
        robot = load_robot(CROSSED)
        for a, v in zip(z["direction_angle"], z["wec"], strict=True):
            assert _close(float(v), planar_wec(robot, -0.2, 0.2, math.radians(a)))
        meta = json.loads(str(z["cablewec_meta"]))
    assert meta["analysis"] == "wec_sweep" and meta["pose"] == [-0.2, 0.2, 0.0]
