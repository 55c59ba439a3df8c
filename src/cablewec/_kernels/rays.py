"""Ray shooting: the all-else-fixed WEC (Eq. 4-5) at one pose along one direction.

With every component but the objective fixed, the wrenches allowed by the query form the line
``w(t) = w0 + t e`` (``e = T[:, g]``, ``w0 = T v``, v the fixed values) and the WEC is

    t_max = min over the facets c of the upper end of {t : -h_-(c) <= c.w0 + t c.e <= h_+(c)},

feasible iff the largest lower end does not exceed t_max (facets and support values from
:mod:`.facets`). An optimum is returned only with the certificate of :mod:`.certificates`; an
infeasibility only with a gap between the two bounds wider than the rounding of both. A
borderline case (the line touching Z within the feasibility band, running parallel to a facet
within it, or grazing its supporting facet; Z flat) is HANDOFF, one whose tensions cannot be
recovered RETRY (:mod:`.codes`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cablewec._kernels.certificates import (
    facet_tensions,
    facet_tensions3,
    facet_tensions_factored,
    wrench_residual,
)
from cablewec._kernels.codes import HANDOFF, INFEASIBLE, OPTIMAL, RETRY
from cablewec._kernels.tolerance_vectors import Z_CERT, Z_GRAZING, Z_MARGIN, Z_TENSION


@njit(cache=True, inline="always")
def slab_projections(C, e, w0, K, n, av, bv):
    """``av[k] = c_k . e`` and ``bv[k] = c_k . w0`` for the K facet normals (rows of C),
    accumulated component by component (loops ordered for vectorisation)."""
    for k in range(K):
        av[k] = 0.0
        bv[k] = 0.0
    zero_w0 = True
    for j in range(n):
        if w0[j] != 0.0:
            zero_w0 = False
    for j in range(n):
        ej = e[j]
        for k in range(K):
            av[k] += C[k, j] * ej
    if not zero_w0:
        for j in range(n):
            wj = w0[j]
            for k in range(K):
                bv[k] += C[k, j] * wj


@njit(cache=True, inline="always")
def slab_interval(av, bv, hp, hm, good, K):
    """The interval of t where ``w0 + t e`` lies in every slab ``-h-_k <= c_k . w <= h+_k``:
    ``(upper end, lower end, its facet, its facet, a slab parallel to the line?)``.
    """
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
        up_best, lo_best, ku, kl = tighten(k, a, bv[k], hp[k], hm[k], up_best, lo_best, ku, kl)
    return up_best, lo_best, ku, kl, parallel


@njit(cache=True, inline="always")
def tighten(k, a, bb, hpk, hmk, up_best, lo_best, ku, kl):
    """Slab k, ``-hmk <= bb + t a <= hpk`` (a != 0), against the interval ``[lo_best, up_best]``
    of t bounded so far by the facets ``kl``, ``ku``: the tighter ends and their facets.

    Branch-free: for a > 0 the slab's upper end is (h+ - b)/a, for a < 0 it is (-h- - b)/a, and
    in both cases it is the larger of the two.
    """
    ia = 1.0 / a
    p1 = (hpk - bb) * ia
    p2 = (-hmk - bb) * ia
    up = max(p1, p2)
    lo = min(p1, p2)
    if up < up_best:
        up_best = up
        ku = k
    if lo > lo_best:
        lo_best = lo
        kl = k
    return up_best, lo_best, ku, kl


@njit(cache=True, inline="always")
def parallel_slabs(av, bv, hp, hm, good, K, margin):
    """Slabs parallel to the line: the line must lie inside each. ``(INFEASIBLE or
    OPTIMAL, inside one only within the margin?)``"""
    ambiguous = False
    for k in range(K):
        if not good[k] or av[k] != 0.0:
            continue
        bb = bv[k]
        if bb > hp[k] + margin or bb < -hm[k] - margin:
            return INFEASIBLE, ambiguous
        if bb > hp[k] - margin or bb < -hm[k] + margin:
            ambiguous = True
    return OPTIMAL, ambiguous


@njit(cache=True, inline="always")
def settle(ku, kl, av, hp, hm, up_best, lo_best, margin, ambiguous, grazing):
    """OPTIMAL at the upper end of the interval, or: Z (nearly) flat -- no facet bounds the
    line, or the binding slab has (nearly) zero width: a degenerate pose (rank-deficient
    generators) -- HANDOFF; the interval empty by more than the band -- INFEASIBLE; within
    the band, the line ambiguous in a parallel slab, or a grazing facet -- HANDOFF."""
    if ku < 0 or kl < 0:
        return HANDOFF
    if hp[ku] + hm[ku] <= margin or hp[kl] + hm[kl] <= margin:
        return HANDOFF
    au = abs(av[ku])
    al = abs(av[kl])
    band = margin * (1.0 / au + 1.0 / al)
    gap = lo_best - up_best
    if gap > band:
        return INFEASIBLE
    if gap >= -band or ambiguous or au < grazing:
        return HANDOFF
    return OPTIMAL


@njit(cache=True)
def ray_wec(Wp, subsets, C, hp, hm, good, e, w0, t_lo, t_hi, wscale, tols, tau, wstar,
            inJ, M, b, y, perm, av, bv, pre, LU, piv, drop, sgn):
    """The all-else-fixed WEC along ``e`` from ``w0`` at one pose, certified: the arrays of the
    pose's :class:`~.scratch.Facets` (``C, hp, hm, good``), of a :class:`~.scratch.Tensions`
    bundle (``tau`` ... ``perm``), of a :class:`~.scratch.Slabs` bundle (``av, bv``) and, if
    ``pre``, of the pose's :class:`~.scratch.Factors` (``LU, piv, drop, sgn``).

    Returns ``(code, value)``; on OPTIMAL ``tau`` holds the certified tensions.
    """
    n = Wp.shape[0]
    K = subsets.shape[0]
    margin = tols[Z_MARGIN] * wscale
    slab_projections(C, e, w0, K, n, av, bv)
    up_best, lo_best, ku, kl, parallel = slab_interval(av, bv, hp, hm, good, K)
    ambiguous = False
    if parallel:
        code, ambiguous = parallel_slabs(av, bv, hp, hm, good, K, margin)
        if code == INFEASIBLE:
            return INFEASIBLE, np.nan
    code = settle(ku, kl, av, hp, hm, up_best, lo_best, margin, ambiguous, tols[Z_GRAZING])
    if code != OPTIMAL:
        return code, np.nan
    su = 1.0 if av[ku] > 0.0 else -1.0
    for j in range(n):
        wstar[j] = w0[j] + up_best * e[j]
    ttol = tols[Z_TENSION]
    if n == 3:
        ok = facet_tensions3(Wp, subsets[ku, 0], subsets[ku, 1], C[ku], su, wstar, t_lo, t_hi,
                              ttol, tau)
    elif pre:
        ok = facet_tensions_factored(Wp, subsets[ku], LU[ku], piv[ku], drop[ku], sgn[ku], su,
                                     wstar, t_lo, t_hi, ttol, tau, b, y)
    else:
        ok = facet_tensions(Wp, subsets[ku], C[ku], su, wstar, t_lo, t_hi, ttol, tau, inJ, M, b,
                            y, perm)
    if not ok:
        return RETRY, np.nan
    # certificate: the tensions reproduce w(t_max), within rounding
    if not (wrench_residual(Wp, tau, wstar) <= tols[Z_CERT] * wscale):
        return RETRY, np.nan
    return OPTIMAL, up_best
