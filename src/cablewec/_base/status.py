"""Outcome and solver codes: what every answer's ``status`` and ``solver`` arrays hold.

The bottom of the pipeline: kernels, solvers, results and writers all read these codes, and
this module imports nothing of cablewec. Codes are plain ints (not an ``IntEnum``, whose numpy
lookups can swallow a Ctrl-C); :class:`Status` gives their words.
"""

from __future__ import annotations

from enum import Enum


class Status(str, Enum):  # noqa: UP042 (str(Status.X) and f-strings keep their format)
    """Outcome of one WEC evaluation.

    ``optimal``: the LP has a solution and ``value`` is its maximum. ``infeasible``: no tensions
    within bounds meet the query's constraints (an answer, not an error). ``invalid_pose``: a cable
    has zero length at this pose. ``solver_error``: the solver could not answer; no number is given.
    """

    OPTIMAL = "optimal"
    INFEASIBLE = "infeasible"
    INVALID_POSE = "invalid_pose"
    SOLVER_ERROR = "solver_error"


#: Integer codes of statuses in batch arrays: ``STATUSES[code]``.
STATUSES = (Status.OPTIMAL, Status.INFEASIBLE, Status.INVALID_POSE, Status.SOLVER_ERROR)
OPTIMAL, INFEASIBLE, INVALID_POSE, SOLVER_ERROR = range(4)

#: Integer codes of who answered, in batch arrays: ``SOLVERS[code]``.
SOLVERS = ("engine", "highs")
BY_ENGINE, BY_HIGHS = range(2)
