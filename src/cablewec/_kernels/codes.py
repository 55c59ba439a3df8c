"""The outcome codes of every compiled kernel, and their one mapping to result statuses.

Each kernel (:mod:`.zonotope`, :mod:`.planar`, :mod:`.tiny_lp`, :mod:`.sections`) writes one of
these codes per answer into an int8 array; :func:`status_of` turns them into
:mod:`cablewec._base.status` codes. The compiled code reads them as module-level integers
(numba freezes them at compile time), so they are numbered once, here. numba keys a cached
kernel on its own source file only: after renumbering, clear the ``__pycache__`` numba caches.

* OPTIMAL -- the value is certified (and so are the tensions, where given): status optimal.
* INFEASIBLE -- certified: no tensions within bounds meet the query: status infeasible.
* INVALID_POSE -- the wrench matrix is not finite (a cable of zero length): invalid_pose.
* HANDOFF -- borderline or degenerate (the line touching Z, grazing a facet, Z flat): HiGHS
  decides.
* RETRY -- not answerable on this path but not borderline (a facet's tensions not recoverable,
  a simplex answer not certified): another exact path may try, then HiGHS.
* GENERIC -- internal to the zonotope kernel: the basis-coordinate selection defers to the
  generic facet set.
* ERROR -- ill-conditioned, no number (the extremes over all directions): solver_error.
* REDUCED -- Z is flat at this pose (rank S < n): the caller's reduced path answers.

The codes without a status map to :data:`UNANSWERED`: the caller gets the answer elsewhere.
"""

from __future__ import annotations

import numpy as np

from cablewec._base import status

OPTIMAL, INFEASIBLE, INVALID_POSE, HANDOFF, RETRY, GENERIC, ERROR, REDUCED = range(8)

#: Status of a code the kernel did not answer (see above).
UNANSWERED = -1


def _status_table() -> np.ndarray:
    table = np.full(8, UNANSWERED, dtype=np.int8)
    table[OPTIMAL] = status.OPTIMAL
    table[INFEASIBLE] = status.INFEASIBLE
    table[INVALID_POSE] = status.INVALID_POSE
    table[ERROR] = status.SOLVER_ERROR
    return table


_STATUS = _status_table()


def status_of(codes, unanswered: int = UNANSWERED):
    """:mod:`cablewec._base.status` codes (int8) of kernel ``codes`` (an array or one code);
    the codes the kernel did not answer get ``unanswered``."""
    out = _STATUS[codes]
    if unanswered != UNANSWERED:
        out = np.where(out == UNANSWERED, np.int8(unanswered), out)
    return out
