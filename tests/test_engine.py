"""The exact engine (solvers/engine.py) against the HiGHS reference, status for status.

Every case is compared with an independent computation: one HiGHS LP per case
(:func:`cablewec.solvers.highs.reference_batch` on W from the public
:func:`wrench_matrix`), or a value
worked out by hand. Random robots are seeded; each test keeps its HiGHS budget small.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cablewec import evaluate, load_robot, make_query, wrench_matrix
from cablewec._base import tolerances as tol
from cablewec.evaluation.result import BY_ENGINE, BY_HIGHS, INFEASIBLE, INVALID_POSE, OPTIMAL
from cablewec.model.direction import frames_from_directions, planar_frames
from cablewec.model.query import Kind
from cablewec.model.robot import Robot
from cablewec.solvers import engine
from cablewec.solvers.engine import solve_batch, solve_poses
from cablewec.solvers.highs import reference_batch
from tests.cases import (
    EXAMPLES,
    cross_robot,
    fixed_query,
    mixed_query,
    random_frames,
    random_poses,
    random_robot,
)

# ---------------------------------------------------------------------------------------------
# agreement


def assert_agree(W, frames, query, values, status, who, taus, *, ref=None):
    """Engine answers equal HiGHS's: status for status, values within AGREEMENT_RTOL/ATOL, and
    tensions that are feasible and achieve the value. Returns ``(vr, sr, handed)``.

    The pairs the engine handed to HiGHS (``who == BY_HIGHS``) are left out of the status and
    value comparison and counted apart (``handed``): their answer is ``reference_batch``'s own on
    the same W, so comparing it with ``reference_batch`` could not fail. Their tensions are still
    checked against the query."""
    vr, sr, _ = reference_batch(W, frames, query) if ref is None else ref
    assert np.all(np.isin(who, (BY_ENGINE, BY_HIGHS)))
    mine = who == BY_ENGINE
    bad = np.argwhere(mine & (status != sr))
    assert bad.size == 0, (f"status differs at {bad[:5].tolist()}: engine "
                           f"{status[tuple(bad[0])]} highs {sr[tuple(bad[0])]}")
    ok = status == OPTIMAL
    allowed = np.maximum(tol.AGREEMENT_RTOL * np.abs(np.nan_to_num(vr)), tol.AGREEMENT_ATOL)
    err = np.where(mine & ok, np.abs(values - vr), 0.0)
    worst = np.unravel_index(np.argmax(err - allowed), err.shape)
    assert np.all(err <= allowed), (f"value differs at {worst}: engine {values[worst]!r} highs "
                                    f"{vr[worst]!r}")
    assert np.all(np.isnan(values[~ok]))
    if taus is not None:
        ts = float(np.max(query.t_max))
        for p, d in np.argwhere(ok):
            tau = taus[p, d]
            assert np.all(tau >= query.t_min - 1e-9 * ts) and np.all(tau <= query.t_max + 1e-9 * ts)
            comps = frames[d].T @ (W[p] @ np.append(tau, 1.0))
            g = query.objective_index
            wscale = np.sum(np.linalg.norm(W[p, :, :-1], axis=0) * query.t_max) + 1.0
            assert abs(comps[g] - values[p, d]) <= 1e-9 * wscale
            for j in range(len(comps)):
                if query.kind[j] == Kind.FIXED:
                    assert abs(comps[j] - query.lo[j]) <= 1e-9 * wscale
                elif query.kind[j] == Kind.BOUNDED:
                    assert query.lo[j] - 1e-9 * wscale <= comps[j] <= query.hi[j] + 1e-9 * wscale
    return vr, sr, int(np.sum(~mine))


def test_assert_agree_fails_on_a_planted_engine_error_and_leaves_handovers_out():
    """The comparison can fail: one engine value off by 1e-7 relative, or one status flipped,
    fails it. A pair marked as handed to HiGHS is not compared (counted apart) -- its answer is
    the reference's own."""
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    rng = np.random.default_rng(5)
    poses, frames = random_poses(rng, robot, 4, tilt=0.1), random_frames(rng, robot, 3)
    q = make_query(robot)
    W = wrench_matrix(robot, poses)
    v, s, w, _ = solve_batch(W, frames, q)
    assert np.all(w == BY_ENGINE) and np.sum(s == OPTIMAL) >= 2
    assert assert_agree(W, frames, q, v, s, w, None)[2] == 0
    p, d = np.argwhere(s == OPTIMAL)[0]
    off = v.copy()
    off[p, d] *= 1 + 1e-7
    with pytest.raises(AssertionError, match="value differs"):
        assert_agree(W, frames, q, off, s, w, None)
    flipped, nan = s.copy(), v.copy()
    flipped[p, d], nan[p, d] = INFEASIBLE, np.nan
    with pytest.raises(AssertionError, match="status differs"):
        assert_agree(W, frames, q, nan, flipped, w, None)
    handed = w.copy()
    handed[p, d] = BY_HIGHS
    assert assert_agree(W, frames, q, off, s, handed, None)[2] == 1


def run_case(robot, poses, frames, query, *, want=True):
    W = wrench_matrix(robot, poses, extra_wrench=query.extra_wrench, strict=False)
    v, s, w, t = solve_batch(W, frames, query, want_tensions=want)
    assert_agree(W, frames, query, v, s, w, t)
    return v, s, w


# ---------------------------------------------------------------------------------------------
# random robots, all else fixed (the zonotope path)


@pytest.fixture(params=["zonotope", "tiny_lp"])
def route(request, monkeypatch):
    """Run an all-fixed test with the zonotope path first, then with the tiny-LP simplex first
    (the other path then retries what the first hands over)."""
    monkeypatch.setattr(engine, "TINY_LP_FIRST_FACETS_PER_DIRECTION",
                        0 if request.param == "tiny_lp" else None)
    return request.param


@pytest.mark.parametrize("planar", [True, False])
@pytest.mark.parametrize("seed", range(4))
def test_all_fixed_random_robots_match_highs(planar, seed, route):
    rng = np.random.default_rng(1000 * planar + seed + 100 * (route == "tiny_lp"))
    n = 3 if planar else 6
    stats = np.zeros(3)
    for _ in range(4):
        m = int(rng.integers(n, 13))
        robot = random_robot(rng, planar, m)
        poses = random_poses(rng, robot, 6)
        frames = random_frames(rng, robot, 5)
        q = fixed_query(rng, robot)
        v, s, w = run_case(robot, poses, frames, q)
        stats += [np.sum(s == OPTIMAL), np.sum(s == INFEASIBLE), np.sum(w == BY_HIGHS)]
    assert stats[0] > 0  # the batch is not all infeasible
    assert stats[2] <= 0.05 * 4 * 30  # handed over rarely on random robots


def test_paper_robots_all_fixed_match_highs(route):
    rng = np.random.default_rng(7)
    for name in ("planar_crossed", "planar_straight", "spatial_8", "suspended_3a",
                 "suspended_3b", "suspended_4"):
        robot = load_robot(EXAMPLES / f"{name}.toml")
        poses = random_poses(rng, robot, 12, tilt=0.2)
        frames = random_frames(rng, robot, 4)
        for objective in ("force", "torque"):
            v, s, w = run_case(robot, poses, frames, make_query(robot, objective=objective))
            assert np.mean(w == BY_ENGINE) >= 0.9


def test_axis_directions_and_symmetric_poses(route):
    """Grid-aligned poses and world-axis directions (exact ties between facets)."""
    for name in ("planar_crossed", "planar_straight", "spatial_8"):
        robot = load_robot(EXAMPLES / f"{name}.toml")
        g = np.array([-0.4, -0.2, 0.0, 0.2, 0.4])
        if robot.planar:
            poses = np.array([[x, y, 0.0] for x in g for y in g])
            frames = planar_frames(np.radians([0, 45, 90, 180, 270]))
        else:
            poses = np.array([[x, y, 0.0, 0, 0, 0] for x in g for y in g])
            frames = frames_from_directions(robot, np.vstack([np.eye(3), -np.eye(3)]))
        for objective in ("force", "torque"):
            run_case(robot, poses, frames, make_query(robot, objective=objective))


# ---------------------------------------------------------------------------------------------
# bounded and free components (the tiny-LP path)


@pytest.mark.parametrize("planar", [True, False])
@pytest.mark.parametrize("seed", range(5))
def test_mixed_queries_random_robots_match_highs(planar, seed):
    rng = np.random.default_rng(2000 + 100 * planar + seed)
    for _ in range(4):
        m = int(rng.integers(2, 13))
        robot = random_robot(rng, planar, m)
        poses = random_poses(rng, robot, 6)
        frames = random_frames(rng, robot, 4)
        run_case(robot, poses, frames, mixed_query(rng, robot))


def test_paper_eq9_suspended_robots():
    """Eq. 9: maximise f_x, torque fixed at 0, 0 <= f_z <= 5 N, for the four suspended robots."""
    rng = np.random.default_rng(9)
    for name in ("suspended_2", "suspended_3a", "suspended_3b", "suspended_4"):
        robot = load_robot(EXAMPLES / f"{name}.toml")
        poses = np.column_stack([rng.uniform(-0.9, 0.9, 40), rng.uniform(-0.9, 0.9, 40),
                                 np.zeros(40)])
        q = make_query(robot, direction="+x", bound={"f_o": (0, 5)})
        run_case(robot, poses, q.frame[None], q)


# ---------------------------------------------------------------------------------------------
# degenerate cases


@pytest.mark.parametrize("planar", [True, False])
def test_near_singular_platforms(planar, route):
    """Tiny platforms (S nearly rank-deficient: torques ~ scale) and exact point platforms."""
    rng = np.random.default_rng(31 + planar)
    n = 3 if planar else 6
    for scale in (1e-4, 1e-7, 1e-10, 0.0):
        robot = random_robot(rng, planar, n + 2, gravity=False, scale=scale)
        poses = random_poses(rng, robot, 5, tilt=0.3)
        frames = random_frames(rng, robot, 4)
        run_case(robot, poses, frames, make_query(robot))
        run_case(robot, poses, frames, mixed_query(rng, robot))


def test_duplicate_and_pinned_cables(route):
    """Two identical cables (dependent column subsets) and cables with t_min == t_max."""
    rng = np.random.default_rng(41)
    for planar in (True, False):
        robot = random_robot(rng, planar, 7 if planar else 9, pinned=2)
        anchors = robot.anchors.copy()
        attach = robot.attachments.copy()
        anchors[-1], attach[-1] = anchors[-2], attach[-2]
        robot = Robot(model=robot.model, plane=robot.plane, anchors=anchors,
                      attachments=attach, t_min=robot.t_min, t_max=robot.t_max,
                      mass=robot.mass)
        poses = random_poses(rng, robot, 8)
        frames = random_frames(rng, robot, 4)
        run_case(robot, poses, frames, fixed_query(rng, robot))
        run_case(robot, poses, frames, mixed_query(rng, robot))


def test_line_touching_the_wrench_set_is_borderline(route):
    """The cross platform's torque-free section is the square |f_x|, |f_y| <= hi - lo (see the
    hand case below). A line touching it at a vertex, or running along an edge, is borderline for
    the zonotope path, which hands it over; the answer still equals HiGHS's. A line missing it by
    1 N is a certified infeasibility."""
    from cablewec.solvers.engine import _zonotope

    lo, hi = 5.0, 60.0
    dl = hi - lo
    robot = cross_robot(0.1, lo, hi)
    pose = np.zeros((1, 3))
    W = wrench_matrix(robot, pose)
    # d = (1,-1)/sqrt2, o = (1,1)/sqrt2: f_o = sqrt2 dl passes through the vertex (dl, dl)
    q = make_query(robot, direction="-45", fix={"f_o": math.sqrt(2) * dl, "t": 0.0})
    assert _zonotope(W, q.frame[None], q, False)[0][0, 0] == 3  # HANDOFF
    v, s, w = run_case(robot, pose, q.frame[None], q)
    assert s[0, 0] == OPTIMAL and abs(v[0, 0]) <= 1e-9
    # along +y (o = -x): f_o = -dl is the edge f_x = dl
    q = make_query(robot, direction="+y", fix={"f_o": -dl, "t": 0.0})
    assert _zonotope(W, q.frame[None], q, False)[0][0, 0] == 3
    v, s, w = run_case(robot, pose, q.frame[None], q)
    assert abs(v[0, 0] - dl) <= 1e-9 * dl
    q = make_query(robot, direction="-45", fix={"f_o": math.sqrt(2) * dl + 1.0, "t": 0.0})
    v, s, w = run_case(robot, pose, q.frame[None], q)
    assert s[0, 0] == INFEASIBLE and w[0, 0] == BY_ENGINE


def test_zero_length_cable_is_invalid_pose():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    # cable 1 runs from A(-1,-1) to b2(0.2,-0.1): the pose (-1.2,-0.9) puts b2 on A
    poses = np.array([[-1.2, -0.9, 0.0], [0.0, 0.0, 0.0]])
    for q in (make_query(robot), make_query(robot, bound={"f_o": (-1, 1)})):
        W = wrench_matrix(robot, poses, strict=False)
        for v, s, _w, _ in (solve_batch(W, q.frame[None], q),
                            solve_poses(robot, poses, q.frame[None], q)):
            assert s[0, 0] == INVALID_POSE and np.isnan(v[0, 0])
            assert s[1, 0] == OPTIMAL


# ---------------------------------------------------------------------------------------------
# hand cases


def test_hand_case_cross_platform(route):
    """f = t (cos a, sin a) with tau1 - tau2 = t cos a, tau3 - tau4 = t sin a, equal sums for zero
    torque: WEC(a) = (hi - lo) / max(|cos a|, |sin a|); torque WEC = 2 b (hi - lo)."""
    b, lo, hi = 0.1, 5.0, 60.0
    robot = cross_robot(b, lo, hi)
    a = np.radians(np.arange(0, 360, 7.5))
    frames = planar_frames(a)
    q = make_query(robot)
    v, s, w, _ = solve_batch(wrench_matrix(robot, [0, 0, 0]), frames, q)
    expected = (hi - lo) / np.maximum(np.abs(np.cos(a)), np.abs(np.sin(a)))
    np.testing.assert_allclose(v[0], expected, rtol=1e-12)
    assert np.all(w == BY_ENGINE)
    qt = make_query(robot, objective="torque")
    v, s, w, _ = solve_batch(wrench_matrix(robot, [0, 0, 0]), planar_frames([0.0, 0.0], 1.0),
                             qt)
    np.testing.assert_allclose(v, 2 * b * (hi - lo), rtol=1e-12)
    # a fixed torque t0: tau3 = tau4 = s, tau1 + tau2 = sigma = 2s - t0/b, and
    # tau1 - tau2 <= min(2 hi - sigma, sigma - 2 lo): WEC_x = min(hi - lo, 2 (hi - lo) - |t0|/b),
    # infeasible when that is negative
    for t0 in (2.0, -2.0, 8.0, -9.5, 12.0):
        q0 = make_query(robot, fix={"f_o": 0.0, "t": t0})
        v, s, w, _ = solve_batch(wrench_matrix(robot, [0, 0, 0]), planar_frames([0.0]), q0)
        expected = min(hi - lo, 2 * (hi - lo) - abs(t0) / b)
        if expected < 0:
            assert s[0, 0] == INFEASIBLE
        else:
            assert abs(v[0, 0] - expected) <= 1e-12 * (hi - lo)


def test_hand_case_point_platform_four_orthogonal_cables():
    """Point platform, cables toward +x, -x, +y, -y: WEC(a) = (hi - lo) / max(|cos a|, |sin a|).

    S has a zero torque row (rank 2 < 3): Z is flat, a degenerate pose that the zonotope path
    hands to HiGHS; with the torque free the tiny-LP simplex answers."""
    lo, hi = 2.0, 30.0
    robot = Robot(model="planar", plane="xy", anchors=[[1, 0], [-1, 0], [0, 1], [0, -1]],
                  attachments=[[0, 0]] * 4, t_min=lo, t_max=hi)
    a = np.radians([0.0, 30.0, 45.0, 120.0, 200.0])
    expected = (hi - lo) / np.maximum(np.abs(np.cos(a)), np.abs(np.sin(a)))
    W = wrench_matrix(robot, [0, 0, 0])
    for q in (make_query(robot), make_query(robot, free=["t"])):
        v, s, w, _ = solve_batch(W, planar_frames(a), q)
        np.testing.assert_allclose(v[0], expected, rtol=1e-9)
    from cablewec.solvers.engine import _zonotope
    codes, _, _ = _zonotope(W, planar_frames(a), make_query(robot), False)
    assert np.all(codes == 3)  # HANDOFF: Z is flat, the facets bound nothing
    v, s, w, _ = solve_batch(W, planar_frames(a), make_query(robot))
    assert np.all(w == BY_HIGHS)


# ---------------------------------------------------------------------------------------------
# paths and entry points


def test_fast_path_matches_reference_w():
    """solve_poses builds W in compiled code; it must agree with HiGHS on W from wrench_matrix."""
    rng = np.random.default_rng(51)
    for planar in (True, False):
        for plane_robot in range(2):
            robot = random_robot(rng, planar, 5 if planar else 8, gravity=bool(plane_robot))
            poses = random_poses(rng, robot, 40)
            frames = random_frames(rng, robot, 2)
            for q in (fixed_query(rng, robot), mixed_query(rng, robot)):
                W = wrench_matrix(robot, poses, extra_wrench=q.extra_wrench, strict=False)
                v, s, w, t = solve_poses(robot, poses, frames, q, want_tensions=True)
                assert_agree(W, frames, q, v, s, w, t)


def test_one_pose_many_directions():
    rng = np.random.default_rng(61)
    for name, D in (("planar_crossed", 360), ("spatial_8", 240)):
        robot = load_robot(EXAMPLES / f"{name}.toml")
        pose = random_poses(rng, robot, 1, tilt=0.1)
        frames = random_frames(rng, robot, D)
        run_case(robot, pose, frames, make_query(robot))


def test_evaluate_auto_equals_highs():
    rng = np.random.default_rng(71)
    robot = load_robot(EXAMPLES / "suspended_4.toml")
    poses = np.column_stack([rng.uniform(-0.8, 0.8, (30, 2)), np.zeros(30)])
    for q in (make_query(robot), make_query(robot, bound={"f_o": (0, 5)})):
        a = evaluate(robot, poses, q, solver="auto", tensions=True, chunk_size=7)
        h = evaluate(robot, poses, q, solver="highs")
        np.testing.assert_array_equal(a.status, h.status)
        ok = a.status == OPTIMAL
        np.testing.assert_allclose(a.values[ok], h.values[ok], rtol=1e-9, atol=1e-9)
        assert np.all(a.solver[ok] == BY_ENGINE)
