"""Cable failure: the WEC when any K cables are lost (issue 13; the paper names cable-failure
recovery as a use of the WEC, section 1).

Losing the cables of a set L removes their columns from the structure matrix (Eq. 1) and from
the wrench matrix ``W = [S w_e]`` (Eq. 2), and their tension bounds from the LP of Eq. 7: the
query is the same (the same frame, fixed, bounded and free components) over the cables left. The
rule ``k <= min(n - 1, m - 1)`` (after Eq. 7) is checked for the intact robot only: it keeps a
*query* meaningful, while a robot left with fewer cables than it needs simply cannot meet it
(``infeasible``), which is the answer a fault-tolerance study wants.

The **worst case** over every set of K cables (``C(m, K)`` sets, in lexicographic order
``(1, 2), (1, 3), ...``) is, at each pose and direction
(:func:`cablewec.evaluation.result.worst_of`):

* the first set, in that order, that makes the query infeasible (then invalid_pose, then
  solver_error), if any: its status, no value;
* else the smallest WEC over the sets, with the first set whose WEC is within
  ``WORST_TIE_RTOL`` / ``WORST_TIE_ATOL`` of it (ties go to the lowest set, whoever answered).

The robot with its cables removed is an ordinary :class:`~cablewec.model.robot.Robot` (the engine
and
HiGHS treat its cable count as any other: fewer cables than dofs, or a rank-deficient S, are
handed to the simplex and HiGHS as for any robot), built by :func:`without_cables`.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec.model.query import Query
from cablewec.model.robot import Robot

#: The largest number of cables a study may lose (``--lose``).
MAX_LOSE = 2
#: A robot keeps at least this many cables (a :class:`Robot` has at least 2).
MIN_CABLES_LEFT = 2


def check_lose(lose, m: int) -> int:
    """``lose`` as an int, 0 (no failure) or 1 .. :data:`MAX_LOSE`, leaving at least
    :data:`MIN_CABLES_LEFT` of the ``m`` cables."""
    if isinstance(lose, bool) or not isinstance(lose, int | np.integer):
        raise CablewecError(f"the number of cables lost must be a whole number, got {lose!r}",
                            field="lose")
    k = int(lose)
    if k < 0 or k > MAX_LOSE:
        raise CablewecError(f"the number of cables lost must be 0 to {MAX_LOSE}, got {k}",
                            field="lose")
    if k and m - k < MIN_CABLES_LEFT:
        raise CablewecError(f"losing {k} of {m} cables leaves {m - k}; a robot keeps at least "
                            f"{MIN_CABLES_LEFT}", field="lose")
    if math.comb(m, k) > tol.MAX_LOST_SETS:
        raise CablewecError(f"losing {k} of {m} cables is C({m}, {k}) = {math.comb(m, k)} sets, "
                            f"more than the {tol.MAX_LOST_SETS} a study evaluates (each is a "
                            f"whole evaluation): lose fewer cables", field="lose")
    return k


def lost_sets(m: int, lose: int) -> np.ndarray:
    """Every set of ``lose`` of ``m`` cables, 0-based, lexicographic: ``(C(m, lose), lose)``.

    >>> lost_sets(4, 2).tolist()
    [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
    """
    k = check_lose(lose, m)
    combos = list(itertools.combinations(range(m), k))
    return np.array(combos, dtype=np.int64).reshape(math.comb(m, k), k)


def without_cables(robot: Robot, lost) -> Robot:
    """The robot with the cables ``lost`` (0-based indices) removed; the rest in their order."""
    keep = np.setdiff1d(np.arange(robot.m), np.asarray(lost, dtype=np.int64))
    return robot.select_cables(keep)


def query_without(query: Query, lost) -> Query:
    """The same query over the cables left: the tension bounds of ``lost`` (0-based) removed.

    Built directly, not by :func:`cablewec.model.query.make_query`: the k-rule of Eq. 7 was checked
    for the intact robot (see the module docstring).
    """
    keep = np.setdiff1d(np.arange(query.t_min.size), np.asarray(lost, dtype=np.int64))
    t_min, t_max = query.t_min[keep].copy(), query.t_max[keep].copy()
    for a in (t_min, t_max):
        a.setflags(write=False)
    return dataclasses.replace(query, t_min=t_min, t_max=t_max)


def set_labels(lost: np.ndarray) -> np.ndarray:
    """Lost sets ``(..., K)`` (1-based) as text ``"3"`` / ``"2 5"``, shape ``(...)``."""
    lost = np.asarray(lost)
    flat = lost.reshape(-1, lost.shape[-1])
    out = np.array([" ".join(str(int(c)) for c in row) for row in flat], dtype=str)
    return out.reshape(lost.shape[:-1])


def set_counts(lost: np.ndarray) -> list[dict]:
    """How often each set is the worst: ``[{"lost": [2, 5], "count": 120}, ...]`` for lost sets
    ``(..., K)`` (1-based), the most frequent first (ties: lexicographic)."""
    lost = np.asarray(lost).reshape(-1, np.asarray(lost).shape[-1])
    if lost.shape[0] == 0:
        return []
    sets, counts = np.unique(lost, axis=0, return_counts=True)
    order = sorted(range(len(sets)), key=lambda i: (-counts[i], sets[i].tolist()))
    return [{"lost": sets[i].tolist(), "count": int(counts[i])} for i in order]


def merge_counts(a: list[dict], b: list[dict]) -> list[dict]:
    """Two :func:`set_counts` summed (chunk by chunk), in the same order."""
    total: dict[tuple, int] = {}
    for row in (*a, *b):
        key = tuple(row["lost"])
        total[key] = total.get(key, 0) + row["count"]
    order = sorted(total, key=lambda k: (-total[k], list(k)))
    return [{"lost": list(k), "count": total[k]} for k in order]
