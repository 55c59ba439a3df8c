"""Structure matrix S (Eq. 1) and wrench matrix W = [S w_e] (Eq. 2): hand-computed columns for
rotated platforms and both planar conventions, gravity, zero-length cables, rank, and an
independent check of S by finite differences of cable lengths (dL = -S^T [dp; dtheta])."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from cablewec._base.errors import InvalidPoseError
from cablewec.evaluation.evaluate import evaluate, wec
from cablewec.evaluation.result import INVALID_POSE, OPTIMAL
from cablewec.model.query import make_query
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import (
    cable_vectors,
    external_wrench,
    invalid_poses,
    planar_rows,
    structure_matrix,
    structure_rank,
    wrench_matrix,
)

DEG = np.pi / 180


def _skew(v):
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], float)


# -- hand-computed columns ----------------------------------------------------------------------

def test_spatial_yaw_90_by_hand():
    """Yaw 90 deg maps attachment (0.2, 0, 0) to r = (0, 0.2, 0). Pose (0.5, -0.3, 0.1):
    cable 1 to anchor (0.5, 2, 0.1): u = (0, 1, 0), r x u = 0;
    cable 2 to anchor (2.5, -0.1, 0.1): u = (1, 0, 0), r x u = (0, 0.2, 0) x (1, 0, 0)
    = (0, 0, -0.2);
    cable 3 (attachment at the COM) to (3.5, 3.7, 0.1): u = (0.6, 0.8, 0), r x u = 0."""
    r = Robot(model="spatial", anchors=[[0.5, 2, 0.1], [2.5, -0.1, 0.1], [3.5, 3.7, 0.1]],
              attachments=[[0.2, 0, 0], [0.2, 0, 0], [0, 0, 0]], t_min=0, t_max=1)
    pose = [0.5, -0.3, 0.1, 0, 0, 90 * DEG]
    u, rr, length = cable_vectors(r, pose)
    np.testing.assert_allclose(rr[0], [[0, 0.2, 0], [0, 0.2, 0], [0, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(length[0], [2.1, 2.0, 5.0], atol=1e-14)
    S = structure_matrix(r, pose)
    assert S.shape == (1, 6, 3)
    expected = np.array([[0, 1, 0, 0, 0, 0], [1, 0, 0, 0, 0, -0.2], [0.6, 0.8, 0, 0, 0, 0]]).T
    np.testing.assert_allclose(S[0], expected, atol=1e-14)


def test_spatial_roll_then_yaw_by_hand():
    """rx = 90 then rz = 90 (fixed axes): platform x -> world y, y -> z, z -> x.
    b = (0.2, 0, 0) -> r = (0, 0.2, 0); anchor (1, 0.2, 0): u = +x, r x u = (0, 0, -0.2).
    b = (0, 0.1, 0) -> r = (0, 0, 0.1); anchor (0, 1, 0.1): u = +y, r x u = (-0.1, 0, 0).
    b = (0, 0, 0.3) -> r = (0.3, 0, 0); anchor (0.3, 0, -2): u = -z, r x u = (0, 0.3, 0)."""
    r = Robot(model="spatial", anchors=[[1, 0.2, 0], [0, 1, 0.1], [0.3, 0, -2]],
              attachments=[[0.2, 0, 0], [0, 0.1, 0], [0, 0, 0.3]], t_min=0, t_max=1)
    S = structure_matrix(r, [0, 0, 0, 90 * DEG, 0, 90 * DEG])[0]
    expected = np.array([[1, 0, 0, 0, 0, -0.2], [0, 1, 0, -0.1, 0, 0],
                         [0, 0, -1, 0, 0.3, 0]]).T
    np.testing.assert_allclose(S, expected, atol=1e-14)


def test_spatial_pitch_by_hand():
    """ry = 90: platform x -> world -z. b = (0.2, 0, 0) -> r = (0, 0, -0.2); anchor (1, 0, -0.2):
    u = +x, r x u = (0, 0, -0.2) x (1, 0, 0) = (0, -0.2, 0)."""
    r = Robot(model="spatial", anchors=[[1, 0, -0.2], [0, 1, 0]],
              attachments=[[0.2, 0, 0], [0, 0, 0]], t_min=0, t_max=1)
    S = structure_matrix(r, [0, 0, 0, 0, 90 * DEG, 0])[0]
    np.testing.assert_allclose(S[:, 0], [1, 0, 0, 0, -0.2, 0], atol=1e-14)


def test_plane_xz_convention_by_hand():
    """Plane xz, wrench [f_x, f_z, t_y], torque about +y.
    Cable 1: attachment 0.1 above the COM, pulling +x (anchor (2, 0.1)): r = (0, 0, 0.1),
    u = (1, 0, 0), r x u = (0, +0.1, 0): t = +0.1 per newton.
    Cable 2: attachment at x = +0.2, pulling up (anchor (0.2, 1)): r x u = (0.2,0,0) x (0,0,1)
    = (0, -0.2, 0): t = -0.2 (counter-clockwise on the page is negative about +y)."""
    r = Robot(model="planar", plane="xz", anchors=[[2, 0.1], [0.2, 1]],
              attachments=[[0, 0.1], [0.2, 0]], t_min=0, t_max=1, mass=5.0)
    W = wrench_matrix(r, [0, 0, 0])
    assert W.shape == (1, 3, 3)
    np.testing.assert_allclose(W[0, :, 0], [1, 0, 0.1], atol=1e-15)
    np.testing.assert_allclose(W[0, :, 1], [0, 1, -0.2], atol=1e-15)
    np.testing.assert_allclose(W[0, :, 2], [0, -5.0 * 9.81, 0], atol=1e-12)  # f_q = -m g
    assert planar_rows(r) == [0, 2, 4]


def test_plane_xz_rotated_platform_by_hand():
    """Angle +90 deg about +y: attachment (0.2, 0) (x, z) goes to (0, -0.2), below the COM.
    Anchor (1, -0.2): u = +x, r x u = (0, 0, -0.2) x (1, 0, 0) = (0, -0.2, 0): t = -0.2."""
    r = Robot(model="planar", plane="xz", anchors=[[1, -0.2], [0, 1]],
              attachments=[[0.2, 0], [0, 0]], t_min=0, t_max=1)
    S = structure_matrix(r, [0, 0, 90 * DEG])[0]
    np.testing.assert_allclose(S[:, 0], [1, 0, -0.2], atol=1e-15)


def test_plane_xy_convention_by_hand():
    """Plane xy, wrench [f_x, f_y, t_z]. Attachment (0.1, 0) pulled +y (anchor (0.1, 1)):
    r x u = (0.1,0,0) x (0,1,0) = (0, 0, 0.1). At angle +90 deg the attachment is at (0, 0.1);
    pulled -x (anchor (-1, 0.1)): r x u = (0,0.1,0) x (-1,0,0) = (0, 0, +0.1). Gravity is normal
    to the plane: no in-plane effect however heavy the platform."""
    r = Robot(model="planar", plane="xy", anchors=[[0.1, 1], [-1, 0.1]],
              attachments=[[0.1, 0], [0.1, 0]], t_min=0, t_max=1, mass=50.0)
    W0 = wrench_matrix(r, [0, 0, 0])[0]
    np.testing.assert_allclose(W0[:, 0], [0, 1, 0.1], atol=1e-15)
    np.testing.assert_array_equal(W0[:, 2], [0, 0, 0])
    S90 = structure_matrix(r, [0, 0, 90 * DEG])[0]
    np.testing.assert_allclose(S90[:, 1], [-1, 0, 0.1], atol=1e-15)
    assert planar_rows(r) == [0, 1, 5]


def test_spatial_gravity_and_extra_wrench():
    r = Robot(model="spatial", anchors=np.eye(3), attachments=np.zeros((3, 3)), t_min=0,
              t_max=1, mass=0.5, gravity=9.8, external_wrench=[1, 2, 3, 4, 5, 6])
    we = external_wrench(r, 2, extra=[0, 0, 0, 0, 0, -1])
    np.testing.assert_allclose(we, [[1, 2, 3 - 4.9, 4, 5, 5]] * 2)
    W = wrench_matrix(r, [[0.1, 0, 0], [0, 0.1, 0]], extra_wrench=[0, 0, 1, 0, 0, 0])
    np.testing.assert_allclose(W[:, :, 3], [[1, 2, 4 - 4.9, 4, 5, 6]] * 2)


def test_planar_external_wrench_components():
    r = Robot(model="planar", plane="xz", anchors=[[1, 0], [0, 1]], attachments=np.zeros((2, 2)),
              t_min=0, t_max=1, mass=2.0, gravity=10.0, external_wrench=[1, 2, 3])
    np.testing.assert_allclose(external_wrench(r, 1), [[1, 2 - 20, 3]])
    rxy = Robot(model="planar", plane="xy", anchors=[[1, 0], [0, 1]],
                attachments=np.zeros((2, 2)), t_min=0, t_max=1, mass=2.0, gravity=10.0,
                external_wrench=[1, 2, 3])
    np.testing.assert_allclose(external_wrench(rxy, 1, extra=[1, 1, 1]), [[2, 3, 4]])


# -- W = [S w_e] and w = W [tau; 1] ------------------------------------------------------------

def _random_spatial(rng, m):
    return Robot(model="spatial", anchors=rng.uniform(-2, 2, (m, 3)),
                 attachments=rng.uniform(-0.2, 0.2, (m, 3)), t_min=0, t_max=1,
                 mass=rng.uniform(0, 2), external_wrench=rng.normal(size=6))


def test_wrench_is_sum_of_cable_forces_and_moments():
    """w = W [tau; 1] equals the sum over cables of the force tau_i u_i and the moment of that
    force about the COM, (Q b_i) x tau_i u_i, plus gravity and the extra wrench (Eq. 2), with u_i
    and Q computed here from scratch."""
    rng = np.random.default_rng(3)
    r = _random_spatial(rng, 7)
    poses = np.column_stack([rng.uniform(-0.3, 0.3, (5, 3)), rng.uniform(-1, 1, (5, 3))])
    W = wrench_matrix(r, poses)
    assert W.shape == (5, 6, 8)
    for p, Wp in zip(poses, W, strict=True):
        Q = expm(_skew([0, 0, p[5]])) @ expm(_skew([0, p[4], 0])) @ expm(_skew([p[3], 0, 0]))
        tau = rng.uniform(0, 1, 7)
        f, t = np.zeros(3), np.zeros(3)
        for a, b, ti in zip(r.anchors, r.attachments, tau, strict=True):
            rr = Q @ b
            v = a - p[:3] - rr
            force = ti * v / np.linalg.norm(v)
            f += force
            t += np.cross(rr, force)
        f[2] -= r.mass * r.gravity
        expected = np.concatenate([f, t]) + r.external_wrench
        np.testing.assert_allclose(Wp @ np.append(tau, 1.0), expected, atol=1e-12)


def _lengths(anchors, attachments, p, Q):
    return np.linalg.norm(anchors - p - attachments @ Q.T, axis=1)


def test_spatial_S_is_minus_length_jacobian():
    """Virtual work: a small twist (dp, dtheta) of the platform (world axes, about the COM) changes
    cable i's length by -(u_i . dp + (r_i x u_i) . dtheta). Central differences, computed with no
    cablewec code, must reproduce S^T."""
    rng = np.random.default_rng(4)
    r = _random_spatial(rng, 8)
    pose = np.array([0.1, -0.2, 0.05, 0.3, -0.4, 0.7])
    S = structure_matrix(r, pose)[0]
    Q0 = (expm(_skew([0, 0, pose[5]])) @ expm(_skew([0, pose[4], 0]))
          @ expm(_skew([pose[3], 0, 0])))
    h = 1e-6
    J = np.zeros((8, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        Lp = _lengths(r.anchors, r.attachments, pose[:3] + e[:3], expm(_skew(e[3:])) @ Q0)
        Lm = _lengths(r.anchors, r.attachments, pose[:3] - e[:3], expm(_skew(-e[3:])) @ Q0)
        J[:, k] = (Lp - Lm) / (2 * h)
    np.testing.assert_allclose(-J, S.T, atol=1e-8)


@pytest.mark.parametrize("plane", ["xy", "xz"])
def test_planar_S_is_minus_length_jacobian_in_pose_coordinates(plane):
    """For a planar robot the pose is (p, q, angle) with the angle about the same axis as the
    torque t: dL = -S^T d(pose). Finite differences of the cable lengths in the plane."""
    rng = np.random.default_rng(5)
    anchors = rng.uniform(-2, 2, (5, 2))
    attach = rng.uniform(-0.3, 0.3, (5, 2))
    r = Robot(model="planar", plane=plane, anchors=anchors, attachments=attach, t_min=0, t_max=1)
    pose = np.array([0.2, -0.1, 0.4])
    S = structure_matrix(r, pose)[0]

    def lengths(ps):
        c, s = np.cos(ps[2]), np.sin(ps[2])
        # angle about +z (xy) turns p toward q; about +y (xz) it turns x toward -z: p toward -q
        R2 = np.array([[c, -s], [s, c]]) if plane == "xy" else np.array([[c, s], [-s, c]])
        return np.linalg.norm(anchors - ps[:2] - attach @ R2.T, axis=1)

    h = 1e-6
    J = np.column_stack([(lengths(pose + h * e) - lengths(pose - h * e)) / (2 * h)
                         for e in np.eye(3)])
    np.testing.assert_allclose(-J, S.T, atol=1e-8)


def test_batch_first_shapes():
    rng = np.random.default_rng(6)
    r = _random_spatial(rng, 4)
    poses = rng.uniform(-0.1, 0.1, (11, 6))
    assert structure_matrix(r, poses).shape == (11, 6, 4)
    W = wrench_matrix(r, poses)
    assert W.shape == (11, 6, 5)
    np.testing.assert_array_equal(W[:, :, :4], structure_matrix(r, poses))
    for i in (0, 7):
        np.testing.assert_array_equal(W[i], wrench_matrix(r, poses[i])[0])
    u, rr, length = cable_vectors(r, poses)
    assert u.shape == rr.shape == (11, 4, 3) and length.shape == (11, 4)
    np.testing.assert_allclose(np.linalg.norm(u, axis=-1), 1.0, rtol=1e-14)


# -- zero-length cables and rank ----------------------------------------------------------------

def _crossing_robot():
    # cable 2's attachment (-0.2, -0.1) meets its anchor (1, -1) at pose (1.2, -0.9)
    return Robot(model="planar", plane="xy", anchors=[[-1, -1], [1, -1], [1, 1], [-1, 1]],
                 attachments=[[0.2, -0.1], [-0.2, -0.1], [-0.2, 0.1], [0.2, 0.1]], t_min=5,
                 t_max=100)


def test_zero_length_cable_is_an_error_not_nan():
    r = _crossing_robot()
    bad = [1.2, -0.9, 0.0]
    with pytest.raises(InvalidPoseError, match="cable 2") as ei:
        structure_matrix(r, bad)
    assert "\n" not in str(ei.value)
    with pytest.raises(InvalidPoseError):
        wrench_matrix(r, bad)
    with pytest.raises(InvalidPoseError):
        wec(r, bad, make_query(r, direction="+x"), solver="highs")
    S = structure_matrix(r, [bad, [0, 0, 0]], strict=False)
    assert np.all(np.isnan(S[0, :, 1])) and np.all(np.isfinite(S[1]))
    np.testing.assert_array_equal(invalid_poses(r, [bad, [0, 0, 0], [1.2, -0.9, 0.1]]),
                                  [True, False, False])


def test_zero_length_cable_in_a_batch_is_marked():
    r = _crossing_robot()
    b = evaluate(r, [[1.2, -0.9, 0.0], [-0.2, 0.2, 0.0]], make_query(r, direction="+x"),
                 solver="highs")
    assert b.status[0, 0] == INVALID_POSE and np.isnan(b.values[0, 0])
    assert b.status[1, 0] == OPTIMAL and np.isfinite(b.values[1, 0])


def test_nearly_zero_length_is_still_a_pose():
    r = _crossing_robot()
    # the attachment is 1e-5 m past its anchor (x = 1 + 1e-5): the cable points back along -x
    # (below ZERO_CABLE_LENGTH_RTOL = 1e-6 of the robot's size the pose is invalid)
    S = structure_matrix(r, [1.2 + 1e-5, -0.9, 0.0])[0]
    np.testing.assert_allclose(S[:2, 1], [-1, 0], atol=1e-6)


def test_structure_rank():
    rng = np.random.default_rng(7)
    r = _random_spatial(rng, 8)
    assert structure_rank(structure_matrix(r, np.zeros((3, 6)))).tolist() == [6, 6, 6]
    # every attachment at the COM: no torque at all, rank 3
    point = Robot(model="spatial", anchors=r.anchors, attachments=np.zeros((8, 3)), t_min=0,
                  t_max=1)
    assert structure_rank(structure_matrix(point, np.zeros(6))).tolist() == [3]
    # planar point platform: the torque row is zero, rank 2 < n = 3
    pp = Robot(model="planar", plane="xy", anchors=[[1, 0], [0, 1], [-1, 0]],
               attachments=np.zeros((3, 2)), t_min=0, t_max=1)
    assert structure_rank(structure_matrix(pp, [0.1, 0.2])).tolist() == [2]
    # two cables: at most rank 2
    assert structure_rank(structure_matrix(_random_spatial(rng, 2), np.zeros(6))).tolist() == [2]
