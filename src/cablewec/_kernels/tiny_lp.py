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

* No certificate either for an optimum with a basic variable off a bound of its box by more
  than KNIFE_FLOOR but less than KNIFE_RTOL (relative to max(1, |bound|)): a vertex decided by
  rounding, where the feasible set may be (within ~1e-9) a single point or empty.
* No certificate for an optimum whose basis still holds an artificial variable (at zero): that
  row is met only as a combination of the others, to rounding -- whether the query is feasible at
  all rests on the last bits of the data.
* No certificate for a constrained row whose largest coefficient is below ROW_RTOL of the LP's
  largest: numerically a ``0 = b`` equation, whose scaled copy looks well conditioned but whose
  answer rests on rounding noise (returned uncertified at once).

When a certificate fails, the tableau is rebuilt from the LU factors and the simplex continues;
if that does not help either, the case is returned uncertified (RETRY, :mod:`.codes`): another
exact path, then HiGHS, answers.

References: the bounded-variable (upper-bounding) simplex method, G. B. Dantzig, "Upper bounds,
secondary constraints, and block triangularity in linear programming", Econometrica 23 (1955),
and Dantzig, *Linear Programming and Extensions* (1963); the ratio test with tolerances, P. M. J.
Harris, "Pivot selection methods of the Devex LP code", Mathematical Programming 5 (1973); the
anti-cycling rule, R. G. Bland, "New finite pivoting rules for the simplex method", Mathematics of
Operations Research 2 (1977).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from cablewec._kernels import chunk_count, entry
from cablewec._kernels import tolerance_vectors as tv
from cablewec._kernels.codes import INFEASIBLE, INVALID_POSE, OPTIMAL, RETRY
from cablewec._kernels.scratch import new_lp_scratch

# The compiled code passes few arrays between functions and makes no array views (each array
# argument of a call that is not inlined, and each view, costs tens of ns -- as much as a pivot):
# the problem data and the work space live in one float matrix WS and one integer matrix IW per
# thread (the fields of a :class:`~.scratch.LpScratch` bundle, unpacked once per chunk: see
# :mod:`.scratch`), indexed as WS[row, k] with the row constants below.
#
# DV (a row of WS): the tolerances (layout TINY_LP of :mod:`.tolerance_vectors`), then lt (m),
# ut (m), rlo (r), rhi (r).
_NTOL = len(tv.TINY_LP)
# WS rows (width max(ncol, len(DV)), ncol = m + 2r): vectors over the columns of the tableau ...
_D, _X, _LB, _UB, _COST, _COST1 = range(6)
# ... vectors over the rows (first r entries) ...
_ELO, _EHI, _RHS, _XB, _RES, _DX, _Y, _CB, _WORK, _E, _COL = range(6, 17)
# ... DV, then Af (r rows: the scaled [A -I Sigma]), the tableau T (r rows), LU (r rows, r columns).
_DV = 17
_AF = 18
# IW rows: basis heads (r), position in the basis of each column (-1: nonbasic), nonbasic at
# upper bound (0/1), LU row permutation (r), constrained component of each row (r), the columns
# that may enter the basis (tensions and slacks with l < u; fixed variables and artificials never
# enter, so their tableau columns are never updated).
_HEAD, _POS, _ATUP, _PERM, _ROWS, _COLS = range(6)
_NIW = 6


@njit(cache=True)
def _pow2(x):
    """The power of two in (x, 2x] for finite x > 0, else 1 (an exact scaling factor)."""
    if not (x > 0.0) or not math.isfinite(x):
        return 1.0
    _, e = math.frexp(x)
    return math.ldexp(1.0, e)


@njit(cache=True)
def _lu(WS, IW, r):
    """In-place LU with partial pivoting of the LU block, ``B[perm] = L U``. False if singular."""
    lu0 = _AF + 2 * r  # first row of the LU block
    for i in range(r):
        IW[_PERM, i] = i
    for k in range(r):
        p = k
        big = abs(WS[lu0 + k, k])
        for i in range(k + 1, r):
            if abs(WS[lu0 + i, k]) > big:
                big = abs(WS[lu0 + i, k])
                p = i
        if big == 0.0 or not math.isfinite(big):
            return False
        if p != k:
            for j in range(r):
                t = WS[lu0 + k, j]
                WS[lu0 + k, j] = WS[lu0 + p, j]
                WS[lu0 + p, j] = t
            t2 = IW[_PERM, k]
            IW[_PERM, k] = IW[_PERM, p]
            IW[_PERM, p] = t2
        piv = WS[lu0 + k, k]
        for i in range(k + 1, r):
            f = WS[lu0 + i, k] / piv
            WS[lu0 + i, k] = f
            if f != 0.0:
                for j in range(k + 1, r):
                    WS[lu0 + i, j] -= f * WS[lu0 + k, j]
    return True


@njit(cache=True, inline="always")
def _lu_solve(WS, IW, r, src, dst):
    """Solve ``B WS[dst] = WS[src]`` (first r entries) from the factors of :func:`_lu`."""
    lu0 = _AF + 2 * r  # first row of the LU block
    for i in range(r):
        s = WS[src, IW[_PERM, i]]
        for j in range(i):
            s -= WS[lu0 + i, j] * WS[dst, j]
        WS[dst, i] = s
    for i in range(r - 1, -1, -1):
        s = WS[dst, i]
        for j in range(i + 1, r):
            s -= WS[lu0 + i, j] * WS[dst, j]
        WS[dst, i] = s / WS[lu0 + i, i]


@njit(cache=True, inline="always")
def _lu_solve_t(WS, IW, r, src, dst):
    """Solve ``B^T WS[dst] = WS[src]`` from the factors of :func:`_lu` (``B[perm] = L U``)."""
    lu0 = _AF + 2 * r  # first row of the LU block
    # B^T = U^T L^T P  ->  U^T w = rhs, L^T z = w, out = P^T z
    for i in range(r):
        s = WS[src, i]
        for j in range(i):
            s -= WS[lu0 + j, i] * WS[_WORK, j]
        WS[_WORK, i] = s / WS[lu0 + i, i]
    for i in range(r - 1, -1, -1):
        s = WS[_WORK, i]
        for j in range(i + 1, r):
            s -= WS[lu0 + j, i] * WS[_WORK, j]
        WS[_WORK, i] = s
    for i in range(r):
        WS[dst, IW[_PERM, i]] = WS[_WORK, i]


@njit(cache=True, inline="always")
def _pivot(WS, IW, r, nact, p, q):
    """Pivot the tableau and the reduced-cost row on element ``(p, q)`` (enterable columns)."""
    t0 = _AF + r  # first row of the tableau
    piv = WS[t0 + p, q]
    for jj in range(nact):
        WS[t0 + p, IW[_COLS, jj]] /= piv
    WS[t0 + p, q] = 1.0
    for i in range(r):
        if i != p:
            f = WS[t0 + i, q]
            if f != 0.0:
                for jj in range(nact):
                    k = IW[_COLS, jj]
                    WS[t0 + i, k] -= f * WS[t0 + p, k]
                WS[t0 + i, q] = 0.0
    f = WS[_D, q]
    if f != 0.0:
        for jj in range(nact):
            k = IW[_COLS, jj]
            WS[_D, k] -= f * WS[t0 + p, k]
    WS[_D, q] = 0.0


@njit(cache=True)
def _iterate(WS, IW, r, nact, first_art, phase1):
    """Primal bounded simplex iterations on the tableau until optimal for the current costs.

    Returns 0 (no improving column; in Phase 1 also when the artificials reach zero),
    1 (unbounded: numerical failure) or 2 (pivot limit: numerical failure).
    """
    t0 = _AF + r  # first row of the tableau
    ptol = WS[_DV, tv.L_PIVOT]
    dtol = WS[_DV, tv.L_PRICE]
    htol = WS[_DV, tv.L_HARRIS]
    maxit = int(WS[_DV, tv.L_ITER] * (nact + 2 * r)) + 10
    degen_limit = int(WS[_DV, tv.L_DEGEN])
    bland = degen_limit < 0  # a negative limit: Bland's rule from the start
    ndeg = 0
    for _ in range(maxit):
        if phase1:
            s = 0.0
            for i in range(r):
                if IW[_HEAD, i] >= first_art:
                    s += WS[_X, IW[_HEAD, i]]
            if s <= WS[_DV, tv.L_PHASE1]:
                return 0
        # pricing
        q = -1
        best = 0.0
        for jj in range(nact):
            k = IW[_COLS, jj]
            if IW[_POS, k] >= 0:
                continue
            score = -WS[_D, k] if IW[_ATUP, k] else WS[_D, k]
            if score > dtol:
                if bland:
                    q = k
                    break
                if score > best:
                    best = score
                    q = k
        if q < 0:
            return 0
        dirn = -1.0 if IW[_ATUP, q] else 1.0
        # ratio test
        p = -1
        theta = np.inf
        if bland:
            for i in range(r):
                alpha = dirn * WS[t0 + i, q]
                k = IW[_HEAD, i]
                t = np.inf
                if alpha > ptol and WS[_LB, k] > -np.inf:
                    t = max((WS[_X, k] - WS[_LB, k]) / alpha, 0.0)
                elif alpha < -ptol and WS[_UB, k] < np.inf:
                    t = max((WS[_UB, k] - WS[_X, k]) / (-alpha), 0.0)
                if t < theta or (t == theta and p >= 0 and k < IW[_HEAD, p]):
                    theta = t
                    p = i
        else:
            tmax = np.inf
            for i in range(r):
                alpha = dirn * WS[t0 + i, q]
                k = IW[_HEAD, i]
                if alpha > ptol and WS[_LB, k] > -np.inf:
                    tmax = min(tmax, (WS[_X, k] - WS[_LB, k] + htol) / alpha)
                elif alpha < -ptol and WS[_UB, k] < np.inf:
                    tmax = min(tmax, (WS[_UB, k] - WS[_X, k] + htol) / (-alpha))
            amax = 0.0
            for i in range(r):
                alpha = dirn * WS[t0 + i, q]
                k = IW[_HEAD, i]
                t = np.inf
                if alpha > ptol and WS[_LB, k] > -np.inf:
                    t = max((WS[_X, k] - WS[_LB, k]) / alpha, 0.0)
                elif alpha < -ptol and WS[_UB, k] < np.inf:
                    t = max((WS[_UB, k] - WS[_X, k]) / (-alpha), 0.0)
                if t < np.inf and t <= tmax and abs(alpha) > amax:
                    amax = abs(alpha)
                    theta = t
                    p = i
        span = WS[_UB, q] - WS[_LB, q]
        if span <= theta:
            # bound flip of the entering variable
            if not (span < np.inf):
                return 1
            step = dirn * span
            for i in range(r):
                WS[_X, IW[_HEAD, i]] -= step * WS[t0 + i, q]
            if dirn > 0:
                WS[_X, q] = WS[_UB, q]
                IW[_ATUP, q] = 1
            else:
                WS[_X, q] = WS[_LB, q]
                IW[_ATUP, q] = 0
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
            WS[_X, IW[_HEAD, i]] -= step * WS[t0 + i, q]
        WS[_X, q] += step
        leave = IW[_HEAD, p]
        if dirn * WS[t0 + p, q] > 0.0:
            WS[_X, leave] = WS[_LB, leave]
            IW[_ATUP, leave] = 0
        else:
            WS[_X, leave] = WS[_UB, leave]
            IW[_ATUP, leave] = 1
        if leave >= first_art:
            # an artificial that leaves never comes back
            WS[_UB, leave] = 0.0
            WS[_LB, leave] = 0.0
            WS[_X, leave] = 0.0
            IW[_ATUP, leave] = 0
        _pivot(WS, IW, r, nact, p, q)
        IW[_HEAD, p] = q
        IW[_POS, q] = p
        IW[_POS, leave] = -1
    return 2


@njit(cache=True)
def _factor_basis(WS, IW, r):
    """Copy the basis columns of Af into the LU block and factor them."""
    lu0 = _AF + 2 * r  # first row of the LU block
    for i in range(r):
        for j in range(r):
            WS[lu0 + i, j] = WS[_AF + i, IW[_HEAD, j]]
    return _lu(WS, IW, r)


@njit(cache=True)
def _basic_solution(WS, IW, r, ncol):
    """Basic values from the nonbasic ones, ``B xb = -N x_N`` (LU + one refinement step)."""
    for i in range(r):
        s = 0.0
        for k in range(ncol):
            if IW[_POS, k] < 0 and WS[_X, k] != 0.0:
                s -= WS[_AF + i, k] * WS[_X, k]
        WS[_RHS, i] = s
    _refined_solve(WS, IW, r, _RHS, _XB, False)


@njit(cache=True)
def _duals(WS, IW, r, cost_row):
    """Duals from ``B^T y = c_B`` (LU + one refinement step)."""
    for i in range(r):
        WS[_CB, i] = WS[cost_row, IW[_HEAD, i]]
    _refined_solve(WS, IW, r, _CB, _Y, True)


@njit(cache=True)
def _refined_solve(WS, IW, r, src, dst, transposed):
    """Solve ``B WS[dst] = WS[src]`` (``B^T`` if ``transposed``) from the factors of :func:`_lu`,
    then one step of iterative refinement: the residual ``WS[src] - B WS[dst]`` (in ``_RES``) is
    solved for the correction (in ``_DX``), which is added."""
    if transposed:
        _lu_solve_t(WS, IW, r, src, dst)
    else:
        _lu_solve(WS, IW, r, src, dst)
    for i in range(r):
        s = WS[src, i]
        if transposed:  # row i of B^T: column i of B
            for j in range(r):
                s -= WS[_AF + j, IW[_HEAD, i]] * WS[dst, j]
        else:
            for j in range(r):
                s -= WS[_AF + i, IW[_HEAD, j]] * WS[dst, j]
        WS[_RES, i] = s
    if transposed:
        _lu_solve_t(WS, IW, r, _RES, _DX)
    else:
        _lu_solve(WS, IW, r, _RES, _DX)
    for i in range(r):
        WS[dst, i] += WS[_DX, i]


@njit(cache=True)
def _condition(WS, IW, r):
    """1-norm condition number of the basis matrix (explicit inverse from the LU factors)."""
    bn = 0.0
    for j in range(r):
        s = 0.0
        for i in range(r):
            s += abs(WS[_AF + i, IW[_HEAD, j]])
        bn = max(bn, s)
    inv_n = 0.0
    for j in range(r):
        for i in range(r):
            WS[_E, i] = 0.0
        WS[_E, j] = 1.0
        _lu_solve(WS, IW, r, _E, _COL)
        s = 0.0
        for i in range(r):
            s += abs(WS[_COL, i])
        inv_n = max(inv_n, s)
    return bn * inv_n


@njit(cache=True)
def _rebuild(WS, IW, r, nact, cost_row):
    """Tableau ``T = B^-1 Af``, basic values (from XB) and reduced costs, from the factors."""
    t0 = _AF + r  # first row of the tableau
    for jj in range(nact):
        k = IW[_COLS, jj]
        for i in range(r):
            WS[_E, i] = WS[_AF + i, k]
        _lu_solve(WS, IW, r, _E, _COL)
        for i in range(r):
            WS[t0 + i, k] = WS[_COL, i]
    for i in range(r):
        WS[_X, IW[_HEAD, i]] = WS[_XB, i]
    _reduced_costs(WS, IW, r, nact, cost_row)


@njit(cache=True, inline="always")
def _reduced_costs(WS, IW, r, nact, cost_row):
    """Reduced costs ``d = c - c_B T`` of the enterable columns from the current tableau."""
    t0 = _AF + r  # first row of the tableau
    for jj in range(nact):
        k = IW[_COLS, jj]
        s = WS[cost_row, k]
        for i in range(r):
            s -= WS[cost_row, IW[_HEAD, i]] * WS[t0 + i, k]
        WS[_D, k] = s
    for i in range(r):
        WS[_D, IW[_HEAD, i]] = 0.0


@njit(cache=True, inline="always")
def _effective_box(WS, k, m):
    """Bounds of column k, slack boxes intersected with the range the tension box implies."""
    if k < m:
        return WS[_LB, k], WS[_UB, k]
    j = k - m
    return max(WS[_LB, k], WS[_ELO, j]), min(WS[_UB, k], WS[_EHI, j])


@njit(cache=True)
def _certify_optimal(WS, IW, r, m, ncol, first_art):
    """Certificate of optimality of the current basis (see module docstring)."""
    if r > 0:
        if not _factor_basis(WS, IW, r):
            return False
        if _condition(WS, IW, r) > WS[_DV, tv.L_COND]:
            return False
        _basic_solution(WS, IW, r, ncol)
        ptol = WS[_DV, tv.L_PRIMAL]
        for i in range(r):
            k = IW[_HEAD, i]
            v = WS[_XB, i]
            if not math.isfinite(v):
                return False
            # an artificial still basic: its row is met only as a combination of the others
            # (to rounding), so feasibility itself is a knife-edge
            if k >= first_art:
                return False
            lo_k, hi_k = WS[_LB, k], WS[_UB, k]
            if lo_k > -np.inf and v < lo_k - ptol * max(1.0, abs(lo_k)):
                return False
            if hi_k < np.inf and v > hi_k + ptol * max(1.0, abs(hi_k)):
                return False
            # knife-edge guard: a basic variable off a bound of a box of positive width by
            # rounding noise only (the feasible set may be a single point, or empty)
            if hi_k > lo_k:
                if lo_k > -np.inf:
                    dl = abs(v - lo_k) / max(1.0, abs(lo_k))
                    if dl > WS[_DV, tv.L_KNIFE0] and dl < WS[_DV, tv.L_KNIFE]:
                        return False
                if hi_k < np.inf:
                    dh = abs(v - hi_k) / max(1.0, abs(hi_k))
                    if dh > WS[_DV, tv.L_KNIFE0] and dh < WS[_DV, tv.L_KNIFE]:
                        return False
        _duals(WS, IW, r, _COST)
        for i in range(r):
            WS[_X, IW[_HEAD, i]] = WS[_XB, i]
    # dual bound: for every feasible x, c.x = d.x <= sum_k max(d_k l_k, d_k u_k) over the
    # (effective) box of the nonbasic columns; the value found is sum_k d_k x_k
    gap = 0.0
    for k in range(first_art):
        if IW[_POS, k] >= 0:
            continue
        dk = WS[_COST, k]
        for i in range(r):
            dk -= WS[_Y, i] * WS[_AF + i, k]
        lo_k, hi_k = _effective_box(WS, k, m)
        term = max(dk * lo_k, dk * hi_k) - dk * WS[_X, k]
        if not math.isfinite(term):
            return False
        if term > 0.0:
            gap += term
    value = 0.0
    for i in range(m):
        value += WS[_COST, i] * WS[_X, i]
    return gap <= WS[_DV, tv.L_GAP] * max(1.0, abs(value))


@njit(cache=True)
def _certify_infeasible(WS, IW, r, m, first_art):
    """Farkas certificate from the Phase-1 basis (see module docstring)."""
    rho = WS[_DV, tv.L_INFEAS]
    # a row whose slack box misses the range the tension box implies: no LP needed
    for j in range(r):
        lo_k, hi_k = _effective_box(WS, m + j, m)
        if lo_k > hi_k + rho * max(1.0, abs(lo_k), abs(hi_k)):
            return True
    if not _factor_basis(WS, IW, r):
        return False
    for k in range(first_art + r):
        WS[_COST1, k] = -1.0 if (k >= first_art and IW[_POS, k] >= 0) else 0.0
    _duals(WS, IW, r, _COST1)
    for i in range(r):
        if IW[_HEAD, i] < first_art and IW[_HEAD, i] >= m:
            WS[_Y, IW[_HEAD, i] - m] = 0.0  # exact value of a basic slack's dual
    gmin = 0.0
    gmax = 0.0
    scale = 0.0
    for k in range(first_art):
        ck = 0.0
        for i in range(r):
            ck += WS[_Y, i] * WS[_AF + i, k]
        if ck == 0.0:
            continue
        lo_k, hi_k = _effective_box(WS, k, m)
        if not (math.isfinite(lo_k) and math.isfinite(hi_k)):
            return False
        a, b = ck * lo_k, ck * hi_k
        gmin += min(a, b)
        gmax += max(a, b)
        scale += abs(ck) * max(1.0, abs(lo_k), abs(hi_k))
    margin = rho * scale
    return scale > 0.0 and (gmin > margin or gmax < -margin)


@njit(cache=True)
def _solve_one(M, p, g, ts, WS, IW, r):
    """The LP of Eq. 7 at pose p (see module docstring). Returns (kernel code, value).

    The optimal scaled tensions are left in ``WS[_X, :m]``.
    """
    t0 = _AF + r  # first row of the tableau
    n = M.shape[1]
    m = M.shape[2] - 1
    first_art = m + r
    ncol = m + 2 * r
    for j in range(n):
        for i in range(m + 1):
            if not math.isfinite(M[p, j, i]):
                return INVALID_POSE, np.nan
    # scaled objective; tensions start at the bound it prefers
    cmax = 0.0
    for i in range(m):
        cmax = max(cmax, abs(M[p, g, i]))
    # a constrained row tiny against the LP's largest coefficient is numerically 0 = b
    amax_all = cmax
    for j in range(r):
        for i in range(m):
            amax_all = max(amax_all, abs(M[p, IW[_ROWS, j], i]))
    for j in range(r):
        amax = 0.0
        for i in range(m):
            amax = max(amax, abs(M[p, IW[_ROWS, j], i]))
        if amax > 0.0 and amax < WS[_DV, tv.L_ROWTOL] * amax_all:
            return RETRY, np.nan
    gam = _pow2(cmax)
    for i in range(m):
        WS[_COST, i] = M[p, g, i] / gam
        WS[_LB, i] = WS[_DV, _NTOL + i]
        WS[_UB, i] = WS[_DV, _NTOL + m + i]
        if WS[_COST, i] > 0.0:
            WS[_X, i] = WS[_DV, _NTOL + m + i]
            IW[_ATUP, i] = 1
        else:
            WS[_X, i] = WS[_DV, _NTOL + i]
            IW[_ATUP, i] = 0
        IW[_POS, i] = -1
    for k in range(m, ncol):
        WS[_COST, k] = 0.0
        IW[_POS, k] = -1
        IW[_ATUP, k] = 0
    # scaled rows, slacks, artificials
    nart = 0
    for j in range(r):
        row = IW[_ROWS, j]
        amax = 0.0
        for i in range(m):
            amax = max(amax, abs(M[p, row, i]))
        rho = _pow2(amax)
        v = 0.0
        ilo = 0.0
        ihi = 0.0
        for i in range(m):
            a = M[p, row, i] / rho
            WS[_AF + j, i] = a
            v += a * WS[_X, i]
            ilo += min(a * WS[_DV, _NTOL + i], a * WS[_DV, _NTOL + m + i])
            ihi += max(a * WS[_DV, _NTOL + i], a * WS[_DV, _NTOL + m + i])
        WS[_ELO, j] = ilo
        WS[_EHI, j] = ihi
        bj = M[p, row, m]
        sl = m + j
        rlo = WS[_DV, _NTOL + 2 * m + j]
        rhi = WS[_DV, _NTOL + 2 * m + r + j]
        lo_s = (rlo - bj) / (rho * ts) if rlo > -np.inf else -np.inf
        hi_s = (rhi - bj) / (rho * ts) if rhi < np.inf else np.inf
        WS[_LB, sl] = lo_s
        WS[_UB, sl] = hi_s
        art = first_art + j
        for jj in range(r):
            WS[_AF + jj, sl] = 0.0
            WS[_AF + jj, art] = 0.0
        WS[_AF + j, sl] = -1.0
        if v >= lo_s and v <= hi_s:
            IW[_HEAD, j] = sl
            IW[_POS, sl] = j
            WS[_X, sl] = v
            WS[_AF + j, art] = 1.0
            WS[_LB, art] = 0.0
            WS[_UB, art] = 0.0
            WS[_X, art] = 0.0
        else:
            bound = lo_s if v < lo_s else hi_s
            WS[_X, sl] = bound
            IW[_ATUP, sl] = 1 if v > hi_s else 0
            sigma = 1.0 if bound > v else -1.0
            WS[_AF + j, art] = sigma
            WS[_LB, art] = 0.0
            WS[_UB, art] = np.inf
            WS[_X, art] = (bound - v) * sigma
            IW[_HEAD, j] = art
            IW[_POS, art] = j
            nart += 1
    # enterable columns, and the tableau of the starting basis (diagonal: -1 or sigma)
    nact = 0
    for k in range(first_art):
        if WS[_UB, k] > WS[_LB, k]:
            IW[_COLS, nact] = k
            nact += 1
    for j in range(r):
        bjj = WS[_AF + j, IW[_HEAD, j]]
        for jj in range(nact):
            k = IW[_COLS, jj]
            WS[t0 + j, k] = WS[_AF + j, k] / bjj
    # Phase 1: minimise the sum of the artificials
    if nart > 0:
        for k in range(ncol):
            WS[_COST1, k] = -1.0 if (k >= first_art and IW[_POS, k] >= 0) else 0.0
        _reduced_costs(WS, IW, r, nact, _COST1)
        feasible = False
        for attempt in range(3):
            if _iterate(WS, IW, r, nact, first_art, True) != 0:
                return RETRY, np.nan
            s = 0.0
            for i in range(r):
                if IW[_HEAD, i] >= first_art:
                    s += WS[_X, IW[_HEAD, i]]
            if s <= WS[_DV, tv.L_PHASE1]:
                feasible = True
                break
            if _certify_infeasible(WS, IW, r, m, first_art):
                return INFEASIBLE, np.nan
            if attempt == 2 or not _factor_basis(WS, IW, r):
                return RETRY, np.nan
            _basic_solution(WS, IW, r, ncol)
            for k in range(ncol):
                WS[_COST1, k] = -1.0 if (k >= first_art and IW[_POS, k] >= 0) else 0.0
            _rebuild(WS, IW, r, nact, _COST1)
        if not feasible:
            return RETRY, np.nan
    # Phase 2: the objective, artificials held at zero
    for k in range(first_art, ncol):
        WS[_LB, k] = 0.0
        WS[_UB, k] = 0.0
        if IW[_POS, k] < 0:
            WS[_X, k] = 0.0
            IW[_ATUP, k] = 0
    _reduced_costs(WS, IW, r, nact, _COST)
    ok = False
    for attempt in range(3):
        if _iterate(WS, IW, r, nact, first_art, False) != 0:
            return RETRY, np.nan
        if _certify_optimal(WS, IW, r, m, ncol, first_art):
            ok = True
            break
        if attempt == 2 or r == 0 or not _factor_basis(WS, IW, r):
            return RETRY, np.nan
        _basic_solution(WS, IW, r, ncol)
        _rebuild(WS, IW, r, nact, _COST)
    if not ok:
        return RETRY, np.nan
    value = M[p, g, m]
    for i in range(m):
        value += M[p, g, i] * (WS[_X, i] * ts)
    return OPTIMAL, value


@entry(7, 8, 9)
@njit(cache=True, parallel=True)
def _solve_batch(M, g, rows, ts, DV, want, nchunks, code, value, tau):
    """Solve the LP at every pose of ``M (P, n, m + 1)`` into ``code, value (P,)``, ``tau (P, m)``.

    The poses are split into ``nchunks`` contiguous chunks run in parallel, each with its own
    work space; ``DV`` holds the tolerances and the scaled bounds (see the layout above).
    """
    P = M.shape[0]
    for c in prange(nchunks):
        _solve_chunk(M, g, rows, ts, DV, want, (c * P) // nchunks, ((c + 1) * P) // nchunks, code,
                     value, tau)


@njit(cache=True)
def _solve_chunk(M, g, rows, ts, DV, want, start, stop, code, value, tau):
    """Poses ``start:stop`` of :func:`_solve_batch`, in one thread's scratch space."""
    m = M.shape[2] - 1
    r = rows.shape[0]
    lp = new_lp_scratch(_AF + 3 * max(r, 1), max(m + 2 * r, DV.shape[0]), _NIW)
    WS, IW = lp.ws, lp.iw
    for j in range(r):
        IW[_ROWS, j] = rows[j]
    for j in range(DV.shape[0]):
        WS[_DV, j] = DV[j]
    for p in range(start, stop):
        k, v = _solve_one(M, p, g, ts, WS, IW, r)
        code[p] = k
        value[p] = v
        if want and k == OPTIMAL:
            for i in range(m):
                tau[p, i] = WS[_X, i] * ts


def frame_lp_codes(M, kind, lo, hi, t_min, t_max, want_tensions):
    """Solve the LP of Eq. 7 at every pose of a batch, each answer certified or flagged.

    Parameters
    ----------
    M : ndarray of float64, shape (P, n, m + 1)
        Wrench matrices in the direction frame, ``T.T @ W`` (Eq. 3).
    kind : ndarray of int8, shape (n,)
        :class:`cablewec.model.query.Kind` of each component (exactly one OBJECTIVE).
    lo, hi : ndarray of float64, shape (n,)
        Fixed value (FIXED, ``lo == hi``) or bounds (BOUNDED, +/-inf allowed) of each component.
    t_min, t_max : ndarray of float64, shape (m,)
        Tension bounds, ``0 <= t_min <= t_max``, finite.
    want_tensions : bool
        Fill ``tau`` with the optimal tensions.

    Returns
    -------
    code : ndarray of int8, shape (P,)
        :mod:`.codes`: OPTIMAL, INFEASIBLE, INVALID_POSE (non-finite M) or, where the kernel
        could not certify its answer, RETRY (another exact path, then HiGHS, must answer).
    value : ndarray of float64, shape (P,)
        Maximum of the objective component; NaN unless optimal.
    tau : ndarray of float64, shape (P, m)
        Optimal tensions where optimal and ``want_tensions``; NaN elsewhere.
    """
    from cablewec.model.query import Kind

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
        DV = np.concatenate([tv.tolerance_vector(tv.TINY_LP), lt, ut, rlo, rhi])
        _solve_batch(M, g, rows, ts, DV, bool(want_tensions), chunk_count(P), code, value, tau)
    value[code != OPTIMAL] = np.nan
    tau[code != OPTIMAL] = np.nan
    return code, value, tau


def _pow2_py(x: float) -> float:
    if not (x > 0.0) or not math.isfinite(x):
        return 1.0
    return math.ldexp(1.0, math.frexp(x)[1])
