"""Certificates of an all-else-fixed optimum: the tensions of its supporting facet.

At the point ``w* = w0 + t_max e`` where the line leaves Z through the facet of the subset J
(normal ``sigma c``), the tensions outside J sit at the bound the sign of ``sigma c.s_i`` picks
and the subset's own n-1 tensions solve the remaining square system (one row dropped: the one
where c is largest, leaving the best conditioned minor). The optimum is certified when these
tensions meet their bounds (within a tolerance, then clipped) and reproduce ``w*``
(:func:`wrench_residual`, within ENGINE_CERT_RTOL of the wrench scale). The helpers called per
direction take the arrays of a :class:`~.scratch.Tensions` bundle (``tau`` out, ``wstar`` in,
the rest work space) one by one: see :mod:`.scratch`.
"""

from __future__ import annotations

import math

from numba import njit

from cablewec._kernels.facets import swap_rows


@njit(cache=True, inline="always")
def wrench_residual(Wp, tau, wstar):
    """``|W [tau; 1] - w*|`` (2-norm) for ``Wp`` ``(n, m+1)``: do the tensions reproduce ``w*``?"""
    n, m = Wp.shape[0], Wp.shape[1] - 1
    r2 = 0.0
    for j in range(n):
        sv = Wp[j, m] - wstar[j]
        for i in range(m):
            sv += Wp[j, i] * tau[i]
        r2 += sv * sv
    return math.sqrt(r2)


@njit(cache=True)
def facet_tensions(Wp, J, c, sigma, wstar, t_lo, t_hi, tension_tol, tau, inJ, M, b, y, perm):
    """Tensions ``tau`` ``(m,)`` reaching the point ``wstar`` of the facet with normal
    ``sigma * c`` spanned by columns ``J``; False if the square system is singular or the subset's
    tensions leave their bounds by more than ``tension_tol`` (within it they are clipped).
    ``inJ`` ``(m,)``, ``M`` ``(n-1, n-1)``, ``b``, ``y`` ``(n-1,)`` and ``perm`` (int, at least
    n-1) are work arrays."""
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    k = n - 1
    for i in range(m):
        inJ[i] = False
    for r in range(k):
        inJ[J[r]] = True
    for i in range(m):
        if inJ[i]:
            continue
        cs = 0.0
        for j in range(n):
            cs += c[j] * Wp[j, i]
        tau[i] = t_hi[i] if sigma * cs > 0.0 else t_lo[i]
    drop = dropped_row(c, n)
    rr = 0
    for j in range(n):
        if j == drop:
            continue
        s = wstar[j] - Wp[j, m]
        for i in range(m):
            if not inJ[i]:
                s -= Wp[j, i] * tau[i]
        b[rr] = s
        for q in range(k):
            M[rr, q] = Wp[j, J[q]]
        rr += 1
    if not _lu_factor(M, k, perm):
        return False
    _lu_solve(M, perm, b, k, y)
    return subset_tensions(J, y, k, t_lo, t_hi, tension_tol, tau)


@njit(cache=True)
def dropped_row(c, n):
    """The row a facet's square system drops: the first where the normal ``c`` ``(n,)`` is
    largest in magnitude (the remaining minor is the best conditioned)."""
    drop = 0
    big = -1.0
    for j in range(n):
        if abs(c[j]) > big:
            big = abs(c[j])
            drop = j
    return drop


@njit(cache=True, inline="always")
def subset_tensions(J, y, k, t_lo, t_hi, tension_tol, tau):
    """The solution ``y`` of the square system as the tensions of the subset's cables ``J``
    (k of them), clipped to their bounds; False if one leaves them by more than
    ``tension_tol``."""
    for q in range(k):
        i = J[q]
        v = y[q]
        if not (v >= t_lo[i] - tension_tol and v <= t_hi[i] + tension_tol):
            return False
        tau[i] = min(max(v, t_lo[i]), t_hi[i])
    return True


@njit(cache=True, inline="always")
def facet_tensions3(Wp, j0, j1, c, sigma, wstar, t_lo, t_hi, tension_tol, tau):
    """:func:`facet_tensions` for n = 3: the 2 x 2 system by Cramer's rule on the minor whose
    determinant is the largest component of the cross product c."""
    m = Wp.shape[1] - 1
    r0 = Wp[0, m] - wstar[0]
    r1 = Wp[1, m] - wstar[1]
    r2 = Wp[2, m] - wstar[2]
    for i in range(m):
        if i == j0 or i == j1:
            continue
        cs = c[0] * Wp[0, i] + c[1] * Wp[1, i] + c[2] * Wp[2, i]
        t = t_hi[i] if sigma * cs > 0.0 else t_lo[i]
        tau[i] = t
        r0 += Wp[0, i] * t
        r1 += Wp[1, i] * t
        r2 += Wp[2, i] * t
    # solve s_j0 x0 + s_j1 x1 = -r on the two rows other than the largest |c_k|
    a0, a1, a2 = abs(c[0]), abs(c[1]), abs(c[2])
    if a0 >= a1 and a0 >= a2:
        p, q = 1, 2
        b0, b1 = -r1, -r2
    elif a1 >= a2:
        p, q = 0, 2
        b0, b1 = -r0, -r2
    else:
        p, q = 0, 1
        b0, b1 = -r0, -r1
    m00, m01 = Wp[p, j0], Wp[p, j1]
    m10, m11 = Wp[q, j0], Wp[q, j1]
    det = m00 * m11 - m01 * m10
    if det == 0.0:
        return False
    x0 = (b0 * m11 - m01 * b1) / det
    x1 = (m00 * b1 - b0 * m10) / det
    if not (x0 >= t_lo[j0] - tension_tol and x0 <= t_hi[j0] + tension_tol):
        return False
    if not (x1 >= t_lo[j1] - tension_tol and x1 <= t_hi[j1] + tension_tol):
        return False
    tau[j0] = min(max(x0, t_lo[j0]), t_hi[j0])
    tau[j1] = min(max(x1, t_lo[j1]), t_hi[j1])
    return True


@njit(cache=True)
def _lu_factor(M, r, perm):
    """In-place LU with partial pivoting of ``M[:r, :r]`` (``M[perm] = L U``); False if
    singular."""
    for i in range(r):
        perm[i] = i
    for k in range(r):
        p = k
        big = abs(M[k, k])
        for i in range(k + 1, r):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                p = i
        if not (big > 0.0):
            return False
        if p != k:
            swap_rows(M, k, p, r)
            perm[k], perm[p] = perm[p], perm[k]
        for i in range(k + 1, r):
            f = M[i, k] / M[k, k]
            M[i, k] = f
            if f != 0.0:
                for j in range(k + 1, r):
                    M[i, j] -= f * M[k, j]
    return True


@njit(cache=True, inline="always")
def _lu_solve(LU, perm, b, r, y):
    """``y`` ``(r,)`` solving ``M y = b`` from the factors ``M[perm] = L U`` of
    :func:`_lu_factor`: forward, then back substitution."""
    for i in range(r):
        sv = b[perm[i]]
        for j in range(i):
            sv -= LU[i, j] * y[j]
        y[i] = sv
    for i in range(r - 1, -1, -1):
        sv = y[i]
        for j in range(i + 1, r):
            sv -= LU[i, j] * y[j]
        y[i] = sv / LU[i, i]


@njit(cache=True)
def facet_factors(Wp, subsets, facets, factors):
    """The :class:`~.scratch.Factors` of every good facet, for many directions at one pose: the
    dropped row, the LU factors of the remaining square minor of the subset's columns, and the
    signs of ``c.s_i``."""
    C, good = facets.C, facets.good
    LU, piv, drop, sgn = factors.LU, factors.piv, factors.drop, factors.sgn
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    k1 = n - 1
    for k in range(subsets.shape[0]):
        if not good[k]:
            continue
        J = subsets[k]
        dr = dropped_row(C[k], n)
        drop[k] = dr
        rr = 0
        for j in range(n):
            if j == dr:
                continue
            for q in range(k1):
                LU[k, rr, q] = Wp[j, J[q]]
            rr += 1
        if not _lu_factor(LU[k], k1, piv[k]):
            drop[k] = -1
        for i in range(m):
            cs = 0.0
            for j in range(n):
                cs += C[k, j] * Wp[j, i]
            sgn[k, i] = 1.0 if cs > 0.0 else (-1.0 if cs < 0.0 else 0.0)
        for q in range(k1):
            sgn[k, J[q]] = 0.0


@njit(cache=True)
def facet_tensions_factored(Wp, J, LUk, pivk, dr, sgnk, sigma, wstar, t_lo, t_hi, tension_tol,
                            tau, b, y):
    """:func:`facet_tensions` from the factors of :func:`facet_factors`."""
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    k1 = n - 1
    if dr < 0:
        return False
    for i in range(m):
        tau[i] = t_hi[i] if sigma * sgnk[i] > 0.0 else t_lo[i]
    for q in range(k1):
        tau[J[q]] = 0.0
    rr = 0
    for j in range(n):
        if j == dr:
            continue
        sv = wstar[j] - Wp[j, m]
        for i in range(m):
            sv -= Wp[j, i] * tau[i]
        b[rr] = sv
        rr += 1
    _lu_solve(LUk, pivk, b, k1, y)
    return subset_tensions(J, y, k1, t_lo, t_hi, tension_tol, tau)
