"""Tension Factor: closed form and HiGHS LP against independent computations."""

import itertools

import numpy as np
import pytest

from cablewec import load_robot
from cablewec.analyses.tension_factor import self_stress, tension_factor, tension_factor_table
from cablewec.evaluation.result import BY_ENGINE, BY_HIGHS, INFEASIBLE, INVALID_POSE, OPTIMAL
from cablewec.model.wrench_matrix import external_wrench, structure_matrix
from tests.cases import EXAMPLES


def _svd_tf(S):
    """Homogeneous TF from the SVD null vector (independent of the minors): 0 if mixed signs."""
    _, _, vt = np.linalg.svd(S)
    k = vt[-1]
    k = k if k.sum() >= 0 else -k
    return float(k.min() / k.max()) if np.all(k > 0) else 0.0


def _random_planar_poses(rng, n):
    return np.column_stack([rng.uniform(-0.8, 0.8, n), rng.uniform(-0.9, 0.9, n), np.zeros(n)])


@pytest.mark.parametrize("name", ["planar_crossed", "planar_straight"])
def test_unbounded_tf_matches_svd_null_vector(name):
    robot = load_robot(EXAMPLES / f"{name}.toml")
    rng = np.random.default_rng(1)
    poses = np.column_stack([rng.uniform(-1, 1, 80), rng.uniform(-1, 1, 80), np.zeros(80)])
    tf = tension_factor(robot, poses, bounded=False)
    assert np.all(tf.status == OPTIMAL) and np.all(tf.solver == BY_ENGINE)
    S = structure_matrix(robot, poses)
    want = np.array([_svd_tf(s) for s in S])
    assert np.allclose(tf.value, want, rtol=1e-9, atol=1e-9)
    assert np.any(want == 0) and np.any(want > 0.3)  # both sides of the SEW boundary sampled


def test_self_stress_is_in_the_kernel():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    S = structure_matrix(robot, _random_planar_poses(np.random.default_rng(2), 20))
    k = self_stress(S)
    assert np.max(np.abs(np.einsum("pij,pj->pi", S, k))) < 1e-12
    assert np.all(np.linalg.norm(k, axis=1) > 1e-6)


@pytest.mark.parametrize("bounded", [True, False])
def test_closed_form_equals_highs(bounded):
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    poses = _random_planar_poses(np.random.default_rng(3), 40)
    a = tension_factor(robot, poses, bounded=bounded)
    h = tension_factor(robot, poses, bounded=bounded, solver="highs")
    assert np.all(h.solver == BY_HIGHS)
    assert np.array_equal(a.status, h.status)
    ok = a.status == OPTIMAL
    assert np.allclose(a.value[ok], h.value[ok], rtol=1e-9, atol=1e-9)
    if bounded:
        assert np.any(a.status == INFEASIBLE)  # ratio below 5/100 somewhere


def test_bounded_tf_is_unbounded_tf_where_ratio_allows():
    """w_e = 0: bounded TF exists iff the self-stress ratio >= t_min/t_max, and then equals it."""
    robot = load_robot(EXAMPLES / "planar_straight.toml")
    poses = _random_planar_poses(np.random.default_rng(4), 80)
    b = tension_factor(robot, poses)
    u = tension_factor(robot, poses, bounded=False)
    ratio = 5.0 / 100.0
    clear = np.abs(u.value - ratio) > 1e-6
    assert np.array_equal((b.status == OPTIMAL)[clear], (u.value >= ratio)[clear])
    ok = b.status == OPTIMAL
    assert np.allclose(b.value[ok], u.value[ok], rtol=1e-9)
    t = b.tensions[ok]
    assert np.all(t >= 5 - 1e-9) and np.all(t <= 100 + 1e-9)


def _line_tf_max(S, we, t_min, t_max):
    """Exact max TF over tau = tau_p + s k within bounds (m = n + 1), by candidate enumeration.

    min/max along a segment is piecewise linear-fractional: its maximum is at an end of the feasible
    interval or where two tensions cross.
    """
    tau_p = np.linalg.lstsq(S, -we, rcond=None)[0]
    k = np.linalg.svd(S)[2][-1]
    lo, hi = -np.inf, np.inf
    for i in range(len(k)):
        if abs(k[i]) < 1e-14:
            if not t_min[i] - 1e-9 <= tau_p[i] <= t_max[i] + 1e-9:
                return None
            continue
        a, b = (t_min[i] - tau_p[i]) / k[i], (t_max[i] - tau_p[i]) / k[i]
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    if lo > hi + 1e-12:
        return None
    cands = [lo, hi]
    for i, j in itertools.combinations(range(len(k)), 2):
        if abs(k[i] - k[j]) > 1e-14:
            s = (tau_p[j] - tau_p[i]) / (k[i] - k[j])
            if lo <= s <= hi:
                cands.append(s)
    return max(float(np.min(tau_p + s * k) / np.max(tau_p + s * k)) for s in cands)


def test_bounded_tf_with_gravity_matches_segment_enumeration():
    robot = load_robot(EXAMPLES / "suspended_4.toml")
    rng = np.random.default_rng(5)
    poses = np.column_stack([rng.uniform(-0.7, 0.7, 40), rng.uniform(-0.9, 0.6, 40),
                             np.zeros(40)])
    tf = tension_factor(robot, poses)
    S = structure_matrix(robot, poses)
    we = external_wrench(robot, len(poses))
    n_ok = 0
    for p in range(len(poses)):
        want = _line_tf_max(S[p], we[p], robot.t_min, robot.t_max)
        if want is None:
            assert tf.status[p] == INFEASIBLE
            continue
        n_ok += 1
        assert tf.status[p] == OPTIMAL
        assert abs(tf.value[p] - want) <= 1e-8
        tau = tf.tensions[p]
        assert np.allclose(S[p] @ tau, -we[p], atol=1e-7)
    assert n_ok >= 5


def test_spatial_tf_is_certified_and_not_beaten_by_sampling():
    robot = load_robot(EXAMPLES / "spatial_8.toml")
    rng = np.random.default_rng(6)
    poses = np.column_stack([rng.uniform(-0.4, 0.4, 6), rng.uniform(-0.4, 0.4, 6),
                             rng.uniform(-0.4, 0.4, 6), np.zeros((6, 3))])
    tf = tension_factor(robot, poses)
    S = structure_matrix(robot, poses)
    we = external_wrench(robot, len(poses))
    for p in np.flatnonzero(tf.status == OPTIMAL):
        tau = tf.tensions[p]
        assert np.allclose(S[p] @ tau, -we[p], atol=1e-7)
        assert np.all(tau >= 0.5 - 1e-7) and np.all(tau <= 10 + 1e-7)
        assert abs(tf.value[p] - tau.min() / tau.max()) < 1e-7
        # random feasible distributions never beat it
        tau_p = np.linalg.lstsq(S[p], -we[p], rcond=None)[0]
        null = np.linalg.svd(S[p])[2][6:].T  # (8, 2)
        c = rng.normal(size=(4000, 2)) * 20
        cand = tau_p + c @ null.T
        ok = np.all((cand >= 0.5) & (cand <= 10), axis=1)
        if ok.any():
            best = np.max(cand[ok].min(1) / cand[ok].max(1))
            assert best <= tf.value[p] + 1e-9
    assert np.sum(tf.status == OPTIMAL) >= 3


def test_point_platform_and_invalid_pose():
    from cablewec.model.robot import Robot

    r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1], [0, -1]],
              attachments=[[0, 0]] * 4, t_min=1, t_max=10)
    tf = tension_factor(r, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    assert tf.value[0] == pytest.approx(1.0, abs=1e-12)
    assert tf.status[1] == INVALID_POSE and np.isnan(tf.value[1])
    # at (0.5, 0): u = (-1,0), (1,0), (-0.5,1)/|.|, (-0.5,-1)/|.|; self-stress by symmetry
    L = np.hypot(0.5, 1)
    # tau3 = tau4 = t, tau1 = a, tau2 = b: y balanced; x: -a + b - t/L = 0 -> b = a + t/L.
    # best ratio: a = t (min), b = t(1 + 1/L) (max): TF = 1 / (1 + 1/L)
    assert tf.value[2] == pytest.approx(1 / (1 + 1 / L), rel=1e-9)
    d = tf.to_dict()
    assert d["defined"] == 2 and d["status_counts"]["invalid_pose"] == 1
    cols = tension_factor_table(r, tf)
    assert set(cols) >= {"x", "y", "angle", "tf", "status", "tau1", "tau4"}
