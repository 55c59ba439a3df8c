"""Batched dense bounded-variable simplex for the tiny LPs of Eq. 7, with a certificate per answer.

At one pose, in the direction frame, with ``M = T.T @ W`` of shape ``(n, m + 1)`` (Eq. 3),
``a_j = M[j, :m]`` and ``b_j = M[j, m]``, the LP of Eq. 7 in the tensions is::

    max  a_g . tau + b_g                                        (objective component g)
    s.t. a_j . tau = lo_j - b_j                  (FIXED components, rows of A)
         lo_j - b_j <= a_j . tau <= hi_j - b_j   (BOUNDED components, rows of B; +/-inf allowed)
         t_min <= tau <= t_max

Method
------
Each constrained row gets a slack ``s_j = a_j . tau`` boxed by its bounds, so the LP reads
``max c.x  s.t.  [A  -I] x = 0,  l <= x <= u`` over ``x = [tau, s]``: every variable is boxed and
the r <= n - 1 rows are tiny. The problem is first scaled by powers of two (tensions by the
largest ``t_max``, each row by its largest coefficient, the objective by its largest coefficient),
which is exact in floating point.

* Phase 1: tensions start at the bound the objective prefers; a row whose slack is out of its box
  gets an artificial variable; the sum of artificials is minimised.
* Phase 2: the objective, from the Phase-1 basis.
* Both phases use a dense tableau, Dantzig pricing with a Harris ratio test, and switch to Bland's
  rule after repeated degenerate pivots (no cycling).
* Certificate of an optimum: from the final basis alone, the basic solution is recomputed by an
  LU factorisation with partial pivoting of the original (scaled) data plus one step of iterative
  refinement; it must satisfy every bound (PRIMAL_RTOL), the basis must be well conditioned
  (1-norm condition number below COND_MAX) and the duals ``y`` must bound the objective: for every
  feasible x, ``c.x <= sum_k max(d_k l_k, d_k u_k)`` with reduced costs ``d = c - [A -I]^T y``
  and slack boxes intersected with the range the tension box implies; that bound may exceed the
  value found by at most GAP_RTOL.
* Certificate of infeasibility (Farkas): a vector y such that ``y^T [A -I] x`` keeps one sign,
  away from zero by INFEAS_RTOL of its scale, over the whole box -- no tension vector, even one
  allowed a relative error of INFEAS_RTOL on every bound, meets the constraints.

When a certificate fails, the tableau is rebuilt from the LU factors and the simplex continues;
if that does not help either, the case is returned uncertified (code 3) for HiGHS to answer.
"""

from __future__ import annotations

import math

import numpy as np
from numba import get_num_threads, njit, prange

from .. import tolerances as tol

#: Kernel outcome codes (mapped to :mod:`cablewec.result` codes by the caller).
K_OPTIMAL, K_INFEASIBLE, K_INVALID, K_UNCERTIFIED = 0, 1, 2, 3

# indices in the tolerance vector handed to the compiled code (kept out of numba globals so that
# a change in tolerances.py never meets a stale compiled cache)
_PIVOT, _PRICE, _HARRIS, _PHASE1, _PRIMAL, _GAP, _COND, _INFEAS, _ITER, _DEGEN = range(10)


def tolerance_vector() -> np.ndarray:
    """The tolerances of :mod:`cablewec.tolerances` the kernel uses, as a float64 vector."""
    return np.array([
        tol.TINY_LP_PIVOT_TOL, tol.TINY_LP_PRICE_TOL, tol.TINY_LP_HARRIS_TOL,
        tol.TINY_LP_PHASE1_TOL, tol.TINY_LP_PRIMAL_RTOL, tol.TINY_LP_GAP_RTOL,
        tol.TINY_LP_COND_MAX, tol.TINY_LP_INFEAS_RTOL, float(tol.TINY_LP_MAX_PIVOTS_PER_COLUMN),
        float(tol.TINY_LP_DEGENERATE_PIVOTS_BEFORE_BLAND),
    ])


@njit(cache=True)
def _pow2(x):
    """The power of two in [x, 2x) for finite x > 0, else 1 (exact scaling factor)."""
    if not (x > 0.0) or not math.isfinite(x):
        return 1.0
    _, e = math.frexp(x)
    return math.ldexp(1.0, e)


@njit(cache=True)
def _lu(B, r, perm):
    """In-place LU with partial pivoting of ``B[:r, :r]``: ``B[perm] = L U``. False if singular."""
    for i in range(r):
        perm[i] = i
    for k in range(r):
        p = k
        big = abs(B[k, k])
        for i in range(k + 1, r):
            if abs(B[i, k]) > big:
                big = abs(B[i, k])
                p = i
        if big == 0.0:
            return False
        if p != k:
            for j in range(r):
                t = B[k, j]
                B[k, j] = B[p, j]
                B[p, j] = t
            t2 = perm[k]
            perm[k] = perm[p]
            perm[p] = t2
        piv = B[k, k]
        for i in range(k + 1, r):
            f = B[i, k] / piv
            B[i, k] = f
            if f != 0.0:
                for j in range(k + 1, r):
                    B[i, j] -= f * B[k, j]
    return True


@njit(cache=True)
def _lu_solve(LU, perm, r, rhs, out):
    """Solve ``B out = rhs`` from the factors of :func:`_lu`."""
    for i in range(r):
        s = rhs[perm[i]]
        for j in range(i):
            s -= LU[i, j] * out[j]
        out[i] = s
    for i in range(r - 1, -1, -1):
        s = out[i]
        for j in range(i + 1, r):
            s -= LU[i, j] * out[j]
        out[i] = s / LU[i, i]


@njit(cache=True)
def _lu_solve_t(LU, perm, r, rhs, out, work):
    """Solve ``B^T out = rhs`` from the factors of :func:`_lu` (``B[perm] = L U``)."""
    # B^T = U^T L^T P  ->  U^T w = rhs, L^T z = w, out = P^T z
    for i in range(r):
        s = rhs[i]
        for j in range(i):
            s -= LU[j, i] * work[j]
        work[i] = s / LU[i, i]
    for i in range(r - 1, -1, -1):
        s = work[i]
        for j in range(i + 1, r):
            s -= LU[j, i] * work[j]
        work[i] = s
    for i in range(r):
        out[perm[i]] = work[i]


@njit(cache=True)
def _pivot(T, d, r, ncol, p, q):
    """Pivot the tableau ``T (r, ncol)`` and reduced-cost row ``d`` on element ``(p, q)``."""
    piv = T[p, q]
    for k in range(ncol):
        T[p, k] /= piv
    T[p, q] = 1.0
    for i in range(r):
        if i != p:
            f = T[i, q]
            if f != 0.0:
                for k in range(ncol):
                    T[i, k] -= f * T[p, k]
                T[i, q] = 0.0
    f = d[q]
    if f != 0.0:
        for k in range(ncol):
            d[k] -= f * T[p, k]
    d[q] = 0.0


@njit(cache=True)
def _iterate(T, d, x, lb, ub, head, pos, atup, r, ncol, first_art, phase1, tols):
    """Primal bounded simplex iterations on the tableau until optimal for the current costs.

    Returns 0 (no improving column; in Phase 1 also when the artificials reach zero),
    1 (unbounded: numerical failure) or 2 (pivot limit: numerical failure).
    """
    ptol = tols[_PIVOT]
    dtol = tols[_PRICE]
    htol = tols[_HARRIS]
    maxit = int(tols[_ITER] * (ncol + r)) + 10
    degen_limit = int(tols[_DEGEN])
    bland = False
    ndeg = 0
    for _ in range(maxit):
        if phase1:
            s = 0.0
            for i in range(r):
                if head[i] >= first_art:
                    s += x[head[i]]
            if s <= tols[_PHASE1]:
                return 0
        # pricing
        q = -1
        best = 0.0
        for k in range(ncol):
            if pos[k] >= 0 or not (ub[k] > lb[k]):
                continue
            score = -d[k] if atup[k] else d[k]
            if score > dtol:
                if bland:
                    q = k
                    break
                if score > best:
                    best = score
                    q = k
        if q < 0:
            return 0
        dirn = -1.0 if atup[q] else 1.0
        # ratio test
        p = -1
        theta = np.inf
        if bland:
            for i in range(r):
                alpha = dirn * T[i, q]
                k = head[i]
                t = np.inf
                if alpha > ptol and lb[k] > -np.inf:
                    t = max((x[k] - lb[k]) / alpha, 0.0)
                elif alpha < -ptol and ub[k] < np.inf:
                    t = max((ub[k] - x[k]) / (-alpha), 0.0)
                if t < theta or (t == theta and p >= 0 and k < head[p]):
                    theta = t
                    p = i
        else:
            tmax = np.inf
            for i in range(r):
                alpha = dirn * T[i, q]
                k = head[i]
                if alpha > ptol and lb[k] > -np.inf:
                    tmax = min(tmax, (x[k] - lb[k] + htol) / alpha)
                elif alpha < -ptol and ub[k] < np.inf:
                    tmax = min(tmax, (ub[k] - x[k] + htol) / (-alpha))
            amax = 0.0
            for i in range(r):
                alpha = dirn * T[i, q]
                k = head[i]
                t = np.inf
                if alpha > ptol and lb[k] > -np.inf:
                    t = max((x[k] - lb[k]) / alpha, 0.0)
                elif alpha < -ptol and ub[k] < np.inf:
                    t = max((ub[k] - x[k]) / (-alpha), 0.0)
                if t < np.inf and t <= tmax and abs(alpha) > amax:
                    amax = abs(alpha)
                    theta = t
                    p = i
        span = ub[q] - lb[q]
        if span <= theta:
            # bound flip of the entering variable
            if not (span < np.inf):
                return 1
            step = dirn * span
            for i in range(r):
                x[head[i]] -= step * T[i, q]
            if dirn > 0:
                x[q] = ub[q]
                atup[q] = True
            else:
                x[q] = lb[q]
                atup[q] = False
            ndeg = 0
            continue
        if p < 0:
            return 1
        if theta <= htol:
            ndeg += 1
            if ndeg > degen_limit:
                bland = True
        step = dirn * theta
        for i in range(r):
            x[head[i]] -= step * T[i, q]
        x[q] += step
        leave = head[p]
        if dirn * T[p, q] > 0.0:
            x[leave] = lb[leave]
            atup[leave] = False
        else:
            x[leave] = ub[leave]
            atup[leave] = True
        if leave >= first_art:
            ub[leave] = 0.0
            lb[leave] = 0.0
            x[leave] = 0.0
            atup[leave] = False
        _pivot(T, d, r, ncol, p, q)
        head[p] = q
        pos[q] = p
        pos[leave] = -1
    return 2


@njit(cache=True)
def _factor_basis(Af, head, r, LU, perm):
    for i in range(r):
        for j in range(r):
            LU[i, j] = Af[i, head[j]]
    return _lu(LU, r, perm)


@njit(cache=True)
def _basic_solution(Af, x, head, pos, r, ncol, LU, perm, rhs, xb, res, dx):
    """Basic values from the nonbasic ones: ``B xb = -N x_N`` (LU + one refinement step)."""
    for i in range(r):
        s = 0.0
        for k in range(ncol):
            if pos[k] < 0 and x[k] != 0.0:
                s -= Af[i, k] * x[k]
        rhs[i] = s
    _lu_solve(LU, perm, r, rhs, xb)
    for i in range(r):
        s = rhs[i]
        for j in range(r):
            s -= Af[i, head[j]] * xb[j]
        res[i] = s
    _lu_solve(LU, perm, r, res, dx)
    for i in range(r):
        xb[i] += dx[i]


@njit(cache=True)
def _duals(Af, cost, head, r, LU, perm, y, cb, res, dy, work):
    """Duals from ``B^T y = c_B`` (LU + one refinement step)."""
    for i in range(r):
        cb[i] = cost[head[i]]
    _lu_solve_t(LU, perm, r, cb, y, work)
    for j in range(r):
        s = cb[j]
        for i in range(r):
            s -= Af[i, head[j]] * y[i]
        res[j] = s
    _lu_solve_t(LU, perm, r, res, dy, work)
    for i in range(r):
        y[i] += dy[i]


@njit(cache=True)
def _condition(Af, head, r, LU, perm, e, col):
    """1-norm condition number of the basis matrix (explicit inverse from the LU factors)."""
    bn = 0.0
    for j in range(r):
        s = 0.0
        for i in range(r):
            s += abs(Af[i, head[j]])
        bn = max(bn, s)
    inv_n = 0.0
    for j in range(r):
        for i in range(r):
            e[i] = 0.0
        e[j] = 1.0
        _lu_solve(LU, perm, r, e, col)
        s = 0.0
        for i in range(r):
            s += abs(col[i])
        inv_n = max(inv_n, s)
    return bn * inv_n


@njit(cache=True)
def _rebuild(Af, cost, T, d, x, head, r, ncol, LU, perm, xb, e, col):
    """Tableau ``T = B^-1 Af``, basic values and reduced costs recomputed from the factors."""
    for k in range(ncol):
        for i in range(r):
            e[i] = Af[i, k]
        _lu_solve(LU, perm, r, e, col)
        for i in range(r):
            T[i, k] = col[i]
    for i in range(r):
        x[head[i]] = xb[i]
    for k in range(ncol):
        s = cost[k]
        for i in range(r):
            s -= cost[head[i]] * T[i, k]
        d[k] = s
    for i in range(r):
        d[head[i]] = 0.0


@njit(cache=True)
def _effective_box(k, m, lb, ub, elo, ehi):
    """Bounds of column k with slack boxes intersected with the range implied by the tensions."""
    if k < m:
        return lb[k], ub[k]
    j = k - m
    return max(lb[k], elo[j]), min(ub[k], ehi[j])


@njit(cache=True)
def _certify_optimal(Af, cost, x, lb, ub, head, pos, r, m, ncol, first_art, elo, ehi, tols,
                     LU, perm, rhs, xb, res, dx, y, cb, work, e, col):
    """Certificate of optimality of the current basis (see module docstring)."""
    if r > 0:
        if not _factor_basis(Af, head, r, LU, perm):
            return False
        if _condition(Af, head, r, LU, perm, e, col) > tols[_COND]:
            return False
        _basic_solution(Af, x, head, pos, r, ncol, LU, perm, rhs, xb, res, dx)
        ptol = tols[_PRIMAL]
        for i in range(r):
            k = head[i]
            v = xb[i]
            if not math.isfinite(v):
                return False
            lo_k, hi_k = lb[k], ub[k]
            if lo_k > -np.inf and v < lo_k - ptol * max(1.0, abs(lo_k)):
                return False
            if hi_k < np.inf and v > hi_k + ptol * max(1.0, abs(hi_k)):
                return False
        _duals(Af, cost, head, r, LU, perm, y, cb, res, dx, work)
        for i in range(r):
            x[head[i]] = xb[i]
    # dual bound: for every feasible x, c.x = d.x <= sum_k max(d_k l_k, d_k u_k) over the
    # (effective) box of the nonbasic columns; the value found is sum_k d_k x_k
    gap = 0.0
    for k in range(first_art):
        if pos[k] >= 0:
            continue
        dk = cost[k]
        for i in range(r):
            dk -= y[i] * Af[i, k]
        lo_k, hi_k = _effective_box(k, m, lb, ub, elo, ehi)
        term = max(dk * lo_k, dk * hi_k) - dk * x[k]
        if not math.isfinite(term):
            return False
        if term > 0.0:
            gap += term
    value = 0.0
    for i in range(m):
        value += cost[i] * x[i]
    return gap <= tols[_GAP] * max(1.0, abs(value))


@njit(cache=True)
def _certify_infeasible(Af, x, lb, ub, head, pos, r, m, first_art, elo, ehi, tols,
                        LU, perm, y, cb, res, dy, work, cost1):
    """Farkas certificate from the Phase-1 basis (see module docstring)."""
    rho = tols[_INFEAS]
    # a row whose slack box misses the range the tension box implies: no LP needed
    for j in range(r):
        k = m + j
        lo_k, hi_k = _effective_box(k, m, lb, ub, elo, ehi)
        if lo_k > hi_k + rho * max(1.0, abs(lo_k), abs(hi_k)):
            return True
    if not _factor_basis(Af, head, r, LU, perm):
        return False
    for k in range(first_art + r):
        cost1[k] = -1.0 if (k >= first_art and pos[k] >= 0) else 0.0
    _duals(Af, cost1, head, r, LU, perm, y, cb, res, dy, work)
    for i in range(r):
        if head[i] < first_art and head[i] >= m:
            y[head[i] - m] = 0.0
    gmin = 0.0
    gmax = 0.0
    scale = 0.0
    for k in range(first_art):
        ck = 0.0
        for i in range(r):
            ck += y[i] * Af[i, k]
        if ck == 0.0:
            continue
        lo_k, hi_k = _effective_box(k, m, lb, ub, elo, ehi)
        if not (math.isfinite(lo_k) and math.isfinite(hi_k)):
            return False
        a, b = ck * lo_k, ck * hi_k
        gmin += min(a, b)
        gmax += max(a, b)
        scale += abs(ck) * max(1.0, abs(lo_k), abs(hi_k))
    margin = rho * scale
    return scale > 0.0 and (gmin > margin or gmax < -margin)


@njit(cache=True)
def _solve_one(Mp, g, rows, rlo, rhi, lt, ut, ts, tols, want, tau_out,
               Af, T, d, x, lb, ub, cost, head, pos, atup, elo, ehi,
               LU, perm, rhs, xb, res, dx, y, cb, work, e, col, cost1):
    """One LP of Eq. 7 (see module docstring). Returns (kernel code, value)."""
    n = Mp.shape[0]
    m = Mp.shape[1] - 1
    r = rows.shape[0]
    first_art = m + r
    ncol = m + 2 * r
    for j in range(n):
        for i in range(m + 1):
            if not math.isfinite(Mp[j, i]):
                return K_INVALID, np.nan
    # scaled objective
    cmax = 0.0
    for i in range(m):
        cmax = max(cmax, abs(Mp[g, i]))
    gam = _pow2(cmax)
    for i in range(m):
        cost[i] = Mp[g, i] / gam
        lb[i] = lt[i]
        ub[i] = ut[i]
        if cost[i] > 0.0:
            x[i] = ut[i]
            atup[i] = True
        else:
            x[i] = lt[i]
            atup[i] = False
        pos[i] = -1
    for k in range(m, ncol):
        cost[k] = 0.0
        pos[k] = -1
        atup[k] = False
    # scaled rows, slacks, artificials
    nart = 0
    for j in range(r):
        row = rows[j]
        amax = 0.0
        for i in range(m):
            amax = max(amax, abs(Mp[row, i]))
        rho = _pow2(amax)
        v = 0.0
        ilo = 0.0
        ihi = 0.0
        for i in range(m):
            a = Mp[row, i] / rho
            Af[j, i] = a
            v += a * x[i]
            ilo += min(a * lt[i], a * ut[i])
            ihi += max(a * lt[i], a * ut[i])
        elo[j] = ilo
        ehi[j] = ihi
        bj = Mp[row, m]
        sl = m + j
        lo_s = (rlo[j] - bj) / (rho * ts) if rlo[j] > -np.inf else -np.inf
        hi_s = (rhi[j] - bj) / (rho * ts) if rhi[j] < np.inf else np.inf
        lb[sl] = lo_s
        ub[sl] = hi_s
        art = first_art + j
        for jj in range(r):
            Af[jj, sl] = 0.0
            Af[jj, art] = 0.0
        Af[j, sl] = -1.0
        if v >= lo_s and v <= hi_s:
            head[j] = sl
            pos[sl] = j
            x[sl] = v
            Af[j, art] = 1.0
            lb[art] = 0.0
            ub[art] = 0.0
            x[art] = 0.0
            for k in range(ncol):
                T[j, k] = -Af[j, k]
        else:
            bound = lo_s if v < lo_s else hi_s
            x[sl] = bound
            atup[sl] = v > hi_s
            sigma = 1.0 if bound > v else -1.0
            Af[j, art] = sigma
            lb[art] = 0.0
            ub[art] = np.inf
            x[art] = (bound - v) * sigma
            head[j] = art
            pos[art] = j
            nart += 1
            for k in range(ncol):
                T[j, k] = Af[j, k] * sigma
    # Phase 1
    if nart > 0:
        for k in range(ncol):
            cost1[k] = -1.0 if (k >= first_art and pos[k] >= 0) else 0.0
        for k in range(ncol):
            s = cost1[k]
            for i in range(r):
                s -= cost1[head[i]] * T[i, k]
            d[k] = s
        for i in range(r):
            d[head[i]] = 0.0
        feasible = False
        for attempt in range(3):
            code = _iterate(T, d, x, lb, ub, head, pos, atup, r, ncol, first_art, True, tols)
            if code != 0:
                return K_UNCERTIFIED, np.nan
            s = 0.0
            for i in range(r):
                if head[i] >= first_art:
                    s += x[head[i]]
            if s <= tols[_PHASE1]:
                feasible = True
                break
            if _certify_infeasible(Af, x, lb, ub, head, pos, r, m, first_art, elo, ehi, tols,
                                   LU, perm, y, cb, res, dx, work, cost1):
                return K_INFEASIBLE, np.nan
            if attempt == 2 or not _factor_basis(Af, head, r, LU, perm):
                return K_UNCERTIFIED, np.nan
            _basic_solution(Af, x, head, pos, r, ncol, LU, perm, rhs, xb, res, dx)
            for k in range(ncol):
                cost1[k] = -1.0 if (k >= first_art and pos[k] >= 0) else 0.0
            _rebuild(Af, cost1, T, d, x, head, r, ncol, LU, perm, xb, e, col)
        if not feasible:
            return K_UNCERTIFIED, np.nan
    # Phase 2
    for k in range(first_art, ncol):
        lb[k] = 0.0
        ub[k] = 0.0
        if pos[k] < 0:
            x[k] = 0.0
            atup[k] = False
    for k in range(ncol):
        s = cost[k]
        for i in range(r):
            s -= cost[head[i]] * T[i, k]
        d[k] = s
    for i in range(r):
        d[head[i]] = 0.0
    ok = False
    for attempt in range(3):
        code = _iterate(T, d, x, lb, ub, head, pos, atup, r, ncol, first_art, False, tols)
        if code != 0:
            return K_UNCERTIFIED, np.nan
        if _certify_optimal(Af, cost, x, lb, ub, head, pos, r, m, ncol, first_art, elo, ehi,
                            tols, LU, perm, rhs, xb, res, dx, y, cb, work, e, col):
            ok = True
            break
        if attempt == 2 or r == 0 or not _factor_basis(Af, head, r, LU, perm):
            return K_UNCERTIFIED, np.nan
        _basic_solution(Af, x, head, pos, r, ncol, LU, perm, rhs, xb, res, dx)
        _rebuild(Af, cost, T, d, x, head, r, ncol, LU, perm, xb, e, col)
    if not ok:
        return K_UNCERTIFIED, np.nan
    value = Mp[g, m]
    for i in range(m):
        t = x[i] * ts
        value += Mp[g, i] * t
        if want:
            tau_out[i] = t
    return K_OPTIMAL, value


@njit(cache=True, parallel=True)
def _solve_batch(M, g, rows, rlo, rhi, lt, ut, ts, tols, want, nchunks,
                 code, value, tau):
    P = M.shape[0]
    m = M.shape[2] - 1
    r = rows.shape[0]
    ncol = m + 2 * r
    rr = max(r, 1)
    for c in prange(nchunks):
        start = (c * P) // nchunks
        stop = ((c + 1) * P) // nchunks
        Af = np.zeros((rr, ncol))
        T = np.zeros((rr, ncol))
        d = np.zeros(ncol)
        x = np.zeros(ncol)
        lb = np.zeros(ncol)
        ub = np.zeros(ncol)
        cost = np.zeros(ncol)
        cost1 = np.zeros(ncol)
        head = np.zeros(rr, np.int64)
        pos = np.zeros(ncol, np.int64)
        atup = np.zeros(ncol, np.bool_)
        elo = np.zeros(rr)
        ehi = np.zeros(rr)
        LU = np.zeros((rr, rr))
        perm = np.zeros(rr, np.int64)
        rhs = np.zeros(rr)
        xb = np.zeros(rr)
        res = np.zeros(rr)
        dx = np.zeros(rr)
        y = np.zeros(rr)
        cb = np.zeros(rr)
        work = np.zeros(rr)
        e = np.zeros(rr)
        col = np.zeros(rr)
        for p in range(start, stop):
            k, v = _solve_one(M[p], g, rows, rlo, rhi, lt, ut, ts, tols, want, tau[p],
                              Af, T, d, x, lb, ub, cost, head, pos, atup, elo, ehi,
                              LU, perm, rhs, xb, res, dx, y, cb, work, e, col, cost1)
            code[p] = k
            value[p] = v


def solve_frame_lps(M, kind, lo, hi, t_min, t_max, want_tensions):
    """Solve the LP of Eq. 7 at every pose of a batch, each answer certified or flagged.

    Parameters
    ----------
    M : ndarray of float64, shape (P, n, m + 1)
        Wrench matrices in the direction frame, ``T.T @ W`` (Eq. 3).
    kind : ndarray of int8, shape (n,)
        :class:`cablewec.query.Kind` of each component (exactly one OBJECTIVE).
    lo, hi : ndarray of float64, shape (n,)
        Fixed value (FIXED, ``lo == hi``) or bounds (BOUNDED, +/-inf allowed) of each component.
    t_min, t_max : ndarray of float64, shape (m,)
        Tension bounds, ``0 <= t_min <= t_max``, finite.
    want_tensions : bool
        Fill ``tau`` with the optimal tensions.

    Returns
    -------
    status : ndarray of int8, shape (P,)
        :mod:`cablewec.result` codes: OPTIMAL, INFEASIBLE, INVALID_POSE (non-finite M) or, where
        not certified, SOLVER_ERROR.
    value : ndarray of float64, shape (P,)
        Maximum of the objective component; NaN unless optimal.
    tau : ndarray of float64, shape (P, m)
        Optimal tensions where optimal and ``want_tensions``; NaN elsewhere.
    certified : ndarray of bool, shape (P,)
        False where the kernel could not certify its answer: hand those poses to HiGHS.
    """
    from ..query import Kind
    from ..result import INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR

    M = np.ascontiguousarray(M, dtype=np.float64)
    kind = np.asarray(kind)
    P, n, m1 = M.shape
    m = m1 - 1
    g = int(np.flatnonzero(kind == Kind.OBJECTIVE)[0])
    rows = np.flatnonzero((kind == Kind.FIXED) | (kind == Kind.BOUNDED)).astype(np.int64)
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    rlo = np.ascontiguousarray(lo[rows])
    rhi = np.ascontiguousarray(np.where(kind[rows] == Kind.FIXED, lo[rows], hi[rows]))
    t_min = np.asarray(t_min, dtype=np.float64)
    t_max = np.asarray(t_max, dtype=np.float64)
    ts = _pow2_py(float(np.max(np.abs(t_max))) if m else 0.0)
    lt = np.ascontiguousarray(t_min / ts)
    ut = np.ascontiguousarray(t_max / ts)
    code = np.empty(P, dtype=np.int8)
    value = np.empty(P, dtype=np.float64)
    tau = np.full((P, m), np.nan)
    if P:
        nchunks = int(min(P, max(1, 8 * get_num_threads())))
        _solve_batch(M, g, rows, rlo, rhi, lt, ut, ts, tolerance_vector(),
                     bool(want_tensions), nchunks, code, value, tau)
    codes = np.array([OPTIMAL, INFEASIBLE, INVALID_POSE, SOLVER_ERROR], dtype=np.int8)
    status = codes[code]
    certified = code != K_UNCERTIFIED
    value[code != K_OPTIMAL] = np.nan
    tau[code != K_OPTIMAL] = np.nan
    return status, value, tau, certified


def _pow2_py(x: float) -> float:
    if not (x > 0.0) or not math.isfinite(x):
        return 1.0
    return math.ldexp(1.0, math.frexp(x)[1])
