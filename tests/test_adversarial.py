"""Degenerate geometry (issue 5): the engine (``evaluate(..., solver="auto")``) against the HiGHS
reference on adversarial cases -- a seeded sample of ``scripts/adversarial.py`` (its families:
``tests/adversarial_cases.py``, its checker: ``tests/adversarial_check.py``).

Each case is one LP of Eq. 7 (robot, pose, query, direction frame); the arbiter is independent of
cablewec (``tests/oracles.py``'s wrench matrix and one ``scipy.optimize.linprog`` per case: the
checker's ``reference``). Families that the engine handles are asserted to agree case for case
(status, value within AGREEMENT_RTOL / the absolute floor, tensions achieving the value), the
cases it hands to HiGHS tallied apart; the engine and reference bugs the script found are pinned
to replayable cases that must keep agreeing with cablewec's reference (``library_reference``),
or be handed to it. The script's own checker is tested to
detect planted disagreements, and the reference fixes found by it (row scaling, tension unit,
right-hand-side clipping, rounding-noise zeros in S, the zero-length threshold) against
hand-built LPs.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from cablewec import evaluate, make_query
from cablewec._base import tolerances as tol
from cablewec.evaluation.result import BY_ENGINE, BY_HIGHS, INFEASIBLE, INVALID_POSE, OPTIMAL
from cablewec.model.query import Kind, rotate_rows
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import structure_matrix, wrench_matrix
from cablewec.solvers.highs import solve_frame_lp
from tests import adversarial_cases as adv
from tests.adversarial_check import Report, check_group, classify, library_reference
from tests.oracles import (
    exact_dual_bound,
    exact_vertex_value,
    infeasibility,
    primal_wec,
    proven_exact,
    wrench_scale,
)

SEED = 20240605
#: Families the engine answers exactly like HiGHS (every case agrees).
CLEAN = ("random", "duplicate", "shared_anchor", "mirror", "collinear", "zero_length",
         "tiny_platform", "underactuated", "on_line")
GROUPS_PER_FAMILY = 30


def family_groups(family: str, seed: int, count: int) -> list[int]:
    k = adv._NAMES.index(family)
    return [k + len(adv._NAMES) * i for i in range(count)]


def check(seed: int, groups) -> Report:
    rep = Report()
    for g in groups:
        rep.add(check_group(adv.make_group(seed, g)))
    return rep


def assert_clean(rep: Report) -> None:
    assert rep.crashes == 0, rep.examples[:3]
    assert rep.status_disagreements == 0, rep.examples[:3]
    assert rep.value_disagreements == 0, rep.examples[:3]
    assert rep.tension_failures == 0, rep.examples[:3]


# ---------------------------------------------------------------------------------------------
# the seeded sample


@pytest.mark.parametrize("family", CLEAN)
def test_family_agrees_with_highs(family):
    rep = check(SEED, family_groups(family, SEED, GROUPS_PER_FAMILY))
    assert rep.cases >= 150
    assert_clean(rep)
    # the sample is not vacuous: answers of both kinds, and the family's degeneracy shows
    assert rep.optimal > 0
    if family == "zero_length":
        assert rep.invalid > 0
    if family in ("collinear", "tiny_platform", "on_line"):
        assert rep.infeasible > 0


def test_groups_replay_identically():
    for g in (0, 5, 11, 12, 100):
        a, b = adv.make_group(SEED, g), adv.make_group(SEED, g)
        assert a.family == b.family and a.notes == b.notes
        assert adv.describe(a) == adv.describe(b)
        assert adv.group_size(SEED, g) == a.size


def test_every_family_and_size_generates():
    rep = check(SEED + 1, range(len(adv._NAMES) * 2))
    assert set(rep.families) == set(adv._NAMES)
    assert rep.crashes == 0, rep.examples[:3]


# ---------------------------------------------------------------------------------------------
# the checker can fail


def _planted(monkeypatch, how):
    """Make ``cablewec.evaluation.evaluate.evaluate`` (what the checker calls) answer wrongly."""
    ev = sys.modules["cablewec.evaluation.evaluate"]
    orig = ev.evaluate

    def fake(*args, **kwargs):
        b = orig(*args, **kwargs)
        values, status = b.values.copy(), b.status.copy()
        ok = status == OPTIMAL
        if how == "value":
            values[ok] *= 1 + 1e-7
        elif how == "status":
            status[ok] = INFEASIBLE
            values[ok] = np.nan
        elif how == "tensions":
            b.tensions[ok] = b.tensions[ok][..., ::-1]
        return type(b)(values=values, status=status, solver=b.solver, poses=b.poses,
                       frames=b.frames, unit=b.unit, tensions=b.tensions, seconds=b.seconds)

    monkeypatch.setattr(ev, "evaluate", fake)


@pytest.mark.parametrize("how", ["value", "status", "tensions"])
def test_checker_detects_planted_disagreements(monkeypatch, how):
    _planted(monkeypatch, how)
    rep = check(SEED, family_groups("random", SEED, 3))
    assert rep.optimal > 0
    if how == "value":
        assert rep.value_disagreements > 0
    elif how == "status":  # every optimal case, the engine's own and (apart) its handovers
        assert rep.status_disagreements + rep.handed_status_disagreements == rep.optimal
        assert rep.status_disagreements > 0
    else:
        assert rep.tension_failures > 0


def test_exact_vertex_value_and_infeasibility_by_hand():
    """Planar point platform, cables to (+-1, 0) and (0, 1), tensions 0..10, torque free:
    max f_x with f_y = 0 is 10 N (the +x cable full, the others slack); f_y fixed at 20 N is
    out of reach by 10 N -- relative violation 10 / (1 x 10 N + 0) = 1."""
    r = Robot(model="planar", plane="xy", anchors=[[1, 0], [-1, 0], [0, 1]],
              attachments=[[0, 0]] * 3, t_min=0, t_max=10)
    q = make_query(r, direction="+x", free=["t"])
    M = q.frame.T @ wrench_matrix(r, [0, 0, 0])[0]
    st, val, tau = solve_frame_lp(M, q.kind, q.lo, q.hi, q.t_min, q.t_max)
    assert st == OPTIMAL and val == pytest.approx(10.0, abs=1e-12)
    assert exact_vertex_value(M, q, tau) == 10.0
    # upper bound from multipliers fitted at that vertex: the optimum is pinned at 10 exactly;
    # a claim above it is then proven off, one below it too
    assert exact_dual_bound(M, q, tau) == 10.0
    assert classify(10.0, 10.5, [10.0], 1e-9, [10.0]) == "highs_off"
    assert classify(10.0, 10.5, [10.0], 1e-9, []) == "unresolved"  # not pinned
    assert classify(10.0, 9.5, [10.0], 1e-9) == "highs_off"
    assert classify(10.5, 10.0, [10.0], 1e-9, [10.0]) == "engine_off"
    # at a non-optimal feasible point the bound still holds (>= 10), it just need not be tight
    assert exact_dual_bound(M, q, np.array([5.0, 5.0, 0.0])) >= 10.0
    W = wrench_matrix(r, [0, 0, 0])[0]
    assert proven_exact(M, q, tau, 10.0, W) and not proven_exact(M, q, tau, 10.5, W)
    assert not proven_exact(M, q, np.array([5.0, 5.0, 0.0]), 0.0, W)  # not pinned there
    assert infeasibility(M, q) == 0.0
    q2 = make_query(r, direction="+x", fix={"f_o": 20.0}, free=["t"])
    M2 = q2.frame.T @ wrench_matrix(r, [0, 0, 0])[0]
    assert infeasibility(M2, q2) == pytest.approx(1.0, rel=1e-9)


# ---------------------------------------------------------------------------------------------
# the reference and the wrench matrix, on the degenerate cases the script found


def test_reference_keeps_the_rows_of_a_tiny_platform():
    """A 1e-9 m platform: its torque row has coefficients ~1e-10, which HiGHS drops (its
    small_matrix_value is 1e-9) unless the reference scales the row. Independent answer: the
    same LP with the torque row multiplied by 1e10, solved directly (``primal_wec``)."""
    rng = np.random.default_rng(3)
    phi = np.sort(rng.uniform(0, 2 * np.pi, 6))
    r = Robot(model="planar", plane="xy", anchors=1.5 * np.column_stack([np.cos(phi),
                                                                          np.sin(phi)]),
              attachments=1e-9 * rng.uniform(-0.3, 0.3, (6, 2)), t_min=1.0, t_max=1e3)
    q = make_query(r, direction="+x", bound={"f_o": (-50.0, 50.0)})  # torque fixed at 0
    M = q.frame.T @ wrench_matrix(r, [0.1, -0.1, 0.2])[0]
    assert np.max(np.abs(M[2, :-1])) < 1e-9
    st, val, _ = solve_frame_lp(M, q.kind, q.lo, q.hi, q.t_min, q.t_max)
    A = M[:, :-1] * [[1.0], [1.0], [1e10]]
    want = primal_wec(A, np.zeros(3), [1.0], np.full(6, 1.0), np.full(6, 1e3),
                      fix=[([0, 0, 1], 0.0)], bound=[([0, 1, 0], -50.0, 50.0)])
    assert st == OPTIMAL and want is not None
    assert val == pytest.approx(want, rel=1e-9)
    b = evaluate(r, [[0.1, -0.1, 0.2]], q)
    assert b.status[0, 0] == OPTIMAL and b.values[0, 0] == pytest.approx(val, rel=1e-9)


def test_reference_right_hand_side_beyond_reach():
    """A weight of 1e24 N on cables of at most 1e12 N is infeasible; HiGHS took a right-hand
    side near 1e20 as infinite. Feasible with a light platform: WEC = t_max / sqrt(2)."""
    anchors = [[-1, 1], [1, 1], [0, -1]]
    heavy = Robot(model="planar", plane="xz", anchors=anchors, attachments=[[0, 0]] * 3,
                  t_min=0, t_max=1e12, mass=1e12, gravity=1e12)
    light = Robot(model="planar", plane="xz", anchors=anchors, attachments=[[0, 0]] * 3,
                  t_min=0, t_max=1e12, mass=1.0, gravity=0.0)
    for robot, want in ((heavy, None), (light, 1e12 / math.sqrt(2))):
        q = make_query(robot, direction="+x", free=["t"])
        for solver in ("highs", "auto"):
            b = evaluate(robot, [[0, 0, 0]], q, solver=solver)
            if want is None:
                assert b.status[0, 0] == INFEASIBLE
            else:
                assert b.status[0, 0] == OPTIMAL
                assert b.values[0, 0] == pytest.approx(want, rel=1e-9)


def test_reference_answer_does_not_depend_on_the_tension_unit():
    """A bounded component set exactly to its extreme value (a one-point face): the same LPs in
    tension units 2**k apart (exact) must get the same status and values 2**k apart. HiGHS's
    feasibility tolerances are absolute, so before the reference scaled the tensions, tensions
    of 1e6 N turned faces met to 1e-15 relative into "infeasible" or a solver failure."""
    rng = np.random.default_rng(11)
    unit = 2.0 ** 20
    for _ in range(40):
        m, n = 4, 6
        M = rng.normal(size=(n, m + 1))
        kind = np.array([Kind.FIXED, Kind.BOUNDED, Kind.OBJECTIVE, Kind.FIXED, Kind.FIXED,
                         Kind.FREE])
        t_min, t_max = np.full(m, 1e-12), np.ones(m)
        tau0 = rng.uniform(0.2, 0.8, m)
        lo = M @ np.append(tau0, 1.0)
        lo[1] = -np.inf
        hi = lo.copy()
        hi[1] = np.inf
        # the smallest achievable bounded component, then that as its upper bound
        A, b = M[:, :-1], M[:, -1]
        fx = [0, 3, 4]
        least = primal_wec(A, b, [0.0, -1.0], t_min, t_max,
                           fix=[(np.eye(n)[j], lo[j]) for j in fx])
        assert least is not None
        hi[1] = -least
        answers = []
        for k in (0, 1):
            s = unit ** k
            Ms = np.column_stack([A, s * b])
            answers.append(solve_frame_lp(Ms, kind, s * lo, s * hi, s * t_min, s * t_max))
        (st0, v0, _), (st1, v1, _) = answers
        assert st0 == st1
        if st0 == OPTIMAL:
            assert v1 == pytest.approx(unit * v0, rel=1e-9, abs=1e-9 * unit)


def test_cables_through_the_centre_of_mass_give_exact_zero_torque_rows():
    """Anchors on the rays from the centre of mass through the attachment points (rotated
    pose): r x u = 0 exactly, so rank S = 3 and the WEC is that of the force rows alone
    (independent LP). Rounding noise rows (1e-17) would make the LP obey random torques."""
    rng = np.random.default_rng(5)
    b = rng.uniform(-0.3, 0.3, (9, 3))
    pose = np.array([0.2, -0.1, 0.3, 0.3, -0.2, 0.5])
    from cablewec.model.pose import rot_x, rot_y, rot_z

    Q = rot_z(pose[5]) @ rot_y(pose[4]) @ rot_x(pose[3])
    world = pose[:3] + b @ Q.T
    anchors = world + 1.3 * (world - pose[:3]) / np.linalg.norm(world - pose[:3], axis=1,
                                                                keepdims=True)
    r = Robot(model="spatial", anchors=anchors, attachments=b, t_min=0.5, t_max=10)
    S = structure_matrix(r, pose)[0]
    assert np.all(S[3:] == 0.0)
    q = make_query(r, direction="1,0.3,-0.2")
    W = wrench_matrix(r, pose)[0]
    M = rotate_rows(q.frame, W)
    st, val, _ = solve_frame_lp(M, q.kind, q.lo, q.hi, q.t_min, q.t_max)
    want = primal_wec(M[:3, :-1], M[:3, -1], [1.0], np.full(9, 0.5), np.full(9, 10.0))
    assert st == OPTIMAL and want is not None
    assert val == pytest.approx(want, rel=1e-9)


def test_zero_length_threshold():
    """A cable shorter than ZERO_CABLE_LENGTH_RTOL of the robot's size makes the pose invalid
    (its direction is rounding noise); just above it engine and HiGHS agree to 1e-9."""
    r = Robot(model="planar", plane="xy", anchors=[[-1, -1], [1, -1], [1, 1], [-1, 1]],
              attachments=[[0.2, -0.1], [-0.2, -0.1], [-0.2, 0.1], [0.2, 0.1]], t_min=5,
              t_max=100)
    L = r.length_scale
    q = make_query(r, direction="30", free=["t"])
    for d, invalid in ((0.0, True), (0.5 * tol.ZERO_CABLE_LENGTH_RTOL, True),
                       (2 * tol.ZERO_CABLE_LENGTH_RTOL, False), (1e-4, False)):
        pose = [[1.2 + d * L, -0.9, 0.0]]
        e = evaluate(r, pose, q, solver="auto")
        h = evaluate(r, pose, q, solver="highs")
        assert (e.status[0, 0] == INVALID_POSE) == invalid
        assert e.status[0, 0] == h.status[0, 0]
        if e.status[0, 0] == OPTIMAL:
            assert e.values[0, 0] == pytest.approx(h.values[0, 0], rel=1e-9, abs=1e-9)


# ---------------------------------------------------------------------------------------------
# known engine bugs, pinned to replayable cases (seed, group, pose, direction) of the script


def assert_case_agrees(seed, group, pose, direction):
    """The engine's answer to a pinned case equals cablewec's HiGHS reference on it (the cases
    were found against it: :func:`library_reference`); or the engine hands the case to HiGHS
    (the fix of most of them), whose answer is then that reference's own and is not compared.
    Returns who answered."""
    g = adv.make_group(seed, group)
    W, vr, sr, _ = library_reference(g)
    b = evaluate(g.robot, g.poses[pose:pose + 1], g.query,
                 directions=g.frames[direction:direction + 1], solver="auto")
    if b.solver[0, 0] == BY_HIGHS:
        return BY_HIGHS
    assert b.status[0, 0] == sr[pose, direction]
    if sr[pose, direction] == OPTIMAL:
        big = max(abs(b.values[0, 0]), abs(vr[pose, direction]))
        floor = max(tol.AGREEMENT_ATOL,
                    tol.AGREEMENT_SCALE_RTOL * wrench_scale(W[pose], g.query))
        assert abs(b.values[0, 0] - vr[pose, direction]) <= max(floor, tol.AGREEMENT_RTOL * big)
    return BY_ENGINE


@pytest.mark.parametrize("case", [
    # noise torque rows through the centre of mass: the compiled W is now snapped to exact zeros
    # like wrench_matrix's
    (1, 773, 0, 0), (1, 1020, 0, 0), (1, 58, 0, 0), (1, 734, 0, 1), (0, 3620, 0, 0),
    # all-fixed queries go to the zonotope path first, which hands borderline cases (line
    # touching Z, grazing or ill-conditioned facets) to HiGHS instead of certifying them
    (0, 1682, 5, 0), (1, 773, 9, 1), (1, 1077, 0, 0), (1, 817, 0, 0), (1, 102, 2, 0),
    (1, 224, 3, 1), (1, 224, 3, 10),
    # ... and degenerate ones (Z flat: no facet bounds the line, or the binding slab has zero
    # width) too, instead of retrying them with the tiny-LP simplex
    (0, 2567, 12, 1), (1, 1450, 2, 0), (1, 3515, 4, 0), (0, 809, 2, 1), (1, 380, 1, 0),
    (0, 148, 1, 0),
    # constraint rows 1e-14..1e-9 of the wrench scale (a pose off coplanar or through-COM
    # geometry by 1e-13..1e-9): the tiny LP hands them to HiGHS (TINY_LP_ROW_RTOL)
    (0, 3620, 2, 0), (0, 3620, 1, 0),
    # knife-edges (a basic variable off its bound by rounding noise only): handed to HiGHS
    # (TINY_LP_KNIFE_RTOL)
    (1, 571, 1, 0), (0, 519, 0, 0)])
def test_former_engine_bugs_now_agree(case):
    """Cases once pinned below as known engine bugs, fixed in solvers/engine.py and
    _kernels/geometry.py (engine helper, issue 3)."""
    assert_case_agrees(*case)


def test_highs_without_verdict_and_engine_proven_exact_is_reported_apart():
    """Seed 2, group 96, pose 4, direction 1: HiGHS fails in every unit; the engine's 7.4084e-5 N
    lies between an exactly feasible vertex and a proven upper bound 3e-10 apart."""
    rep = check_group(adv.make_group(2, 96), arbiter=library_reference)
    assert rep.highs_failed >= 1 and rep.status_disagreements == 0


@pytest.mark.parametrize("case", [(1, 883, 0, 0), (1, 2380, 1, 0),
                                  # HiGHS "optimal" with tensions 6e-4 / 3e-3 N below t_min at
                                  # 5e5 / 1e6 N: not accepted (REFERENCE_PRIMAL_RTOL), both say
                                  # solver_error
                                  (2, 107, 2, 0), (2, 276, 2, 17)])
def test_former_reference_knife_edges_now_agree(case):
    """A bound exactly at its extreme value with tensions up to 1e6 N: the engine's tensions meet
    every constraint to 1e-15 relative, but HiGHS, given absolute feasibility tolerances of 1e-10
    on tensions of 1e6 N (below the data's rounding), said infeasible or failed. The reference now
    scales the tensions by a power of two (solvers/highs.py) and agrees."""
    assert_case_agrees(*case)
