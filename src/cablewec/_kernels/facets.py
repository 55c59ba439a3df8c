"""Facets of the available wrench set Z at a pose, by hyperplane shifting.

At a pose the cables produce the wrenches ``Z = {w_e + S tau : t_min <= tau <= t_max}``, a
zonotope with centre ``z0 = w_e + S tau_mid`` and generators ``s_i r_i`` (``r_i`` the half range
of cable i). Every (n-1)-subset J of the columns of S spans (when of rank n-1) a hyperplane with
unit normal c (their generalised cross product), and Z lies in the slab
``-h_-(c) <= c.w <= h_+(c)`` with the support values

    h_+(c) =  c.z0 + sum_i |c.s_i| r_i,        h_-(c) = -c.z0 + sum_i |c.s_i| r_i

(hyperplane shifting: Gouttefarde & Krut, "Characterization of parallel manipulator available
wrench set facets", ARK 2010; Bouchard, Gosselin & Moore, "On the ability of a cable-driven robot
to generate a prescribed set of wrenches", ASME J. Mechanisms Robotics 2010). These inequalities
hold for *any* vector c (they are the support function of Z), so a rounded normal still gives a
valid bound; the facets of a full-dimensional Z are exactly these planes.
"""

from __future__ import annotations

import math

from numba import njit

from cablewec._kernels import entry


@njit(cache=True, inline="always")
def wrench_scale(Wp, t_lo, t_hi, vnorm):
    """The wrench scale of a pose, ``sum_i |s_i| max(|t_min_i|, |t_max_i|) + |w_e| + vnorm``
    (N or N·m), for ``Wp = [S w_e]`` ``(n, m+1)`` and ``vnorm`` the 2-norm of the query's fixed
    values: the one definition the relative tolerances of :mod:`cablewec._base.tolerances`
    ("wscale")
    are relative to (summed in this order)."""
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
            swap_rows(A, p, bi, n)
        if bj != p:
            for i in range(k):
                t = A[i, p]
                A[i, p] = A[i, bj]
                A[i, bj] = t
            perm[p], perm[bj] = perm[bj], perm[p]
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


@njit(cache=True)
def swap_rows(A, a, b, width):
    """Swap the first ``width`` entries of rows ``a`` and ``b`` of ``A`` (a pivoting step)."""
    for j in range(width):
        t = A[a, j]
        A[a, j] = A[b, j]
        A[b, j] = t


@njit(cache=True)
def pose_facets(Wp, subsets, t_lo, t_hi, normal_tol, facets, elim, z0):
    """The :class:`~.scratch.Facets` of Z at a pose, and its centre ``z0`` ``(n,)``.

    ``facets.good[k]`` is False where subset k is numerically dependent (quality below
    ``normal_tol``). Returns the smallest quality among the good subsets (1.0 if none).
    ``elim`` is the :class:`~.scratch.Elimination` work space.
    """
    C, hp, hm, good = facets.C, facets.hp, facets.hm, facets.good
    A, perm, x = elim.A, elim.perm, elim.x
    n = Wp.shape[0]
    m = Wp.shape[1] - 1
    K = subsets.shape[0]
    zonotope_centre(Wp, t_lo, t_hi, z0)
    if n == 3:
        return planar_facets(Wp, subsets, t_lo, t_hi, normal_tol, C, hp, hm, good, z0)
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
def planar_facets(Wp, subsets, t_lo, t_hi, normal_tol, C, hp, hm, good, z0):
    """:func:`pose_facets` for n = 3 (``z0`` given), into the arrays of a
    :class:`~.scratch.Facets` bundle: normals are cross products of column pairs."""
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


#: :func:`wrench_scale` for callers in Python (compiled under the lock: see
#: :func:`cablewec._kernels.entry`): ``wrench_scale_from_python(W, t_min, t_max, vnorm)``.
wrench_scale_from_python = entry()(wrench_scale)
