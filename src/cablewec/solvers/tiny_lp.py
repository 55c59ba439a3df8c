"""The exact tiny-LP solver of Eq. 7: a batched bounded-variable simplex, each answer certified.

For every pose of a batch, in the direction frame (``M = T.T @ W``, Eq. 3), it solves::

    max  a_g . tau + b_g
    s.t. a_j . tau = lo_j - b_j                  (fixed components, rows of A)
         lo_j - b_j <= a_j . tau <= hi_j - b_j   (bounded components, rows of B)
         t_min <= tau <= t_max

the LP of Eq. 7, with ``M_j = [a_j, b_j]``. The kernel (:mod:`cablewec._kernels.tiny_lp`) returns
with each answer whether it could certify it -- an optimum by a recomputed, well-conditioned,
primal- and dual-feasible basis, an infeasibility by a Farkas vector with a clear margin. Where it
could not (``certified`` False) the caller must ask HiGHS (:mod:`cablewec.solvers.highs`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.status import SOLVER_ERROR, STATUSES
from cablewec._kernels.codes import RETRY, status_of
from cablewec._kernels.tiny_lp import frame_lp_codes
from cablewec.model.query import Kind, Query


@dataclass(frozen=True)
class TinyLpBatch:
    """Answers of :func:`solve_tiny_lps` for ``P`` poses (unpacks as a 4-tuple, in this order).

    Attributes
    ----------
    status : ndarray of int8, shape (P,)
        :mod:`cablewec.evaluation.result` codes: OPTIMAL, INFEASIBLE, INVALID_POSE (M not finite) or
        SOLVER_ERROR where not certified.
    values : ndarray, shape (P,)
        The maximum of the objective component; NaN unless optimal.
    tensions : ndarray, shape (P, m), or None
        Optimal tensions (NaN unless optimal), when requested.
    certified : ndarray of bool, shape (P,)
        False where the kernel could not certify its answer: solve those with HiGHS.
    """

    status: np.ndarray
    values: np.ndarray
    tensions: np.ndarray | None
    certified: np.ndarray

    def __iter__(self):
        return iter((self.status, self.values, self.tensions, self.certified))

    def to_dict(self) -> dict:
        return {
            "count": int(self.status.size),
            "status_counts": {s.value: int(np.sum(self.status == i))
                              for i, s in enumerate(STATUSES)},
            "uncertified": int(np.sum(~self.certified)),
        }


def solve_tiny_lps(M, query: Query, *, want_tensions: bool = False) -> TinyLpBatch:
    """Solve Eq. 7 at every pose with the certified tiny-LP simplex.

    Parameters
    ----------
    M : array_like, shape (P, n, m + 1)
        Wrench matrices in the query's direction frame (:func:`cablewec.model.query.frame_rows`).
        Poses whose M is not finite get status INVALID_POSE.
    query : Query
        Its component kinds, values and bounds, and tension bounds, are used (not its frame: M is
        already in the frame).
    want_tensions : bool
        Also return the optimal tensions.

    Returns
    -------
    TinyLpBatch
        ``status, values, tensions, certified = solve_tiny_lps(...)`` also works.

    Raises
    ------
    CablewecError
        If M is not a real array of shape ``(P, n, m + 1)`` matching the query.
    """
    if not isinstance(query, Query):
        raise CablewecError(f"query must be a Query (see make_query), got {type(query).__name__}",
                            field="query")
    n, m = len(query.kind), len(query.t_min)
    arr = np.asarray(M)
    if arr.dtype.kind not in "fiub":
        raise CablewecError(f"M must hold real numbers, got dtype {arr.dtype}", field="M")
    if arr.ndim != 3 or arr.shape[1:] != (n, m + 1):
        raise CablewecError(f"M must have shape (P, {n}, {m + 1}) for this query, got "
                            f"{arr.shape}", field="M")
    kind = np.asarray(query.kind, dtype=np.int8)
    if np.sum(kind == Kind.OBJECTIVE) != 1:
        raise CablewecError("the query must have exactly one objective component", field="query")
    code, values, tau = frame_lp_codes(
        np.ascontiguousarray(arr, dtype=np.float64), kind,
        np.asarray(query.lo, dtype=np.float64), np.asarray(query.hi, dtype=np.float64),
        np.asarray(query.t_min, dtype=np.float64), np.asarray(query.t_max, dtype=np.float64),
        bool(want_tensions))
    return TinyLpBatch(status=status_of(code, unanswered=SOLVER_ERROR), values=values,
                       tensions=tau if want_tensions else None, certified=code != RETRY)
