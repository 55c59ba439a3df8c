"""The available wrench set as a zonotope, and the all-else-fixed WEC as ray shooting.

At a pose the cables can produce the wrenches ``Z = {w_e + S tau : t_min <= tau <= t_max}``, a
zonotope with centre ``z0 = w_e + S tau_mid`` and generators ``s_i r_i`` (``r_i`` the half range
of cable i). Hyperplane shifting gives its facets in closed form: every (n-1)-subset J of columns
of S spans (when of rank n-1) a hyperplane with unit normal c (their generalised cross product),
and ``Z`` lies in the slab ``-h_-(c) <= c.w <= h_+(c)`` with the support values

    h_+(c) =  c.z0 + sum_i |c.s_i| r_i,        h_-(c) = -c.z0 + sum_i |c.s_i| r_i.

These inequalities hold for *any* vector c (they are the support function of Z), so a rounded
normal still gives a valid bound; the facets of a full-dimensional Z are exactly these planes.

With every component but the objective fixed (Eq. 4-5), the wrenches allowed by the query form the
line ``w(t) = w0 + t e`` (``e = T[:, g]``, ``w0 = T v``, v the fixed values) and the WEC is

    t_max = min over c of the upper end of {t : -h_-(c) <= c.w0 + t c.e <= h_+(c)},

feasible iff the largest lower end does not exceed t_max. Every answer is certified before it is
returned: an optimum by the tensions of its supporting facet (``tau_i`` at the bound the sign of
``c.s_i`` picks outside J, the subset's own tensions from the remaining square system), which must
meet their bounds and reproduce ``w(t_max)``; an infeasibility by a gap between the two bounds
wider than the rounding of both. A borderline case (the line touching Z within the feasibility
band, or grazing a facet) is handed back as HANDOFF (for HiGHS); one this path cannot settle
otherwise as RETRY.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import entry

#: Kernel outcome codes (mapped to :mod:`cablewec.result` codes by the caller).
K_OPTIMAL, K_INFEASIBLE, K_INVALID, K_HANDOFF = 0, 1, 2, 3
#: Not answerable here, but not borderline either (a facet whose tensions cannot be recovered,
#: e.g. more than n-1 generators in its plane): another exact path may try before HiGHS.
#: K_HANDOFF, by contrast, marks a borderline or degenerate case (the line touching Z, grazing
#: a facet, Z flat): HiGHS decides.
K_RETRY = 4
#: Internal: the basis-coordinate selection defers to the generic facet path.
K_GENERIC = 5
#: Up to this many directions per pose the facets are selected in basis coordinates (cheap per
#: pose); beyond, the generic facet set (cheaper per direction) is built once per pose.
BASIS_MAX_DIRECTIONS = 48
#: From this many directions per pose on (n > 3), each facet's tension system is factored once
#: per pose.
FACTOR_MIN_DIRECTIONS = 8

# indices in the tolerance vector handed to the compiled code
_NORMAL, _CERT, _MARGIN, _GRAZING, _TENSION = range(5)


def tolerance_vector(t_scale: float) -> np.ndarray:
    """The tolerances of :mod:`cablewec.tolerances` the kernels use, as a float64 vector
    (the tension tolerance made absolute with the tension scale ``t_scale``, max t_max)."""
    from .. import tolerances as tol

    return np.array([tol.ENGINE_NORMAL_RTOL, tol.ENGINE_CERT_RTOL, tol.ENGINE_MARGIN_RTOL,
                     tol.ENGINE_GRAZING_COS, tol.ENGINE_TENSION_RTOL * max(t_scale, 1e-300)])


# ---------------------------------------------------------------------------------------------
# facets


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
def subset_normal(Wp, J, c, A, perm, x):
    """Unit normal ``c`` ``(n,)`` to the columns ``J`` (n-1 of them) of ``Wp``'s S part.

    Returns a quality in [0, 1]: the sine of the angle between the two columns (n = 3), or the
    ratio of the last to the first pivot of Gaussian elimination with complete pivoting (n > 3);
    0 when the columns are (numerically) dependent. ``A`` ``(n-1, n)``, ``perm``, ``x`` ``(n,)``
    are work arrays.
    """
    n = Wp.shape[0]
    k = n - 1
    if n == 3:
        a0, a1, a2 = Wp[0, J[0]], Wp[1, J[0]], Wp[2, J[0]]
        b0, b1, b2 = Wp[0, J[1]], Wp[1, J[1]], Wp[2, J[1]]
        c0 = a1 * b2 - a2 * b1
        c1 = a2 * b0 - a0 * b2
        c2 = a0 * b1 - a1 * b0
        nc = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        na = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        nb = math.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
        if not (nc > 0.0):
            c[0] = 0.0
            c[1] = 0.0
            c[2] = 0.0
            return 0.0
        c[0] = c0 / nc
        c[1] = c1 / nc
        c[2] = c2 / nc
        return nc / (na * nb)
    for r in range(k):
        for j in range(n):
            A[r, j] = Wp[j, J[r]]
    return null_vector(A, k, n, c, perm, x)


@njit(cache=True)
def null_vector(A, k, n, c, perm, x):
    """Unit null vector ``c`` ``(n,)`` of the ``k x n`` matrix ``A[:k, :n]`` (k = n - 1, A is
    destroyed) by Gaussian elimination with complete pivoting; returns the ratio of the last to
    the first pivot (0 if rank-deficient)."""
    for j in range(n):
        perm[j] = j
    first = 0.0
    for p in range(k):
        best = -1.0
        bi = p
        bj = p
        for i in range(p, k):
            for j in range(p, n):
                v = abs(A[i, j])
                if v > best:
                    best = v
                    bi = i
                    bj = j
        if p == 0:
            first = best
        if not (best > 0.0):
            for j in range(n):
                c[j] = 0.0
            return 0.0
        if bi != p:
            for j in range(n):
                t = A[p, j]
                A[p, j] = A[bi, j]
                A[bi, j] = t
        if bj != p:
            for i in range(k):
                t = A[i, p]
                A[i, p] = A[i, bj]
                A[i, bj] = t
            tp = perm[p]
            perm[p] = perm[bj]
            perm[bj] = tp
        piv = A[p, p]
        for i in range(p + 1, k):
            f = A[i, p] / piv
            if f != 0.0:
                for j in range(p + 1, n):
                    A[i, j] -= f * A[p, j]
    x[k] = 1.0
    for p in range(k - 1, -1, -1):
        s = A[p, k]
        for j in range(p + 1, k):
            s += A[p, j] * x[j]
        x[p] = -s / A[p, p]
    nrm = 0.0
    for j in range(n):
        nrm += x[j] * x[j]
    nrm = math.sqrt(nrm)
    for j in range(n):
        c[perm[j]] = x[j] / nrm
    if k == 0:
        return 1.0
    return abs(A[k - 1, k - 1]) / first


@njit(cache=True, inline="always")
def zonotope_centre(Wp, t_lo, t_hi, z0):
    """``z0`` ``(n,)``: the centre of Z, ``w_e + S (t_min + t_max) / 2``."""
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    for j in range(n):
        s = Wp[j, m]
        for i in range(m):
            s += Wp[j, i] * (0.5 * (t_lo[i] + t_hi[i]))
        z0[j] = s


@njit(cache=True)
def pose_facets(Wp, subsets, t_lo, t_hi, normal_tol, C, hp, hm, good, A, perm, x, z0):
    """Facet normals ``C`` ``(K, n)`` and support values ``hp``, ``hm`` ``(K,)`` of Z at a pose.

    ``good[k]`` is False where subset k is numerically dependent (quality below ``normal_tol``).
    Returns the smallest quality among the good subsets (1.0 if none).
    """
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    K = subsets.shape[0]
    zonotope_centre(Wp, t_lo, t_hi, z0)
    if n == 3:
        return planar_facets(Wp, subsets, t_lo, t_hi, normal_tol, C, hp, hm, good, x, z0)
    worst = 1.0
    for k in range(K):
        q = subset_normal(Wp, subsets[k], C[k], A, perm, x)
        if q < normal_tol:
            good[k] = False
            continue
        good[k] = True
        if q < worst:
            worst = q
        cz = 0.0
        for j in range(n):
            cz += C[k, j] * z0[j]
        rad = 0.0
        for i in range(m):
            cs = 0.0
            for j in range(n):
                cs += C[k, j] * Wp[j, i]
            rad += abs(cs) * (0.5 * (t_hi[i] - t_lo[i]))
        hp[k] = cz + rad
        hm[k] = -cz + rad
    return worst


@njit(cache=True, inline="always")
def planar_facets(Wp, subsets, t_lo, t_hi, normal_tol, C, hp, hm, good, cs, z0):
    """:func:`pose_facets` for n = 3: normals are cross products of column pairs."""
    m = Wp.shape[1] - 1
    K = subsets.shape[0]
    worst = 1.0
    for k in range(K):
        i0 = subsets[k, 0]
        i1 = subsets[k, 1]
        a0, a1, a2 = Wp[0, i0], Wp[1, i0], Wp[2, i0]
        b0, b1, b2 = Wp[0, i1], Wp[1, i1], Wp[2, i1]
        c0 = a1 * b2 - a2 * b1
        c1 = a2 * b0 - a0 * b2
        c2 = a0 * b1 - a1 * b0
        nc2 = c0 * c0 + c1 * c1 + c2 * c2
        na2 = (a0 * a0 + a1 * a1 + a2 * a2) * (b0 * b0 + b1 * b1 + b2 * b2)
        if not (nc2 >= normal_tol * normal_tol * na2) or nc2 == 0.0:
            good[k] = False
            continue
        good[k] = True
        q = math.sqrt(nc2 / na2)
        if q < worst:
            worst = q
        inv = 1.0 / math.sqrt(nc2)
        c0 *= inv
        c1 *= inv
        c2 *= inv
        C[k, 0] = c0
        C[k, 1] = c1
        C[k, 2] = c2
        rad = 0.0
        for i in range(m):
            rad += abs(c0 * Wp[0, i] + c1 * Wp[1, i] + c2 * Wp[2, i]) * (0.5 * (t_hi[i] - t_lo[i]))
        cz = c0 * z0[0] + c1 * z0[1] + c2 * z0[2]
        hp[k] = cz + rad
        hm[k] = -cz + rad
    return worst


@njit(cache=True, inline="always")
def wrench_scale(Wp, t_lo, t_hi, vnorm):
    """Scale of the wrenches at a pose: ``sum_i |s_i| max|tau_i| + |w_e| + |v|``."""
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    sc = vnorm
    for i in range(m):
        s2 = 0.0
        for j in range(n):
            s2 += Wp[j, i] * Wp[j, i]
        sc += math.sqrt(s2) * max(abs(t_lo[i]), abs(t_hi[i]))
    s2 = 0.0
    for j in range(n):
        s2 += Wp[j, m] * Wp[j, m]
    return sc + math.sqrt(s2)


# ---------------------------------------------------------------------------------------------
# tensions from a supporting facet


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
    # drop the row where the normal is largest: the remaining minor is the best conditioned
    drop = 0
    big = -1.0
    for j in range(n):
        if abs(c[j]) > big:
            big = abs(c[j])
            drop = j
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
    for q in range(k):
        i = J[q]
        v = y[q]
        if not (v >= t_lo[i] - tension_tol and v <= t_hi[i] + tension_tol):
            return False
        tau[i] = min(max(v, t_lo[i]), t_hi[i])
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
            for j in range(r):
                t = M[k, j]
                M[k, j] = M[p, j]
                M[p, j] = t
            t2 = perm[k]
            perm[k] = perm[p]
            perm[p] = t2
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
def facet_factors(Wp, subsets, C, good, LU, piv, drop, sgn):
    """Per facet, for many directions at one pose: the dropped row, the LU factors of the
    remaining square minor of the subset's columns, and the signs of ``c.s_i``."""
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    k1 = n - 1
    for k in range(subsets.shape[0]):
        if not good[k]:
            continue
        J = subsets[k]
        dr = 0
        big = -1.0
        for j in range(n):
            if abs(C[k, j]) > big:
                big = abs(C[k, j])
                dr = j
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
def _facet_tensions_lu(Wp, J, LUk, pivk, dr, sgnk, sigma, wstar, t_lo, t_hi, tension_tol, tau,
                       b, y):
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
    for q in range(k1):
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


# ---------------------------------------------------------------------------------------------
# ray shooting for one pose and one direction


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

    Branch-free per slab: for a > 0 the upper end is (h+ - b)/a, for a < 0 it is (-h- - b)/a,
    and in both cases it is the larger of the two.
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
    return up_best, lo_best, ku, kl, parallel


@njit(cache=True, inline="always")
def parallel_slabs(av, bv, hp, hm, good, K, margin):
    """Slabs parallel to the line: the line must lie inside each. ``(K_INFEASIBLE or
    K_OPTIMAL, inside one only within the margin?)``"""
    ambiguous = False
    for k in range(K):
        if not good[k] or av[k] != 0.0:
            continue
        bb = bv[k]
        if bb > hp[k] + margin or bb < -hm[k] - margin:
            return K_INFEASIBLE, ambiguous
        if bb > hp[k] - margin or bb < -hm[k] + margin:
            ambiguous = True
    return K_OPTIMAL, ambiguous


@njit(cache=True, inline="always")
def settle(ku, kl, av, hp, hm, up_best, lo_best, margin, ambiguous, grazing):
    """K_OPTIMAL at the upper end of the interval, or: Z (nearly) flat -- no facet bounds the
    line, or the binding slab has (nearly) zero width: a degenerate pose (rank-deficient
    generators) -- K_HANDOFF; the interval empty by more than the band -- K_INFEASIBLE; within
    the band, the line ambiguous in a parallel slab, or a grazing facet -- K_HANDOFF."""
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


@njit(cache=True)
def ray_wec(Wp, subsets, C, hp, hm, good, e, w0, t_lo, t_hi, wscale, tols, tau, wstar,
            inJ, M, b, y, perm, res, pre, LU, piv, drop, sgn):
    """The all-else-fixed WEC along ``e`` from ``w0`` at one pose, certified.

    Returns ``(code, value)``; on K_OPTIMAL ``tau`` holds the certified tensions.
    """
    n = Wp.shape[0]
    K = subsets.shape[0]
    margin = tols[_MARGIN] * wscale
    av = res[n:n + K]
    bv = res[n + K:n + 2 * K]
    slab_projections(C, e, w0, K, n, av, bv)
    up_best, lo_best, ku, kl, parallel = slab_interval(av, bv, hp, hm, good, K)
    ambiguous = False
    if parallel:
        code, ambiguous = parallel_slabs(av, bv, hp, hm, good, K, margin)
        if code == K_INFEASIBLE:
            return K_INFEASIBLE, np.nan
    code = settle(ku, kl, av, hp, hm, up_best, lo_best, margin, ambiguous, tols[_GRAZING])
    if code != K_OPTIMAL:
        return code, np.nan
    su = 1.0 if av[ku] > 0.0 else -1.0
    for j in range(n):
        wstar[j] = w0[j] + up_best * e[j]
    ttol = tols[_TENSION]
    if n == 3:
        ok = facet_tensions3(Wp, subsets[ku, 0], subsets[ku, 1], C[ku], su, wstar, t_lo, t_hi,
                              ttol, tau)
    elif pre:
        ok = _facet_tensions_lu(Wp, subsets[ku], LU[ku], piv[ku], drop[ku], sgn[ku], su, wstar,
                                t_lo, t_hi, ttol, tau, b, y)
    else:
        ok = facet_tensions(Wp, subsets[ku], C[ku], su, wstar, t_lo, t_hi, ttol, tau, inJ, M, b,
                            y, perm)
    if not ok:
        return K_RETRY, np.nan
    # certificate: the tensions reproduce w(t_max), within rounding
    if not (wrench_residual(Wp, tau, wstar) <= tols[_CERT] * wscale):
        return K_RETRY, np.nan
    return K_OPTIMAL, up_best


# ---------------------------------------------------------------------------------------------
# fast facet selection in basis coordinates (n > 3)
#
# Gauss-Jordan elimination with complete pivoting picks n columns of S as a basis B and gives
# G = B^-1 S, whose basis columns are unit vectors. A subset J then has its normal in these
# coordinates, y (c = B^-T y), supported on the s+1 basis rows not in J and orthogonal to the s
# non-basis columns of J: a tiny null vector (s = 0, 1, 2 in closed form). The facets found this
# way only *select* the supporting facet; its bound is then recomputed from the exact normal in
# world coordinates and certified as on the generic path.


@njit(cache=True)
def pose_basis(Wp, pivot_tol, active, G, Binv, bcol, brow):
    """``G = B^-1 S`` ``(n, m)`` and ``Binv`` ``(n, n)``, the basis among the ``active`` columns
    (those with a tension range); ``bcol[r]`` is the basis column of row r, ``brow[i]`` the row of
    column i (-1 off the basis). False if they are (nearly) rank-deficient (a pivot below
    ``pivot_tol`` times the first)."""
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
            for j in range(m):
                t = G[p, j]
                G[p, j] = G[bi, j]
                G[bi, j] = t
            for j in range(n):
                t = Binv[p, j]
                Binv[p, j] = Binv[bi, j]
                Binv[bi, j] = t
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
def pose_facets_basis(G, bcol, brow, z0b, comps, active, t_lo, t_hi, normal_tol, Yv, Ys, ny, hp,
                      hm, good, nbc, coln, NJ, Ms, ys, perm, xs):
    """Facet normals in basis coordinates, sparse: subset k's normal has ``ny[k]`` non-zeros
    ``Yv[k, :ny[k]]`` at rows ``Ys[k, :ny[k]]``; and their support values ``hp``, ``hm``.

    Subset k is given by its complement ``comps[k]`` among the active cables: the normal lives
    on the rows of the basis cables in the complement and is orthogonal to the non-basis cables
    outside it (those of the subset)."""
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
                  tols, tau, wstar, inJ, M, b, y, ep, wp, c, A, perm, x):
    """As :func:`ray_wec`, selecting the facets in basis coordinates. Returns K_GENERIC where the
    selection cannot be trusted (the generic path then answers)."""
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
            return K_GENERIC, np.nan
        ia = 1.0 / a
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
    if ku < 0 or kl < 0:
        return K_GENERIC, np.nan
    margin = tols[_MARGIN] * wscale
    au, bu, hpu, hmu = world_slab(Wp, Yv[ku], Ys[ku], ny[ku], Binv, z0, e, w0, t_lo, t_hi, c)
    if not (au != 0.0):
        return K_GENERIC, np.nan
    if au > 0.0:
        U = (hpu - bu) / au
        su = 1.0
    else:
        U = (-hmu - bu) / au
        su = -1.0
    if lo_best > up_best:
        # infeasible candidate: both bounds exactly, with the rounding band
        al, bl, hpl, hml = world_slab(Wp, Yv[kl], Ys[kl], ny[kl], Binv, z0, e, w0, t_lo, t_hi,
                                      wstar)
        if not (al != 0.0):
            return K_GENERIC, np.nan
        L = (-hml - bl) / al if al > 0.0 else (hpl - bl) / al
        band = margin * (1.0 / abs(au) + 1.0 / abs(al))
        if L - U > band:
            return K_INFEASIBLE, np.nan
        return K_GENERIC, np.nan
    if abs(au) < tols[_GRAZING]:
        return K_HANDOFF, np.nan
    for j in range(n):
        wstar[j] = w0[j] + U * e[j]
    if not facet_tensions(Wp, subsets[ku], c, su, wstar, t_lo, t_hi, tols[_TENSION], tau, inJ, M,
                          b, y, perm):
        return K_GENERIC, np.nan
    if not (wrench_residual(Wp, tau, wstar) <= tols[_CERT] * wscale):
        return K_GENERIC, np.nan
    return K_OPTIMAL, U


# ---------------------------------------------------------------------------------------------
# batched drivers


@njit(cache=True, inline="always")
def pose_invalid(Wp, p, values, codes):
    """Mark pose p invalid (all directions) if its W is not finite; True if so."""
    n = Wp.shape[0]
    m1 = Wp.shape[1]
    for j in range(n):
        for i in range(m1):
            if not math.isfinite(Wp[j, i]):
                for d in range(codes.shape[1]):
                    codes[p, d] = K_INVALID
                    values[p, d] = np.nan
                return True
    return False


@njit(cache=True)
def _store(code, val, tau, want, p, d, values, codes, taus):
    codes[p, d] = code
    values[p, d] = val
    if want:
        for i in range(tau.shape[0]):
            taus[p, d, i] = tau[i] if code == K_OPTIMAL else np.nan


@njit(cache=True)
def _pose_generic(Wp, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, p, values, codes, taus,
                  C, hp, hm, good, A, perm, x, z0, tau, wstar, inJ, M, b, y, res, LU, piv, drop,
                  sgn):
    """Every direction at one pose from the generic facet set."""
    if pose_invalid(Wp, p, values, codes):
        return
    wscale = wrench_scale(Wp, t_lo, t_hi, vnorm)
    pose_facets(Wp, subsets, t_lo, t_hi, tols[_NORMAL], C, hp, hm, good, A, perm, x, z0)
    pre = Wp.shape[0] > 3 and E.shape[0] >= FACTOR_MIN_DIRECTIONS
    if pre:
        facet_factors(Wp, subsets, C, good, LU, piv, drop, sgn)
    for d in range(E.shape[0]):
        code, val = ray_wec(Wp, subsets, C, hp, hm, good, E[d], W0[d], t_lo, t_hi, wscale, tols,
                            tau, wstar, inJ, M, b, y, perm, res, pre, LU, piv, drop, sgn)
        _store(code, val, tau, want, p, d, values, codes, taus)


@njit(cache=True)
def _pose_basis(Wp, subsets, comps, active, t_lo, t_hi, E, W0, vnorm, tols, want, p, values,
                codes, taus,
                C, hp, hm, good, A, perm, x, z0, tau, wstar, inJ, M, b, y, res, LU, piv, drop, sgn,
                G, Binv, bcol, brow, z0b, Yv, Ys, ny, hpb, hmb, goodb, stamp, coln, NJ, Ms,
                ys, ep, wp, cc):
    """Every direction at one pose, the facets selected in basis coordinates (n > 3, few
    directions); a direction the selection cannot settle falls back to the generic facets."""
    if pose_invalid(Wp, p, values, codes):
        return
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    wscale = wrench_scale(Wp, t_lo, t_hi, vnorm)
    for j in range(n):
        sv = Wp[j, m]
        for i in range(m):
            sv += Wp[j, i] * (0.5 * (t_lo[i] + t_hi[i]))
        z0[j] = sv
    use_basis = pose_basis(Wp, tols[_NORMAL], active, G, Binv, bcol, brow)
    if use_basis:
        for i in range(n):
            sv = 0.0
            for j in range(n):
                sv += Binv[i, j] * z0[j]
            z0b[i] = sv
        pose_facets_basis(G, bcol, brow, z0b, comps, active, t_lo, t_hi, tols[_NORMAL], Yv, Ys,
                          ny, hpb, hmb, goodb, stamp, coln, NJ, Ms, ys, perm, x)
    generic = False
    for d in range(E.shape[0]):
        code = K_GENERIC
        val = np.nan
        if use_basis:
            code, val = ray_wec_basis(Wp, subsets, Yv, Ys, ny, hpb, hmb, goodb, Binv, z0, E[d],
                                      W0[d], t_lo, t_hi, wscale, tols, tau, wstar, inJ, M, b, y,
                                      ep, wp, cc, A, perm, x)
        if code == K_GENERIC:
            if not generic:
                pose_facets(Wp, subsets, t_lo, t_hi, tols[_NORMAL], C, hp, hm, good, A, perm, x,
                            z0)
                generic = True
            code, val = ray_wec(Wp, subsets, C, hp, hm, good, E[d], W0[d], t_lo, t_hi, wscale,
                                tols, tau, wstar, inJ, M, b, y, perm, res, False, LU, piv, drop,
                                sgn)
        _store(code, val, tau, want, p, d, values, codes, taus)


@njit(cache=True)
def _work(K, n, m):
    return (np.empty((K, n)), np.empty(K), np.empty(K), np.empty(K, np.bool_),
            np.empty((n - 1, n)), np.empty(n, np.int64), np.empty(n), np.empty(n), np.empty(m),
            np.empty(n), np.empty(m, np.bool_), np.empty((n - 1, n - 1)), np.empty(n - 1),
            np.empty(n - 1), np.empty(n + 2 * K),
            np.empty((n, m)), np.empty((n, n)), np.empty(n, np.int64), np.empty(m, np.int64),
            np.empty(n), np.empty((K, n)), np.empty((K, n), np.int64), np.empty(K, np.int64),
            np.empty(K), np.empty(K), np.empty(K, np.bool_), np.empty(m, np.int64), np.empty(m),
            np.empty(n, np.int64), np.empty((n, n)), np.empty(n), np.empty(n), np.empty(n),
            np.empty(n), np.empty((K, n - 1, n - 1)), np.empty((K, n - 1), np.int64),
            np.empty(K, np.int64), np.empty((K, m)))


@entry(10, 11, 12)
@njit(cache=True, parallel=True)
def all_fixed_from_w(W, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, nchunks, values, codes,
                     taus):
    """All-else-fixed WEC for wrench matrices ``W`` ``(P, n, m+1)`` along directions ``E``
    ``(D, n)`` from points ``W0`` ``(D, n)``: fills ``values``, ``codes`` ``(P, D)`` and (if
    ``want``) ``taus`` ``(P, D, m)``."""
    P = W.shape[0]
    n = W.shape[1]
    m = W.shape[2] - 1
    K = subsets.shape[0]
    basis = n > 3 and E.shape[0] <= BASIS_MAX_DIRECTIONS
    comps = complements(subsets, t_lo, t_hi)
    active = t_hi > t_lo
    for ch in prange(nchunks):
        start = (ch * P) // nchunks
        stop = ((ch + 1) * P) // nchunks
        (C, hp, hm, good, A, perm, x, z0, tau, wstar, inJ, M, b, y, res, G, Binv, bcol, brow,
         z0b, Yv, Ys, ny, hpb, hmb, goodb, stamp, coln, NJ, Ms, ys, ep, wp, cc, LU, piv, drop,
         sgn) = _work(K, n, m)
        for p in range(start, stop):
            if basis:
                _pose_basis(W[p], subsets, comps, active, t_lo, t_hi, E, W0, vnorm, tols, want,
                            p, values, codes, taus, C, hp, hm, good, A, perm, x, z0, tau, wstar,
                            inJ, M, b, y, res, LU, piv, drop, sgn, G, Binv, bcol, brow, z0b, Yv,
                            Ys, ny, hpb, hmb, goodb, stamp, coln, NJ, Ms, ys, ep, wp, cc)
            else:
                _pose_generic(W[p], subsets, t_lo, t_hi, E, W0, vnorm, tols, want, p, values,
                              codes, taus, C, hp, hm, good, A, perm, x, z0, tau, wstar, inJ, M,
                              b, y, res, LU, piv, drop, sgn)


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
    Cs = np.empty((P, K, n))
    hps = np.empty((P, K))
    hms = np.empty((P, K))
    goods = np.empty((P, K), np.bool_)
    scales = np.empty(P)
    valid = np.empty(P, np.bool_)
    pre = n > 3 and D >= FACTOR_MIN_DIRECTIONS
    PF = P if pre else 1
    LUs = np.empty((PF, K, n - 1, n - 1))
    pivs = np.empty((PF, K, n - 1), np.int64)
    drops = np.empty((PF, K), np.int64)
    sgns = np.empty((PF, K, m))
    for p in prange(P):
        A = np.empty((n - 1, n))
        perm = np.empty(n, np.int64)
        x = np.empty(n)
        z0 = np.empty(n)
        ok = True
        for j in range(n):
            for i in range(m + 1):
                if not math.isfinite(W[p, j, i]):
                    ok = False
        valid[p] = ok
        if ok:
            pose_facets(W[p], subsets, t_lo, t_hi, tols[_NORMAL], Cs[p], hps[p], hms[p],
                        goods[p], A, perm, x, z0)
            scales[p] = wrench_scale(W[p], t_lo, t_hi, vnorm)
            if pre:
                facet_factors(W[p], subsets, Cs[p], goods[p], LUs[p], pivs[p], drops[p], sgns[p])
    total = P * D
    for ch in prange(nchunks):
        start = (ch * total) // nchunks
        stop = ((ch + 1) * total) // nchunks
        tau = np.empty(m)
        wstar = np.empty(n)
        inJ = np.empty(m, np.bool_)
        M = np.empty((n - 1, n - 1))
        b = np.empty(n - 1)
        y = np.empty(n - 1)
        perm = np.empty(n, np.int64)
        res = np.empty(n + 2 * K)
        for q in range(start, stop):
            p = q // D
            d = q - p * D
            if not valid[p]:
                codes[p, d] = K_INVALID
                values[p, d] = np.nan
                continue
            pf = p if pre else 0
            code, val = ray_wec(W[p], subsets, Cs[p], hps[p], hms[p], goods[p], E[d], W0[d],
                                t_lo, t_hi, scales[p], tols, tau, wstar, inJ, M, b, y, perm, res,
                                pre, LUs[pf], pivs[pf], drops[pf], sgns[pf])
            codes[p, d] = code
            values[p, d] = val
            if want:
                for i in range(m):
                    taus[p, d, i] = tau[i] if code == K_OPTIMAL else np.nan
