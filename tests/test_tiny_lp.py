"""The certified tiny-LP simplex (solvers/tiny_lp.py) against hand-worked cases and HiGHS."""

import math

import numpy as np
import pytest

from cablewec import evaluate, load_robot
from cablewec._base.errors import CablewecError
from cablewec.evaluation.result import INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR
from cablewec.model.query import Kind, frame_rows, make_query
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import wrench_matrix
from cablewec.solvers.highs import solve_frame_lp
from cablewec.solvers.tiny_lp import solve_tiny_lps
from tests.cases import EXAMPLES

RTOL = ATOL = 1e-9


def point_robot(anchors, t_min, t_max):
    return Robot(model="planar", plane="xy", anchors=anchors,
                 attachments=[[0.0, 0.0]] * len(anchors), t_min=t_min, t_max=t_max)


def solve(robot, poses, query, want_tensions=True):
    M = frame_rows(wrench_matrix(robot, poses), query)
    return M, solve_tiny_lps(M, query, want_tensions=want_tensions)


def highs(M, query):
    """Status and value of every pose by the reference solver (one HiGHS LP each)."""
    out = [solve_frame_lp(Mp, query.kind, query.lo, query.hi, query.t_min, query.t_max)
           for Mp in M]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


def close(a, b):
    return abs(a - b) <= max(RTOL * max(abs(a), abs(b)), ATOL)


def check_tensions(M, query, value, tau):
    """Independent check of one optimal answer: bounds, constraints, objective value."""
    scale = max(1.0, float(np.max(query.t_max)))
    assert np.all(tau >= query.t_min - 1e-9 * scale) and np.all(tau <= query.t_max + 1e-9 * scale)
    c = M @ np.append(tau, 1.0)
    for j, kd in enumerate(query.kind):
        if kd == Kind.FIXED:
            assert abs(c[j] - query.lo[j]) <= 1e-8 * scale
        elif kd == Kind.BOUNDED:
            assert c[j] >= query.lo[j] - 1e-8 * scale and c[j] <= query.hi[j] + 1e-8 * scale
        elif kd == Kind.OBJECTIVE:
            assert close(c[j], value)


# -- hand-worked cases -------------------------------------------------------------------------

CROSS = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]


@pytest.mark.parametrize("t_min,t_max", [(5.0, 100.0), (0.0, 10.0), (2.5, 2.5)])
def test_point_platform_cross_cables(t_min, t_max):
    # cables along +x, -x, +y, -y on a point: f_x = tau1 - tau2, f_y = tau3 - tau4, t = 0.
    # Max f_x with f_y fixed at 0 (and the all-zero torque row fixed at 0): t_max - t_min.
    robot = point_robot(CROSS, t_min, t_max)
    q = make_query(robot, direction="+x")
    M, res = solve(robot, [[0.0, 0.0, 0.0]], q)
    assert res.certified[0] and res.status[0] == OPTIMAL
    assert close(res.values[0], t_max - t_min)
    check_tensions(M[0], q, res.values[0], res.tensions[0])
    # along -y with f_o (= +x turned... here the frame's second axis) bounded: still t_max - t_min
    q2 = make_query(robot, direction="-y", bound={"f_o": (-1.0, 1.0)}, free=["t"])
    M, res = solve(robot, [[0.0, 0.0, 0.0]], q2)
    assert res.certified[0] and close(res.values[0], t_max - t_min)


def test_point_platform_fixed_sideways_force():
    # f_y fixed at 3: tau3 - tau4 = 3 is reachable within [0, 10]; f_x max is still 10.
    robot = point_robot(CROSS, 0.0, 10.0)
    q = make_query(robot, direction="+x", fix={"f_o": 3.0}, free=["t"])
    M, res = solve(robot, [[0.0, 0.0, 0.0]], q)
    assert res.certified[0] and close(res.values[0], 10.0)
    check_tensions(M[0], q, res.values[0], res.tensions[0])
    # f_y fixed at 11 is out of reach: infeasible
    q = make_query(robot, direction="+x", fix={"f_o": 11.0}, free=["t"])
    _, res = solve(robot, [[0.0, 0.0, 0.0]], q)
    assert res.certified[0] and res.status[0] == INFEASIBLE and math.isnan(res.values[0])


DIAG = [[1.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]


def test_bounded_row_active_at_optimum():
    # u1 = (1, 1)/sqrt2, u2 = -x, u3 = -y, tensions in [0, 10], point platform at the origin:
    # f_x = tau1/sqrt2 - tau2, f_y = tau1/sqrt2 - tau3. With f_y <= -5: tau1/sqrt2 <= tau3 - 5
    # <= 5, so max f_x = 5 (tau1 = 5 sqrt2, tau2 = 0, tau3 = 10): the bounded row is active.
    robot = point_robot(DIAG, 0.0, 10.0)
    q = make_query(robot, direction="+x", bound={"f_o": (-np.inf, -5.0)}, free=["t"])
    M, res = solve(robot, [[0.0, 0.0, 0.0]], q)
    assert res.certified[0] and res.status[0] == OPTIMAL
    assert close(res.values[0], 5.0)
    assert np.allclose(res.tensions[0], [5 * math.sqrt(2), 0.0, 10.0], rtol=0, atol=1e-12)
    # without the bound the cap is tau1 = 10: f_x = 10/sqrt2
    q = make_query(robot, direction="+x", free=["f_o", "t"])
    _, res = solve(robot, [[0.0, 0.0, 0.0]], q)
    assert res.certified[0] and close(res.values[0], 10 / math.sqrt(2))
    # a two-sided bound whose lower side is active: f_y in [2, 3] -> tau1/sqrt2 >= 2 + tau3,
    # f_x = tau1/sqrt2 - tau2 is maximal at tau1 = 10, tau2 = 0: 10/sqrt2 (f_y between bounds)
    q = make_query(robot, direction="+x", bound={"f_o": (2.0, 3.0)}, free=["t"])
    M, res = solve(robot, [[0.0, 0.0, 0.0]], q)
    assert res.certified[0] and close(res.values[0], 10 / math.sqrt(2))
    check_tensions(M[0], q, res.values[0], res.tensions[0])


def test_bounded_row_out_of_reach_is_infeasible():
    # f_y = tau1/sqrt2 - tau3 <= 10/sqrt2 < 100 for every admissible tension vector
    robot = point_robot(DIAG, 0.0, 10.0)
    q = make_query(robot, direction="+x", bound={"f_o": (100.0, np.inf)}, free=["t"])
    _, res = solve(robot, [[0.0, 0.0, 0.0]], q)
    assert res.certified[0] and res.status[0] == INFEASIBLE
    assert math.isnan(res.values[0]) and np.all(np.isnan(res.tensions[0]))


def test_no_constraint_rows_is_the_box_maximum():
    # every other component free: max a_g . tau + b_g over the box, sum_i max(a_i t_min, a_i t_max)
    robot = Robot(model="planar", plane="xz", anchors=[[-1, 1], [1, 1], [0, -1]],
                  attachments=[[-0.2, 0.1], [0.2, 0.1], [0.0, -0.1]], t_min=[1, 2, 3],
                  t_max=[10, 20, 30], mass=2.0)
    q = make_query(robot, direction="30", free=["f_o", "t"])
    M, res = solve(robot, [[0.1, 0.2, 0.3]], q)
    a, b = M[0, 0, :-1], M[0, 0, -1]
    expected = b + np.sum(np.maximum(a * q.t_min, a * q.t_max))
    assert res.certified[0] and close(res.values[0], expected)


def test_non_finite_pose_is_invalid_and_others_unaffected():
    robot = point_robot(CROSS, 0.0, 10.0)
    q = make_query(robot, direction="+x")
    M = frame_rows(wrench_matrix(robot, [[0.1, 0.1, 0.0]] * 3), q)
    M[1, 0, 0] = np.nan
    res = solve_tiny_lps(M, q)
    assert res.status.tolist() == [OPTIMAL, INVALID_POSE, OPTIMAL]
    assert res.certified.all() and np.isnan(res.values[1]) and res.tensions is None


def test_unpacks_and_validates():
    robot = point_robot(CROSS, 0.0, 10.0)
    q = make_query(robot, direction="+x")
    M = frame_rows(wrench_matrix(robot, [[0.0, 0.0, 0.0]]), q)
    status, values, tau, cert = solve_tiny_lps(M, q, want_tensions=True)
    assert status.shape == (1,) and values.shape == (1,) and tau.shape == (1, 4)
    assert cert.dtype == bool and status.dtype == np.int8
    assert solve_tiny_lps(M, q).to_dict()["uncertified"] == 0
    with pytest.raises(CablewecError, match="shape"):
        solve_tiny_lps(M[0], q)
    with pytest.raises(CablewecError, match="shape"):
        solve_tiny_lps(M[:, :, :-1], q)
    with pytest.raises(CablewecError, match="real"):
        solve_tiny_lps(M.astype(complex), q)
    with pytest.raises(CablewecError, match="Query"):
        solve_tiny_lps(M, {"kind": q.kind})
    empty = solve_tiny_lps(M[:0], q)
    assert empty.status.shape == (0,)


# -- the paper's Eq. 9 and borderline cases ----------------------------------------------------

def _grid(robot, k):
    x = np.linspace(-0.95, 0.95, k)
    z = np.linspace(-0.95, 0.95, k)
    X, Z = np.meshgrid(x, z)
    return np.column_stack([X.ravel(), Z.ravel(), np.zeros(X.size)])


@pytest.mark.parametrize("name", ["suspended_4", "suspended_3a", "suspended_3b", "suspended_2"])
def test_eq9_suspended_matches_highs(name):
    robot = load_robot(EXAMPLES / f"{name}.toml")
    q = make_query(robot, direction="+x", bound={"f_o": (0, 5)})
    M, res = solve(robot, _grid(robot, 21), q)
    st, val = highs(M, q)
    cert = res.certified
    assert np.mean(~cert) < 0.01, f"uncertified {np.sum(~cert)} of {cert.size}"
    assert np.array_equal(st[cert], res.status[cert])
    opt = cert & (st == OPTIMAL)
    for p in np.flatnonzero(opt):
        assert close(res.values[p], val[p]), (p, res.values[p], val[p])
        check_tensions(M[p], q, res.values[p], res.tensions[p])
    assert not np.any(cert & (res.status == SOLVER_ERROR))
    if name == "suspended_4":
        assert np.sum(opt) > 100  # the comparison is not vacuous


def test_borderline_feasibility_is_not_certified_as_infeasible():
    # Eq. 9 on suspended_4 with f_o bounded below at its largest reachable value f_max (found by
    # HiGHS: max f_o with t = 0). Slightly below f_max the LP is feasible; slightly above, the
    # infeasibility margin is far below TINY_LP_INFEAS_RTOL: it must not be certified infeasible.
    robot = load_robot(EXAMPLES / "suspended_4.toml")
    pose = np.array([[0.3, 0.2, 0.0]])
    up = make_query(robot, direction="+z", free=["f_o"])
    M = frame_rows(wrench_matrix(robot, pose), up)
    st, fmax, _ = solve_frame_lp(M[0], up.kind, up.lo, up.hi, up.t_min, up.t_max)
    assert st == OPTIMAL
    for delta, feasible in ((-1e-6, True), (1e-12, None), (1e-9, None), (1e-3, False)):
        q = make_query(robot, direction="+x", bound={"f_o": (fmax + delta, np.inf)})
        Mq, res = solve(robot, pose, q)
        hs, hv = highs(Mq, q)
        if feasible is None:  # borderline: certified answers must agree with HiGHS, if any
            if res.certified[0] and res.status[0] == INFEASIBLE:
                pytest.fail(f"margin {delta} certified infeasible")
            if res.certified[0] and hs[0] == OPTIMAL:
                assert close(res.values[0], hv[0])
        else:
            assert res.certified[0]
            assert res.status[0] == (OPTIMAL if feasible else INFEASIBLE) == hs[0]
            if feasible:
                assert close(res.values[0], hv[0])


# -- seeded random comparison with HiGHS -------------------------------------------------------

def random_robot(rng, planar, m, gravity):
    dim = 2 if planar else 3
    anchors = rng.uniform(-1.0, 1.0, (m, dim)) * rng.uniform(0.5, 3.0)
    attach = rng.uniform(-0.2, 0.2, (m, dim))
    t_min = rng.uniform(0.0, 5.0, m) * (rng.random() < 0.8)
    t_max = t_min + rng.uniform(1.0, 100.0, m)
    kw = dict(plane="xz" if rng.random() < 0.5 else "xy") if planar else {}
    return Robot(model="planar" if planar else "spatial", anchors=anchors, attachments=attach,
                 t_min=t_min, t_max=t_max, mass=rng.uniform(0.1, 5.0) if gravity else 0.0, **kw)


def random_query(rng, robot):
    names = ("f_d", "f_o", "t") if robot.planar else ("f_d", "f_o1", "f_o2", "t_d", "t_o1", "t_o2")
    n, m = robot.n, robot.m
    objective = "force" if rng.random() < 0.7 else "torque"
    obj = "f_d" if objective == "force" else ("t" if robot.planar else "t_d")
    others = [c for c in names if c != obj]
    rng.shuffle(others)
    kmax = min(n - 1, m - 1)
    k = int(rng.integers(0, kmax + 1))
    fix = {c: (0.0 if rng.random() < 0.6 else float(rng.normal(0, 5))) for c in others[:k]}
    bound, free = {}, []
    scale = float(np.mean(robot.t_max))
    for c in others[k:]:
        u = rng.random()
        if u < 0.55:
            lo = float(rng.normal(-0.2, 0.4) * scale)
            hi = lo + float(rng.uniform(0.05, 1.0) * scale)
            side = rng.random()
            bound[c] = (lo, np.inf) if side < 0.2 else ((-np.inf, hi) if side < 0.4 else (lo, hi))
        else:
            free.append(c)
    d = rng.normal(size=robot.dim)
    tension = None
    if rng.random() < 0.2:  # some cables with equal bounds (fixed tension)
        t_max = robot.t_max.copy()
        t_max[0] = robot.t_min[0]
        tension = (robot.t_min, t_max)
    return make_query(robot, objective=objective, direction=d / np.linalg.norm(d), fix=fix,
                      bound=bound, free=free, tension=tension)


def random_poses(rng, robot, P):
    pos = rng.uniform(-0.4, 0.4, (P, robot.dim))
    ang = rng.normal(0.0, 0.3, (P, 1 if robot.planar else 3))
    return np.column_stack([pos, ang])


def compare_random(seed, cases, poses_per_case, planar, m_range):
    rng = np.random.default_rng(seed)
    counts = dict(lps=0, optimal=0, infeasible=0, uncertified=0)
    worst = 0.0
    failures = []
    for _ in range(cases):
        m = int(rng.integers(m_range[0], m_range[1] + 1))
        robot = random_robot(rng, planar, m, gravity=rng.random() < 0.5)
        q = random_query(rng, robot)
        M, res = solve(robot, random_poses(rng, robot, poses_per_case), q)
        st, val = highs(M, q)
        for p in range(M.shape[0]):
            counts["lps"] += 1
            if not res.certified[p]:
                counts["uncertified"] += 1
                continue
            if res.status[p] != st[p]:
                failures.append(("status", m, q.to_dict()["components"], int(res.status[p]),
                                 int(st[p])))
                continue
            if st[p] == OPTIMAL:
                counts["optimal"] += 1
                err = abs(res.values[p] - val[p]) / max(abs(val[p]), 1.0)
                worst = max(worst, err)
                if not close(res.values[p], val[p]):
                    failures.append(("value", m, float(res.values[p]), float(val[p])))
                check_tensions(M[p], q, res.values[p], res.tensions[p])
            else:
                counts["infeasible"] += 1
    return counts, worst, failures


@pytest.mark.parametrize("seed,planar,m_range", [
    (1, True, (2, 12)),
    (2, False, (2, 12)),
    (3, True, (2, 3)),    # underactuated / minimally actuated planar
    (4, False, (2, 6)),   # underactuated spatial
    (5, False, (7, 12)),  # redundant spatial
])
def test_random_cases_match_highs(seed, planar, m_range):
    counts, worst, failures = compare_random(seed, cases=120, poses_per_case=6, planar=planar,
                                             m_range=m_range)
    frac = counts["uncertified"] / counts["lps"]
    msg = f"{counts}, uncertified fraction {frac:.4f}, worst rel. diff {worst:.2e}"
    assert not failures, f"{len(failures)} disagreements, first {failures[:3]}; {msg}"
    assert frac < 0.01, msg
    # the comparison is not vacuous: both outcomes occur in numbers
    assert counts["optimal"] > 50 and counts["infeasible"] > 20, msg


def test_blands_rule_from_the_start_gives_the_same_answers(monkeypatch):
    # the anti-cycling rule is a different pivoting path to the same certified optimum
    from cablewec._base import tolerances as tol

    monkeypatch.setattr(tol, "TINY_LP_DEGENERATE_PIVOTS_BEFORE_BLAND", -1)
    counts, worst, failures = compare_random(6, cases=60, poses_per_case=5, planar=False,
                                             m_range=(2, 12))
    assert not failures, failures[:3]
    assert counts["uncertified"] <= 0.01 * counts["lps"], counts
    assert counts["optimal"] > 30 and counts["infeasible"] > 10, counts


def test_uncertified_answers_are_handed_over_not_given(monkeypatch):
    # with an impossible condition-number limit no optimum with a basis can be certified: those
    # cases must come back as SOLVER_ERROR, certified False, value NaN -- never as a number
    from cablewec._base import tolerances as tol

    robot = load_robot(EXAMPLES / "suspended_4.toml")
    q = make_query(robot, direction="+x", bound={"f_o": (0, 5)})
    poses = _grid(robot, 9)
    _, before = solve(robot, poses, q)
    monkeypatch.setattr(tol, "TINY_LP_COND_MAX", 0.5)
    _, after = solve(robot, poses, q)
    was_opt = before.status == OPTIMAL
    assert was_opt.sum() > 10
    assert not after.certified[was_opt].any()
    assert np.all(after.status[was_opt] == SOLVER_ERROR)
    assert np.all(np.isnan(after.values[was_opt])) and np.all(np.isnan(after.tensions[was_opt]))
    # infeasible answers rest on a Farkas certificate, not on the basis condition
    inf = before.status == INFEASIBLE
    assert np.array_equal(after.status[inf & after.certified], before.status[inf & after.certified])


def test_near_zero_constraint_row_is_handed_to_highs():
    # f_y fixed at 0 by the cross cables; the same row shrunk below TINY_LP_ROW_RTOL of the LP's
    # largest coefficient is numerically 0 = 0 and must not be certified
    robot = point_robot(CROSS, 0.0, 10.0)
    q = make_query(robot, direction="+x", fix={"f_o": 0.0}, free=["t"])
    M = frame_rows(wrench_matrix(robot, [[0.0, 0.0, 0.0]]), q)
    row = int(np.flatnonzero(np.asarray(q.kind) == Kind.FIXED)[0])
    for shrink, certified in ((1.0, True), (1e-3, True), (1e-9, False), (1e-13, False)):
        Ms = M.copy()
        Ms[:, row] *= shrink
        res = solve_tiny_lps(Ms, q)
        assert bool(res.certified[0]) is certified, shrink
        if certified:
            st, val = highs(Ms, q)
            assert res.status[0] == st[0] and close(res.values[0], val[0])


def test_knife_edge_basic_variable_is_handed_to_highs():
    # f_y fixed just below its reach (10 N, the +y cable full): the +y tension is basic a hair
    # off its upper bound -- within rounding of a single-point slice, not certified; a clear
    # margin is certified and agrees with HiGHS. At the exact extreme the f_y row ends Phase 1
    # with its artificial basic at zero: feasibility rests on the last bits, not certified either
    # (evaluate then answers with HiGHS, and agrees with it)
    robot = point_robot(CROSS, 0.0, 10.0)
    for fy, certified in ((10.0 * (1 - 1e-12), False), (10.0 * (1 - 1e-6), True), (10.0, False)):
        q = make_query(robot, direction="+x", fix={"f_o": fy}, free=["t"])
        M, res = solve(robot, [[0.0, 0.0, 0.0]], q)
        assert bool(res.certified[0]) is certified, fy
        st, val = highs(M, q)
        if certified:
            assert res.status[0] == st[0] and close(res.values[0], val[0])
        b = evaluate(robot, [[0.0, 0.0, 0.0]], q)
        assert b.status[0, 0] == st[0] and close(b.values[0, 0], val[0])
