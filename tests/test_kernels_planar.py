"""The fused planar kernel (_kernels/planar.py) against the generic zonotope path it
replaces for n = 3: bit for bit the same codes, values and tensions, on generic robots and on the
degenerate planar cases of scripts/adversarial.py (parallel, collinear, duplicated cables,
boundary queries, pinned tensions...). Through the engine, it agrees with HiGHS."""

import numpy as np
import pytest

from cablewec import evaluate, make_query
from cablewec._kernels import codes
from cablewec._kernels import zonotope as zk
from cablewec._kernels.planar import all_fixed_planar
from cablewec._kernels.tolerance_vectors import zonotope_tolerances
from cablewec.evaluation.result import OPTIMAL
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import wrench_matrix
from cablewec.solvers.engine import direction_data, facet_subsets
from tests import adversarial_cases as adv


def both(W, frames, q):
    """(codes, values, taus) of the generic kernel and of the planar one."""
    subsets = facet_subsets(q.t_min, q.t_max, 3)
    t_lo = np.ascontiguousarray(q.t_min, dtype=float)
    t_hi = np.ascontiguousarray(q.t_max, dtype=float)
    E, W0, vnorm = direction_data(frames, q)
    tols = zonotope_tolerances(float(np.max(np.abs(t_hi))))
    P, D, m = W.shape[0], frames.shape[0], W.shape[2] - 1
    out = []
    for kernel in (zk.all_fixed_from_w, all_fixed_planar):
        values = np.full((P, D), -7.0)
        codes = np.full((P, D), -1, dtype=np.int8)
        taus = np.full((P, D, m), np.nan)
        kernel(np.ascontiguousarray(W), subsets, t_lo, t_hi, E, W0, vnorm, tols, True, 3,
               values, codes, taus)
        out.append((codes, values, taus))
    return out


def assert_identical(a, b):
    for x, y in zip(a, b, strict=True):
        assert x.shape == y.shape
        assert np.array_equal(x, y, equal_nan=True)


def test_hand_cases():
    """Two horizontal cables through the centre of mass (to (+-2, 0), attached at (+-0.5, 0)) and
    two vertical ones (to (+-0.5, 2), attached at (+-0.5, 0)), tensions 0..10. With f_y fixed at
    5 N and the torque at 0 the vertical cables take 2.5 N each, so along +x the WEC is 10 N (the
    +x cable full, the -x one slack). A point platform (every cable through the centre: Z flat)
    is handed over by both paths."""
    r = Robot(model="planar", plane="xy", anchors=[[2, 0], [-2, 0], [0.5, 2], [-0.5, 2]],
              attachments=[[0.5, 0], [-0.5, 0], [0.5, 0], [-0.5, 0]], t_min=0.0, t_max=10.0)
    q = make_query(r, direction="+x", fix={"f_o": 5.0})
    g, p = both(wrench_matrix(r, [[0.0, 0.0, 0.0]]), q.frame[None], q)
    assert_identical(g, p)
    assert p[0][0, 0] == codes.OPTIMAL and p[1][0, 0] == pytest.approx(10.0, abs=1e-12)
    assert np.allclose(p[2][0, 0], [10.0, 0.0, 2.5, 2.5], atol=1e-12)
    point = Robot(model="planar", plane="xy", anchors=[[-1, -1], [1, -1], [1, 1], [-1, 1]],
                  attachments=np.zeros((4, 2)), t_min=0.0, t_max=10.0)
    q = make_query(point, direction="+x")
    g, p = both(wrench_matrix(point, [[0.0, 0.0, 0.0]]), q.frame[None], q)
    assert_identical(g, p)
    assert p[0][0, 0] == codes.HANDOFF


@pytest.mark.parametrize("seed", range(6))
def test_generic_robots_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    for m in (3, 4, 6, 9, 16):  # all fixed needs m >= n
        phi = rng.uniform(0, 2 * np.pi, m)
        r = Robot(model="planar", plane="xy" if seed % 2 else "xz",
                  anchors=1.5 * np.column_stack([np.cos(phi), np.sin(phi)]),
                  attachments=rng.uniform(-0.2, 0.2, (m, 2)),
                  t_min=rng.uniform(0, 2, m), t_max=rng.uniform(20, 60, m),
                  mass=1.0 if seed % 3 == 0 else 0.0)
        fix = {"f_o": float(rng.uniform(-3, 3)), "t": float(rng.uniform(-0.5, 0.5))}
        q = make_query(r, direction="+x", fix=fix if seed % 2 else {})
        poses = np.column_stack([rng.uniform(-0.8, 0.8, (40, 2)), rng.uniform(-0.5, 0.5, 40)])
        W = wrench_matrix(r, poses, strict=False)
        ang = rng.uniform(0, 2 * np.pi, 7)
        frames = np.stack([make_query(r, direction=[np.cos(a), np.sin(a)]).frame for a in ang])
        g, p = both(W, frames, q)
        assert_identical(g, p)
        assert np.any(p[0] == codes.OPTIMAL)


def test_adversarial_planar_cases_bit_for_bit():
    """Every planar all-fixed group among the first 400 of seed 3: degenerate layouts, boundary
    queries, pinned and 1e-6..1e6 tensions, mm and km."""
    seen = 0
    for index in range(400):
        g = adv.make_group(3, index)
        if not g.robot.planar or not g.query.all_fixed:
            continue
        W = wrench_matrix(g.robot, g.poses, extra_wrench=g.query.extra_wrench, strict=False)
        gen, pla = both(W, g.frames, g.query)
        assert_identical(gen, pla)
        seen += 1
    assert seen > 40


def test_engine_uses_it_and_agrees_with_highs():
    rng = np.random.default_rng(9)
    r = Robot(model="planar", plane="xy", anchors=[[-1, -1], [1, -1], [1, 1], [-1, 1], [0, 1.2]],
              attachments=rng.uniform(-0.1, 0.1, (5, 2)), t_min=1.0, t_max=40.0)
    q = make_query(r, direction="+y")
    poses = np.column_stack([rng.uniform(-0.9, 0.9, (300, 2)), rng.uniform(-0.3, 0.3, 300)])
    a = evaluate(r, poses, q, tensions=True)
    b = evaluate(r, poses, q, solver="highs")
    assert np.array_equal(a.status, b.status)
    ok = a.status == OPTIMAL
    assert ok.sum() > 50
    assert np.allclose(a.values[ok], b.values[ok], rtol=1e-9, atol=1e-9)
