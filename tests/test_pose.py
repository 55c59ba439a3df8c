"""Poses (pose.py): elementary rotations, the orientation convention Q = Rz(rz) Ry(ry) Rx(rx),
planar embedding, validation and parsing (degrees at the interface, radians inside)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from cablewec._base.errors import CablewecError
from cablewec.model.pose import (
    as_poses,
    embed,
    orientation,
    parse_pose,
    pose_to_degrees,
    position,
    rot_x,
    rot_y,
    rot_z,
)
from cablewec.model.robot import Robot

EX, EY, EZ = np.eye(3)


def _axis_angle(axis, angle):
    """Rotation by ``angle`` about unit ``axis``: the exponential of the skew matrix (independent
    of pose.py's closed forms)."""
    x, y, z = axis
    K = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], float)
    return expm(angle * K)


def _robot(model="spatial", plane=None):
    if model == "spatial":
        return Robot(model="spatial", anchors=np.eye(3), attachments=np.zeros((3, 3)), t_min=0,
                     t_max=1)
    return Robot(model="planar", plane=plane, anchors=[[1, 0], [0, 1], [-1, -1]],
                 attachments=np.zeros((3, 2)), t_min=0, t_max=1)


def test_quarter_turns_by_hand():
    q = np.pi / 2
    # right-hand rule: x -> y about z, y -> z about x, z -> x about y
    np.testing.assert_allclose(rot_z(q) @ EX, EY, atol=1e-15)
    np.testing.assert_allclose(rot_z(q) @ EY, -EX, atol=1e-15)
    np.testing.assert_allclose(rot_x(q) @ EY, EZ, atol=1e-15)
    np.testing.assert_allclose(rot_x(q) @ EZ, -EY, atol=1e-15)
    np.testing.assert_allclose(rot_y(q) @ EZ, EX, atol=1e-15)
    np.testing.assert_allclose(rot_y(q) @ EX, -EZ, atol=1e-15)


def test_elementary_rotations_match_axis_angle():
    rng = np.random.default_rng(1)
    for a in rng.uniform(-4, 4, 20):
        for fn, axis in ((rot_x, EX), (rot_y, EY), (rot_z, EZ)):
            np.testing.assert_allclose(fn(a), _axis_angle(axis, a), atol=1e-13)


def test_elementary_rotations_batch_shape():
    a = np.linspace(-1, 1, 7).reshape(7, 1)
    R = rot_z(a)
    assert R.shape == (7, 1, 3, 3)
    np.testing.assert_allclose(R[3, 0], rot_z(a[3, 0]))


def test_spatial_orientation_order_by_hand():
    """rx = 90 deg then rz = 90 deg about FIXED world axes: roll sends y to z and z to -y; the yaw
    then leaves z alone and sends -y to +x, x to y."""
    r = _robot()
    Q = orientation(r, np.array([[0, 0, 0, np.pi / 2, 0, np.pi / 2]]))[0]
    np.testing.assert_allclose(Q @ EX, EY, atol=1e-15)
    np.testing.assert_allclose(Q @ EY, EZ, atol=1e-15)
    np.testing.assert_allclose(Q @ EZ, EX, atol=1e-15)
    # the other order (yaw first) would give a different matrix: the order is tested
    assert not np.allclose(Q, rot_x(np.pi / 2) @ rot_z(np.pi / 2))


def test_spatial_orientation_random_matches_composition():
    r = _robot()
    rng = np.random.default_rng(2)
    poses = np.column_stack([rng.normal(size=(10, 3)), rng.uniform(-3, 3, (10, 3))])
    Q = orientation(r, poses)
    for p, Qp in zip(poses, Q, strict=True):
        expected = _axis_angle(EZ, p[5]) @ _axis_angle(EY, p[4]) @ _axis_angle(EX, p[3])
        np.testing.assert_allclose(Qp, expected, atol=1e-12)


def test_planar_orientation_about_plane_normal():
    q = np.pi / 2
    Qxy = orientation(_robot("planar", "xy"), np.array([[0, 0, q]]))[0]
    np.testing.assert_allclose(Qxy @ EX, EY, atol=1e-15)  # counter-clockwise seen from +z
    Qxz = orientation(_robot("planar", "xz"), np.array([[0, 0, q]]))[0]
    # about +y: x goes to -z, i.e. clockwise on a page with x right and z up
    np.testing.assert_allclose(Qxz @ EX, -EZ, atol=1e-15)
    np.testing.assert_allclose(Qxz @ EY, EY, atol=1e-15)


def test_embed_and_position():
    rxy, rxz, rs = _robot("planar", "xy"), _robot("planar", "xz"), _robot()
    np.testing.assert_array_equal(embed(rxy, [[1.0, 2.0]]), [[1, 2, 0]])
    np.testing.assert_array_equal(embed(rxz, [[1.0, 2.0]]), [[1, 0, 2]])
    np.testing.assert_array_equal(embed(rs, [[1.0, 2.0, 3.0]]), [[1, 2, 3]])
    np.testing.assert_array_equal(position(rxz, np.array([[1.0, 2.0, 0.7]])), [[1, 0, 2]])
    np.testing.assert_array_equal(position(rs, np.array([[1, 2, 3, 0.1, 0.2, 0.3]])), [[1, 2, 3]])


def test_as_poses_shapes_and_padding():
    rs, rp = _robot(), _robot("planar", "xy")
    np.testing.assert_array_equal(as_poses(rs, [1, 2, 3]), [[1, 2, 3, 0, 0, 0]])
    np.testing.assert_array_equal(as_poses(rp, [[1, 2], [3, 4]]), [[1, 2, 0], [3, 4, 0]])
    np.testing.assert_array_equal(as_poses(rp, [1, 2, 0.5]), [[1, 2, 0.5]])
    assert as_poses(rs, np.zeros((5, 6))).shape == (5, 6)


@pytest.mark.parametrize("poses, match", [
    ([1, 2, 3, 4], "3 or 6 numbers"),
    ([1, 2], "3 or 6 numbers"),
    (np.zeros((2, 2, 6)), "shape"),
    ([0, 0, np.nan], "finite"),
    ([[0, 0, 0, 0, 0, np.inf]], "finite"),
])
def test_as_poses_refuses(poses, match):
    with pytest.raises(CablewecError, match=match):
        as_poses(_robot(), poses)


def test_parse_pose_degrees():
    rs, rp = _robot(), _robot("planar", "xz")
    np.testing.assert_allclose(parse_pose(rs, "0.2,0.4,0"), [[0.2, 0.4, 0, 0, 0, 0]])
    np.testing.assert_allclose(parse_pose(rs, "1,2,3,90,-45,180"),
                               [[1, 2, 3, np.pi / 2, -np.pi / 4, np.pi]])
    np.testing.assert_allclose(parse_pose(rp, " -0.2, 0.2, 30 "), [[-0.2, 0.2, np.pi / 6]])
    np.testing.assert_allclose(parse_pose(rp, "-0.2,0.2"), [[-0.2, 0.2, 0.0]])
    np.testing.assert_allclose(parse_pose(rp, "1e-1,2,"), [[0.1, 2, 0]])  # a trailing comma


@pytest.mark.parametrize("text, match", [
    ("a,b", "comma-separated numbers"),
    ("1,,2", "comma-separated numbers"),
    ("", "got 0"),
    ("1", "got 1"),
    ("1,2,3,4", "got 4"),
    ("nan,0", "finite"),
    ("0,0,inf", "finite"),
])
def test_parse_pose_refuses(text, match):
    rp = _robot("planar", "xy")
    with pytest.raises(CablewecError, match=match) as ei:
        parse_pose(rp, text)
    assert ei.value.field == "pose" and "\n" not in str(ei.value)


def test_parse_pose_spatial_counts():
    with pytest.raises(CablewecError, match=r"3 or 6 numbers \(x,y,z,rx,ry,rz"):
        parse_pose(_robot(), "1,2,3,4")


def test_pose_to_degrees_round_trip():
    rs = _robot()
    p = parse_pose(rs, "1,2,3,10,20,30")
    np.testing.assert_allclose(pose_to_degrees(rs, p), [[1, 2, 3, 10, 20, 30]])
    assert p[0, 3] == pytest.approx(np.radians(10))  # the input is not modified
