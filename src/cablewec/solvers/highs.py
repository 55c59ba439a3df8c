"""Every HiGHS call of cablewec, in one place.

HiGHS is called through ``highspy`` (its own Python package), handed each LP exactly as
``scipy.optimize.linprog(method="highs")`` hands it (:func:`_linprog`): the same dense-to-CSC
matrix, row bounds, options and status mapping. It answers the same LP as that reference, and
the suite checks it against ``linprog`` itself (``tests/test_highs.py``). Importing
``scipy.optimize`` is a large part of every command that solves an LP (it pulls in
scipy.special, linalg and fft); ``highspy`` imports many times faster (docs/performance.md).

* :func:`solve_lp` -- the one solve: each constraint row (and the objective) scaled
  by a power of two (exact) that brings its largest coefficient into [0.5, 1), and the
  variables in a power-of-two unit. HiGHS drops matrix entries below 1e-9 in absolute value,
  which silently deleted the torque rows of a small platform (or of a millimetre-scale robot)
  and gave the answer of another LP; its feasibility tolerances are absolute, so on tensions of
  1e6 N a tolerance of 1e-10 is below the rounding of the data itself.
* :func:`solve_frame_lp` -- the reference of the WEC, Eq. 7 as written, one pose and frame;
  the arbiter every engine is checked against, deliberately plain.
* :func:`solve_pairs` -- the per-LP loop over (pose, direction) pairs: the whole batch of
  ``evaluate(..., solver="highs")`` and the cases the engine hands over.
* :func:`static_feasibility` -- is ``S tau + w_e = 0`` solvable within the tension bounds (the
  SFW's HiGHS route and the tension factor's fallback).

In the direction frame the rows of the wrench matrix are ``M = T.T @ W`` (Eq. 3), shape
``(n, m + 1)``, and with ``M_j = [a_j, b_j]`` (cable part, external part) the LP in the tensions
is::

    max  a_G . tau + b_G                          (objective component G)
    s.t. a_j . tau = v_j - b_j                     (fixed components, rows of A)
         lo_j - b_j <= a_j . tau <= hi_j - b_j     (bounded components, rows of B and -B)
         t_min <= tau <= t_max

The tensions are handed over in a unit (a power of two again) that brings the largest tension
bound to about 2**13 (``HIGHS_TENSION_RANGES``). When HiGHS gives up (numerical difficulties: no
verdict), or reports an optimum whose tensions miss their bounds or the components their values
by more than ``REFERENCE_PRIMAL_RTOL``, the same LP is solved once more with the tensions scaled
to about 1; SOLVER_ERROR means both failed.
"""

from __future__ import annotations

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.exact import exact_matvec
from cablewec._base.status import INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR
from cablewec.model.query import Kind, rotate_rows


class _Outcome:
    """What :func:`_linprog` returns: ``linprog``'s ``status`` code (0 optimal, 2 infeasible,
    anything else no verdict), ``x`` (optimal only) and HiGHS's ``message``."""

    __slots__ = ("status", "x", "message")

    def __init__(self, status: int, x, message: str):
        self.status, self.x, self.message = status, x, message


def _csc(A: np.ndarray):
    """A dense matrix ``(rows, cols)`` as CSC arrays (start, index, value) of its nonzeros, row
    indices ascending in each column: what ``scipy.sparse.csc_array(A)`` holds."""
    nz = A.T != 0
    start = np.concatenate([[0], np.cumsum(nz.sum(axis=1))]).astype(np.int32)
    index = np.nonzero(nz)[1].astype(np.int32)
    return start, index, A.T[nz]


def _linprog(c, *, bounds, A_ub=None, b_ub=None, A_eq=None, b_eq=None) -> _Outcome:
    """``min c.x`` s.t. ``A_ub x <= b_ub``, ``A_eq x = b_eq``, ``bounds[:, 0] <= x <=
    bounds[:, 1]`` by HiGHS, with ``HIGHS_OPTIONS``: the LP ``scipy.optimize.linprog(c, ...,
    method="highs")`` hands HiGHS (rows ``A_ub`` then ``A_eq`` with row bounds ``(-inf, b_ub]``
    and ``[b_eq, b_eq]``, the matrix's nonzeros column-wise, dual simplex strategy, no output),
    and its status mapping (``kOptimal`` 0; ``kInfeasible`` 2; ``kUnbounded`` 3; anything else,
    ``kModelError`` too, 4: a solver error. linprog maps ``kModelError`` to "infeasible", a
    verdict on the robot for what is a fault of the model handed to HiGHS; here it is never
    reported as an answer)."""
    import highspy

    c = np.asarray(c, float)
    n = c.size
    A = [np.reshape(np.asarray(M, float), (-1, n)) for M in (A_ub, A_eq) if M is not None]
    A = np.vstack(A) if A else np.zeros((0, n))
    b_ub = np.zeros(0) if A_ub is None else np.asarray(b_ub, float).ravel()
    b_eq = np.zeros(0) if A_eq is None else np.asarray(b_eq, float).ravel()
    inf = highspy.kHighsInf
    bounds = np.asarray(bounds, float)
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(A)) and not np.any(np.isnan(b_ub))
            and not np.any(np.isnan(b_eq)) and not np.any(np.isnan(bounds))):
        # HiGHS reads a NaN cost or matrix entry as optimal: never hand it one
        return _Outcome(4, None, "non-finite LP data (NaN or infinite coefficients)")
    lp = highspy.HighsLp()
    lp.num_col_ = n
    lp.num_row_ = A.shape[0]
    lp.col_cost_ = c
    lp.col_lower_ = np.clip(bounds[:, 0], -inf, inf)
    lp.col_upper_ = np.clip(bounds[:, 1], -inf, inf)
    lp.row_lower_ = np.concatenate([np.full(b_ub.size, -inf), b_eq])
    lp.row_upper_ = np.clip(np.concatenate([b_ub, b_eq]), -inf, inf)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.num_col_ = n
    lp.a_matrix_.num_row_ = A.shape[0]
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = _csc(A)
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("log_to_console", False)
    h.setOptionValue("simplex_strategy", 1)  # dual, as linprog sets it
    for key, val in tol.HIGHS_OPTIONS.items():
        h.setOptionValue(key, ("on" if val else "off") if key == "presolve" else val)
    if h.passModel(lp) == highspy.HighsStatus.kError:
        return _Outcome(4, None, "HiGHS refused the model")
    h.run()
    ms = h.getModelStatus()
    message = h.modelStatusToString(ms)
    if ms == highspy.HighsModelStatus.kOptimal:
        return _Outcome(0, np.array(h.getSolution().col_value, float), message)
    if ms == highspy.HighsModelStatus.kInfeasible:
        return _Outcome(2, None, message)
    if ms == highspy.HighsModelStatus.kUnbounded:
        return _Outcome(3, None, message)
    return _Outcome(4, None, message)


def solve_lp(c, *, A_ub=None, b_ub=None, A_eq=None, b_eq=None, lo, hi,
             unit_range: float = tol.HIGHS_TENSION_RANGES[0]):
    """``min c.x`` s.t. ``A_ub x <= b_ub``, ``A_eq x = b_eq``, ``lo <= x <= hi`` by HiGHS.

    Exact rescalings first: the variables in the power of two that brings the largest finite
    bound into ``[unit_range / 2, unit_range)``, each row and the objective by the power of two
    that brings its largest coefficient into [0.5, 1); a right-hand side beyond what its row can
    reach over the bounds (``|row . x| <= reach``) is clipped to twice the reach (the same LP:
    an equality stays infeasible, an inequality always or never met), so HiGHS never sees a
    value near its infinity (1e20), which it would drop.

    Returns
    -------
    status : int
        ``OPTIMAL``, ``INFEASIBLE`` or ``SOLVER_ERROR``.
    x : ndarray or None
        The solution, in the caller's units (optimal only).
    xs : ndarray or None
        The solution in HiGHS's units (``x`` divided by the variables' unit ``ts``).
    ts : float
        The variables' unit.
    """
    c = np.asarray(c, float)
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    mag = np.maximum(np.where(np.isfinite(lo), np.abs(lo), 0.0),
                     np.where(np.isfinite(hi), np.abs(hi), 0.0))
    ts = _tension_unit(float(np.max(mag, initial=0.0)), unit_range)
    reach_x = np.maximum(np.abs(lo), np.abs(hi)) / ts  # inf for an unbounded variable
    kw = {}
    for name, A, b in (("ub", A_ub, b_ub), ("eq", A_eq, b_eq)):
        if A is None or np.size(A) == 0:
            continue
        A = np.atleast_2d(np.asarray(A, float)) * ts
        s = _row_scales(A)
        finite = np.isfinite(reach_x)
        reach = 2.0 * (np.abs(A) @ np.where(finite, reach_x, 0.0)) * s + 1.0
        reach[np.any(A[:, ~finite] != 0, axis=1)] = np.inf  # an unbounded variable's row
        kw[f"A_{name}"] = s[:, None] * A
        kw[f"b_{name}"] = np.clip(s * np.asarray(b, float), -reach, reach)
    cs = c * ts
    if np.any(cs):
        cs = cs * float(_row_scales(cs[None])[0])
    res = _linprog(cs, bounds=np.column_stack([lo, hi]) / ts, **kw)
    if res.status == 0:
        xs = np.asarray(res.x, float)
        return OPTIMAL, xs * ts, xs, ts
    if res.status == 2:
        return INFEASIBLE, None, None, ts
    return SOLVER_ERROR, None, None, ts


def static_feasibility(S: np.ndarray, w_e: np.ndarray, t_min: np.ndarray,
                       t_max: np.ndarray) -> tuple[int, np.ndarray | None]:
    """Tensions with ``S tau + w_e = 0`` and ``t_min <= tau <= t_max`` (one pose): ``OPTIMAL``
    and such tensions, ``INFEASIBLE``, or ``SOLVER_ERROR``."""
    st, tau, _, _ = solve_lp(np.zeros(S.shape[1]), A_eq=S, b_eq=-np.asarray(w_e, float),
                             lo=t_min, hi=t_max)
    return st, tau


def solve_pairs(W_of, frames, query, pairs, values, status, taus=None) -> None:
    """Answer the (pose, direction) ``pairs`` with :func:`solve_frame_lp`, in place.

    ``W_of(p)`` gives pose p's wrench matrix ``(n, m + 1)`` (asked once per pose); a W holding
    NaN (a zero-length cable) gives ``INVALID_POSE``. ``values``, ``status`` ``(P, D)`` and
    ``taus`` ``(P, D, m)`` (optional) are filled at the pairs.
    """
    cache: dict[int, np.ndarray] = {}
    for p, d in pairs:
        if p not in cache:
            cache[p] = W_of(p)
        Wp = cache[p]
        if not np.all(np.isfinite(Wp)):
            status[p, d] = INVALID_POSE
            values[p, d] = np.nan
            continue
        M = rotate_rows(frames[d], Wp)  # Eq. 3, with the exact zeros of query.frame_rows
        st, val, tau = solve_frame_lp(M, query.kind, query.lo, query.hi, query.t_min,
                                      query.t_max)
        status[p, d] = st
        values[p, d] = val
        if taus is not None:
            taus[p, d] = np.nan if tau is None else tau


def reference_batch(W: np.ndarray, frames: np.ndarray, query, *, want_tensions: bool = False):
    """The per-LP HiGHS loop over wrench matrices ``(P, n, m+1)`` and frames ``(D, n, n)``:
    values ``(P, D)``, status codes ``(P, D)`` and tensions ``(P, D, m)`` or None
    (:func:`solve_pairs` on every pair; a W holding NaN gives ``invalid_pose``)."""
    P, D, m = W.shape[0], frames.shape[0], W.shape[2] - 1
    values = np.full((P, D), np.nan)
    status = np.full((P, D), INVALID_POSE, dtype=np.int8)
    tens = np.full((P, D, m), np.nan) if want_tensions else None
    solve_pairs(lambda p: W[p], frames, query, [(p, d) for p in range(P) for d in range(D)],
                values, status, tens)
    return values, status, tens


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
        Component roles and values (see :class:`cablewec.model.query.Query`).
    t_min, t_max : ndarray, shape (m,)

    Returns
    -------
    status : int
        ``OPTIMAL``, ``INFEASIBLE`` or ``SOLVER_ERROR`` (codes of
        :mod:`cablewec.evaluation.result`).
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
    """One HiGHS solve of Eq. 7 (:func:`solve_lp`), tensions in the unit that brings the
    largest bound near ``tension_range``."""
    A, b = M[:, :-1], M[:, -1]
    g = int(np.flatnonzero(kind == Kind.OBJECTIVE)[0])
    fixed = np.flatnonzero(kind == Kind.FIXED)
    a_ub, b_ub = [], []
    for j in np.flatnonzero(kind == Kind.BOUNDED):
        if np.isfinite(hi[j]):
            a_ub.append(A[j])
            b_ub.append(hi[j] - b[j])
        if np.isfinite(lo[j]):
            a_ub.append(-A[j])
            b_ub.append(b[j] - lo[j])
    status, tau, x, ts = solve_lp(
        -A[g], A_ub=np.array(a_ub) if a_ub else None, b_ub=np.array(b_ub) if b_ub else None,
        A_eq=A[fixed] if fixed.size else None, b_eq=(lo[fixed] - b[fixed]) if fixed.size else None,
        lo=t_min, hi=t_max, unit_range=tension_range)
    if status != OPTIMAL:
        return status, float("nan"), None
    # the value from the tensions, correctly rounded (a plain dot product of pinned tensions on
    # a symmetric layout gives 6.7e-16 where the LP's value is exactly 0)
    value = float(exact_matvec(np.append(A[g] * ts, b[g])[None], np.append(x, 1.0))[0])
    return OPTIMAL, value, tau
