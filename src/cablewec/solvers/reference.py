"""The reference solver: one HiGHS LP (``scipy.optimize.linprog``) per query, Eq. 7 as written.

This is the arbiter every engine is checked against; it is deliberately plain. In the direction
frame the rows of the wrench matrix are ``M = T.T @ W`` (Eq. 3), shape ``(n, m + 1)``, and with
``M_j = [a_j, b_j]`` (cable part, external part) the LP in the tensions is::

    max  a_G . tau + b_G                          (objective component G)
    s.t. a_j . tau = v_j - b_j                     (fixed components, rows of A)
         lo_j - b_j <= a_j . tau <= hi_j - b_j     (bounded components, rows of B and -B)
         t_min <= tau <= t_max

Each row is handed to HiGHS scaled by a power of two (exact) that brings its largest coefficient
into [0.5, 1): HiGHS drops matrix entries below 1e-9 in absolute value, which silently deleted the
torque rows of a small platform (or of a millimetre-scale robot) and gave the WEC of another LP.
The tensions are handed over in a unit (a power of two again) that brings the largest tension
bound to about 2**13: HiGHS's feasibility tolerances (``HIGHS_OPTIONS``) are absolute, and on
tensions of 1e6 N a tolerance of 1e-10 is below the rounding of the data itself -- faces met to
1e-15 relative were reported infeasible, or not solved at all (``HIGHS_TENSION_RANGES``). When
HiGHS gives up (numerical difficulties: no verdict), or reports an optimum whose tensions miss
their bounds or the components their values by more than ``REFERENCE_PRIMAL_RTOL``, the same LP
is solved once more with the tensions scaled to about 1; SOLVER_ERROR means both failed.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .. import tolerances as tol
from ..exact import exact_matvec
from ..query import Kind
from ..result import INFEASIBLE, OPTIMAL, SOLVER_ERROR


def _row_scales(A: np.ndarray) -> np.ndarray:
    """Powers of two ``(n,)`` bringing each row's largest |coefficient| into [0.5, 1) (1 for a
    zero row)."""
    big = np.max(np.abs(A), axis=1) if A.shape[1] else np.zeros(A.shape[0])
    _, e = np.frexp(big)
    return np.where(big > 0, np.ldexp(1.0, -e), 1.0)


def _tension_unit(big: float, tension_range: float) -> float:
    """The power of two that brings ``big`` (the largest tension bound) into
    ``[tension_range / 2, tension_range)`` (1 for 0)."""
    if not big > 0.0:
        return 1.0
    return float(np.ldexp(1.0, int(np.frexp(big / tension_range)[1])))


def solve_frame_lp(M: np.ndarray, kind: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                   t_min: np.ndarray, t_max: np.ndarray) -> tuple[int, float, np.ndarray | None]:
    """Solve Eq. 7 for one pose and frame with HiGHS.

    Parameters
    ----------
    M : ndarray, shape (n, m + 1)
        Wrench matrix in the direction frame.
    kind, lo, hi : ndarray, shape (n,)
        Component roles and values (see :class:`cablewec.query.Query`).
    t_min, t_max : ndarray, shape (m,)

    Returns
    -------
    status : int
        ``OPTIMAL``, ``INFEASIBLE`` or ``SOLVER_ERROR`` (codes of :mod:`cablewec.result`).
    value : float
        The maximum of the objective component (NaN unless optimal).
    tau : ndarray (m,) or None
    """
    # HiGHS failing (numerical trouble, not a verdict) on one exact scaling of the LP is retried
    # on the next; SOLVER_ERROR only if every one fails
    for scale in tol.HIGHS_TENSION_RANGES:
        status, value, tau = _solve_scaled(M, kind, lo, hi, t_min, t_max, scale)
        if status == OPTIMAL and not _meets_constraints(M, kind, lo, hi, t_min, t_max, tau):
            status, value, tau = SOLVER_ERROR, float("nan"), None
        if status != SOLVER_ERROR:
            break
    return status, value, tau


def _meets_constraints(M, kind, lo, hi, t_min, t_max, tau) -> bool:
    """Do HiGHS's tensions meet the bounds and the fixed / bounded components, to
    ``REFERENCE_PRIMAL_RTOL`` of the largest tension (rows: of the row's reach)?"""
    if tau is None or not np.all(np.isfinite(tau)):
        return False
    A, b = M[:, :-1], M[:, -1]
    tmax = float(np.max(np.maximum(np.abs(t_min), np.abs(t_max)), initial=0.0))
    eps = tol.REFERENCE_PRIMAL_RTOL
    if np.any(tau < t_min - eps * tmax) or np.any(tau > t_max + eps * tmax):
        return False
    comp = A @ tau + b
    for j in np.flatnonzero((kind == Kind.FIXED) | (kind == Kind.BOUNDED)):
        slack = eps * (float(np.max(np.abs(A[j]), initial=0.0)) * tmax + abs(b[j]))
        if (np.isfinite(lo[j]) and comp[j] < lo[j] - slack) or (
                np.isfinite(hi[j]) and comp[j] > hi[j] + slack):
            return False
    return True


def _solve_scaled(M, kind, lo, hi, t_min, t_max, tension_range):
    """One HiGHS solve of Eq. 7, tensions in the unit :func:`_tension_unit` gives."""
    A, b = M[:, :-1], M[:, -1]
    g = int(np.flatnonzero(kind == Kind.OBJECTIVE)[0])
    fixed = np.flatnonzero(kind == Kind.FIXED)
    # the tensions in a unit (a power of two: exact) that brings the largest tension bound to
    # about tension_range: HiGHS's feasibility tolerances are absolute (tolerances.py)
    tmag = np.maximum(np.abs(t_min), np.abs(t_max))
    ts = _tension_unit(float(np.max(tmag, initial=0.0)), tension_range)
    A = A * ts
    tmag = tmag / ts
    # each row (and the objective) scaled by a power of two to largest |coefficient| in
    # [0.5, 1): exact, and HiGHS drops matrix entries below 1e-9 in absolute value, which would
    # silently delete the rows of a small platform's torques
    s = _row_scales(A)
    # a right-hand side beyond what the row can reach (|row . tau| <= reach) is clipped to twice
    # the reach: the LP is the same (an equality stays infeasible, an inequality stays always or
    # never met) and HiGHS never sees a value near its infinity (1e20), which it would drop
    reach = 2.0 * (np.abs(A) @ tmag) * s + 1.0
    a_ub, b_ub = [], []
    for j in np.flatnonzero(kind == Kind.BOUNDED):
        if np.isfinite(hi[j]):
            a_ub.append(s[j] * A[j])
            b_ub.append(np.clip(s[j] * (hi[j] - b[j]), -reach[j], reach[j]))
        if np.isfinite(lo[j]):
            a_ub.append(-s[j] * A[j])
            b_ub.append(np.clip(s[j] * (b[j] - lo[j]), -reach[j], reach[j]))
    res = linprog(
        -s[g] * A[g],
        A_ub=np.array(a_ub) if a_ub else None,
        b_ub=np.array(b_ub) if b_ub else None,
        A_eq=s[fixed, None] * A[fixed] if fixed.size else None,
        b_eq=(np.clip(s[fixed] * (lo[fixed] - b[fixed]), -reach[fixed], reach[fixed])
              if fixed.size else None),
        bounds=np.column_stack([t_min, t_max]) / ts,
        method="highs",
        options=dict(tol.HIGHS_OPTIONS),
    )
    if res.status == 0:
        x = np.asarray(res.x, float)
        # the value from the tensions, correctly rounded (a plain dot product of pinned
        # tensions on a symmetric layout gives 6.7e-16 where the LP's value is exactly 0)
        value = float(exact_matvec(np.append(A[g], b[g])[None], np.append(x, 1.0))[0])
        return OPTIMAL, value, x * ts
    if res.status == 2:
        return INFEASIBLE, float("nan"), None
    return SOLVER_ERROR, float("nan"), None
