"""SEW (wrench closure) for m > n + 2 cables by the engine: the same masks as the HiGHS TF route
(issue 15 item 4), on seeded robots, grids and poses near the boundary, and a hand-worked case."""

import numpy as np
import pytest

from cablewec import load_robot
from cablewec._base import tolerances
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.tension_factor import tension_factor_raw
from cablewec.analyses.workspace import membership, tf_upper_bound, workspace
from cablewec.evaluation.result import BY_ENGINE, BY_HIGHS
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import structure_matrix
from tests import cases
from tests.cases import EXAMPLES
from tests.oracles import positive_self_stress

#: Four more cables for the paper's spatial robot (anchors at edge midpoints of its cube).
EXTRA = ([[0, -1, 1], [0, 1, -1], [-1, 0, 1], [1, 0, -1]],
         [[0, -0.05, 0.1], [0, 0.05, -0.1], [-0.2, 0, 0.1], [0.2, 0, -0.1]])


def _spatial(m):
    """examples/spatial_8.toml with m - 8 of :data:`EXTRA` added (m = 10 or 12)."""
    r = load_robot(EXAMPLES / "spatial_8.toml")
    k = m - 8
    return Robot(model="spatial", anchors=np.vstack([r.anchors, EXTRA[0][:k]]),
                 attachments=np.vstack([r.attachments, EXTRA[1][:k]]), t_min=0.5, t_max=10.0,
                 mass=0.5)


def _tf(robot, poses):
    """The HiGHS TF of the best self-stress (the LP the HiGHS route decides on)."""
    poses = np.asarray(poses, float)
    S = structure_matrix(robot, poses, strict=False)
    return tension_factor_raw(robot, poses, S, np.zeros((len(poses), robot.n)), robot.t_min,
                              robot.t_max, bounded=False, solver="highs")[0]


def _cross(order, b=0.1):
    """The planar cross robot (tests/cases.py: S = [[1,-1,0,0],[0,0,1,-1],[-b,-b,b,b]] at the
    origin) with its cables taken in ``order`` (repeats allowed)."""
    anchors = np.array([[2, b], [-2, -b], [b, 2], [-b, -2]])
    attach = np.array([[0, b], [0, -b], [b, 0], [-b, 0]])
    return Robot(model="planar", plane="xy", anchors=anchors[order], attachments=attach[order],
                 t_min=1, t_max=10)


def test_hand_worked_six_cables():
    """Cables 1,2,3,4,1,3 of the cross: S z = 0 needs z1 + z5 = z2, z3 + z6 = z4 and (torque)
    z2 = z4, so the best self-stress is z2 = z4 = 1, the others 1/2: TF = 1/2, inside.
    Cables 1,1,3,4,3,4: no cable pulls along -x, c = (1, 0, 0) (normal to cables 3 and 4) has
    S.T c >= 0: TF = 0, outside."""
    inside, outside = _cross([0, 1, 2, 3, 0, 2]), _cross([0, 0, 2, 3, 2, 3])
    pose = [[0.0, 0.0, 0.0]]
    for r, tf, want in ((inside, 0.5, True), (outside, 0.0, False)):
        S = structure_matrix(r, pose)
        assert abs(float(_tf(r, pose)[0]) - tf) < 1e-9
        ub = float(tf_upper_bound(S)[0])
        assert ub >= tf - 1e-12 and ub < tf + 1e-12  # over all facet normals: the TF itself
        for solver in ("engine", "highs"):
            mem = membership(r, pose, solver=solver)
            assert mem.inside.tolist() == [want]
            assert mem.solver[0] == (BY_HIGHS if solver == "highs" else BY_ENGINE)


@pytest.mark.parametrize("m", [10, 12])
def test_spatial_grid_equals_highs(m):
    """The paper's robot with 10 and 12 cables on an x-y grid and a tilted x-z grid: the engine's
    masks equal the HiGHS route's, and the engine answers almost every pose."""
    r = _spatial(m)
    for specs, base in ((["x=-1:1:21", "y=-1:1:21"], [0, 0, 0]),
                        (["x=-0.9:0.9:15", "z=-0.9:0.9:15"], [0, 0.2, 0, 10, -5, 20])):
        g = parse_grid(r, specs, base)
        a = workspace(r, g)
        h = workspace(r, g, solver="highs")
        assert np.array_equal(a.mask, h.mask)
        assert np.all(h.solver == BY_HIGHS)
        assert np.mean(a.solver == BY_ENGINE) > 0.95
        assert 0.1 < a.fraction < 0.9


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_random_robots_equal_highs_and_a_direct_lp(seed):
    rng = np.random.default_rng(100 + seed)
    planar = seed % 2 == 0
    m = int(rng.integers(6, 9)) if planar else int(rng.integers(9, 12))
    r = cases.planar_robot(rng, m) if planar else cases.spatial_robot(rng, m)
    poses = cases.random_poses(rng, r, 150, tilt=0.3)
    a = membership(r, poses, solver="engine")
    h = membership(r, poses, solver="highs")
    assert np.array_equal(a.inside, h.inside) and np.array_equal(a.invalid, h.invalid)
    S = structure_matrix(r, poses, strict=False)
    tf = _tf(r, poses)
    clear = np.isfinite(tf) & ((tf > 1e-6) | (tf < 1e-12))
    assert clear.sum() > 100
    for p in np.flatnonzero(clear)[:40]:  # independent LP, away from the threshold
        assert a.inside[p] == positive_self_stress(S[p])
    ok = np.isfinite(tf)
    ub = tf_upper_bound(S[ok])
    assert np.all(ub >= tf[ok] - 1e-9)  # a valid upper bound
    assert np.allclose(ub, tf[ok], atol=1e-7)  # ... and over all facets the TF itself


def test_poses_near_the_boundary():
    """Bisection between an inside and an outside pose down to TF ~ 1e-13: poses with TF on
    both sides of SEW_TF_MIN and in the HiGHS band [SEW_TF_OUTSIDE, SEW_TF_INSIDE]; the masks
    equal the HiGHS route's, the band's poses are marked HiGHS (so are most poses just
    outside: the engine hands their WEC LPs over, although the facet bound then decides)."""
    r = _spatial(10)
    rng = np.random.default_rng(7)
    g = parse_grid(r, ["x=-1:1:9", "y=-1:1:9"], [0, 0, 0]).poses()
    h = membership(r, g, solver="highs").inside
    ins, outs = g[h], g[~h]
    pairs = [(ins[rng.integers(len(ins))], outs[rng.integers(len(outs))]) for _ in range(6)]
    lo = np.array([a for a, _ in pairs])
    hi = np.array([b for _, b in pairs])
    steps = []  # the six bisections side by side: one HiGHS membership call per step
    for k in range(60):
        mid = 0.5 * (lo + hi)
        inside = membership(r, mid, solver="highs").inside[:, None]
        lo, hi = np.where(inside, mid, lo), np.where(inside, hi, mid)
        if k >= 8:
            steps.append(np.stack([lo, hi], axis=1))
    # the grid, then each bisection's (lo, hi) pairs in turn
    pts = np.concatenate([g, np.stack(steps, axis=1).reshape(-1, g.shape[1])])
    tf = _tf(r, pts)
    a = membership(r, pts, solver="engine")
    h = membership(r, pts, solver="highs")
    assert np.array_equal(a.inside, h.inside)
    band = (tf > tolerances.SEW_TF_OUTSIDE) & (tf < tolerances.SEW_TF_INSIDE)
    assert band.sum() >= 6 and np.all(a.solver[band] == BY_HIGHS)
    assert np.any(a.inside & (tf < 1e-6)) and np.any(~a.inside)
    far = tf > 1e-3  # the grid: the engine answers it
    assert far.sum() >= 10 and np.mean(a.solver[far] == BY_ENGINE) > 0.9


@pytest.mark.routing
def test_auto_sends_a_small_job_to_highs():
    from cablewec.solvers import choice

    r = _spatial(10)
    pose = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]
    small = membership(r, pose)  # auto, 1 pose <= SMALL_JOB_LPS: HiGHS whole
    assert small.inside.tolist() == [True] and small.solver[0] == BY_HIGHS
    big = membership(r, np.zeros((choice.SMALL_JOB_LPS + 1, 6)))
    assert big.inside.all() and np.all(big.solver == BY_ENGINE)
