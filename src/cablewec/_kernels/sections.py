"""Sections of the available wrench set and their extremes over all directions.

With every component but the objective's fixed at 0, the wrenches allowed along any direction d
of the objective's space (forces, or torques) are the points ``[x; 0]`` of Z: the *section*
``Sigma = {x : [x; 0] in Z}``, a polytope in R^k (k = 2 or 3 for a force, 1 or 3 for a torque).
Each facet slab of Z gives two planes of Sigma, ``a.x <= b`` with ``a = +-c_x`` and
``b = h_+-(c)`` (the other components being 0), and the WEC along a unit d is Sigma's radial
function ``rho(d) = min over a.d > 0 of b / (a.d)`` (when 0 is in Sigma). Hence

* ``min over d of rho(d)`` = the distance from 0 to the nearest plane, ``min b / |a|`` (a plane
  that is redundant for Sigma lies farther away and never wins);
* ``max over d of rho(d)`` = the largest ``|x|`` over Sigma, reached at a vertex: exact in the
  plane (k = 2, each plane clipped by all others) and on a line (k = 1), sampled in space (k = 3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from cablewec._kernels import entry
from cablewec._kernels.codes import ERROR, INFEASIBLE, INVALID_POSE, OPTIMAL, REDUCED
from cablewec._kernels.facets import pose_facets, wrench_scale
from cablewec._kernels.geometry import pose_wrench
from cablewec._kernels.scratch import new_elimination, new_facets
from cablewec._kernels.tolerance_vectors import S_BOUNDARY, S_FLAT, S_NORMAL, S_QUALITY

#: Sampled maximum (k = 3): the faces through which this many of the best samples leave are
#: searched for their farthest vertex.
REFINE = 32


@njit(cache=True)
def planes_min(A, b, Q, band, out_dir):
    """Distance from 0 to the nearest of the planes ``A[q].x <= b[q]`` (q < Q) -> (code, value);
    ``out_dir`` gets the unit outward normal of that plane."""
    k = A.shape[1]
    best = np.inf
    bq = -1
    for q in range(Q):
        if b[q] < -band:
            return INFEASIBLE, np.nan
        na = 0.0
        for j in range(k):
            na += A[q, j] * A[q, j]
        na = math.sqrt(na)
        if na == 0.0:
            continue
        if abs(b[q]) <= band and na < 1e-6:
            return ERROR, np.nan  # 0 on a facet nearly containing the section's space
        d = max(b[q], 0.0) / na
        if d < best:
            best = d
            bq = q
    if bq < 0:
        return ERROR, np.nan
    na = 0.0
    for j in range(k):
        na += A[bq, j] * A[bq, j]
    na = math.sqrt(na)
    for j in range(k):
        out_dir[j] = A[bq, j] / na
    return OPTIMAL, best


@njit(cache=True)
def planes_max_line(A, b, Q, band, out_dir):
    """k = 1: the larger end of the interval ``{x : A[q] x <= b[q]}`` seen from 0."""
    up = np.inf
    dn = np.inf
    for q in range(Q):
        if b[q] < -band:
            return INFEASIBLE, np.nan
        a = A[q, 0]
        if a > 0.0:
            up = min(up, max(b[q], 0.0) / a)
        elif a < 0.0:
            dn = min(dn, max(b[q], 0.0) / -a)
    if not (math.isfinite(up) and math.isfinite(dn)):
        return ERROR, np.nan
    if up >= dn:
        out_dir[0] = 1.0
        return OPTIMAL, up
    out_dir[0] = -1.0
    return OPTIMAL, dn


@njit(cache=True)
def planes_max_polygon(A, b, Q, band, out_dir, check_origin=True, skip=-1):
    """k = 2: the farthest vertex from 0 of the polygon ``{x : A[q].x <= b[q]}`` (q != skip);
    each line is clipped by all the others and the ends of its edge are vertices. With
    ``check_origin`` a polygon not containing 0 is infeasible; without, an empty polygon gives
    ERROR."""
    if check_origin:
        for q in range(Q):
            if b[q] < -band:
                return INFEASIBLE, np.nan
    best = -1.0
    bx = 0.0
    by = 0.0
    for i in range(Q):
        if i == skip:
            continue
        a0, a1 = A[i, 0], A[i, 1]
        n2 = a0 * a0 + a1 * a1
        if n2 == 0.0:
            continue
        na = math.sqrt(n2)
        x0 = b[i] * a0 / n2
        y0 = b[i] * a1 / n2
        t0, t1 = -a1 / na, a0 / na
        slo = -np.inf
        shi = np.inf
        empty = False
        for j in range(Q):
            if j == i or j == skip:
                continue
            alpha = A[j, 0] * t0 + A[j, 1] * t1
            beta = b[j] - (A[j, 0] * x0 + A[j, 1] * y0)
            nj = math.sqrt(A[j, 0] * A[j, 0] + A[j, 1] * A[j, 1])
            if abs(alpha) <= 1e-14 * nj:
                if beta < -band:
                    empty = True
                    break
                continue
            s = beta / alpha
            if alpha > 0.0:
                if s < shi:
                    shi = s
            else:
                if s > slo:
                    slo = s
        if empty or slo > shi:
            continue
        if not (math.isfinite(slo) and math.isfinite(shi)):
            return ERROR, np.nan  # unbounded: the facet set is incomplete
        for s in (slo, shi):
            px = x0 + s * t0
            py = y0 + s * t1
            r = math.sqrt(px * px + py * py)
            if r > best:
                best = r
                bx = px
                by = py
    if best < 0.0:
        return ERROR, np.nan
    if best > 0.0:
        out_dir[0] = bx / best
        out_dir[1] = by / best
    else:
        out_dir[0] = 1.0
        out_dir[1] = 0.0
    return OPTIMAL, best


@njit(cache=True)
def _face_farthest(A, b, Q, band, q0, A2, b2, v2, out):
    """The farthest vertex from 0 of the face of ``{x : A.x <= b}`` (k = 3) on plane ``q0``:
    in an orthonormal basis (u, v) of the plane around the foot x0 of the perpendicular,
    ``|x0 + s u + t v|^2 = |x0|^2 + s^2 + t^2``, a 2-D farthest-vertex problem. Returns |x| or
    -1 if the face is empty."""
    a = A[q0]
    n2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
    if n2 == 0.0:
        return -1.0
    x0 = np.empty(3)
    for j in range(3):
        x0[j] = b[q0] * a[j] / n2
    # u: a unit vector orthogonal to a; w = a x u / |a|
    ax, ay, az = abs(a[0]), abs(a[1]), abs(a[2])
    e = np.zeros(3)
    if ax <= ay and ax <= az:
        e[0] = 1.0
    elif ay <= az:
        e[1] = 1.0
    else:
        e[2] = 1.0
    u = np.empty(3)
    ea = (e[0] * a[0] + e[1] * a[1] + e[2] * a[2]) / n2
    for j in range(3):
        u[j] = e[j] - ea * a[j]
    nu = math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    for j in range(3):
        u[j] /= nu
    na = math.sqrt(n2)
    w = np.empty(3)
    w[0] = (a[1] * u[2] - a[2] * u[1]) / na
    w[1] = (a[2] * u[0] - a[0] * u[2]) / na
    w[2] = (a[0] * u[1] - a[1] * u[0]) / na
    for q in range(Q):
        A2[q, 0] = A[q, 0] * u[0] + A[q, 1] * u[1] + A[q, 2] * u[2]
        A2[q, 1] = A[q, 0] * w[0] + A[q, 1] * w[1] + A[q, 2] * w[2]
        b2[q] = b[q] - (A[q, 0] * x0[0] + A[q, 1] * x0[1] + A[q, 2] * x0[2])
    code, r2 = planes_max_polygon(A2, b2, Q, band, v2, False, q0)
    if code != OPTIMAL:
        return -1.0
    s = r2 * v2[0]
    t = r2 * v2[1]
    for j in range(3):
        out[j] = x0[j] + s * u[j] + t * w[j]
    return math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])


@njit(cache=True)
def planes_max_sampled(A, b, Q, band, samples, out_dir):
    """k = 3: the largest radial value ``rho(d)`` over the unit directions ``samples`` (N, 3),
    refined to the farthest vertex of each face through which the best REFINE samples leave --
    a lower bound on the maximum over all directions, attained along the direction returned."""
    k = A.shape[1]
    for q in range(Q):
        if b[q] < -band:
            return INFEASIBLE, np.nan
    N = samples.shape[0]
    rhos = np.empty(N)
    exits = np.empty(N, np.int64)
    for s in range(N):
        rho = np.inf
        ex = -1
        for q in range(Q):
            ad = 0.0
            for j in range(k):
                ad += A[q, j] * samples[s, j]
            if ad > 0.0:
                v = max(b[q], 0.0) / ad
                if v < rho:
                    rho = v
                    ex = q
        if not math.isfinite(rho):
            return ERROR, np.nan
        rhos[s] = rho
        exits[s] = ex
    order = np.argsort(-rhos)
    best = rhos[order[0]]
    for j in range(k):
        out_dir[j] = samples[order[0], j]
    A2 = np.empty((Q, 2))
    b2 = np.empty(Q)
    v2 = np.empty(2)
    vx = np.empty(3)
    done = np.zeros(Q, np.bool_)
    for r in range(min(REFINE, N)):
        q0 = exits[order[r]]
        if done[q0]:
            continue
        done[q0] = True
        far = _face_farthest(A, b, Q, band, q0, A2, b2, v2, vx)
        if far > best:
            best = far
            for j in range(3):
                out_dir[j] = vx[j] / far
    return OPTIMAL, best


@njit(cache=True)
def section_extreme(A, b, Q, band, which, samples, out_dir):
    """Dispatch: ``which`` 0 = minimum, 1 = maximum over all directions."""
    k = A.shape[1]
    if which == 0:
        return planes_min(A, b, Q, band, out_dir)
    if k == 1:
        return planes_max_line(A, b, Q, band, out_dir)
    if k == 2:
        return planes_max_polygon(A, b, Q, band, out_dir)
    return planes_max_sampled(A, b, Q, band, samples, out_dir)


@entry(15, 16, 17)
@njit(cache=True, parallel=True)
def extremes_from_poses(poses, mode, a3, b3, rows, we, limits, subsets, t_lo, t_hi, xi,
                        which, samples, tols, nchunks, values, dirs, codes):
    """Minimum (``which`` 0) or maximum (1) over all directions of the WEC with every other
    component at 0, at each pose; rank-deficient poses get REDUCED."""
    P = poses.shape[0]
    for ch in prange(nchunks):
        _chunk(poses, mode, a3, b3, rows, we, limits, subsets, t_lo, t_hi, xi, which, samples,
               tols, (ch * P) // nchunks, ((ch + 1) * P) // nchunks, values, dirs, codes)


@njit(cache=True)
def _chunk(poses, mode, a3, b3, rows, we, limits, subsets, t_lo, t_hi, xi, which, samples, tols,
           start, stop, values, dirs, codes):
    """Poses ``start:stop`` of :func:`extremes_from_poses`, in one thread's scratch space."""
    n = rows.shape[0]
    m = a3.shape[0]
    K = subsets.shape[0]
    k = xi.shape[0]
    Wp = np.empty((n, m + 1))
    facets = new_facets(K, n)
    C, hp, hm, good = facets.C, facets.hp, facets.hm, facets.good
    elim = new_elimination(n)
    z0 = np.empty(n)
    PA = np.empty((2 * K, k))
    pb = np.empty(2 * K)
    d = np.empty(k)
    for p in range(start, stop):
        for j in range(k):
            dirs[p, j] = np.nan
        values[p] = np.nan
        if not pose_wrench(mode, poses[p], a3, b3, rows, we, limits, Wp):
            codes[p] = INVALID_POSE
            continue
        worst = pose_facets(Wp, subsets, t_lo, t_hi, tols[S_NORMAL], facets, elim, z0)
        wscale = wrench_scale(Wp, t_lo, t_hi, 0.0)
        wmax = 0.0
        Q = 0
        for kk in range(K):
            if not good[kk]:
                continue
            wmax = max(wmax, hp[kk] + hm[kk])
            for j in range(k):
                PA[Q, j] = C[kk, xi[j]]
                PA[Q + 1, j] = -C[kk, xi[j]]
            pb[Q] = hp[kk]
            pb[Q + 1] = hm[kk]
            Q += 2
        if not (wmax > tols[S_FLAT] * wscale):
            codes[p] = REDUCED
            continue
        if worst < tols[S_QUALITY]:
            codes[p] = ERROR
            continue
        code, val = section_extreme(PA, pb, Q, tols[S_BOUNDARY] * wscale, which, samples, d)
        codes[p] = code
        if code == OPTIMAL:
            values[p] = val
            for j in range(k):
                dirs[p, j] = d[j]


#: :func:`section_extreme` for callers in Python (canonical arguments, compiled under the lock:
#: see :func:`cablewec._kernels.entry`); compiled code calls ``section_extreme`` itself.
section_extreme_from_python = entry(6)(section_extreme)
