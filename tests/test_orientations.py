"""Poses as people have them (issue 12): Euler conventions and quaternions against scipy's
Rotation (an independent computation), named poses, ``--poses FILE.csv`` maps, and one-line
refusals (exit 2) of bad input."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cablewec._base.errors import CablewecError
from cablewec.cli import main
from cablewec.io.robot_file import load_robot
from cablewec.model.orientations import AXIS_SEQUENCES, euler_matrix, quaternion_matrix
from cablewec.model.pose import orientation, parse_pose
from tests.cases import EXAMPLES

SPATIAL = EXAMPLES / "spatial_8.toml"
ALL = [s for a in AXIS_SEQUENCES for s in (a, a.lower())]


def run(capsys, args):
    rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.mark.parametrize("seq", ALL)
def test_euler_conventions_match_scipy(seq):
    """Each of the 24 conventions, on seeded random angles (gimbal-lock angles included): the
    matrix is scipy's, and the pose parsed with it has scipy's orientation."""
    rng = np.random.default_rng(sum(map(ord, seq)))
    ang = rng.uniform(-180, 180, (40, 3))
    ang[:4, 1] = [90.0, -90.0, 0.0, 180.0]  # gimbal lock of Tait-Bryan / proper sequences
    want = Rotation.from_euler(seq, ang, degrees=True).as_matrix()
    np.testing.assert_allclose(euler_matrix(seq, np.radians(ang)), want, atol=1e-14)
    robot = load_robot(SPATIAL)
    for a, R in zip(ang[:12], want[:12], strict=True):
        p = parse_pose(robot, "0.1,0,0," + ",".join(map(repr, a.tolist())), euler=seq)
        np.testing.assert_allclose(orientation(robot, p)[0], R, atol=1e-13)


def test_default_convention_is_extrinsic_xyz_and_caspr_xyz_is_rx_ry_rz():
    robot = load_robot(SPATIAL)
    a = [10.0, 20.0, 30.0]
    p0 = parse_pose(robot, "0,0,0,10,20,30")
    assert np.array_equal(p0, parse_pose(robot, "0,0,0,10,20,30", euler="xyz"))
    Rx, Ry, Rz = (Rotation.from_euler(ax, v, degrees=True).as_matrix()
                  for ax, v in zip("xyz", a, strict=True))
    np.testing.assert_allclose(orientation(robot, p0)[0], Rz @ Ry @ Rx, atol=1e-15)
    p = parse_pose(robot, "0,0,0,10,20,30", euler="XYZ")
    np.testing.assert_allclose(orientation(robot, p)[0], Rx @ Ry @ Rz, atol=1e-15)


def test_quaternions_match_scipy_and_are_normalised():
    rng = np.random.default_rng(4)
    robot = load_robot(SPATIAL)
    for q in rng.normal(size=(30, 4)) * rng.uniform(0.01, 100, (30, 1)):
        want = Rotation.from_quat(q, scalar_first=True).as_matrix()
        np.testing.assert_allclose(quaternion_matrix(q), want, atol=1e-14)
        p = parse_pose(robot, "0,0.1,0", quat=",".join(map(repr, q.tolist())))
        np.testing.assert_allclose(orientation(robot, p)[0], want, atol=1e-13)
        np.testing.assert_allclose(quaternion_matrix(-q), want, atol=1e-14)


def _named(tmp_path, extra: str):
    text = SPATIAL.read_text() + "\n" + extra
    path = tmp_path / "named.toml"
    path.write_text(text)
    return path


def test_named_pose_is_the_pose_typed(tmp_path, capsys):
    path = _named(tmp_path, "[poses]\nhome = [0.2, 0.4, 0.0]\ntilted = [0, 0, 0.1, 5, -5, 10]\n")
    robot = load_robot(path)
    assert set(robot.named_poses) == {"home", "tilted"}
    np.testing.assert_allclose(parse_pose(robot, "tilted"), parse_pose(robot, "0,0,0.1,5,-5,10"))
    rc, a, _ = run(capsys, ["wec", path, "--pose", "home", "--json"])
    rc2, b, _ = run(capsys, ["wec", path, "--pose", "0.2,0.4,0", "--json"])
    assert rc == rc2 == 0 and json.loads(a)["value"] == json.loads(b)["value"]


def test_cli_euler_and_quat_give_the_converted_pose(capsys):
    """--euler ZYX with (rz, ry, rx) and --quat of the same rotation give the WEC of the pose in
    the default convention."""
    rc, a, _ = run(capsys, ["wec", SPATIAL, "--pose", "0.1,0.1,0,5,-8,12", "--json"])
    rc2, b, _ = run(capsys, ["wec", SPATIAL, "--pose", "0.1,0.1,0,12,-8,5", "--euler", "ZYX",
                             "--json"])
    q = Rotation.from_euler("xyz", [5, -8, 12], degrees=True).as_quat(scalar_first=True)
    rc3, c, _ = run(capsys, ["wec", SPATIAL, "--pose", "0.1,0.1,0", "--quat",
                             ",".join(map(repr, q.tolist())), "--json"])
    assert rc == rc2 == rc3 == 0
    va, vb, vc = (json.loads(t)["value"] for t in (a, b, c))
    assert va is not None and abs(va - vb) <= 1e-9 * abs(va) and abs(va - vc) <= 1e-9 * abs(va)


def test_map_over_a_poses_file_equals_wec_pose_by_pose(tmp_path, capsys):
    f = tmp_path / "traj.csv"
    f.write_text("x,y,z,rx,ry,rz\n0,0,0,0,0,0\n# comment\n\n0.1,0.2,0,3,4,5\n0.2,0.4,0,0,0,0\n")
    out = tmp_path / "m.csv"
    rc, _, err = run(capsys, ["map", SPATIAL, "--poses", f, "--euler", "XYZ", "-o", out])
    assert rc == 0, err
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["pose", "x", "y", "z", "rx", "ry", "rz", "wec", "status", "solver"]
    assert [r["pose"] for r in rows] == ["0", "1", "2"]
    for r, text in zip(rows, ["0,0,0,0,0,0", "0.1,0.2,0,3,4,5", "0.2,0.4,0,0,0,0"], strict=True):
        rc, j, _ = run(capsys, ["wec", SPATIAL, "--pose", text, "--euler", "XYZ", "--json"])
        v = json.loads(j)["value"]
        assert (r["wec"] == "") == (v is None)
        if v is not None:
            assert abs(float(r["wec"]) - v) <= 1e-9 * abs(v)
    # positions only: no angle columns; a planar file in plane xz
    f2 = tmp_path / "pts.csv"
    f2.write_text("z,x\n-0.2,0.1\n0.0,0.0\n")
    rc, _, err = run(capsys, ["map", EXAMPLES / "suspended_4.toml", "--poses", f2, "-o", out])
    assert rc == 0, err
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0])[:3] == ["pose", "x", "z"] and rows[0]["x"] == "0.1"


@pytest.mark.parametrize("content, words", [
    ("x,y\n0,0\n", ["pts.csv:1", "'z'", "missing column"]),
    ("x,y,z,w\n0,0,0,1\n", ["pts.csv:1", "'w'", "unknown column"]),
    ("x,y,z\n0,0,zero\n", ["pts.csv:2", "'z'", "expected a number"]),
    ("x,y,z\n0,0\n", ["pts.csv:2", "expected 3 values"]),
    ("x,y,z\n0,nan,0\n", ["pts.csv:2", "'y'", "finite"]),
    ("x,y,z,qw,qx,qy,qz\n0,0,0,0,0,0,0\n", ["pts.csv:2", "zero quaternion"]),
    ("x,y,z,qw,qx\n0,0,0,1,0\n", ["pts.csv:1", "'qy'", "missing column"]),
    ("x,y,z,x\n0,0,0,0\n", ["pts.csv:1", "twice"]),
    ("", ["pts.csv", "empty"]),
    ("x,y,z\n", ["pts.csv", "no poses"]),
])
def test_bad_poses_file_is_one_line_exit_2(tmp_path, capsys, content, words):
    f = tmp_path / "pts.csv"
    f.write_text(content)
    rc, out, err = run(capsys, ["map", SPATIAL, "--poses", f])
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)


@pytest.mark.parametrize("args, words", [
    (["--pose", "0,0,0,1,2,3", "--euler", "XYQ"], ["--euler", "unknown Euler sequence"]),
    (["--pose", "0,0,0,1,2,3", "--euler", "XyZ"], ["--euler", "unknown Euler sequence"]),
    (["--pose", "0,0,0", "--quat", "0,0,0,0"], ["--quat", "zero quaternion"]),
    (["--pose", "0,0,0", "--quat", "1,0,0"], ["--quat", "4 numbers"]),
    (["--pose", "0,0,0", "--quat", "1,nan,0,0"], ["--quat", "finite"]),
    (["--pose", "0,0,0,1,2,3", "--quat", "1,0,0,0"], ["--pose", "position only"]),
    (["--pose", "0,0,0", "--quat", "1,0,0,0", "--euler", "XYZ"], ["--quat", "once"]),
    (["--pose", "home"], ["--pose", "no pose named 'home'"]),
])
def test_bad_orientation_input_is_one_line_exit_2(capsys, args, words):
    rc, out, err = run(capsys, ["wec", SPATIAL, *args])
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)


def test_planar_robots_refuse_euler_and_quat(capsys):
    for extra in (["--euler", "XYZ"], ["--quat", "1,0,0,0"]):
        rc, _, err = run(capsys, ["wec", EXAMPLES / "planar_crossed.toml", "--pose", "0,0",
                                  *extra])
        assert rc == 2 and "planar robot has one angle" in err


def test_bad_named_poses_in_the_robot_file(tmp_path):
    for extra, words in (("[poses]\nhome = [0, 0]\n", ["poses.home", "3 or 6 numbers"]),
                         ("[poses]\nhome = [0, 0, nan]\n", ["poses.home", "finite"]),
                         ("[poses]\nhome = 'up'\n", ["poses.home", "list of numbers"])):
        with pytest.raises(CablewecError) as ei:
            load_robot(_named(tmp_path, extra))
        msg = str(ei.value)
        assert "\n" not in msg and "named.toml" in msg
        for w in words:
            assert w in msg, (w, msg)
