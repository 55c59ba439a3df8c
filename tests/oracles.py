"""Independent answers the tests and scripts check cablewec against: one naive oracle file (as
stumpy's ``tests/naive.py``). Nothing here calls cablewec's solvers or its wrench matrix (only
the agreement tolerance's wrench scale is the library's one definition: :func:`wrench_scale`).

Each formulation is a genuinely different cross-check of Eq. 7 (max c_G(tau) s.t. the fixed and
bounded components, t_min <= tau <= t_max), each written once:

* :func:`independent_W` -- the wrench matrix from the geometry, with scipy's rotations (and
  swivel pulleys' leaving points by root-finding on the wheel, :func:`pulley_leaving_point`);
* :func:`primal_wec` -- the LP on hand-built rows of ``w = S tau + w_e`` (HiGHS simplex, tight
  tolerances), with :func:`force_wec` (a robot at a pose, from :func:`independent_W`) and
  :func:`eq9_wec` (the paper's Eq. 9) on top;
* :func:`frame_wec` -- Eq. 7 as written in the frame rows ``T^T W`` of any query (fixed, bounded
  and free components), with :func:`query_wec` (a robot, a pose, a frame and a query, on
  :func:`query_W`: the scripts' arbiter);
* :func:`dual_wec` -- the LP dual of Eq. 7 in frame rows: strong duality gives the same value;
  an infeasible query has an unbounded dual (the dual is always feasible);
* :func:`scaled_wec` -- tensions shifted and scaled, ``tau = t_min + (t_max - t_min) x`` with
  ``x in [0, 1]``, every constraint (equalities too) as ``A_ub x <= b_ub``, solved by HiGHS'
  interior-point method;
* :func:`vertex_wec` -- no LP solver at all: every vertex of the feasible polytope, tiny cases;
* :func:`exact_vertex_value`, :func:`exact_dual_bound`, :func:`proven_exact` -- rational
  arithmetic on an LP's floating-point data (a proven lower and upper bound of the maximum), with
  :func:`infeasibility` (how far a query is from feasible);
* :func:`statically_feasible`, :func:`positive_self_stress` -- the workspace LPs (SFW, SEW).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.optimize import brentq, linprog
from scipy.spatial.transform import Rotation

from cablewec._base import tolerances as tol
from cablewec.model.query import Kind
from cablewec.solvers.engine import wrench_scale as library_wrench_scale

RTOL, ATOL = tol.AGREEMENT_RTOL, tol.AGREEMENT_ATOL
#: HiGHS options of :func:`primal_wec`: feasibility to 1e-10 (the defaults are 1e-7).
TIGHT = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
#: :func:`frame_wec` takes tensions in a unit that brings the largest bound to at most this (N).
TENSION_UNIT_MAX = 1e3


def close(a: float, b: float, rtol: float = RTOL, atol: float = ATOL) -> bool:
    return abs(a - b) <= max(atol, rtol * max(abs(a), abs(b)))


# ---------------------------------------------------------------------------------------------
# the wrench matrix from the geometry


#: World axes (0 x, 1 y, 2 z) of each plane's coordinates (p, q) and of its normal (README).
PLANE_AXES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0)}


def embedding(robot) -> np.ndarray:
    """``P3`` (3, k): world coordinates of a robot's point coordinates (planar: the plane's two
    axes; spatial: the identity)."""
    if not robot.planar:
        return np.eye(3)
    axes = PLANE_AXES[robot.plane]
    P3 = np.zeros((3, 2))
    P3[axes[0], 0] = P3[axes[1], 1] = 1.0
    return P3


def world_attachments(robot, pose):
    """``(Q, p, B)``: the platform's rotation (scipy's extrinsic x-y-z = Rz Ry Rx; planar the
    rotation about the plane's normal, t about +z for "xy", +y for "xz", +x for "yz"), the
    platform frame's origin and the attachment points ``p + Q b_i`` (m, 3), world axes."""
    P3 = embedding(robot)
    if robot.planar:
        normal = np.eye(3)[PLANE_AXES[robot.plane][2]]
        Q = Rotation.from_rotvec(pose[2] * normal).as_matrix()
        p = P3 @ pose[:2]
    else:
        Q = Rotation.from_euler("xyz", pose[3:]).as_matrix()
        p = np.asarray(pose[:3], float)
    return Q, p, p + (robot.attachments @ P3.T) @ Q.T


def pulley_leaving_point(a, k, R, b):
    """The point where a cable leaves its swivel pulley (docs/pulleys.md), found without
    cablewec's formulas: the wheel's plane holds the axis k and the attachment point b (e_r:
    b - a with its part along k removed), points of the circle P(t) = M + R (cos t e_r + sin t k)
    about M = a + R e_r; the cable, running along +k at a (t = pi), goes round with t
    decreasing, so at P(t) it runs along (sin t e_r - cos t k). The leaving point is the root of
    (b - P) . (P - M) = 0 at which that running direction points at b: brute-force sampling
    brackets it, brentq refines. Returns ``(C, wrap angle, cable length R wrap + |b - C|)``."""
    k = k / np.linalg.norm(k)
    v = b - a
    e = v - (v @ k) * k
    e /= np.linalg.norm(e)
    M = a + R * e

    def P(t):
        return M + R * (math.cos(t) * e + math.sin(t) * k)

    def f(t):
        return (b - P(t)) @ (P(t) - M)

    ts = np.linspace(-math.pi, math.pi, 2001)
    Ps = M + R * (np.cos(ts)[:, None] * e + np.sin(ts)[:, None] * k)  # P(t) at every sample
    fs = np.einsum("ij,ij->i", b - Ps, Ps - M)  # f at every sample (the brackets' signs)
    roots = [brentq(f, ts[i], ts[i + 1], xtol=1e-15, rtol=1e-15)
             for i in np.flatnonzero(np.sign(fs[:-1]) != np.sign(fs[1:]))]
    good = [t for t in roots if (b - P(t)) @ (math.sin(t) * e - math.cos(t) * k) > 0]
    assert len(good) == 1, roots
    t = good[0]
    C = P(t)
    wrap = (math.pi - t) % (2 * math.pi)
    return C, wrap, R * wrap + np.linalg.norm(b - C)


def cable_exits(robot, pose) -> np.ndarray:
    """The world points ``(m, 3)`` the cables leave the frame from: the anchors, or for a cable
    over a swivel pulley :func:`pulley_leaving_point` (an ``AssertionError`` where there is none:
    the attachment point inside the wheel or on its axis)."""
    P3 = embedding(robot)
    a = robot.anchors @ P3.T
    if getattr(robot, "pulley_radius", None) is not None:
        _, _, B = world_attachments(robot, pose)
        a = a.copy()
        for i in np.flatnonzero(robot.pulley_radius > 0):
            a[i] = pulley_leaving_point(a[i], P3 @ robot.pulley_axis[i],
                                        robot.pulley_radius[i], B[i])[0]
    return a


def independent_W(robot, pose):
    """W = [S w_e] (n, m+1) from the geometry (:func:`world_attachments`) and the planar
    conventions of the README.

    The pose places the platform frame's origin; torques are about the wrench point ``p_w`` and
    the weight acts at the centre of mass ``c`` (both platform frame): the attachment point is at
    ``p + Q b_i``, its lever ``Q (b_i - p_w)``, the weight's lever ``Q (c - p_w)``. A cable over
    a swivel pulley runs toward :func:`pulley_leaving_point` instead of its anchor."""
    P3 = embedding(robot)
    Q, p, _ = world_attachments(robot, pose)
    a = cable_exits(robot, pose)
    b = robot.attachments @ P3.T
    c, w = P3 @ robot.com, P3 @ robot.wrench_point
    v = a - p - b @ Q.T
    u = v / np.linalg.norm(v, axis=1, keepdims=True)
    r = (b - w) @ Q.T
    weight = np.array([0.0, 0.0, -robot.mass * robot.gravity])
    S6 = np.vstack([u.T, np.cross(r, u).T])
    we6 = np.concatenate([weight, np.cross(Q @ (c - w), weight)])
    if robot.planar:
        axes = PLANE_AXES[robot.plane]
        rows = [axes[0], axes[1], 3 + axes[2]]
        S6, we6 = S6[rows], we6[rows]
    return np.column_stack([S6, we6 + robot.external_wrench])


# ---------------------------------------------------------------------------------------------
# the primal LP on hand-built rows


def orthogonal_rows(e) -> list[np.ndarray]:
    """Rows spanning the directions orthogonal to ``e`` (unit rows for a unit ``e``): ``w`` is
    parallel to ``e`` exactly when these rows of ``w`` are 0. The axes ``e`` has no part along are
    exact unit rows; in a coordinate plane the other row is ``e`` turned by 90 degrees, exactly."""
    e = np.asarray(e, float)
    on = np.flatnonzero(e)
    rows = [np.eye(e.size)[j] for j in np.flatnonzero(e == 0)]
    if on.size == 2:
        r = np.zeros(e.size)
        r[on] = [-e[on[1]], e[on[0]]]
        rows.append(r)
    elif on.size > 2:
        for v in np.linalg.svd(e[None, on])[2][1:]:
            r = np.zeros(e.size)
            r[on] = v
            rows.append(r)
    return rows


def primal_wec(S, we, d, t_min, t_max, *, fix=None, bound=()):
    """max d.w over w = S tau + we, t_min <= tau <= t_max, subject to ``r.w = v`` for each
    ``(r, v)`` of ``fix`` (default: every direction orthogonal to d at 0, i.e. w parallel to d:
    Eq. 4-5 with zero fixed values) and ``lo <= r.w <= hi`` for each ``(r, lo, hi)`` of ``bound``
    (an infinite side left out). ``d`` (a unit vector) is padded with zeros to the n rows of S, so
    a force direction will do. HiGHS simplex with :data:`TIGHT` tolerances; None when infeasible.
    """
    S, we = np.asarray(S, float), np.asarray(we, float)
    e = np.zeros(S.shape[0])
    e[: len(d)] = d
    if fix is None:
        fix = [(r, 0.0) for r in orthogonal_rows(e)]
    a_eq = [np.asarray(r, float) @ S for r, _ in fix]
    b_eq = [v - np.asarray(r, float) @ we for r, v in fix]
    a_ub, b_ub = [], []
    for r, lo, hi in bound:
        r = np.asarray(r, float)
        if math.isfinite(hi):
            a_ub.append(r @ S)
            b_ub.append(hi - r @ we)
        if math.isfinite(lo):
            a_ub.append(-(r @ S))
            b_ub.append(-(lo - r @ we))
    res = linprog(-(e @ S), A_eq=np.array(a_eq) if a_eq else None,
                  b_eq=np.array(b_eq) if b_eq else None, A_ub=np.array(a_ub) if a_ub else None,
                  b_ub=np.array(b_ub) if b_ub else None,
                  bounds=list(zip(t_min, t_max, strict=True)), method="highs", options=TIGHT)
    if res.status == 2:
        return None
    assert res.status == 0, res.message
    return float(e @ (S @ res.x + we))


def lost_worst(robot, pose, d, lose, *, fix=None, bound=()):
    """Cable failure from :func:`primal_wec` on W (:func:`independent_W`) with the columns of
    each lost set deleted: ``(None, first infeasible set)`` or ``(min value, [(value, set), ...])``
    over the sets of ``lose`` cables in lexicographic order (1-based)."""
    W = independent_W(robot, np.asarray(pose, float))
    S, we = W[:, :-1], W[:, -1]
    found = []
    for lost in itertools.combinations(range(robot.m), lose):
        keep = [i for i in range(robot.m) if i not in lost]
        v = primal_wec(S[:, keep], we, d, robot.t_min[keep], robot.t_max[keep], fix=fix,
                       bound=bound)
        found.append((v, tuple(c + 1 for c in lost)))
    bad = [s for v, s in found if v is None]
    if bad:
        return None, bad[0]
    return min(v for v, _ in found), found


def force_wec(robot, pose, d, *, bound_o=None):
    """The WEC of ``robot`` at ``pose`` along the unit force direction ``d``, from
    :func:`independent_W`: every other component 0, or (planar) the torque 0 and f_o, along d
    turned +90 degrees, within ``bound_o = (lo, hi)``."""
    W = independent_W(robot, np.asarray(pose, float))
    S, we = W[:, :-1], W[:, -1]
    if bound_o is None:
        return primal_wec(S, we, d, robot.t_min, robot.t_max)
    o = np.array([-d[1], d[0], 0.0])
    return primal_wec(S, we, d, robot.t_min, robot.t_max, fix=[([0.0, 0.0, 1.0], 0.0)],
                      bound=[(o, *bound_o)])


def eq9_wec(S, we, t_min, t_max):
    """The paper's Eq. 9 (plane xz): max f_x s.t. t_y = 0, 0 <= f_z <= 5 N."""
    return primal_wec(S, we, [1.0], t_min, t_max, fix=[([0.0, 0.0, 1.0], 0.0)],
                      bound=[([0.0, 1.0, 0.0], 0.0, 5.0)])


# ---------------------------------------------------------------------------------------------
# Eq. 7 in frame rows: dual, scaled interior point, vertices


def lp_data(M, kind, lo, hi):
    """Eq. 7 written out from the frame rows M ``(n, m+1)``: objective (c, c0), equalities
    ``Aeq tau = beq`` and inequalities ``Aub tau <= bub`` (each finite bound one row)."""
    A, b = M[:, :-1], M[:, -1]
    g = [j for j, kd in enumerate(kind) if kd == Kind.OBJECTIVE]
    assert len(g) == 1
    eq = [j for j, kd in enumerate(kind) if kd == Kind.FIXED]
    rows, rhs = [], []
    for j, kd in enumerate(kind):
        if kd != Kind.BOUNDED:
            continue
        if math.isfinite(hi[j]):  # a_j tau + b_j <= hi_j
            rows.append(A[j])
            rhs.append(hi[j] - b[j])
        if math.isfinite(lo[j]):  # a_j tau + b_j >= lo_j
            rows.append(-A[j])
            rhs.append(b[j] - lo[j])
    m = A.shape[1]
    Aeq = A[eq].reshape(len(eq), m)
    beq = np.array([lo[j] - b[j] for j in eq])
    Aub = np.array(rows).reshape(len(rows), m)
    return A[g[0]], b[g[0]], Aeq, beq, Aub, np.array(rhs)


def frame_wec(M, kind, lo, hi, t_min, t_max):
    """``(status, value, tensions)`` of Eq. 7 in frame rows M ``(n, m+1)``: max the objective row
    subject to the fixed rows at their values, the bounded rows within their bounds (the free rows
    left out) and t_min <= tau <= t_max (:func:`lp_data`), one ``scipy.optimize.linprog`` call
    (HiGHS simplex, :data:`TIGHT` tolerances). ``status`` is ``"optimal"``, ``"infeasible"`` or
    ``"error"`` (HiGHS gave no verdict); value NaN and tensions None unless optimal.

    HiGHS's tolerances are absolute, so the LP is posed near unit scale: each constraint row
    divided by its largest |coefficient| (else the torque rows of a tiny platform, coefficients
    ~1e-10, would hold for any tensions at all; rows of pure rounding noise must then be exact
    zeros: :func:`query_W`), and tensions above :data:`TENSION_UNIT_MAX` taken in a unit that
    brings the largest to it (1e-10 of 1e6 N is below the data's rounding: HiGHS gave up)."""
    c, c0, Aeq, beq, Aub, bub = lp_data(M, kind, lo, hi)
    t_min, t_max = np.asarray(t_min, float), np.asarray(t_max, float)
    unit = max(1.0, float(np.max(np.abs(t_max), initial=0.0)) / TENSION_UNIT_MAX)

    def unit_rows(A, b):
        A = A * unit  # the columns of tau / unit
        big = np.max(np.abs(A), axis=1, initial=0.0)
        big = np.where(big > 0, big, 1.0)
        return A / big[:, None], b / big

    Aeq, beq = unit_rows(Aeq, beq)
    Aub, bub = unit_rows(Aub, bub)
    res = linprog(-c * unit, A_eq=Aeq if beq.size else None, b_eq=beq if beq.size else None,
                  A_ub=Aub if bub.size else None, b_ub=bub if bub.size else None,
                  bounds=list(zip(t_min / unit, t_max / unit, strict=True)), method="highs",
                  options=TIGHT)
    if res.status == 0:
        tau = np.clip(res.x * unit, t_min, t_max)
        return "optimal", float(c @ tau + c0), tau
    return ("infeasible" if res.status == 2 else "error"), math.nan, None


def length_scale(robot) -> float:
    """The robot's size as the README states it for ``invalid_pose``: its largest coordinate of
    an anchor or a platform point (or pulley radius)."""
    parts = [robot.anchors, robot.attachments, robot.com, robot.wrench_point]
    if getattr(robot, "pulley_radius", None) is not None:
        parts.append(robot.pulley_radius)
    return max(float(np.max(np.abs(x), initial=0.0)) for x in parts)


def query_W(robot, pose, extra=None):
    """:func:`independent_W` at ``pose`` with the query's extra wrench ``extra`` (shape ``(n,)``)
    added to w_e, its entries of S below their own rounding error set to exact zeros; None where
    the pose is invalid: a cable's straight part shorter than ``ZERO_CABLE_LENGTH_RTOL`` of the
    robot's size (:func:`length_scale`, the README's rule), or a pulley without a leaving point
    (:func:`cable_exits`).

    The rounding error, bounded here from the geometry: ``u_i = (a_i - p - Q b_i) / L_i`` is
    good to ``16 eps (|a_i| + |p| + |b_i| + |r_i|) / L_i`` per component, ``r_i x u_i`` to
    ``|r_i|`` times that. Below it an entry is noise of a geometric zero (a cable through the
    wrench point has no torque, not 1e-17 N m of random sign), which :func:`frame_wec`'s row
    scaling would otherwise blow up to a real constraint."""
    pose = np.asarray(pose, float)
    P3 = embedding(robot)
    Q, p, B = world_attachments(robot, pose)
    with np.errstate(invalid="ignore", divide="ignore"):
        try:
            a = cable_exits(robot, pose)
        except (AssertionError, ValueError):  # no leaving point (brentq: no sign change)
            return None
    lengths = np.linalg.norm(a - B, axis=1)
    if not np.all(lengths > tol.ZERO_CABLE_LENGTH_RTOL * length_scale(robot)):
        return None
    W = independent_W(robot, pose)
    b = robot.attachments @ P3.T
    r = np.linalg.norm((b - P3 @ robot.wrench_point) @ Q.T, axis=1)
    u_err = (16 * np.finfo(float).eps * (np.linalg.norm(a, axis=1) + np.linalg.norm(p)
                                         + np.linalg.norm(b, axis=1) + r) / lengths)
    nf = 2 if robot.planar else 3  # force rows, then torque rows
    S = W[:, :-1]
    S[:nf][np.abs(S[:nf]) <= u_err] = 0.0
    S[nf:][np.abs(S[nf:]) <= r * u_err] = 0.0
    if extra is not None:
        W[:, -1] += extra
    return W


def query_wec(robot, pose, T, q):
    """``(status, value, tensions)`` of the query ``q`` (its roles, values, tension bounds and
    extra wrench) along the frame ``T`` ``(n, n)`` at ``pose``: ``"invalid_pose"`` where
    :func:`query_W` finds none, else :func:`frame_wec` on the frame rows ``T^T W``."""
    W = query_W(robot, pose, q.extra_wrench)
    if W is None:
        return "invalid_pose", math.nan, None
    return frame_wec(np.asarray(T).T @ W, q.kind, q.lo, q.hi, q.t_min, q.t_max)


def dual_wec(M, kind, lo, hi, t_min, t_max):
    """(optimal?, value) from the dual LP: min beq.y + bub.z + t_max.p - t_min.q + c0 subject to
    Aeq^T y + Aub^T z + p - q = c, z, p, q >= 0 (y free)."""
    c, c0, Aeq, beq, Aub, bub = lp_data(M, kind, lo, hi)
    m, k, nb = c.size, beq.size, bub.size
    res = linprog(np.concatenate([beq, bub, t_max, -t_min]),
                  A_eq=np.hstack([Aeq.T, Aub.T, np.eye(m), -np.eye(m)]), b_eq=c,
                  bounds=[(None, None)] * k + [(0, None)] * (nb + 2 * m), method="highs")
    if res.status == 0:
        return True, float(res.fun + c0)
    assert res.status == 3, res.message  # the dual is feasible: only "unbounded" is possible
    return False, math.nan


def scaled_wec(M, kind, lo, hi, t_min, t_max):
    """(optimal?, value) in x = (tau - t_min) / (t_max - t_min) in [0, 1], inequalities only."""
    c, c0, Aeq, beq, Aub, bub = lp_data(M, kind, lo, hi)
    span = t_max - t_min
    r_eq = beq - Aeq @ t_min
    A_all = np.vstack([Aeq * span, -Aeq * span, Aub * span])
    b_all = np.concatenate([r_eq, -r_eq, bub - Aub @ t_min])
    res = linprog(-(c * span), A_ub=A_all if b_all.size else None,
                  b_ub=b_all if b_all.size else None, bounds=[(0, 1)] * c.size,
                  method="highs-ipm")
    if res.status == 0:
        return True, float(-res.fun + c @ t_min + c0)
    assert res.status == 2, res.message
    return False, math.nan


def vertex_wec(M, kind, lo, hi, t_min, t_max, feas_tol=1e-9):
    """(optimal?, value) by enumerating the vertices of {tau : Aeq tau = beq, Aub tau <= bub,
    t_min <= tau <= t_max}: each is the solution of the equalities and m - k active inequalities.
    The polytope is bounded, so it is empty exactly when it has no vertex. Tiny cases only."""
    c, c0, Aeq, beq, Aub, bub = lp_data(M, kind, lo, hi)
    m, k = c.size, beq.size
    G = np.vstack([Aub, np.eye(m), -np.eye(m)])
    h = np.concatenate([bub, t_max, -t_min])
    subsets = np.array(list(itertools.combinations(range(G.shape[0]), m - k)), int)
    if subsets.size == 0:
        subsets = subsets.reshape(1, 0)
    Asys = np.concatenate([np.broadcast_to(Aeq, (len(subsets), k, m)), G[subsets]], axis=1)
    bsys = np.concatenate([np.broadcast_to(beq, (len(subsets), k)), h[subsets]], axis=1)
    ok = np.abs(np.linalg.det(Asys)) > 1e-12 * np.prod(np.linalg.norm(Asys, axis=2), axis=1)
    tau = np.linalg.solve(Asys[ok], bsys[ok][..., None])[..., 0]
    scale = 1.0 + np.abs(h).max()
    feasible = np.all(tau @ G.T <= h + feas_tol * scale, axis=1)
    if k:
        feasible &= np.all(np.abs(tau @ Aeq.T - beq) <= feas_tol * scale, axis=1)
    if not feasible.any():
        return False, math.nan
    return True, float((tau[feasible] @ c).max() + c0)


# ---------------------------------------------------------------------------------------------
# exact checks: rational arithmetic on the floating-point data of one LP (frame rows M, query q)


def wrench_scale(W: np.ndarray, q) -> float:
    """The scale of the wrenches at a pose (N, N·m), ``sum_i |s_i| max|tau_i| + |w_e| + |v|``:
    the library's one definition (:func:`cablewec.solvers.engine.wrench_scale`), the scale its
    own tolerances are relative to. A tolerance, not an answer: no solver is called.

    Values are compared to ``max(AGREEMENT_ATOL, AGREEMENT_SCALE_RTOL * scale)`` in absolute
    terms: below that they are at the rounding resolution of the LP's own data.
    """
    return library_wrench_scale(W, q)


def _row_scale(A: np.ndarray, b: np.ndarray, j: int, ts: float) -> float:
    return float(np.max(np.abs(A[j]))) * ts + abs(b[j]) + 1e-300


def violation(M: np.ndarray, q, tau) -> float:
    """Largest relative violation of the query's constraints by the tensions ``tau`` (clipped to
    their bounds), each row relative to its scale (largest |coefficient| x largest tension +
    |external part|); inf without tensions."""
    if tau is None or not np.all(np.isfinite(tau)):
        return float("inf")
    A, b = M[:, :-1], M[:, -1]
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    c = M @ np.append(np.clip(tau, q.t_min, q.t_max), 1.0)
    worst = 0.0
    for j in range(len(q.kind)):
        if q.kind[j] in (Kind.FIXED, Kind.BOUNDED):
            over = max(c[j] - q.hi[j] if np.isfinite(q.hi[j]) else 0.0,
                       q.lo[j] - c[j] if np.isfinite(q.lo[j]) else 0.0, 0.0)
            worst = max(worst, over / _row_scale(A, b, j, ts))
    return worst


def infeasibility(M: np.ndarray, q, *witnesses) -> float:
    """Smallest relative violation of the query's constraints over tensions within bounds (an LP
    with one slack s: ``|row_j(tau) - v_j| <= s * scale_j``, row scales as :func:`violation`),
    or less if one of the ``witnesses`` (tension vectors) does better -- HiGHS's own LP can stop
    short on a knife-edge. 0 if feasible, tiny on a knife-edge."""
    best = min([violation(M, q, w) for w in witnesses] + [float("inf")])
    A, b = M[:, :-1], M[:, -1]
    m = A.shape[1]
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    rows, rhs = [], []
    for j in range(len(q.kind)):
        sc = _row_scale(A, b, j, ts)
        if q.kind[j] in (Kind.FIXED, Kind.BOUNDED):
            if np.isfinite(q.hi[j]):
                rows.append(np.append(A[j] / sc, -1.0))
                rhs.append((q.hi[j] - b[j]) / sc)
            if np.isfinite(q.lo[j]):
                rows.append(np.append(-A[j] / sc, -1.0))
                rhs.append((b[j] - q.lo[j]) / sc)
    if not rows:
        return 0.0
    c = np.zeros(m + 1)
    c[-1] = 1.0
    bounds = [*zip(q.t_min, q.t_max, strict=True), (0, None)]
    res = linprog(c, A_ub=np.array(rows), b_ub=np.array(rhs), bounds=bounds, method="highs",
                  options=dict(tol.HIGHS_OPTIONS))
    if res.status == 0:
        best = min(best, float(res.x[-1]), violation(M, q, res.x[:-1]))
    return best


def exact_vertex_value(M: np.ndarray, q, tau: np.ndarray):
    """The objective at the vertex the tensions ``tau`` sit on, in exact rational arithmetic on
    the floating-point data ``M`` (tensions at a bound within 1e-9 of the tension scale are on
    it; the others solve the active rows exactly), if that vertex meets every constraint exactly;
    None if the vertex cannot be identified (not a vertex) or is not exactly feasible. A value
    returned is therefore a proven lower bound of the true maximum."""
    from fractions import Fraction

    if tau is None or not np.all(np.isfinite(tau)):
        return None
    A, b = M[:, :-1], M[:, -1]
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    at = {}
    for i, t in enumerate(tau):
        if abs(t - q.t_min[i]) <= 1e-9 * ts:
            at[i] = Fraction(float(q.t_min[i]))
        elif abs(t - q.t_max[i]) <= 1e-9 * ts:
            at[i] = Fraction(float(q.t_max[i]))
    free = [i for i in range(len(tau)) if i not in at]
    comps = M @ np.append(tau, 1.0)
    active = []
    for j in range(len(q.kind)):
        sc = float(np.max(np.abs(A[j]))) * ts + abs(b[j])
        if q.kind[j] == Kind.FIXED:
            active.append((j, q.lo[j]))
        elif q.kind[j] == Kind.BOUNDED:
            for v in (q.lo[j], q.hi[j]):
                if np.isfinite(v) and abs(comps[j] - v) <= 1e-9 * sc:
                    active.append((j, v))
                    break
    if len(active) < len(free):
        return None
    k = len(free)
    rows = []
    for j, v in active:
        r = [Fraction(float(A[j, i])) for i in free]
        rhs = Fraction(float(v)) - Fraction(float(b[j])) - sum(
            Fraction(float(A[j, i])) * t for i, t in at.items())
        rows.append(r + [rhs])
    for c in range(k):  # Gaussian elimination, exact; extra rows (a degenerate vertex) left over
        piv = next((r for r in range(c, len(rows)) if rows[r][c] != 0), None)
        if piv is None:
            return None
        rows[c], rows[piv] = rows[piv], rows[c]
        for r in range(len(rows)):
            if r != c and rows[r][c] != 0:
                f = rows[r][c] / rows[c][c]
                rows[r] = [x - f * y for x, y in zip(rows[r], rows[c], strict=True)]
    x = {i: rows[c][k] / rows[c][c] for c, i in enumerate(free)}
    if any(not (Fraction(float(q.t_min[i])) <= x[i] <= Fraction(float(q.t_max[i])))
           for i in free):
        return None
    full = {**at, **x}

    def row(j):
        return Fraction(float(b[j])) + sum(Fraction(float(A[j, i])) * t for i, t in full.items())

    for j in range(len(q.kind)):  # every constraint met exactly, not only the active ones
        if q.kind[j] == Kind.FIXED and row(j) != Fraction(float(q.lo[j])):
            return None
        if q.kind[j] == Kind.BOUNDED:
            v = row(j)
            if (np.isfinite(q.lo[j]) and v < Fraction(float(q.lo[j]))) or (
                    np.isfinite(q.hi[j]) and v > Fraction(float(q.hi[j]))):
                return None
    return float(row(q.objective_index))


def exact_dual_bound(M: np.ndarray, q, tau: np.ndarray):
    """A proven upper bound of the maximum, in exact rational arithmetic on the floating-point
    data ``M``, from multipliers fitted to the vertex the tensions ``tau`` sit on; None without
    tensions or multipliers.

    For multipliers ``y`` of the constrained rows (any sign for a fixed row, ``y >= 0`` paired with
    a bounded row's upper bound, ``y <= 0`` with its lower bound) every feasible tau has
    ``c.tau = y.(A tau) + d.tau <= y.(v - b) + sum_i max(d_i t_min_i, d_i t_max_i)``, where
    ``d = c - A^T y``. ``y`` is the least-squares solution of ``A_F^T y = c_F`` over the tensions
    strictly inside their bounds (floating point, then taken as exact): its rounding only
    loosens the bound. With :func:`exact_vertex_value` (a lower bound) it pins the optimum.
    """
    from fractions import Fraction

    if tau is None or not np.all(np.isfinite(tau)):
        return None
    A, b = M[:, :-1], M[:, -1]
    g = q.objective_index
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    comps = M @ np.append(tau, 1.0)
    rows, side = [], []  # (row, value paired with it, sign allowed: 0 any, +1, -1)
    for j in range(len(q.kind)):
        sc = float(np.max(np.abs(A[j]))) * ts + abs(b[j])
        if q.kind[j] == Kind.FIXED:
            rows.append(j)
            side.append((float(q.lo[j]), 0))
        elif q.kind[j] == Kind.BOUNDED:
            if np.isfinite(q.hi[j]) and abs(comps[j] - q.hi[j]) <= 1e-9 * sc:
                rows.append(j)
                side.append((float(q.hi[j]), 1))
            elif np.isfinite(q.lo[j]) and abs(comps[j] - q.lo[j]) <= 1e-9 * sc:
                rows.append(j)
                side.append((float(q.lo[j]), -1))
    inside = [i for i in range(len(tau)) if q.t_min[i] + 1e-9 * ts < tau[i] < q.t_max[i]
              - 1e-9 * ts]
    if rows and inside:
        y = np.linalg.lstsq(A[np.ix_(rows, inside)].T, A[g, inside], rcond=None)[0]
    else:
        y = np.zeros(len(rows))
    y = [0.0 if (sg > 0 and yj < 0) or (sg < 0 and yj > 0) or not np.isfinite(yj) else float(yj)
         for yj, (_, sg) in zip(y, side, strict=True)]
    bound = Fraction(float(b[g]))
    d = [Fraction(float(A[g, i])) for i in range(len(tau))]
    for yj, j, (v, _) in zip(y, rows, side, strict=True):
        if yj == 0.0:
            continue
        fy = Fraction(yj)
        bound += fy * (Fraction(v) - Fraction(float(b[j])))
        for i in range(len(tau)):
            d[i] -= fy * Fraction(float(A[j, i]))
    for i, di in enumerate(d):
        bound += max(di * Fraction(float(q.t_min[i])), di * Fraction(float(q.t_max[i])))
    return float(bound)


def proven_exact(M: np.ndarray, q, tau, value: float, Wp: np.ndarray) -> bool:
    """Is ``value`` the exact optimum of the LP, within the agreement tolerance? True when the
    vertex ``tau`` sits on is exactly feasible (a lower bound), the multipliers fitted there give
    an upper bound within the tolerance of it, and ``value`` lies within the tolerance too."""
    lower = exact_vertex_value(M, q, tau)
    upper = exact_dual_bound(M, q, tau)
    if lower is None or upper is None or not np.isfinite(value):
        return False
    allowed = max(tol.AGREEMENT_ATOL, tol.AGREEMENT_SCALE_RTOL * wrench_scale(Wp, q),
                  tol.AGREEMENT_RTOL * abs(value))
    return upper - lower <= allowed and abs(value - lower) <= allowed


# ---------------------------------------------------------------------------------------------
# workspaces


def statically_feasible(S, we, t_min, t_max) -> bool:
    """Static feasibility (SFW): t_min <= tau <= t_max with S tau = -we (HiGHS, its default
    tolerances)."""
    res = linprog(np.zeros(S.shape[1]), A_eq=S, b_eq=-we,
                  bounds=np.column_stack([t_min, t_max]), method="highs")
    return res.status == 0


def positive_self_stress(S, margin=1e-7) -> bool:
    """Wrench closure (SEW): a self-stress S tau = 0 with every 0 <= tau <= 1 and its smallest
    tension above ``margin`` (maximise that smallest tension)."""
    n, m = S.shape
    c = np.r_[np.zeros(m), -1.0]
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=np.hstack([S, np.zeros((n, 1))]),
                  b_eq=np.zeros(n), bounds=[(0, 1)] * m + [(None, None)], method="highs")
    return res.status == 0 and -res.fun > margin
