"""Tests of a box of poses that use derivatives of the frame rows ``A`` (used by
:mod:`cablewec.analyses.certify`; the argument in full is in ``docs/certify.md``).

* :func:`tension_proof` (WEC >= v on the box): tensions ``tau(p) = t(p) + c(p)`` with the affine
  policy ``t(p) = tau_c + K (p - p_c)`` (K from the first-order condition
  ``A_c K_k = -(dA/dp_k) tau_c``, chosen in floating point by :func:`_choose`) and a correction
  ``c(p)``, ``|c_i| <= h_i`` (the margins left by ``t``), with ``A(p) c(p) = r(p) = y - A(p) t(p)``.
  ``r`` is enclosed by the mean value theorem (:func:`affine_enclosures`, second order in the
  box's width); the correction exists if ``r(p)`` lies in the zonotope ``A(p) diag(h) [-1, 1]^m``
  for every pose, shown by the facet test with cancellation of support functions
  (:func:`zonotope_contains`).
* :func:`dual_refutation` (no ``f >= v`` feasible on the box): an affine Farkas certificate
  ``nu(p) = nu_c + N (p - p_c)`` (:func:`dual_enclosures`).

Derivatives (:func:`frame_derivatives`): ``d u_i / d p = -(I - u_i u_i^T) / L_i`` (the cable
vector moves by -dp), the torque rows ``r_i x du_i``; for a turn about a world axis n,
``dr_i = n x r_i``, ``dv_i = -dr_i``, ``du_i = (dv_i - u_i (u_i . dv_i)) / L_i``, torque row
``dr_i x u_i + r_i x du_i``, per degree. Every factor is enclosed over the box.
"""

from __future__ import annotations

import itertools

import numpy as np

from cablewec._base import intervals as iv
from cablewec._base.intervals import Interval
from cablewec.analyses import box_facets
from cablewec.analyses.box_enclosures import BoxRows, cross, row_ranges
from cablewec.analyses.box_facets import facet_normals, facet_subsets, meet, nu_dot
from cablewec.model.features import ALL
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import planar_rows

#: The robot features (:mod:`cablewec.model.features`) whose derivatives :func:`frame_derivatives`
#: writes: all but swivel pulleys (whose cable direction moves with the leaving point; certify
#: then uses its facet tests alone).
SUPPORTED = ALL - {"pulleys"}

#: Largest number of basic sets C(m, n) compared by condition number (more: by tension margins).
MAX_BASES = 64
#: Trial values per held tension (m - n <= 3) when choosing ``tau*_N``.
HELD_TRIALS = 9
#: Zoomed grids after the first (each ZOOM_FACTOR times the last one's window, ZOOM_TRIALS
#: points per held tension) when choosing the centre tensions (:func:`_choose`).
ZOOM_STAGES = 4
ZOOM_TRIALS = 5
ZOOM_FACTOR = 0.35
#: Reweighting passes for the gain K (:func:`_choose`).
LAWSON_PASSES = 4


def _choose(Acm: np.ndarray, dAm: list[np.ndarray], ym: np.ndarray, hw: np.ndarray,
            t_min: np.ndarray, t_max: np.ndarray, basic: np.ndarray, nb: np.ndarray):
    """Centre tensions ``tau_c`` ``(B, m)`` and the gain ``K`` ``(B, m, d)`` of the affine
    tension policy ``tau_c + K (p - p_c)``, chosen in floating point (any choice is valid: the
    proof checks it). Candidates ``tau_c`` on the affine set ``A_c tau = y_c``: the held
    tensions ``tau_N`` on a grid of their bounds, ``tau_B`` solved. For each, ``K`` is the
    weighted least-norm solution of the first-order condition ``A_c K_k = -(dA/dp_k) tau_c``
    (weights the squared margins, so a cable near a bound moves little); the candidate with the
    largest least ``margin_i - sum_k |K_ik| hw_k`` (relative to the tension range) wins."""
    B, n, m = Acm.shape
    rows_i = np.arange(B)[:, None]
    k = m - n
    rng = np.maximum(t_max - t_min, 1e-300)
    Ab = np.nan_to_num(Acm[rows_i, :, basic].transpose(0, 2, 1))  # (B, n, n)
    An = np.nan_to_num(Acm[rows_i, :, nb].transpose(0, 2, 1))  # (B, n, k)
    with np.errstate(invalid="ignore", divide="ignore"):
        Rm = np.linalg.pinv(Ab)
    base = np.einsum("bij,bj->bi", Rm, np.nan_to_num(ym))
    Gm = Rm @ An  # (B, n, k)
    Acz = np.nan_to_num(Acm)
    dAz = [np.nan_to_num(d) for d in dAm]

    def evaluate(cand):  # (B, K, k) held tensions -> tau, K, score, margins, weights, J
        tb = base[:, None, :] - cand @ Gm.transpose(0, 2, 1)  # (B, K, n)
        tau = np.empty((B, cand.shape[1], m))
        tau[rows_i, :, basic] = tb.transpose(0, 2, 1)
        tau[rows_i, :, nb] = cand.transpose(0, 2, 1)
        marg = np.minimum(tau - t_min, t_max - tau)  # (B, K, m)
        Wt = np.maximum(marg, 1e-6 * rng) ** 2
        Aw = Acz[:, None] * Wt[:, :, None, :]  # A W  (B, K, n, m)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            AWA = Aw @ Acz.transpose(0, 2, 1)[:, None]  # (B, K, n, n)
            J = np.stack([tau @ d.transpose(0, 2, 1) for d in dAz], -1)  # (B, K, n, d)
            try:
                z = np.linalg.solve(AWA, -J)  # (B, K, n, d)
            except np.linalg.LinAlgError:
                z = np.einsum("bkij,bkjd->bkid", np.linalg.pinv(AWA), -J)
            K = Aw.transpose(0, 1, 3, 2) @ z  # (B, K, m, d)
            var = (np.abs(K) @ hw[:, None, :, None])[..., 0]
            score = ((marg - var) / rng).min(axis=2)
        return tau, K, np.where(np.isfinite(score), score, -np.inf), marg, Wt, J

    sel = np.arange(B)
    if k == 0:
        tau, K, score, marg, Wt, J = evaluate(np.zeros((B, 1, 0)))
        best = np.zeros(B, np.int64)
        tau, K, score, marg, W, J = (x[sel, best] for x in (tau, K, score, marg, Wt, J))
    else:
        kk = min(k, 3)
        lo_n, hi_n = t_min[nb], t_max[nb]  # (B, k)
        centre_n = 0.5 * (lo_n + hi_n)
        half = 0.5 * (hi_n - lo_n)
        score = np.full(B, -np.inf)
        tau = np.zeros((B, m))
        K = np.zeros((B, m, len(dAm)))
        marg = W = J = None
        # a grid over the held tensions' bounds, then grids zoomed around the best so far
        for stage in range(ZOOM_STAGES + 1):
            npts = (HELD_TRIALS if k <= 2 else 5) if stage == 0 else ZOOM_TRIALS
            t = np.linspace(-1.0, 1.0, npts)
            grid = np.stack(np.meshgrid(*[t] * kk, indexing="ij"), -1).reshape(-1, kk)
            if k > 3:  # the others held at the middle of the window
                grid = np.concatenate([grid, np.zeros((grid.shape[0], k - 3))], 1)
            cand = np.clip(centre_n[:, None, :] + grid[None] * half[:, None, :],
                           lo_n[:, None, :], hi_n[:, None, :])  # (B, K, k)
            tau_s, K_s, sc, marg_s, Wt_s, J_s = evaluate(cand)
            best = np.argmax(sc, axis=1)
            better = sc[sel, best] > score
            if marg is None:
                marg, W, J = marg_s[sel, best], Wt_s[sel, best], J_s[sel, best]
            upd = better[:, None]
            tau = np.where(upd, tau_s[sel, best], tau)
            K = np.where(upd[..., None], np.nan_to_num(K_s[sel, best]), K)
            marg = np.where(upd, marg_s[sel, best], marg)
            W = np.where(upd, Wt_s[sel, best], W)
            J = np.where(upd[..., None], J_s[sel, best], J)
            score = np.where(better, sc[sel, best], score)
            centre_n = np.where(upd, cand[sel, best], centre_n)
            half = half * ZOOM_FACTOR
    # reweighting (Lawson-like, toward the least largest var_i / margin_i): cables whose
    # variation uses much of their margin get a smaller weight; kept where it helps
    for _ in range(LAWSON_PASSES):
        var = np.einsum("bmd,bd->bm", np.abs(K), hw)
        ratio = var / np.maximum(marg, 1e-6 * rng)
        W = W / np.maximum(ratio, 1e-3)
        W = W / np.maximum(W.max(axis=1, keepdims=True), 1e-300)
        Aw = Acz * W[:, None, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            try:
                z = np.linalg.solve(np.einsum("bnm,bjm->bnj", Aw, Acz), -J)
            except np.linalg.LinAlgError:
                break
            K2 = np.nan_to_num(np.einsum("bnm,bnd->bmd", Aw, z))
            s2 = ((marg - np.einsum("bmd,bd->bm", np.abs(K2), hw)) / rng).min(axis=1)
        better = s2 > score
        K = np.where(better[:, None, None], K2, K)
        score = np.where(better, s2, score)
    return tau, K, score


def tension_proof(robot: Robot, frame: np.ndarray, rows: BoxRows, centre: BoxRows,
                  y: Interval, delta: Interval, pos_axes: list[int], t_min: np.ndarray,
                  t_max: np.ndarray, mid: np.ndarray, rot_axis: int | None = None,
                  dAs: list[Interval] | None = None) -> np.ndarray:
    """Boxes ``(B,)`` proven by the tension test for the targets ``y`` ``(B, n)`` (enclosing
    ``f e + w~ - b`` over each box).

    The tensions ``tau(p) = t(p) + c(p)``: the affine policy ``t(p) = tau_c + K delta``
    (``delta = p - p_c``; :func:`_choose`) and a correction ``|c_i| <= h_i`` (``h`` the margins
    ``t`` leaves within the bounds, rounded down) with ``A(p) c = r(p) = y - A(p) t(p)``, so
    ``A(p) tau(p) = y``. ``r`` is enclosed by :func:`affine_enclosures`; the correction exists
    at every pose if ``r(p)`` lies in ``A(p) diag(h) [-1, 1]^m`` (:func:`zonotope_contains`).
    Boxes whose floating-point estimate of the least margin is not positive are not tested.

    Parameters
    ----------
    rows, centre : BoxRows
        Enclosures over the boxes and at their centres.
    delta : Interval, shape (B, len(pos_axes) [+ 1])
        ``p - p_c`` over the box, on the world position axes ``pos_axes``; with ``rot_axis``,
        a last column: the angle's ``theta - theta_c`` in degrees.
    mid : ndarray
        Unused (kept for the signature).
    rot_axis : int, optional
        A world axis n about which the box also turns (the planar angle, or a spatial ``rz``
        with ``rx``, ``ry`` fixed: ``dQ/dtheta = [n]x Q``); see :func:`frame_derivatives`.
    """
    A, Ac = rows.A, centre.A
    B, n, m = A.shape
    Acm = Ac.mid()
    ym = y.mid()
    # the basic set: the n columns of the best-conditioned A_B (every choice when few)
    choices = np.array(list(itertools.combinations(range(m), n)))
    if choices.shape[0] <= MAX_BASES:
        with np.errstate(invalid="ignore", divide="ignore"):
            cond = np.linalg.cond(np.nan_to_num(Acm[:, :, choices].transpose(0, 2, 1, 3)))
        best = np.argmin(np.where(np.isfinite(cond), cond, np.inf), axis=1)
        basic = choices[best]
        nb = np.array([[i for i in range(m) if i not in set(row)] for row in basic],
                      dtype=np.int64).reshape(B, m - n)
    else:
        with np.errstate(invalid="ignore"):
            pinv = np.linalg.pinv(np.nan_to_num(Acm))
        tau0 = mid[None] + np.einsum("bij,bj->bi", pinv, ym - Acm @ mid)
        margin = np.minimum(tau0 - t_min, t_max - tau0) / np.maximum(t_max - t_min, 1e-300)
        order = np.argsort(margin, axis=1)
        nb = order[:, : m - n]
        basic = np.sort(order[:, m - n:], axis=1)
    if dAs is None:
        dAs = frame_derivatives(robot, frame, rows, pos_axes, rot_axis)
    hw = delta.mag()
    tau_c, K, score = _choose(Acm, [d.mid() for d in dAs], ym, hw, t_min, t_max, basic, nb)
    out = np.zeros(B, bool)
    idx = np.flatnonzero(score > 0)  # the others would fail (an estimate: it only saves time)
    _last.clear()
    if idx.size == 0:
        return out
    sub = BoxRows(**{k: getattr(rows, k)[idx] for k in ("A", "b", "length", "v", "r", "u")})
    A, Ac, y, delta = sub.A, Ac[idx], y[idx], delta[idx]
    dAs = [dA[idx] for dA in dAs]
    tau_c, K = tau_c[idx], K[idx]
    Tenc, r = affine_enclosures(A, Ac, dAs, y, delta, tau_c, K)
    # the correction c, |c| <= h: r(p) in A(p) diag(h) [-1, 1]^m (the zonotope test)
    h = np.minimum(iv.down(t_max - Tenc.hi), iv.down(Tenc.lo - t_min))  # (B, m)
    good = np.all(h > 0, axis=1) & np.all(np.isfinite(h), axis=1)
    h = np.where(good[:, None], h, 0.0)
    ok = good & zonotope_contains(robot, frame, sub, h, r)
    acc = Interval(Tenc.lo - h, Tenc.hi + h)
    out[idx] = ok
    _last.update(idx=idx, acc=acc, tau_c=tau_c, K=K, h=h, r=r, T=Tenc)  # diagnostics
    return out


#: Facet normals per box tried by :func:`dual_refutation` (the best by the centre's estimate).
REFUTE_NORMALS = 2


def dual_refutation(A: Interval, Ac: Interval, dAs: list[Interval], y: Interval,
                    delta: Interval, nu: np.ndarray, subsets: np.ndarray, obj: int,
                    t_min: np.ndarray, t_max: np.ndarray) -> np.ndarray:
    """Boxes ``(B,)`` where no tensions within bounds produce ``f e + y0`` for any ``f >= v``
    at any pose (``y`` ``(B, n)`` encloses ``v e + y0``, constant over each box): an affine
    Farkas certificate ``nu(p) = nu_c + N (p - p_c)``, the dual of the tension policy.

    For a vector ``nu`` with ``nu_obj >= 0``: if ``f >= v`` were feasible at p with tensions
    tau, ``nu . y <= nu . (f e + y0) = nu . A(p) tau <= sum_i max(R_i t_min,i, R_i t_max,i)``,
    ``R_i = nu . A_i(p)``. So the box is refuted if ``g(p) = nu(p) . y - sum_i max(...) > 0``
    everywhere. ``nu_c`` is a facet normal ``nu_J`` of the middle's zonotope (``(B, J, n)``,
    made ``nu_obj >= 0``; ``N`` keeps ``nu_obj`` fixed). For the cables i of J, ``R_i`` is near
    0 at the centre; N solves ``N_k . A_i = -nu_c . dA_i/dp_k`` for them (floating point, any
    N is valid), so their ``R_i(p)`` are of second order, enclosed by the mean value theorem
    (``R_i(p_c) + sum_k (N_k . A_i + nu . dA_i/dp_k) delta_k``) and bounded by the four
    products with the bounds. The other cables take the vertex ``tau*_i`` (``t_max`` where the
    centre's ``R_i >= 0``, else ``t_min``): ``max(R_i t_min, R_i t_max) <= R_i tau*_i +
    (t_max,i - t_min,i) max(0, -+R_i)`` (0 where the enclosure of ``R_i`` has the vertex's
    sign), and ``nu(p) . (y - A(p) tau*)`` (tau* 0 on J) is enclosed by the mean value theorem
    as one expression."""
    B, J, n = nu.shape
    nu = np.where(nu[..., obj:obj + 1] < 0, -nu, nu)
    nu = nu / np.maximum(np.abs(nu).max(axis=-1, keepdims=True), 1e-300)
    Acm = np.nan_to_num(Ac.mid())
    ym = np.nan_to_num(y.mid())
    Rc = np.einsum("bjn,bnm->bjm", nu, Acm)
    with np.errstate(invalid="ignore"):
        est = np.einsum("bjn,bn->bj", nu, ym) - np.maximum(Rc * t_min, Rc * t_max).sum(-1)
    pick = np.argsort(-np.where(np.isfinite(est), est, -np.inf), axis=1)[:, :REFUTE_NORMALS]
    out = np.zeros(B, bool)
    bi = np.arange(B)[:, None]
    others = [j for j in range(n) if j != obj]
    d = len(dAs)
    dAm = [np.nan_to_num(x.mid()) for x in dAs]
    rng = Interval(t_max) - Interval(t_min)
    for c in range(pick.shape[1]):
        jj = pick[:, c]
        nc = nu[np.arange(B), jj]  # (B, n) point
        S = subsets[jj]  # (B, n - 1) the cables of J
        onJ = np.zeros((B, A.shape[-1]), bool)
        onJ[bi, S] = True
        # N_k (B, n) with N_k,obj = 0 and N_k . A_c,i = -nc . dA_k,i for i in J
        Msys = Acm[bi, :, S][:, :, others]  # (B, n - 1, n - 1): rows i in J, columns others
        N = np.zeros((B, n, d))
        for k in range(d):
            rhs = -np.einsum("bn,bnm->bm", nc, dAm[k])[bi, S]  # (B, n - 1)
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                try:
                    sol = np.linalg.solve(Msys, rhs[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    sol = np.einsum("bij,bj->bi", np.linalg.pinv(Msys), rhs)
            N[:, others, k] = np.nan_to_num(sol)
        Rcen = np.einsum("bn,bnm->bm", nc, Acm)
        top = Rcen >= 0
        tstar = np.where(onJ, 0.0, np.where(top, t_max, t_min))  # (B, m)
        R, psi = dual_enclosures(A, Ac, dAs, y, delta, nc, N, tstar)
        four = np.maximum(np.maximum(R.lo * t_min, R.lo * t_max),
                          np.maximum(R.hi * t_min, R.hi * t_max))
        onj = Interval(iv.up(four) + 1e-300)  # >= max(R_i t_min, R_i t_max), i in J
        wrong = Interval(np.where(top, np.maximum(-R.lo, 0.0), np.maximum(R.hi, 0.0))) * rng
        extra = Interval(np.where(onJ, onj.hi, wrong.hi)).sum(-1)
        with np.errstate(invalid="ignore"):
            out |= (psi.lo - iv.up(extra.hi)) > 0
    return out


def dual_enclosures(A: Interval, Ac: Interval, dAs: list[Interval], y: Interval,
                    delta: Interval, nc: np.ndarray, N: np.ndarray, tstar: np.ndarray
                    ) -> tuple[Interval, Interval]:
    """Enclosures over B boxes of ``R_i(p) = nu(p) . A_i(p)`` ``(B, m)`` and of
    ``psi(p) = nu(p) . (y - A(p) tau*)`` ``(B,)`` for ``nu(p) = nc + N delta`` (points ``nc``
    ``(B, n)``, ``N`` ``(B, n, d)``, ``tau*`` ``(B, m)``; ``y`` constant over each box), by the
    mean value theorem with derivatives ``N_k . A_i + nu . dA_i/dp_k`` and
    ``N_k . (y - A tau*) - nu . (dA/dp_k) tau*`` enclosed over the box."""
    d = len(dAs)
    nuI = Interval(nc)
    for k in range(d):
        nuI = nuI + Interval(N[:, :, k]) * iv.expand(delta[:, k], (slice(None), None))
    nue = iv.expand(nuI, (slice(None), slice(None), None))  # (B, n, 1)
    R = (Interval(nc)[:, :, None] * Ac).sum(-2)  # (B, m) at the centre
    for k in range(d):
        gk = (Interval(N[:, :, k])[:, :, None] * A).sum(-2) + (nue * dAs[k]).sum(-2)
        R = R + gk * iv.expand(delta[:, k], (slice(None), None))
    ts = Interval(tstar)[:, None, :]
    psi = (Interval(nc) * (y - (Ac * ts).sum(-1))).sum(-1)  # (B,)
    for k in range(d):
        gk = ((Interval(N[:, :, k]) * (y - (A * ts).sum(-1))).sum(-1)
              - (nuI * (dAs[k] * ts).sum(-1)).sum(-1))
        psi = psi + gk * delta[:, k]
    return R, psi


def affine_enclosures(A: Interval, Ac: Interval, dAs: list[Interval], y: Interval,
                      delta: Interval, tau_c: np.ndarray, K: np.ndarray
                      ) -> tuple[Interval, Interval]:
    """Enclosures over B boxes of the affine tensions ``t(p) = tau_c + K delta`` ``(B, m)`` and
    of the residual ``r(p) = y - A(p) t(p)`` ``(B, n)``, for any point ``tau_c`` ``(B, m)`` and
    ``K`` ``(B, m, d)``: ``A(p) t(p) = phi(p)`` lies in ``phi(p_c) + sum_k [d phi / d p_k]
    delta_k`` (mean value theorem per component, p_c in the box), ``d phi / d p_k =
    (dA/dp_k) t + A K_k`` enclosed over the box (``A``, ``dAs`` over the box, ``Ac`` at p_c)."""
    d = len(dAs)
    Tenc = Interval(tau_c)
    for a in range(d):
        Tenc = Tenc + Interval(K[..., a]) * iv.expand(delta[:, a], (slice(None), None))
    phi = (Ac * Interval(tau_c)[:, None, :]).sum(-1)  # (B, n)
    Te = iv.expand(Tenc, (slice(None), None, slice(None)))
    for a, dA in enumerate(dAs):
        grad = (dA * Te).sum(-1) + (A * Interval(K[:, None, :, a])).sum(-1)  # (B, n)
        phi = phi + grad * iv.expand(delta[:, a], (slice(None), None))
    return Tenc, y - phi


def zonotope_contains(robot: Robot, frame: np.ndarray, rows: BoxRows, h: np.ndarray,
                      r: Interval) -> np.ndarray:
    """Boxes ``(B,)`` where ``r(p)`` lies in ``A(p) diag(h) [-1, 1]^m`` at every pose p of the
    box, for every ``r(p)`` in the enclosure ``r`` ``(B, n)`` and half widths ``h >= 0``
    ``(B, m)`` (exact doubles): the facet test of :func:`cablewec.analyses.certify.box_verdicts`
    (point matrix ``G_c = mid(A diag(h))``, its facet normals, cancellation of support
    functions) with the target ``r`` in place of ``d_f``."""
    B, n, m = rows.A.shape
    H = Interval(h)[:, None, :]
    Gc = (rows.A * Interval(h)[:, None, :]).mid()
    nu = facet_normals(Gc, facet_subsets(m, n))  # (B, J, n)
    R = meet(row_ranges(robot, frame, rows, nu), nu_dot(nu, rows.A))  # (B, J, m)
    Ec = nu_dot(nu, Interval(Gc))
    hc = Ec.abs().sum(-1)
    pert = Interval((R * H - Ec).mag()).sum(-1).hi
    nd = (nu * iv.expand(r, (slice(None), None))).sum(-1)
    slack = Interval(hc.lo) - Interval(pert) - Interval(nd.mag())
    planted = box_facets.PLANTED_ERROR * hc.lo  # 0: the test hook of tests/test_certify.py
    return np.all(slack.lo + planted >= 0, axis=1) & np.any(hc.lo > 0, axis=1)


#: The last call's enclosures (tension_proof's diagnostics, for tests and benchmarks).
_last: dict = {}


def frame_derivatives(robot: Robot, frame: np.ndarray, rows: BoxRows, pos_axes: list[int],
                      rot_axis: int | None = None) -> list[Interval]:
    """Enclosures over the boxes of ``dA / dp_k`` (world position axes ``pos_axes``, per m) and,
    with ``rot_axis``, of ``dA / dtheta`` (per degree), each ``(B, n, m)`` (see
    :func:`tension_proof`)."""
    u, L = rows.u, rows.length
    T = np.asarray(frame, float)
    dAs = []
    for k in pos_axes:
        # d u_i / d p_k = -(e_k - u_i u_i,k) / L_i
        ek = np.zeros(3)
        ek[k] = 1.0
        du = -((Interval(ek) - u * iv.expand(u[..., k], (..., None))) /
               iv.expand(L, (..., None)))  # (B, m, 3)
        dt = cross(rows.r, du)
        S6 = iv.stack([du[..., j] for j in range(3)] + [dt[..., j] for j in range(3)], -2)
        S = S6[:, planar_rows(robot), :] if robot.planar else S6
        dAs.append(iv.point_matmul(T.T, S))  # (B, n, m)
    if rot_axis is not None:
        nvec = np.zeros((1, 1, 3))
        nvec[..., rot_axis] = 1.0
        dr = cross(Interval(np.broadcast_to(nvec, rows.r.shape)), rows.r)
        dv = -dr
        udv = iv.expand((u * dv).sum(-1), (..., None))
        du = (dv - u * udv) / iv.expand(L, (..., None))
        dt = cross(dr, u) + cross(rows.r, du)
        S6 = iv.stack([du[..., j] for j in range(3)] + [dt[..., j] for j in range(3)], -2)
        S = S6[:, planar_rows(robot), :] if robot.planar else S6
        dAs.append(iv.point_matmul(T.T, S) * iv.radians(Interval(1.0)))  # per degree
    return dAs
