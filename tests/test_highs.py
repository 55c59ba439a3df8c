"""The HiGHS reference (solvers/highs.py) against independent formulations of Eq. 7, and
closed-form WEC values worked by hand.

The independent formulations are those of ``tests/oracles.py``: :func:`dual_wec` (the LP dual:
strong duality gives the same value; an infeasible query has an unbounded dual),
:func:`scaled_wec` (tensions shifted and scaled into [0, 1], inequalities only, HiGHS'
interior-point method) and :func:`vertex_wec` (no LP solver: every vertex of the feasible
polytope, tiny cases), on random frame-row instances (:func:`cases.random_instance`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cablewec._base import tolerances as tol
from cablewec.evaluation.evaluate import wec
from cablewec.evaluation.result import INFEASIBLE, OPTIMAL, SOLVER_ERROR
from cablewec.model.query import Kind, make_query, rotate_rows
from cablewec.model.robot import Robot
from cablewec.solvers import highs as reference
from cablewec.solvers.highs import solve_frame_lp
from tests.cases import random_instance
from tests.oracles import ATOL, close, dual_wec, scaled_wec, vertex_wec

SOLVERS = ("highs", "auto")


def _check_tensions(M, kind, lo, hi, t_min, t_max, value, tau):
    """The returned tensions are admissible, meet the query, and achieve the value."""
    scale = max(1.0, float(np.abs(t_max).max()))
    ftol = tol.FEASIBILITY_RTOL * scale
    assert np.all(tau >= t_min - ftol) and np.all(tau <= t_max + ftol)
    w = M @ np.append(tau, 1.0)
    for j, kd in enumerate(kind):
        if kd == Kind.FIXED:
            assert abs(w[j] - lo[j]) <= ftol * max(1.0, np.abs(M[j]).sum())
        elif kd == Kind.BOUNDED:
            assert lo[j] - ftol * np.abs(M[j]).sum() <= w[j] <= hi[j] + ftol * np.abs(M[j]).sum()
        elif kd == Kind.OBJECTIVE:
            assert close(w[j], value, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [3, 6])
def test_reference_matches_dual_and_scaled_lp(n):
    rng = np.random.default_rng(100 + n)
    counts = {True: 0, False: 0}
    for _ in range(150):
        m = int(rng.integers(2, 10))
        inst = random_instance(rng, n, m)
        st, val, tau = solve_frame_lp(*inst)
        ok_d, val_d = dual_wec(*inst)
        ok_s, val_s = scaled_wec(*inst)
        assert st in (OPTIMAL, INFEASIBLE)
        assert ok_d == ok_s == (st == OPTIMAL)
        counts[st == OPTIMAL] += 1
        if st == OPTIMAL:
            assert close(val, val_d), (val, val_d)
            assert close(val, val_s), (val, val_s)
            _check_tensions(*inst, val, tau)
        else:
            assert math.isnan(val) and tau is None
    assert counts[True] >= 60 and counts[False] >= 20, counts  # both outcomes are exercised


def test_reference_matches_vertex_enumeration():
    rng = np.random.default_rng(7)
    counts = {True: 0, False: 0}
    for _ in range(120):
        n = int(rng.choice([3, 6]))
        m = int(rng.integers(2, 6))
        inst = random_instance(rng, n, m)
        st, val, _ = solve_frame_lp(*inst)
        ok_v, val_v = vertex_wec(*inst)
        assert ok_v == (st == OPTIMAL)
        counts[ok_v] += 1
        if ok_v:
            assert close(val, val_v, rtol=1e-8, atol=1e-8), (val, val_v)
    assert counts[True] >= 50 and counts[False] >= 15, counts


def test_underactuated_spatial_eq6_against_independent_formulations():
    """Eq. 6: a spatial robot with 3 cables, 2 force components fixed, the torques bounded."""
    rng = np.random.default_rng(8)
    feasible = 0
    for _ in range(40):
        r = Robot(model="spatial", anchors=rng.uniform(-1, 1, (3, 3)) + [0, 0, 2],
                  attachments=rng.uniform(-0.1, 0.1, (3, 3)), t_min=0.5, t_max=10,
                  mass=rng.uniform(0, 1))
        pose = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.uniform(-0.3, 0.3, 3)])
        from cablewec.model.wrench_matrix import wrench_matrix

        W = wrench_matrix(r, pose)[0]
        w0 = W @ np.append(rng.uniform(0.5, 10, 3), 1.0)
        q = make_query(r, direction=rng.normal(size=3), bound={"t_d": (-1, 1), "t_o1": (-1, 1),
                                                               "t_o2": (-1, 1)})
        comps = q.frame.T @ w0
        q = make_query(r, direction=q.frame, fix={"f_o1": comps[1], "f_o2": comps[2]},
                       bound={name: (comps[j] - 0.5, comps[j] + 0.5)
                              for j, name in ((3, "t_d"), (4, "t_o1"), (5, "t_o2"))})
        M = rotate_rows(q.frame, W)
        inst = (M, q.kind, q.lo, q.hi, q.t_min, q.t_max)
        st, val, tau = solve_frame_lp(*inst)
        ok_v, val_v = vertex_wec(*inst)
        ok_d, val_d = dual_wec(*inst)
        assert st == OPTIMAL and ok_v and ok_d  # built around an admissible wrench
        assert close(val, val_v, 1e-8, 1e-8) and close(val, val_d)
        _check_tensions(*inst, val, tau)
        res = wec(r, pose, q, solver="auto")
        assert res.status.value == "optimal" and close(res.value, val)
        feasible += 1
    assert feasible == 40


def test_solver_failure_is_a_status_not_a_number(monkeypatch):
    class Fake:
        status, x, message = 4, None, "numerical difficulties"

    calls = []
    monkeypatch.setattr(reference, "_linprog", lambda *a, **k: calls.append(1) or Fake())
    inst = random_instance(np.random.default_rng(1), 3, 4)
    st, val, tau = solve_frame_lp(*inst)
    assert st == SOLVER_ERROR and math.isnan(val) and tau is None
    assert len(calls) == len(tol.HIGHS_TENSION_RANGES)  # every scaling tried


def test_numerical_failure_is_retried_in_another_tension_unit(monkeypatch):
    """HiGHS giving up on the first scaling (status 4: no verdict) is retried once with the
    tensions scaled to about 1; the answer is that of the same LP (exact scalings), in newtons."""
    inst = random_instance(np.random.default_rng(1), 3, 4)
    want = solve_frame_lp(*inst)
    assert want[0] == OPTIMAL
    calls = []
    real = reference._linprog

    def flaky(*a, **k):
        calls.append(k["bounds"].max())
        if len(calls) == 1:
            class Fake:
                status, x, message = 4, None, "numerical difficulties"
            return Fake()
        return real(*a, **k)

    monkeypatch.setattr(reference, "_linprog", flaky)
    st, val, tau = solve_frame_lp(*inst)
    assert len(calls) == 2 and calls[0] >= tol.HIGHS_TENSION_RANGES[0] / 2 and calls[1] < 1.0
    assert st == OPTIMAL and close(val, want[1]) and np.allclose(tau, want[2], rtol=1e-9)


def test_optimum_off_its_bounds_is_not_accepted(monkeypatch):
    """HiGHS reporting "optimal" with tensions below t_min by more than REFERENCE_PRIMAL_RTOL of
    the largest tension is a failed solve: every unit is tried, then SOLVER_ERROR."""
    inst = random_instance(np.random.default_rng(1), 3, 4)
    M, kind, lo, hi, t_min, t_max = inst
    calls = []
    real = reference._linprog

    def off(*a, **k):
        res = real(*a, **k)
        calls.append(1)
        res.x = res.x.copy()
        res.x[0] = k["bounds"][0, 0] - 1e-6 * k["bounds"].max()
        return res

    monkeypatch.setattr(reference, "_linprog", off)
    st, val, tau = solve_frame_lp(*inst)
    assert st == SOLVER_ERROR and math.isnan(val) and tau is None
    assert len(calls) == len(tol.HIGHS_TENSION_RANGES)


# -- closed forms worked by hand ----------------------------------------------------------------

def _point_robot(plane, anchors, t_min, t_max, mass=0.0):
    return Robot(model="planar", plane=plane, anchors=anchors,
                 attachments=np.zeros((len(anchors), 2)), t_min=t_min, t_max=t_max, mass=mass)


@pytest.mark.parametrize("solver", SOLVERS)
def test_symmetric_diagonal_robot(solver):
    """Point platform at the centre of the square A(-1,-1) B(1,-1) C(1,1) D(-1,1): u_i are the
    diagonals (+-1, +-1)/sqrt2. Along +x with f_y = 0: cables B, C at t_max and A, D at t_min give
    f_x = 2 (t_max - t_min)/sqrt2 = sqrt2 (t_max - t_min) and f_y = 0. Along the diagonal (1,1)
    only C and A act on f_d: WEC = t_max - t_min (B = D keeps f_o = 0)."""
    lo, hi = 5.0, 100.0
    r = _point_robot("xy", [[-1, -1], [1, -1], [1, 1], [-1, 1]], lo, hi)
    res = wec(r, [0, 0, 0], make_query(r, direction="+x"), solver=solver)
    assert close(res.value, math.sqrt(2) * (hi - lo))
    res = wec(r, [0, 0, 0], make_query(r, direction="45"), solver=solver)
    assert close(res.value, hi - lo)
    res = wec(r, [0, 0, 0], make_query(r, direction="-1,-1"), solver=solver)
    assert close(res.value, hi - lo)


@pytest.mark.parametrize("solver", SOLVERS)
def test_symmetric_platform_with_radial_cables(solver):
    """A 0.2 x 0.2 platform whose corner cables run radially to the square's corners: every
    cable line passes through the COM (no torque), so the point-platform answers hold."""
    lo, hi = 2.0, 30.0
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
    r = Robot(model="planar", plane="xy", anchors=corners, attachments=0.1 * corners,
              t_min=lo, t_max=hi)
    for d, expected in (("+x", math.sqrt(2) * (hi - lo)), ("-y", math.sqrt(2) * (hi - lo)),
                        ("1,1", hi - lo)):
        res = wec(r, [0, 0, 0], make_query(r, direction=d), solver=solver)
        assert close(res.value, expected), (d, res.value, expected)


@pytest.mark.parametrize("solver", SOLVERS)
def test_pinwheel_pure_torque(solver):
    """Four tangential cables, attachment a from the COM, each giving torque +a per newton about
    +z: b1 = (a, 0) pulled +y, b2 = (-a, 0) pulled -y, b3 = (0, a) pulled -x, b4 = (0, -a) pulled
    +x. f = (tau4 - tau3, tau1 - tau2) = 0 forces tau1 = tau2, tau3 = tau4: the largest torque is
    4 a t_max, and the largest torque about -z is -4 a t_min."""
    a, L, lo, hi = 0.15, 2.0, 1.0, 40.0
    r = Robot(model="planar", plane="xy",
              anchors=[[a, L], [-a, -L], [-L, a], [L, -a]],
              attachments=[[a, 0], [-a, 0], [0, a], [0, -a]], t_min=lo, t_max=hi)
    res = wec(r, [0, 0, 0], make_query(r, objective="torque"), solver=solver)
    assert close(res.value, 4 * a * hi)
    np.testing.assert_allclose(res.tensions, [hi] * 4, rtol=1e-9)
    res = wec(r, [0, 0, 0], make_query(r, objective="torque", direction="-z"), solver=solver)
    assert close(res.value, -4 * a * lo)
    # every cable adds torque a tau_i >= a t_min > 0: a force with t = 0 is impossible ...
    res = wec(r, [0, 0, 0], make_query(r, direction="+x"), solver=solver)
    assert res.status.value == "infeasible" and res.value is None and res.tensions is None
    # ... but with the torque free, f_x = tau4 - tau3 reaches t_max - t_min (f_y = 0: tau1 = tau2)
    res = wec(r, [0, 0, 0], make_query(r, direction="+x", free=["t"]), solver=solver)
    assert close(res.value, hi - lo)


@pytest.mark.parametrize("solver", SOLVERS)
def test_gravity_shifts_the_vertical_wec_by_mg(solver):
    """Vertical plane xz, point platform, cables toward +-x and +-z (anchors (+-2, 0), (0, +-2)).
    Along +z: (tau_up - tau_down) - m g, at most (t_max - t_min) - m g; along -z: (t_max - t_min)
    + m g; along +x gravity does not enter: t_max - t_min."""
    lo, hi, mass, g = 5.0, 100.0, 3.0, 9.81
    anchors = [[2, 0], [-2, 0], [0, 2], [0, -2]]
    r = _point_robot("xz", anchors, lo, hi, mass=mass)
    r0 = _point_robot("xz", anchors, lo, hi, mass=0.0)
    for d, expected in (("+z", hi - lo - mass * g), ("-z", hi - lo + mass * g), ("+x", hi - lo)):
        res = wec(r, [0, 0, 0], make_query(r, direction=d), solver=solver)
        assert close(res.value, expected), (d, res.value)
        assert res.wrench[1] == pytest.approx(expected if d == "+z" else
                                              -expected if d == "-z" else 0, abs=1e-9)
    up = wec(r, [0, 0, 0], make_query(r, direction="+z"), solver=solver).value
    up0 = wec(r0, [0, 0, 0], make_query(r0, direction="+z"), solver=solver).value
    assert close(up0 - up, mass * g)
    # plane xy: the same mass has no in-plane effect
    rxy = _point_robot("xy", anchors, lo, hi, mass=mass)
    assert close(wec(rxy, [0, 0, 0], make_query(rxy, direction="+y"), solver=solver).value,
                 hi - lo)


@pytest.mark.parametrize("solver", SOLVERS)
def test_spatial_six_axis_point_robot_with_gravity(solver):
    """Six cables toward +-x, +-y, +-z from a point platform (torques free: they are all 0):
    along +z the WEC is (t_max - t_min) - m g, along -z (t_max - t_min) + m g, along +x
    t_max - t_min (the opposite cable of each axis at t_min, the others balanced)."""
    lo, hi, mass = 0.5, 10.0, 0.5
    anchors = np.vstack([np.eye(3), -np.eye(3)]) * 2
    r = Robot(model="spatial", anchors=anchors, attachments=np.zeros((6, 3)), t_min=lo,
              t_max=hi, mass=mass)
    q = make_query(r, direction="+z", free=["t_d", "t_o1", "t_o2"])
    assert close(wec(r, np.zeros(6), q, solver=solver).value, hi - lo - mass * 9.81)
    q = make_query(r, direction="-z", free=["t_d", "t_o1", "t_o2"])
    assert close(wec(r, np.zeros(6), q, solver=solver).value, hi - lo + mass * 9.81)
    q = make_query(r, direction="+x", free=["t_d", "t_o1", "t_o2"])
    assert close(wec(r, np.zeros(6), q, solver=solver).value, hi - lo)


@pytest.mark.parametrize("solver", SOLVERS)
def test_two_cable_suspended_eq9_closed_form(solver):
    """The paper's 2-cable robot (A(-1,1)-UL(-0.2,0.1), B(1,1)-UR(0.2,0.1), 5 kg) with Eq. 9's
    query. At a pose (x0, z0) torque t = 0 fixes the ratio of the tensions: tau = s v with v
    spanning the null space of the torque row; f_x = s a, f_z = s b - m g with a = S_x v,
    b = S_z v. The WEC is max s a over the s allowed by 0 <= f_z <= 5 and the tension bounds.
    At the symmetric pose x0 = 0, a = 0: the WEC is exactly 0."""
    mass, g, lo, hi = 5.0, 9.81, 5.0, 100.0
    A, B = np.array([-1.0, 1.0]), np.array([1.0, 1.0])
    UL, UR = np.array([-0.2, 0.1]), np.array([0.2, 0.1])
    r = Robot(model="planar", plane="xz", anchors=[A, B], attachments=[UL, UR], t_min=lo,
              t_max=hi, mass=mass)
    q = make_query(r, direction="+x", bound={"f_o": (0, 5)})
    outcomes = []
    for x0, z0 in ((0.0, 0.0), (-0.2, 0.2), (0.3, -0.4), (-0.5, 0.5), (0.1, 0.6), (0.0, 0.8)):
        # geometry by hand, in (x, z): u toward the anchor; torque about +y of r x u is
        # r_z u_x - r_x u_z
        cols = []
        for anchor, att in ((A, UL), (B, UR)):
            v = anchor - np.array([x0, z0]) - att
            u = v / np.linalg.norm(v)
            cols.append([u[0], u[1], att[1] * u[0] - att[0] * u[1]])
        S = np.array(cols).T
        v = np.array([S[2, 1], -S[2, 0]])  # null vector of the torque row
        v = v if v.sum() > 0 else -v
        a, b = S[0] @ v, S[1] @ v
        s_lo = max(lo / v[0], lo / v[1], (0 + mass * g) / b)
        s_hi = min(hi / v[0], hi / v[1], (5 + mass * g) / b)
        res = wec(r, [x0, z0, 0], q, solver=solver)
        outcomes.append(v.min() > 0 and s_lo <= s_hi)
        if not outcomes[-1]:
            assert res.status.value == "infeasible" and res.value is None
            continue
        expected = max(s_lo * a, s_hi * a)
        assert res.status.value == "optimal", (x0, z0)
        assert close(res.value, expected), (x0, z0, res.value, expected)
        if x0 == 0.0:
            assert abs(res.value) <= ATOL
    assert outcomes.count(True) >= 3 and outcomes.count(False) >= 1, outcomes


# -- the HiGHS call itself (highspy) against scipy's linprog(method="highs") -------------------

def _random_lp(rng):
    """A seeded LP of every shape the solvers hand over: inequality rows, equality rows, both or
    none, sparse rows, an unbounded variable; feasible, infeasible and unbounded ones."""
    n = int(rng.integers(1, 10))
    kw = {}
    for name, rows in (("ub", int(rng.integers(0, 6))), ("eq", int(rng.integers(0, 4)))):
        if rows:
            A = rng.normal(size=(rows, n))
            A[rng.random(A.shape) < 0.3] = 0.0  # zeros: absent from the CSC matrix
            kw[f"A_{name}"], kw[f"b_{name}"] = A, rng.normal(size=rows)
    lo = rng.uniform(-2.0, 0.0, n)
    hi = lo + rng.uniform(0.0, 3.0, n)
    if rng.random() < 0.2:
        hi[0] = np.inf
    if rng.random() < 0.1:
        lo[-1] = -np.inf
    return rng.normal(size=n), np.column_stack([lo, hi]), kw


def test_highs_call_is_linprogs():
    """``_linprog`` hands HiGHS (highspy) the LP scipy's ``linprog(method="highs")`` hands it:
    on 3000 seeded LPs the same status (optimal, infeasible, unbounded) and the same solution
    within 1e-9 (bit for bit when the two HiGHS builds agree, as 1.12 and 1.15 did here on all
    but a handful)."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(2026)
    seen = {0: 0, 2: 0, 3: 0}
    exact = 0
    for _ in range(3000):
        c, bounds, kw = _random_lp(rng)
        want = linprog(c, bounds=bounds, method="highs", options=dict(tol.HIGHS_OPTIONS), **kw)
        got = reference._linprog(c, bounds=bounds, **kw)
        assert got.status == want.status, (want.message, got.message)
        seen[want.status] += 1
        if want.status == 0:
            assert np.allclose(got.x, want.x, rtol=1e-9, atol=1e-9), (got.x, want.x)
            exact += bool(np.array_equal(got.x, want.x))
    assert min(seen.values()) >= 20, seen  # every outcome exercised
    assert exact >= 0.95 * seen[0]


def test_highs_call_by_hand():
    """min -x - y s.t. x + y <= 1.5, x - y = 0.5, 0 <= x, y <= 1: x = 1, y = 0.5 (worked by
    hand); x + y <= -1 with x, y >= 0 is infeasible; min -x with x unbounded above is
    unbounded."""
    r = reference._linprog([-1.0, -1.0], A_ub=[[1.0, 1.0]], b_ub=[1.5], A_eq=[[1.0, -1.0]],
                           b_eq=[0.5], bounds=np.array([[0.0, 1.0], [0.0, 1.0]]))
    assert r.status == 0 and np.allclose(r.x, [1.0, 0.5], atol=1e-12)
    r = reference._linprog([0.0, 0.0], A_ub=[[1.0, 1.0]], b_ub=[-1.0],
                           bounds=np.array([[0.0, 1.0], [0.0, 1.0]]))
    assert r.status == 2 and r.x is None
    r = reference._linprog([-1.0], bounds=np.array([[0.0, np.inf]]))
    assert r.status == 3 and r.x is None


def test_solving_an_lp_does_not_import_scipy_optimize():
    """``cablewec wec`` (HiGHS) imports highspy, neither scipy.optimize (0.4-0.9 s of start-up)
    nor numba."""
    import subprocess
    import sys

    from tests.cases import EXAMPLES

    code = ("import contextlib, io, sys\n"
            "from cablewec.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    rc = main(['wec', {str(EXAMPLES / 'suspended_4.toml')!r}, '--pose', '-0.2,0.2',"
            " '--direction', '+x', '--bound', 'f_o=0:5'])\n"
            "print(rc, sorted(m for m in ('scipy.optimize', 'numba', 'highspy')"
            " if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "0 ['highspy']"


def test_model_error_and_non_finite_data_are_solver_errors(monkeypatch):
    """HiGHS's kModelError is a fault of the model, not a verdict: status 4 (no answer), where
    linprog says "infeasible". A NaN cost or matrix entry, which HiGHS reads as optimal, is never
    handed to it."""
    import highspy

    box = np.array([[0.0, 1.0], [0.0, 1.0]])
    r = reference._linprog([np.nan, 1.0], bounds=box)
    assert r.status == 4 and r.x is None
    r = reference._linprog([1.0, 1.0], A_ub=[[np.nan, 1.0]], b_ub=[1.0], bounds=box)
    assert r.status == 4 and r.x is None
    monkeypatch.setattr(highspy.Highs, "getModelStatus",
                        lambda self: highspy.HighsModelStatus.kModelError)
    r = reference._linprog([1.0, 1.0], bounds=box)
    assert r.status == 4 and r.x is None
