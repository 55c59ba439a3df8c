"""The direction frame of Eq. 3 (direction.py): the completion rule, planar frames, the accepted
ways of writing a direction, and frame validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec.model.direction import (
    check_frame,
    complete_frame,
    component_names,
    frame_direction,
    frames_from_directions,
    parse_direction,
    planar_frames,
    spatial_frames,
)
from cablewec.model.pose import rot_x, rot_y, rot_z
from cablewec.model.robot import Robot

EX, EY, EZ = np.eye(3)
DEG = math.pi / 180


def _spatial():
    return Robot(model="spatial", anchors=np.eye(3), attachments=np.zeros((3, 3)), t_min=0,
                 t_max=1)


def _planar(plane="xy"):
    return Robot(model="planar", plane=plane, anchors=[[1, 0], [0, 1], [-1, -1]],
                 attachments=np.zeros((3, 2)), t_min=0, t_max=1)


def _is_rotation(R):
    return np.allclose(R.T @ R, np.eye(3), atol=1e-13) and np.linalg.det(R) == pytest.approx(1)


# -- completion rule ----------------------------------------------------------------------------

def test_completion_examples_by_hand():
    # d = -y: o2 = +z, o1 = o2 x d = z x (-y) = +x: R = [-y, x, z] = Rz(-90) (paper, 3.3)
    np.testing.assert_allclose(complete_frame([0, -1, 0]), rot_z(-90 * DEG), atol=1e-15)
    np.testing.assert_allclose(complete_frame([1, 0, 0]), np.eye(3), atol=1e-15)
    np.testing.assert_allclose(complete_frame([0, 1, 0]), rot_z(90 * DEG), atol=1e-15)
    # vertical d = +z: +x is the reference: o1 = x, o2 = z x x = y
    np.testing.assert_allclose(complete_frame([0, 0, 1]), np.column_stack([EZ, EX, EY]),
                               atol=1e-15)
    # d = -z: o1 = x, o2 = -z x x = -y
    np.testing.assert_allclose(complete_frame([0, 0, -1]), np.column_stack([-EZ, EX, -EY]),
                               atol=1e-15)
    # unnormalised d = (1, 0, 1)/sqrt2: o2 = z - (d.z) d = (-1, 0, 1)/sqrt2,
    # o1 = o2 x d = (0*1 - 1*0, 1*1 - (-1)*1, 0)/2 = +y
    s = 1 / math.sqrt(2)
    np.testing.assert_allclose(complete_frame([3, 0, 3]),
                               np.column_stack([[s, 0, s], [0, 1, 0], [-s, 0, s]]), atol=1e-15)


def test_completion_rule_properties_random():
    rng = np.random.default_rng(10)
    d = rng.normal(size=(400, 3))
    d[:50, :2] *= 1e-3  # some within the near-vertical cone
    R = complete_frame(d)
    du = d / np.linalg.norm(d, axis=1, keepdims=True)
    vertical = np.abs(du[:, 2]) > tol.DIRECTION_VERTICAL_COS
    assert 30 < vertical.sum() < 100
    for Ri, di, v in zip(R, du, vertical, strict=True):
        assert _is_rotation(Ri)
        np.testing.assert_allclose(Ri[:, 0], di, atol=1e-14)
        if v:  # o1 is +x made orthogonal to d
            assert abs(Ri[:, 1] @ np.cross(di, EX)) < 1e-13 and Ri[0, 1] > 0
        else:  # o2 is +z made orthogonal to d: o1 is horizontal, o2 points up
            assert abs(Ri[2, 1]) < 1e-13 and Ri[2, 2] > 0


def test_completion_batched_matches_single():
    d = np.array([[0.3, -0.2, 0.9], [0.001, 0.0, 1.0], [-1, 2, 0.5]])
    R = complete_frame(d)
    for i in range(3):
        np.testing.assert_array_equal(R[i], complete_frame(d[i]))


def test_spatial_and_planar_frames():
    R = rot_z(0.3) @ rot_x(0.2)
    T = spatial_frames(R)[0]
    np.testing.assert_array_equal(T[:3, :3], R)
    np.testing.assert_array_equal(T[3:, 3:], R)
    np.testing.assert_array_equal(T[:3, 3:], 0)
    T = planar_frames([30 * DEG, 120 * DEG], sign=-1.0)
    assert T.shape == (2, 3, 3)
    c, s = math.cos(30 * DEG), math.sin(30 * DEG)
    # o is d turned +90 degrees: (-s, c)
    np.testing.assert_allclose(T[0], [[c, -s, 0], [s, c, 0], [0, 0, -1]], atol=1e-15)


def test_frames_from_directions():
    rs, rp = _spatial(), _planar()
    T = frames_from_directions(rs, [[0, -2, 0], [0, 0, 5]])
    np.testing.assert_allclose(T[0][:3, :3], rot_z(-90 * DEG), atol=1e-15)
    np.testing.assert_allclose(frame_direction(rs, T[1]), [0, 0, 1])
    Tp = frames_from_directions(rp, [[1, 1], [0, -3]])
    np.testing.assert_allclose(Tp[0, :2, 0], [2 ** -0.5] * 2)
    np.testing.assert_allclose(Tp[1, :2, :2], [[0, 1], [-1, 0]], atol=1e-15)
    # planar angles (radians) as a 1-D array
    np.testing.assert_allclose(frames_from_directions(rp, [math.pi / 2])[0, :2, 0], [0, 1],
                               atol=1e-15)
    with pytest.raises(CablewecError, match="3 components"):
        frames_from_directions(rs, [[1, 0]])
    with pytest.raises(CablewecError, match="non-zero"):
        frames_from_directions(rs, [[0, 0, 0]])
    with pytest.raises(CablewecError, match="finite"):
        frames_from_directions(rp, [[np.nan, 1]])


# -- parsing ------------------------------------------------------------------------------------

@pytest.mark.parametrize("text, R", [
    ("+x", np.eye(3)),
    ("x", np.eye(3)),
    ("-Y", rot_z(-90 * DEG)),
    ("rz:-90", rot_z(-90 * DEG)),
    ("rz:-90,rx:30", rot_z(-90 * DEG) @ rot_x(30 * DEG)),
    ("ry:45, rz:10", rot_y(45 * DEG) @ rot_z(10 * DEG)),
    ("0,-1,0", rot_z(-90 * DEG)),
    ("0,0,1,1,0,0,0,1,0", np.column_stack([[0, 1, 0], [0, 0, 1], [1, 0, 0]])),  # row-major
])
def test_parse_spatial(text, R):
    T = parse_direction(_spatial(), text)
    np.testing.assert_allclose(T, spatial_frames(R)[0], atol=1e-15)


def test_parse_default():
    np.testing.assert_array_equal(parse_direction(_spatial(), None), np.eye(6))
    np.testing.assert_array_equal(parse_direction(_planar(), "  "), np.eye(3))


@pytest.mark.parametrize("plane, text, torque, d, sign", [
    ("xy", "+x", False, (1, 0), 1),
    ("xy", "-x", False, (-1, 0), 1),
    ("xy", "+y", False, (0, 1), 1),
    ("xy", "30", False, (math.cos(30 * DEG), math.sin(30 * DEG)), 1),
    ("xy", "1,1", False, (2 ** -0.5, 2 ** -0.5), 1),
    ("xz", "+z", False, (0, 1), 1),
    ("xz", "-z", False, (0, -1), 1),
    ("xz", "90", False, (0, 1), 1),
    ("xy", "-z", True, (1, 0), -1),  # torque about the negative normal
    ("xy", "+z", True, (1, 0), 1),
    ("xz", "-y", True, (1, 0), -1),
    ("xz", "y", True, (1, 0), 1),
])
def test_parse_planar(plane, text, torque, d, sign):
    T = parse_direction(_planar(plane), text, torque=torque)
    np.testing.assert_allclose(T[:2, 0], d, atol=1e-15)
    np.testing.assert_allclose(T[:2, 1], [-d[1], d[0]], atol=1e-15)  # o = d turned +90 deg
    assert T[2, 2] == sign


@pytest.mark.parametrize("robot, text, torque, match", [
    ("xy", "+z", False, "normal to the plane xy"),
    ("xz", "-y", False, "normal to the plane xz"),
    ("xy", "1,2,3", False, "got 3 numbers"),
    ("xy", "0,0", False, "non-zero"),
    ("xy", "inf", False, "finite"),
    ("xy", "+q", False, "cannot read"),
    ("xy", "rz:30", False, "cannot read"),
    ("spatial", "1,0", False, "got 2 numbers"),
    ("spatial", "0,0,0", False, "non-zero"),
    ("spatial", "1,0,nan", False, "finite"),
    ("spatial", "rq:30", False, "unknown elementary rotation"),
    ("spatial", "rz:abc", False, "cannot read"),
    ("spatial", "1,0,0,0,1,0,0,0,2", False, "not a rotation"),
    ("spatial", "1,0,0,0,1,0,0,0,-1", False, "not a rotation"),  # a reflection
    ("spatial", "0.7071,0.7071,0,-0.7071,0.7071,0,0,0,1", False, "not a rotation"),  # rounded
])
def test_parse_refuses(robot, text, torque, match):
    r = _spatial() if robot == "spatial" else _planar(robot)
    with pytest.raises(CablewecError, match=match) as ei:
        parse_direction(r, text, torque=torque, label="--direction")
    assert ei.value.field == "--direction" and "\n" not in str(ei.value)


def test_component_names():
    assert component_names(_spatial()) == ("f_d", "f_o1", "f_o2", "t_d", "t_o1", "t_o2")
    assert component_names(_planar()) == ("f_d", "f_o", "t")


# -- frame validation ---------------------------------------------------------------------------

def test_check_frame_accepts_valid_frames():
    rng = np.random.default_rng(11)
    for d in rng.normal(size=(10, 3)):
        T = spatial_frames(complete_frame(d))[0]
        np.testing.assert_array_equal(check_frame(_spatial(), T), T)
    for a in rng.uniform(-4, 4, 5):
        for sign in (1.0, -1.0):
            T = planar_frames([a], sign)[0]
            np.testing.assert_array_equal(check_frame(_planar(), T), T)


@pytest.mark.parametrize("robot, T", [
    ("spatial", np.ones((6, 6))),
    ("spatial", -np.eye(6)),  # det -1
    ("spatial", np.eye(3)),  # wrong shape
    ("spatial", np.block([[np.eye(3), np.zeros((3, 3))],
                          [np.zeros((3, 3)), rot_z(0.1)]])),  # two different rotations
    ("planar", 2 * np.eye(3)),
    ("planar", np.diag([1.0, -1.0, 1.0])),  # reflected in-plane frame
    ("planar", np.diag([1.0, 1.0, 0.5])),
])
def test_check_frame_refuses(robot, T):
    r = _spatial() if robot == "spatial" else _planar()
    with pytest.raises(CablewecError, match="direction frame"):
        check_frame(r, T)
