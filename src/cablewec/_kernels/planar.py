"""The planar all-else-fixed WEC (n = 3) in one compiled loop: the fast path of planar maps.

It computes exactly what :func:`cablewec._kernels.zonotope.all_fixed_from_w` computes for n = 3
-- the same facets (cross products of column pairs), the same ray shooting with the same
feasibility band, grazing and flatness hand-overs, the same tensions (Cramer's rule on the
facet's pair) and the same certificate (the tensions reproduce ``w0 + t e`` within
ENGINE_CERT_RTOL of the wrench scale) -- with the same floating-point operations in the same
order, so its answers are bit for bit those of the generic path (tested).

Why a separate loop: the generic path calls a handful of compiled helpers per pose and per
direction, each taking twenty to thirty work arrays; passing an array costs tens of nanoseconds,
as much as a planar facet. Here every helper's body is written out in one function over scalars
and a few per-thread arrays, which makes planar maps about twice as fast.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import entry
from .zonotope import (
    _CERT,
    _GRAZING,
    _MARGIN,
    _NORMAL,
    _TENSION,
    K_HANDOFF,
    K_INFEASIBLE,
    K_INVALID,
    K_OPTIMAL,
    K_RETRY,
)


@entry(10, 11, 12)
@njit(cache=True, parallel=True)
def all_fixed_planar(W, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, nchunks, values, codes,
                     taus):
    """:func:`cablewec._kernels.zonotope.all_fixed_from_w` for planar robots (n = 3).

    ``W`` ``(P, 3, m+1)``, ``subsets`` ``(K, 2)``, directions ``E`` and points ``W0`` ``(D, 3)``;
    fills ``values``, ``codes`` ``(P, D)`` and (if ``want``) ``taus`` ``(P, D, m)``.
    """
    P = W.shape[0]
    m = W.shape[2] - 1
    K = subsets.shape[0]
    D = E.shape[0]
    normal_tol = tols[_NORMAL]
    ttol = tols[_TENSION]
    for ch in prange(nchunks):
        start = (ch * P) // nchunks
        stop = ((ch + 1) * P) // nchunks
        C = np.empty((K, 3))
        hp = np.empty(K)
        hm = np.empty(K)
        good = np.empty(K, np.bool_)
        av = np.empty(K)
        bv = np.empty(K)
        tau = np.empty(m)
        rad_w = np.empty(m)
        mid = np.empty(m)
        for i in range(m):
            rad_w[i] = 0.5 * (t_hi[i] - t_lo[i])
            mid[i] = 0.5 * (t_lo[i] + t_hi[i])
        for p in range(start, stop):
            # a pose whose W is not finite is invalid (every direction)
            finite = True
            for j in range(3):
                for i in range(m + 1):
                    if not math.isfinite(W[p, j, i]):
                        finite = False
            if not finite:
                for d in range(D):
                    codes[p, d] = K_INVALID
                    values[p, d] = np.nan
                    if want:
                        for i in range(m):
                            taus[p, d, i] = np.nan
                continue
            # wrench scale: sum_i |s_i| max|tau_i| + |w_e| + |v|
            wscale = vnorm
            for i in range(m):
                s2 = 0.0
                for j in range(3):
                    s2 += W[p, j, i] * W[p, j, i]
                wscale += math.sqrt(s2) * max(abs(t_lo[i]), abs(t_hi[i]))
            s2 = 0.0
            for j in range(3):
                s2 += W[p, j, m] * W[p, j, m]
            wscale = wscale + math.sqrt(s2)
            # centre of Z, and the facets: normals of column pairs, support values h+ / h-
            z00 = W[p, 0, m]
            z01 = W[p, 1, m]
            z02 = W[p, 2, m]
            for i in range(m):
                z00 += W[p, 0, i] * mid[i]
                z01 += W[p, 1, i] * mid[i]
                z02 += W[p, 2, i] * mid[i]
            for k in range(K):
                i0 = subsets[k, 0]
                i1 = subsets[k, 1]
                a0, a1, a2 = W[p, 0, i0], W[p, 1, i0], W[p, 2, i0]
                b0, b1, b2 = W[p, 0, i1], W[p, 1, i1], W[p, 2, i1]
                c0 = a1 * b2 - a2 * b1
                c1 = a2 * b0 - a0 * b2
                c2 = a0 * b1 - a1 * b0
                nc2 = c0 * c0 + c1 * c1 + c2 * c2
                na2 = (a0 * a0 + a1 * a1 + a2 * a2) * (b0 * b0 + b1 * b1 + b2 * b2)
                if not (nc2 >= normal_tol * normal_tol * na2) or nc2 == 0.0:
                    good[k] = False
                    continue
                good[k] = True
                inv = 1.0 / math.sqrt(nc2)
                c0 *= inv
                c1 *= inv
                c2 *= inv
                C[k, 0] = c0
                C[k, 1] = c1
                C[k, 2] = c2
                rad = 0.0
                for i in range(m):
                    rad += abs(c0 * W[p, 0, i] + c1 * W[p, 1, i] + c2 * W[p, 2, i]) * rad_w[i]
                cz = c0 * z00 + c1 * z01 + c2 * z02
                hp[k] = cz + rad
                hm[k] = -cz + rad
            margin = tols[_MARGIN] * wscale
            for d in range(D):
                e0, e1, e2 = E[d, 0], E[d, 1], E[d, 2]
                w00, w01, w02 = W0[d, 0], W0[d, 1], W0[d, 2]
                zero_w0 = w00 == 0.0 and w01 == 0.0 and w02 == 0.0
                for k in range(K):
                    av[k] = 0.0
                    bv[k] = 0.0
                # the same accumulation order as the generic path (component by component)
                for k in range(K):
                    av[k] += C[k, 0] * e0
                for k in range(K):
                    av[k] += C[k, 1] * e1
                for k in range(K):
                    av[k] += C[k, 2] * e2
                if not zero_w0:
                    for k in range(K):
                        bv[k] += C[k, 0] * w00
                    for k in range(K):
                        bv[k] += C[k, 1] * w01
                    for k in range(K):
                        bv[k] += C[k, 2] * w02
                up_best = np.inf
                lo_best = -np.inf
                ku = -1
                kl = -1
                parallel = False
                for k in range(K):
                    a = av[k]
                    if a == 0.0:
                        parallel = parallel or good[k]
                        continue
                    if not good[k]:
                        continue
                    ia = 1.0 / a
                    bb = bv[k]
                    p1 = (hp[k] - bb) * ia
                    p2 = (-hm[k] - bb) * ia
                    up = max(p1, p2)
                    lo = min(p1, p2)
                    if up < up_best:
                        up_best = up
                        ku = k
                    if lo > lo_best:
                        lo_best = lo
                        kl = k
                code = K_OPTIMAL
                ambiguous = False
                if parallel:
                    for k in range(K):
                        if not good[k] or av[k] != 0.0:
                            continue
                        bb = bv[k]
                        if bb > hp[k] + margin or bb < -hm[k] - margin:
                            code = K_INFEASIBLE
                            break
                        if bb > hp[k] - margin or bb < -hm[k] + margin:
                            ambiguous = True
                if code == K_OPTIMAL:
                    code = _settle(ku, kl, av, hp, hm, up_best, lo_best, margin, ambiguous,
                                   tols[_GRAZING])
                if code == K_OPTIMAL:
                    su = 1.0 if av[ku] > 0.0 else -1.0
                    ws0 = w00 + up_best * e0
                    ws1 = w01 + up_best * e1
                    ws2 = w02 + up_best * e2
                    code = _tensions(W, p, subsets[ku, 0], subsets[ku, 1], C[ku, 0], C[ku, 1],
                                     C[ku, 2], su, ws0, ws1, ws2, t_lo, t_hi, ttol, tau,
                                     tols[_CERT] * wscale)
                codes[p, d] = code
                values[p, d] = up_best if code == K_OPTIMAL else np.nan
                if want:
                    for i in range(m):
                        taus[p, d, i] = tau[i] if code == K_OPTIMAL else np.nan


@njit(cache=True, inline="always")
def _settle(ku, kl, av, hp, hm, up_best, lo_best, margin, ambiguous, grazing):
    """Z flat, the line outside Z, or a borderline case? (the checks of ``ray_wec``)"""
    if ku < 0 or kl < 0:
        return K_HANDOFF
    if hp[ku] + hm[ku] <= margin or hp[kl] + hm[kl] <= margin:
        return K_HANDOFF
    au = abs(av[ku])
    al = abs(av[kl])
    band = margin * (1.0 / au + 1.0 / al)
    gap = lo_best - up_best
    if gap > band:
        return K_INFEASIBLE
    if gap >= -band or ambiguous or au < grazing:
        return K_HANDOFF
    return K_OPTIMAL


@njit(cache=True, inline="always")
def _tensions(W, p, j0, j1, c0, c1, c2, sigma, ws0, ws1, ws2, t_lo, t_hi, tension_tol, tau,
              cert):
    """The facet's tensions (``_facet_tensions3``) and their certificate (``wrench_residual``):
    K_OPTIMAL, or K_RETRY when they cannot be recovered or do not reproduce ``w*``."""
    m = W.shape[2] - 1
    r0 = W[p, 0, m] - ws0
    r1 = W[p, 1, m] - ws1
    r2 = W[p, 2, m] - ws2
    for i in range(m):
        if i == j0 or i == j1:
            continue
        cs = c0 * W[p, 0, i] + c1 * W[p, 1, i] + c2 * W[p, 2, i]
        t = t_hi[i] if sigma * cs > 0.0 else t_lo[i]
        tau[i] = t
        r0 += W[p, 0, i] * t
        r1 += W[p, 1, i] * t
        r2 += W[p, 2, i] * t
    a0, a1, a2 = abs(c0), abs(c1), abs(c2)
    if a0 >= a1 and a0 >= a2:
        pr, qr = 1, 2
        b0, b1 = -r1, -r2
    elif a1 >= a2:
        pr, qr = 0, 2
        b0, b1 = -r0, -r2
    else:
        pr, qr = 0, 1
        b0, b1 = -r0, -r1
    m00, m01 = W[p, pr, j0], W[p, pr, j1]
    m10, m11 = W[p, qr, j0], W[p, qr, j1]
    det = m00 * m11 - m01 * m10
    if det == 0.0:
        return K_RETRY
    x0 = (b0 * m11 - m01 * b1) / det
    x1 = (m00 * b1 - b0 * m10) / det
    if not (x0 >= t_lo[j0] - tension_tol and x0 <= t_hi[j0] + tension_tol):
        return K_RETRY
    if not (x1 >= t_lo[j1] - tension_tol and x1 <= t_hi[j1] + tension_tol):
        return K_RETRY
    tau[j0] = min(max(x0, t_lo[j0]), t_hi[j0])
    tau[j1] = min(max(x1, t_lo[j1]), t_hi[j1])
    # certificate: |W [tau; 1] - w*| within rounding
    s0 = W[p, 0, m] - ws0
    s1 = W[p, 1, m] - ws1
    s2 = W[p, 2, m] - ws2
    for i in range(m):
        s0 += W[p, 0, i] * tau[i]
    for i in range(m):
        s1 += W[p, 1, i] * tau[i]
    for i in range(m):
        s2 += W[p, 2, i] * tau[i]
    res = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    if not (res <= cert):
        return K_RETRY
    return K_OPTIMAL
