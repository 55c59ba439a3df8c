"""Results: a frozen dataclass per pose (:class:`WecResult`) and per batch (:class:`WecBatch`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from cablewec._base.views import Labelled, provided

if TYPE_CHECKING:
    from cablewec.model.query import Query
    from cablewec.model.robot import Robot


from cablewec._base.status import (  # noqa: E402,F401 (the codes live at the bottom; re-exported here)
    BY_ENGINE,
    BY_HIGHS,
    INFEASIBLE,
    INVALID_POSE,
    OPTIMAL,
    SOLVER_ERROR,
    SOLVERS,
    STATUSES,
    Status,
)

#: Order of the statuses in a worst case (:func:`worst_of`): a definite failure first, then a
#: pose at which the robot is not defined, then a case no solver could answer, then a number.
WORST_ORDER = (INFEASIBLE, INVALID_POSE, SOLVER_ERROR, OPTIMAL)


def worst_of(values: np.ndarray, status: np.ndarray):
    """The worst case along the first axis of ``values`` / ``status`` ``(S, ...)``.

    The worst candidate is the first (lowest index) whose status comes first in
    :data:`WORST_ORDER`; when every candidate is optimal, the first whose value is within
    ``WORST_TIE_RTOL`` / ``WORST_TIE_ATOL`` of the smallest value (so that candidates equal to
    the solvers' accuracy resolve to the lowest index, whoever answered).

    Parameters
    ----------
    values : ndarray, shape (S, ...)
        NaN where not optimal.
    status : ndarray of int8, shape (S, ...)

    Returns
    -------
    value : ndarray, shape (...)
        The smallest value where every candidate is optimal, else NaN.
    status : ndarray of int8, shape (...)
    index : ndarray of int, shape (...)
        The worst candidate.

    Examples
    --------
    >>> v = np.array([[3.0, 1.0], [2.0, np.nan], [2.0 + 1e-12, 0.5]])
    >>> s = np.array([[OPTIMAL, OPTIMAL], [OPTIMAL, INFEASIBLE], [OPTIMAL, OPTIMAL]], np.int8)
    >>> val, st, idx = worst_of(v, s)
    >>> val.tolist(), st.tolist(), idx.tolist()
    ([2.0, nan], [0, 1], [1, 1])
    """
    from cablewec._base import tolerances as tol

    values = np.asarray(values, float)
    status = np.asarray(status, np.int8)
    rank_of = np.empty(len(STATUSES), np.int8)
    rank_of[list(WORST_ORDER)] = np.arange(len(WORST_ORDER))
    rank = rank_of[status]
    worst_rank = rank.min(axis=0)
    all_ok = worst_rank == rank_of[OPTIMAL]
    ok_vals = np.where(status == OPTIMAL, values, np.inf)
    vmin = ok_vals.min(axis=0)
    band = np.maximum(tol.WORST_TIE_ATOL, tol.WORST_TIE_RTOL * np.abs(vmin))
    chosen = np.where(all_ok, ok_vals <= vmin + band, rank == worst_rank)
    index = np.argmax(chosen, axis=0)
    worst_status = np.asarray(WORST_ORDER, np.int8)[worst_rank]
    return np.where(all_ok, vmin, np.nan), worst_status, index


def _list(a):
    return None if a is None else np.asarray(a, float).tolist()


@dataclass(frozen=True)
class WecResult(Labelled):
    """The WEC at one pose for one query.

    Attributes
    ----------
    status : Status
    value : float or None
        The WEC (N for a force, N·m for a torque); None unless ``status`` is optimal.
    tensions : ndarray (m,) or None
        Cable tensions that achieve it (one optimal solution; several may exist); a lost
        cable (``lost``) carries 0.
    wrench : ndarray (n,) or None
        Total wrench ``W [tau; 1]`` on the platform at those tensions, world axes.
    components : ndarray (n,) or None
        The same wrench in the direction frame (``names`` order).
    pose : ndarray (pose_dim,)
        The pose, angles in degrees.
    rank : int
        Numerical rank of the structure matrix S at the pose. ``singular`` is
        ``rank < min(n, m)``: the pose loses rank that the cable count could give (a robot with
        fewer cables than dofs, ``m < n``, is underactuated, not singular).
    solver : str
        ``"highs"`` (reference) or ``"engine"``.
    query : dict
        The query echoed back (:meth:`Query.to_dict`).
    robot : Robot or None
        The robot (for :meth:`plot`, and the world axis names of :meth:`to_xarray`).
    query_object : Query or None
        The query itself (for :meth:`plot`).
    lost : tuple of int or None
        With cable failure (``wec(..., lose=K)``): the lost cables (1-based) of the worst case
        over every set of K (:mod:`cablewec.model.cable_loss`); ``to_dict()`` then has ``lost``.
    """

    status: Status
    value: float | None
    tensions: np.ndarray | None
    wrench: np.ndarray | None
    components: np.ndarray | None
    objective: str
    unit: str
    names: tuple[str, ...]
    pose: np.ndarray
    rank: int
    n: int
    m: int
    solver: str
    query: dict = field(repr=False)
    robot: Robot | None = field(default=None, repr=False, compare=False)
    query_object: Query | None = field(default=None, repr=False, compare=False)
    lost: tuple[int, ...] | None = None

    @property
    def cables_left(self) -> int:
        """Cables that pull: ``m`` less the lost ones (``--lose``)."""
        return self.m - (len(self.lost) if self.lost else 0)

    @property
    def singular(self) -> bool:
        return self.rank < min(self.n, self.cables_left)

    @property
    def underactuated(self) -> bool:
        return self.cables_left < self.n

    def to_dict(self) -> dict:
        return {
            "status": self.status.value,
            "value": None if self.value is None else float(self.value),
            "unit": self.unit,
            "objective": self.objective,
            "tensions": _list(self.tensions),
            "wrench": _list(self.wrench),
            "components": (None if self.components is None
                           else dict(zip(self.names, _list(self.components), strict=True))),
            "pose": _list(self.pose),
            "rank": int(self.rank),
            "singular": bool(self.singular),
            "underactuated": bool(self.underactuated),
            "solver": self.solver,
            "query": self.query,
            **({} if self.lost is None else {"lost": list(self.lost)}),
        }

    def to_xarray(self):
        """The result as an :class:`xarray.Dataset` (:func:`cablewec.io.labelled.point_dataset`):
        ``wec``, ``status`` (text), ``tensions`` / ``t_min`` / ``t_max`` over ``cable`` (m,),
        ``components`` over ``component`` (n,), ``wrench`` over ``wrench_axis`` (n,); with
        cable failure ``lost`` over ``lost_cable`` (1-based, as ``to_dict()["lost"]``); the pose
        (degrees) and the query in the attributes."""
        point_dataset = provided("point_dataset")

        return point_dataset(self)

    def to_pandas(self):
        """One row per cable (``cable`` 1..m): ``tensions``, ``t_min``, ``t_max`` (N); ``attrs``
        hold ``wec``, ``status``, (with cable failure) ``lost`` and those of
        :meth:`to_xarray`."""
        frame = provided("frame")

        df = frame(self.to_xarray(), ["tensions", "t_min", "t_max"])
        df.attrs = {"wec": self.value, "status": self.status.value,
                    **({} if self.lost is None else {"lost": list(self.lost)}), **df.attrs}
        return df

    def plot(self, *, workspace=None):
        """The figure of ``cablewec plot point``: the robot at the pose, each cable's tension as
        an arrow, the WEC as an arrow (force) or arc (torque).

        Parameters
        ----------
        workspace : Workspace, optional
            Draw its outline too (``plot point -w``; planar robots).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from cablewec._base.errors import CablewecError
        draw_point, make_figure = provided("draw_point", "make_figure")

        if self.robot is None or self.query_object is None:
            raise CablewecError("this result carries no robot and query to draw (compute it "
                                "with cablewec.wec)", field="result")
        if workspace is not None:
            provided("check_workspace")(workspace)  # a class above this layer: checked there
        r = self.robot
        pose = np.array(self.pose, float)
        pose[r.dim:] = np.radians(pose[r.dim:])
        outlines = workspace
        return make_figure(lambda fig: draw_point(fig, r, pose, self.query_object, self,
                                                  outlines=outlines))


@dataclass(frozen=True)
class WecBatch:
    """The WEC of one query over poses ``(P,)`` and directions ``(D,)``.

    Attributes
    ----------
    values : ndarray, shape (P, D)
        WEC values; NaN where the status is not optimal.
    status : ndarray of int8, shape (P, D)
        Status codes, ``STATUSES[code]``.
    solver : ndarray of int8, shape (P, D)
        Who answered, ``SOLVERS[code]`` (the engine, or HiGHS where the engine handed over).
    poses : ndarray, shape (P, pose_dim)
        Poses, angles in radians.
    frames : ndarray, shape (D, n, n)
        Direction frames.
    tensions : ndarray, shape (P, D, m), optional
        Optimal tensions (NaN where not optimal), when requested; lost cables carry 0.
    seconds : float
        Wall time of the evaluation.
    lost : ndarray of int, shape (P, D, K), optional
        With cable failure (``evaluate(..., lose=K)``): the lost cables (1-based) of the worst
        set at each pose and direction (:mod:`cablewec.model.cable_loss`).
    """

    values: np.ndarray
    status: np.ndarray
    solver: np.ndarray
    poses: np.ndarray
    frames: np.ndarray
    unit: str
    tensions: np.ndarray | None = None
    seconds: float = 0.0
    lost: np.ndarray | None = None

    @property
    def feasible(self) -> np.ndarray:
        return self.status == OPTIMAL

    def to_dict(self) -> dict:
        summary = BatchSummary(directions=int(self.values.shape[1]))
        summary.add(self.values, self.status, self.solver)
        return summary.to_dict(self.unit, self.seconds)


@dataclass
class BatchSummary:
    """Counts, min, max and mean of WEC results, accumulated chunk by chunk.

    A map that writes no file streams its chunks through one of these and keeps no per-pose
    array, so its memory does not grow with the grid. The mean is the exactly rounded sum
    (``math.fsum``) of the chunks' sums over the count: the same for the same chunks whether or
    not the values are kept.
    """

    directions: int = 1
    count: int = 0
    status_counts: np.ndarray = field(default_factory=lambda: np.zeros(len(STATUSES), np.int64))
    minimum: float = math.inf
    maximum: float = -math.inf
    sums: list = field(default_factory=list)
    feasible: int = 0
    by_highs: int = 0

    def add(self, values: np.ndarray, status: np.ndarray, solver: np.ndarray) -> None:
        """Add a chunk: values, status and solver codes of one shape."""
        ok = status == OPTIMAL
        v = values[ok]
        self.count += int(values.size)
        self.status_counts += np.bincount(status.ravel().astype(np.int64),
                                          minlength=len(STATUSES))[:len(STATUSES)]
        if v.size:
            self.minimum = min(self.minimum, float(v.min()))
            self.maximum = max(self.maximum, float(v.max()))
            self.sums.append(float(np.sum(v)))
        self.feasible += int(v.size)
        self.by_highs += int(np.sum(solver == BY_HIGHS))

    def to_dict(self, unit: str, seconds: float = 0.0) -> dict:
        f = self.feasible
        return {
            "count": int(self.count),
            "poses": int(self.count // max(1, self.directions)),
            "directions": int(self.directions),
            "feasible": int(f),
            "status_counts": {s.value: int(self.status_counts[i])
                              for i, s in enumerate(STATUSES)},
            "min": self.minimum if f else None,
            "max": self.maximum if f else None,
            "mean": math.fsum(self.sums) / f if f else None,
            "unit": unit,
            "by_highs": int(self.by_highs),
            "seconds": float(seconds),
        }
