"""The planar all-else-fixed WEC (n = 3) in one compiled loop: the fast path of planar maps.

It computes exactly what :func:`cablewec._kernels.zonotope.all_fixed_from_w` computes for n = 3
-- the same facets (cross products of column pairs), the same ray shooting with the same
feasibility band, grazing and flatness hand-overs, the same tensions (Cramer's rule on the
facet's pair) and the same certificate (the tensions reproduce ``w0 + t e`` within
ENGINE_CERT_RTOL of the wrench scale) -- with the same floating-point operations in the same
order, so its answers are bit for bit those of the generic path (tested).

Why a separate loop: the generic path calls a handful of compiled helpers per pose and per
direction, each taking twenty to thirty work arrays; passing an array costs tens of nanoseconds,
as much as a planar facet. Here every step is the generic path's own helper (validity, wrench
scale, centre and facets of Z, slab projections and interval, parallel slabs, the borderline
checks, the facet's tensions and their certificate), inlined into one loop over a few per-thread
arrays; planar maps run several times faster (docs/performance.md).

The loop is the ``prange`` body itself, on plain arrays -- the one exception to the chunk
functions and bundles of :mod:`.scratch`: numba compiles a ``prange`` body with ``noalias`` on
its arrays, which makes this loop faster than the same code in a chunk function
(docs/performance.md), and a ``prange`` body must not read a bundle's fields.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from cablewec._kernels import entry
from cablewec._kernels.certificates import facet_tensions3, wrench_residual
from cablewec._kernels.codes import OPTIMAL, RETRY
from cablewec._kernels.facets import planar_facets, wrench_scale, zonotope_centre
from cablewec._kernels.rays import parallel_slabs, settle, slab_interval, slab_projections
from cablewec._kernels.tolerance_vectors import Z_CERT, Z_GRAZING, Z_MARGIN, Z_NORMAL, Z_TENSION
from cablewec._kernels.zonotope import pose_invalid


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
    normal_tol = tols[Z_NORMAL]
    ttol = tols[Z_TENSION]
    for ch in prange(nchunks):
        start = (ch * P) // nchunks
        stop = ((ch + 1) * P) // nchunks
        # plain arrays, no bundles (see the module docstring)
        C = np.empty((K, 3))
        hp = np.empty(K)
        hm = np.empty(K)
        good = np.empty(K, np.bool_)
        av = np.empty(K)
        bv = np.empty(K)
        tau = np.empty(m)
        wstar = np.empty(3)
        z0 = np.empty(3)
        for p in range(start, stop):
            Wp = W[p]
            if pose_invalid(Wp, p, values, codes):
                continue
            wscale = wrench_scale(Wp, t_lo, t_hi, vnorm)
            zonotope_centre(Wp, t_lo, t_hi, z0)
            planar_facets(Wp, subsets, t_lo, t_hi, normal_tol, C, hp, hm, good, z0)
            margin = tols[Z_MARGIN] * wscale
            for d in range(D):
                slab_projections(C, E[d], W0[d], K, 3, av, bv)
                up_best, lo_best, ku, kl, parallel = slab_interval(av, bv, hp, hm, good, K)
                code = OPTIMAL
                ambiguous = False
                if parallel:
                    code, ambiguous = parallel_slabs(av, bv, hp, hm, good, K, margin)
                if code == OPTIMAL:
                    code = settle(ku, kl, av, hp, hm, up_best, lo_best, margin, ambiguous,
                                  tols[Z_GRAZING])
                if code == OPTIMAL:
                    su = 1.0 if av[ku] > 0.0 else -1.0
                    for j in range(3):
                        wstar[j] = W0[d, j] + up_best * E[d, j]
                    if not facet_tensions3(Wp, subsets[ku, 0], subsets[ku, 1], C[ku], su, wstar,
                                           t_lo, t_hi, ttol, tau):
                        code = RETRY
                    elif not (wrench_residual(Wp, tau, wstar) <= tols[Z_CERT] * wscale):
                        code = RETRY  # certificate: the tensions reproduce w*, within rounding
                codes[p, d] = code
                values[p, d] = up_best if code == OPTIMAL else np.nan
                if want:
                    for i in range(m):
                        taus[p, d, i] = tau[i] if code == OPTIMAL else np.nan
