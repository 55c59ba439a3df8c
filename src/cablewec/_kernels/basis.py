"""Fast facet selection in basis coordinates (n > 3, few directions per pose).

Gauss-Jordan elimination with complete pivoting picks n columns of S as a basis B and gives
G = B^-1 S, whose basis columns are unit vectors. A subset J then has its normal in these
coordinates, y (c = B^-T y), supported on the s+1 basis rows not in J and orthogonal to the s
non-basis columns of J: a tiny null vector (s = 0, 1, 2 in closed form). The facets found this
way only *select* the supporting facet; its bound is then recomputed from the exact normal in
world coordinates and certified as on the generic path (:mod:`.rays`). The work space is one
:class:`~.scratch.BasisFacets` bundle.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cablewec._kernels.certificates import facet_tensions, wrench_residual
from cablewec._kernels.codes import GENERIC, HANDOFF, INFEASIBLE, OPTIMAL
from cablewec._kernels.facets import null_vector, swap_rows
from cablewec._kernels.rays import tighten
from cablewec._kernels.tolerance_vectors import Z_CERT, Z_GRAZING, Z_MARGIN, Z_TENSION


@njit(cache=True)
def pose_basis(Wp, pivot_tol, active, basis):
    """``basis.G = B^-1 S`` ``(n, m)`` and ``basis.Binv`` ``(n, n)``, the basis among the
    ``active`` columns (those with a tension range); ``basis.bcol[r]`` is the basis column of row
    r, ``basis.brow[i]`` the row of column i (-1 off the basis). False if they are (nearly)
    rank-deficient (a pivot below ``pivot_tol`` times the first)."""
    G, Binv, bcol, brow = basis.G, basis.Binv, basis.bcol, basis.brow
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    for i in range(n):
        for j in range(m):
            G[i, j] = Wp[i, j]
        for j in range(n):
            Binv[i, j] = 1.0 if i == j else 0.0
    for j in range(m):
        brow[j] = -1
    first = 0.0
    for p in range(n):
        best = -1.0
        bi = p
        bj = -1
        for i in range(p, n):
            for j in range(m):
                if brow[j] >= 0 or not active[j]:
                    continue
                v = abs(G[i, j])
                if v > best:
                    best = v
                    bi = i
                    bj = j
        if p == 0:
            first = best
        if bj < 0 or not (best > pivot_tol * first):
            return False
        if bi != p:
            swap_rows(G, p, bi, m)
            swap_rows(Binv, p, bi, n)
        inv = 1.0 / G[p, bj]
        for j in range(m):
            G[p, j] *= inv
        for j in range(n):
            Binv[p, j] *= inv
        G[p, bj] = 1.0
        for i in range(n):
            if i == p:
                continue
            f = G[i, bj]
            if f != 0.0:
                for j in range(m):
                    G[i, j] -= f * G[p, j]
                for j in range(n):
                    Binv[i, j] -= f * Binv[p, j]
                G[i, bj] = 0.0
        bcol[p] = bj
        brow[bj] = p
    return True


@njit(cache=True)
def complements(subsets, t_lo, t_hi):
    """For each (n-1)-subset of the active cables, the other active cables ``(K, m_a - n + 1)``
    (same order as ``subsets``)."""
    m = t_lo.shape[0]
    K = subsets.shape[0]
    na = 0
    for i in range(m):
        if t_hi[i] > t_lo[i]:
            na += 1
    L = na - subsets.shape[1]
    out = np.empty((K, max(L, 0)), np.int64)
    for k in range(K):
        q = 0
        for i in range(m):
            if not (t_hi[i] > t_lo[i]):
                continue
            inside = False
            for r in range(subsets.shape[1]):
                if subsets[k, r] == i:
                    inside = True
            if not inside:
                out[k, q] = i
                q += 1
    return out


@njit(cache=True)
def pose_facets_basis(basis, comps, active, t_lo, t_hi, normal_tol, elim):
    """Facet normals in basis coordinates, sparse: subset k's normal has ``ny[k]`` non-zeros
    ``Yv[k, :ny[k]]`` at rows ``Ys[k, :ny[k]]``; and their support values ``hp``, ``hm`` (all in
    ``basis``, from its ``G``, ``bcol``, ``brow`` and centre ``z0b``).

    Subset k is given by its complement ``comps[k]`` among the active cables: the normal lives
    on the rows of the basis cables in the complement and is orthogonal to the non-basis cables
    outside it (those of the subset)."""
    G, bcol, brow, z0b = basis.G, basis.bcol, basis.brow, basis.z0b
    Yv, Ys, ny, hp, hm, good = basis.Yv, basis.Ys, basis.ny, basis.hp, basis.hm, basis.good
    nbc, coln, NJ, Ms, ys = basis.nbc, basis.coln, basis.NJ, basis.Ms, basis.ys
    perm, xs = elim.perm, elim.x
    n = G.shape[0]
    m = G.shape[1]
    K = comps.shape[0]
    L = comps.shape[1]
    nnb = 0
    for i in range(m):
        if active[i] and brow[i] < 0:
            nbc[nnb] = i
            nnb += 1
            s2 = 0.0
            for r in range(n):
                s2 += G[r, i] * G[r, i]
            coln[i] = math.sqrt(s2)
    for k in range(K):
        Jc = comps[k]
        nr = 0
        for q in range(L):
            r = brow[Jc[q]]
            if r >= 0:
                Ys[k, nr] = r
                nr += 1
        ny[k] = nr
        ns = 0
        for t in range(nnb):
            j = nbc[t]
            inside = False
            for q in range(L):
                if Jc[q] == j:
                    inside = True
            if not inside:
                NJ[ns] = j
                ns += 1
        ok = True
        if ns == 0:
            ys[0] = 1.0
        elif ns == 1:
            j = NJ[0]
            ys[0] = G[Ys[k, 1], j]
            ys[1] = -G[Ys[k, 0], j]
            ok = abs(ys[0]) + abs(ys[1]) > normal_tol * coln[j]
        elif ns == 2:
            j0 = NJ[0]
            j1 = NJ[1]
            r0, r1, r2 = Ys[k, 0], Ys[k, 1], Ys[k, 2]
            u0, u1, u2 = G[r0, j0], G[r1, j0], G[r2, j0]
            v0, v1, v2 = G[r0, j1], G[r1, j1], G[r2, j1]
            ys[0] = u1 * v2 - u2 * v1
            ys[1] = u2 * v0 - u0 * v2
            ys[2] = u0 * v1 - u1 * v0
            ok = abs(ys[0]) + abs(ys[1]) + abs(ys[2]) > normal_tol * coln[j0] * coln[j1]
        else:
            for q in range(ns):
                for t in range(nr):
                    Ms[q, t] = G[Ys[k, t], NJ[q]]
            ok = null_vector(Ms, ns, nr, ys, perm, xs) > normal_tol
        if not ok:
            good[k] = False
            continue
        good[k] = True
        cz = 0.0
        rad = 0.0
        for t in range(nr):
            r = Ys[k, t]
            Yv[k, t] = ys[t]
            cz += ys[t] * z0b[r]
            i = bcol[r]
            rad += abs(ys[t]) * (0.5 * (t_hi[i] - t_lo[i]))
        for q in range(L):
            i = Jc[q]
            if brow[i] >= 0:
                continue
            sv = 0.0
            for t in range(nr):
                sv += ys[t] * G[Ys[k, t], i]
            rad += abs(sv) * (0.5 * (t_hi[i] - t_lo[i]))
        hp[k] = cz + rad
        hm[k] = -cz + rad


@njit(cache=True)
def world_slab(Wp, Yv, Ys, nyk, Binv, z0, e, w0, t_lo, t_hi, c):
    """The normal ``c = B^-T y`` of a basis-coordinate facet in world coordinates (unit) and,
    along the line ``w0 + t e``: ``(c.e, c.w0, h_+(c), h_-(c))`` computed there -- a valid slab
    of Z whatever the rounding of c."""
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    nrm = 0.0
    for j in range(n):
        sv = 0.0
        for t in range(nyk):
            sv += Binv[Ys[t], j] * Yv[t]
        c[j] = sv
        nrm += sv * sv
    nrm = math.sqrt(nrm)
    a = 0.0
    b = 0.0
    cz = 0.0
    for j in range(n):
        c[j] /= nrm
        a += c[j] * e[j]
        b += c[j] * w0[j]
        cz += c[j] * z0[j]
    rad = 0.0
    for i in range(m):
        cs = 0.0
        for j in range(n):
            cs += c[j] * Wp[j, i]
        rad += abs(cs) * (0.5 * (t_hi[i] - t_lo[i]))
    return a, b, cz + rad, -cz + rad


@njit(cache=True)
def ray_wec_basis(Wp, subsets, Yv, Ys, ny, hp, hm, good, Binv, z0, e, w0, t_lo, t_hi, wscale,
                  tols, tau, wstar, inJ, M, b, y, perm, ep, wp, c):
    """As :func:`.rays.ray_wec`, selecting the facets in basis coordinates: the arrays of the
    pose's :class:`~.scratch.BasisFacets` (``Yv`` ... ``Binv``, ``ep, wp, c``), ``z0`` the centre
    of Z, and those of a :class:`~.scratch.Tensions` bundle. Returns GENERIC where the selection
    cannot be trusted (the generic path then answers)."""
    n = Wp.shape[0]
    K = subsets.shape[0]
    zero_w0 = True
    for j in range(n):
        if w0[j] != 0.0:
            zero_w0 = False
    for i in range(n):
        s1 = 0.0
        s2 = 0.0
        for j in range(n):
            s1 += Binv[i, j] * e[j]
            s2 += Binv[i, j] * w0[j]
        ep[i] = s1
        wp[i] = s2
    up_best = np.inf
    lo_best = -np.inf
    ku = -1
    kl = -1
    for k in range(K):
        if not good[k]:
            continue
        a = 0.0
        bb = 0.0
        for t in range(ny[k]):
            a += Yv[k, t] * ep[Ys[k, t]]
        if not zero_w0:
            for t in range(ny[k]):
                bb += Yv[k, t] * wp[Ys[k, t]]
        if a == 0.0:
            return GENERIC, np.nan
        up_best, lo_best, ku, kl = tighten(k, a, bb, hp[k], hm[k], up_best, lo_best, ku, kl)
    if ku < 0 or kl < 0:
        return GENERIC, np.nan
    margin = tols[Z_MARGIN] * wscale
    au, bu, hpu, hmu = world_slab(Wp, Yv[ku], Ys[ku], ny[ku], Binv, z0, e, w0, t_lo, t_hi, c)
    if not (au != 0.0):
        return GENERIC, np.nan
    if au > 0.0:
        U = (hpu - bu) / au
        su = 1.0
    else:
        U = (-hmu - bu) / au
        su = -1.0
    if lo_best > up_best:
        # infeasible candidate: both bounds exactly, with the rounding band
        # (wstar is free until the optimum's point: it takes the second normal)
        al, bl, hpl, hml = world_slab(Wp, Yv[kl], Ys[kl], ny[kl], Binv, z0, e, w0, t_lo, t_hi,
                                      wstar)
        if not (al != 0.0):
            return GENERIC, np.nan
        L = (-hml - bl) / al if al > 0.0 else (hpl - bl) / al
        band = margin * (1.0 / abs(au) + 1.0 / abs(al))
        if L - U > band:
            return INFEASIBLE, np.nan
        return GENERIC, np.nan
    if abs(au) < tols[Z_GRAZING]:
        return HANDOFF, np.nan
    for j in range(n):
        wstar[j] = w0[j] + U * e[j]
    if not facet_tensions(Wp, subsets[ku], c, su, wstar, t_lo, t_hi, tols[Z_TENSION], tau, inJ, M,
                          b, y, perm):
        return GENERIC, np.nan
    if not (wrench_residual(Wp, tau, wstar) <= tols[Z_CERT] * wscale):
        return GENERIC, np.nan
    return OPTIMAL, U
