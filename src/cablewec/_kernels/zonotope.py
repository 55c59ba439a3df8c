"""The all-else-fixed WEC (Eq. 4-5) of many poses and directions: the batched drivers.

At a pose the available wrench set ``Z = {w_e + S tau : t_min <= tau <= t_max}`` is a zonotope;
hyperplane shifting gives its facets in closed form (Gouttefarde & Krut, "Characterization of
parallel manipulator available wrench set facets", ARK 2010; Bouchard, Gosselin & Moore, "On the
ability of a cable-driven robot to generate a prescribed set of wrenches", ASME J. Mechanisms
Robotics 2010), and the WEC with every component but the objective fixed is the exit of the
line ``w0 + t e`` from Z (ray shooting). The method is split by concept:

* :mod:`.facets` -- facet normals and support values of Z at a pose; the wrench scale;
* :mod:`.rays` -- ray shooting along one direction, with the borderline hand-overs;
* :mod:`.certificates` -- the tensions of the supporting facet that certify an optimum;
* :mod:`.basis` -- the same facet selection in basis coordinates (n > 3, few directions);
* :mod:`.scratch` -- the named work space of each thread.

Every answer is certified before it is returned; a borderline case (the line touching Z within
the feasibility band, or grazing a facet) is handed back as HANDOFF (for HiGHS), one this path
cannot settle otherwise as RETRY (:mod:`.codes`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from cablewec._kernels import entry
from cablewec._kernels.basis import complements, pose_basis, pose_facets_basis, ray_wec_basis
from cablewec._kernels.certificates import facet_factors
from cablewec._kernels.codes import GENERIC, INVALID_POSE, OPTIMAL
from cablewec._kernels.facets import pose_facets, wrench_scale, zonotope_centre
from cablewec._kernels.rays import ray_wec
from cablewec._kernels.scratch import (
    Facets,
    Factors,
    facets_at,
    factors_at,
    new_elimination,
    new_slabs,
    new_tensions,
    new_zonotope_scratch,
)
from cablewec._kernels.tolerance_vectors import Z_NORMAL

#: Up to this many directions per pose the facets are selected in basis coordinates (cheap per
#: pose); beyond, the generic facet set (cheaper per direction) is built once per pose.
BASIS_MAX_DIRECTIONS = 48
#: From this many directions per pose on (n > 3), each facet's tension system is factored once
#: per pose.
FACTOR_MIN_DIRECTIONS = 8


@njit(cache=True, inline="always")
def pose_invalid(Wp, p, values, codes):
    """Mark pose p invalid (all directions) if its W is not finite; True if so."""
    n = Wp.shape[0]
    m1 = Wp.shape[1]
    for j in range(n):
        for i in range(m1):
            if not math.isfinite(Wp[j, i]):
                for d in range(codes.shape[1]):
                    codes[p, d] = INVALID_POSE
                    values[p, d] = np.nan
                return True
    return False


@njit(cache=True)
def _store(code, val, tau, want, p, d, values, codes, taus):
    codes[p, d] = code
    values[p, d] = val
    if want:
        for i in range(tau.shape[0]):
            taus[p, d, i] = tau[i] if code == OPTIMAL else np.nan


@njit(cache=True)
def _pose_generic(Wp, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, p, values, codes, taus, s):
    """Every direction at one pose from the generic facet set (``s``: the thread's
    :class:`~.scratch.ZonotopeScratch`)."""
    if pose_invalid(Wp, p, values, codes):
        return
    wscale = wrench_scale(Wp, t_lo, t_hi, vnorm)
    pose_facets(Wp, subsets, t_lo, t_hi, tols[Z_NORMAL], s.facets, s.elim, s.z0)
    pre = Wp.shape[0] > 3 and E.shape[0] >= FACTOR_MIN_DIRECTIONS
    if pre:
        facet_factors(Wp, subsets, s.facets, s.factors)
    f, t, sl, fa = s.facets, s.tensions, s.slabs, s.factors
    C, hp, hm, good = f.C, f.hp, f.hm, f.good
    tau, wstar, inJ, M, b, y, perm = t.tau, t.wstar, t.inJ, t.M, t.b, t.y, t.perm
    av, bv = sl.av, sl.bv
    LU, piv, drop, sgn = fa.LU, fa.piv, fa.drop, fa.sgn
    for d in range(E.shape[0]):
        code, val = ray_wec(Wp, subsets, C, hp, hm, good, E[d], W0[d], t_lo, t_hi, wscale, tols,
                            tau, wstar, inJ, M, b, y, perm, av, bv, pre, LU, piv, drop, sgn)
        _store(code, val, tau, want, p, d, values, codes, taus)


@njit(cache=True)
def _pose_basis(Wp, subsets, comps, active, t_lo, t_hi, E, W0, vnorm, tols, want, p, values,
                codes, taus, s):
    """Every direction at one pose, the facets selected in basis coordinates (n > 3, few
    directions); a direction the selection cannot settle falls back to the generic facets."""
    if pose_invalid(Wp, p, values, codes):
        return
    n = Wp.shape[0]
    wscale = wrench_scale(Wp, t_lo, t_hi, vnorm)
    z0 = s.z0
    zonotope_centre(Wp, t_lo, t_hi, z0)
    basis = s.basis
    Yv, Ys, ny, Binv, z0b = basis.Yv, basis.Ys, basis.ny, basis.Binv, basis.z0b
    hpb, hmb, goodb, ep, wp, cc = basis.hp, basis.hm, basis.good, basis.ep, basis.wp, basis.c
    use_basis = pose_basis(Wp, tols[Z_NORMAL], active, basis)
    if use_basis:
        for i in range(n):
            sv = 0.0
            for j in range(n):
                sv += Binv[i, j] * z0[j]
            z0b[i] = sv
        pose_facets_basis(basis, comps, active, t_lo, t_hi, tols[Z_NORMAL], s.elim)
    f, t, sl, fa = s.facets, s.tensions, s.slabs, s.factors
    C, hp, hm, good = f.C, f.hp, f.hm, f.good
    tau, wstar, inJ, M, b, y, perm = t.tau, t.wstar, t.inJ, t.M, t.b, t.y, t.perm
    generic = False
    for d in range(E.shape[0]):
        code = GENERIC
        val = np.nan
        if use_basis:
            code, val = ray_wec_basis(Wp, subsets, Yv, Ys, ny, hpb, hmb, goodb, Binv, z0, E[d],
                                      W0[d], t_lo, t_hi, wscale, tols, tau, wstar, inJ, M, b, y,
                                      perm, ep, wp, cc)
        if code == GENERIC:
            if not generic:
                pose_facets(Wp, subsets, t_lo, t_hi, tols[Z_NORMAL], f, s.elim, z0)
                generic = True
            code, val = ray_wec(Wp, subsets, C, hp, hm, good, E[d], W0[d], t_lo, t_hi, wscale,
                                tols, tau, wstar, inJ, M, b, y, perm, sl.av, sl.bv, False,
                                fa.LU, fa.piv, fa.drop, fa.sgn)
        _store(code, val, tau, want, p, d, values, codes, taus)


@entry(10, 11, 12)
@njit(cache=True, parallel=True)
def all_fixed_from_w(W, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, nchunks, values, codes,
                     taus):
    """All-else-fixed WEC for wrench matrices ``W`` ``(P, n, m+1)`` along directions ``E``
    ``(D, n)`` from points ``W0`` ``(D, n)``: fills ``values``, ``codes`` ``(P, D)`` and (if
    ``want``) ``taus`` ``(P, D, m)``."""
    P = W.shape[0]
    comps = complements(subsets, t_lo, t_hi)
    active = t_hi > t_lo
    for ch in prange(nchunks):
        _chunk(W, subsets, comps, active, t_lo, t_hi, E, W0, vnorm, tols, want,
               (ch * P) // nchunks, ((ch + 1) * P) // nchunks, values, codes, taus)


@njit(cache=True)
def _chunk(W, subsets, comps, active, t_lo, t_hi, E, W0, vnorm, tols, want, start, stop, values,
           codes, taus):
    """Poses ``start:stop`` of :func:`all_fixed_from_w`, in one thread's scratch space."""
    n = W.shape[1]
    s = new_zonotope_scratch(subsets.shape[0], n, W.shape[2] - 1)
    basis = n > 3 and E.shape[0] <= BASIS_MAX_DIRECTIONS
    for p in range(start, stop):
        if basis:
            _pose_basis(W[p], subsets, comps, active, t_lo, t_hi, E, W0, vnorm, tols, want, p,
                        values, codes, taus, s)
        else:
            _pose_generic(W[p], subsets, t_lo, t_hi, E, W0, vnorm, tols, want, p, values, codes,
                          taus, s)


@entry(10, 11, 12)
@njit(cache=True, parallel=True)
def all_fixed_few_poses(W, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, nchunks, values, codes,
                        taus):
    """As :func:`all_fixed_from_w` for few poses and many directions: the facets of each pose
    are computed once, then the (pose, direction) pairs are shared among the threads."""
    P = W.shape[0]
    n = W.shape[1]
    m = W.shape[2] - 1
    K = subsets.shape[0]
    D = E.shape[0]
    pre = n > 3 and D >= FACTOR_MIN_DIRECTIONS
    # the facets (and, if pre, their factors) of every pose: bundles of per-pose arrays
    facet_sets = Facets(np.empty((P, K, n)), np.empty((P, K)), np.empty((P, K)),
                        np.empty((P, K), np.bool_))
    PF = P if pre else 1
    factor_sets = Factors(np.empty((PF, K, n - 1, n - 1)), np.empty((PF, K, n - 1), np.int64),
                          np.empty((PF, K), np.int64), np.empty((PF, K, m)))
    scales = np.empty(P)
    valid = np.empty(P, np.bool_)
    for p in prange(P):
        _pose_facet_set(W, p, subsets, t_lo, t_hi, vnorm, tols, pre, facet_sets, factor_sets,
                        scales, valid)
    total = P * D
    for ch in prange(nchunks):
        _pairs(W, subsets, t_lo, t_hi, E, W0, tols, want, pre, facet_sets, factor_sets, scales,
               valid, (ch * total) // nchunks, ((ch + 1) * total) // nchunks, values, codes, taus)


@njit(cache=True)
def _pose_facet_set(W, p, subsets, t_lo, t_hi, vnorm, tols, pre, facet_sets, factor_sets, scales,
                    valid):
    """Pose p of :func:`all_fixed_few_poses`: its facets (and factors), scale and validity."""
    n = W.shape[1]
    m = W.shape[2] - 1
    ok = True
    for j in range(n):
        for i in range(m + 1):
            if not math.isfinite(W[p, j, i]):
                ok = False
    valid[p] = ok
    if ok:
        facets = facets_at(facet_sets, p)
        pose_facets(W[p], subsets, t_lo, t_hi, tols[Z_NORMAL], facets, new_elimination(n),
                    np.empty(n))
        scales[p] = wrench_scale(W[p], t_lo, t_hi, vnorm)
        if pre:
            facet_factors(W[p], subsets, facets, factors_at(factor_sets, p))


@njit(cache=True)
def _pairs(W, subsets, t_lo, t_hi, E, W0, tols, want, pre, facet_sets, factor_sets, scales, valid,
           start, stop, values, codes, taus):
    """The (pose, direction) pairs ``start:stop`` of :func:`all_fixed_few_poses`."""
    D = E.shape[0]
    t = new_tensions(W.shape[1], W.shape[2] - 1)
    tau, wstar, inJ, M, b, y, perm = t.tau, t.wstar, t.inJ, t.M, t.b, t.y, t.perm
    sl = new_slabs(subsets.shape[0])
    av, bv = sl.av, sl.bv
    Cs, hps, hms, goods = facet_sets.C, facet_sets.hp, facet_sets.hm, facet_sets.good
    LUs, pivs, drops, sgns = factor_sets.LU, factor_sets.piv, factor_sets.drop, factor_sets.sgn
    for q in range(start, stop):
        p = q // D
        d = q - p * D
        if not valid[p]:
            codes[p, d] = INVALID_POSE
            values[p, d] = np.nan
            continue
        pf = p if pre else 0
        code, val = ray_wec(W[p], subsets, Cs[p], hps[p], hms[p], goods[p], E[d], W0[d], t_lo,
                            t_hi, scales[p], tols, tau, wstar, inJ, M, b, y, perm, av, bv, pre,
                            LUs[pf], pivs[pf], drops[pf], sgns[pf])
        _store(code, val, tau, want, p, d, values, codes, taus)
