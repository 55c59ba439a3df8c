"""The design space of a layout search: what ``cablewec optimise`` may change, and within what.

The paper's purpose is design: "the most effective cable layout could be identified once the
geometrical features of the tasks to be executed and of the workcell were known" (section 1).
A task file's ``[design]`` table (:mod:`cablewec.io.task_file`) names the workcell:

* ``anchors``: each anchor anywhere in its own box (world frame, m) -- the frame's free space;
* ``attachments``: each attachment point anywhere in its own box (platform frame, m);
* ``topology``: which anchor each cable runs to (a permutation of the anchors; each anchor
  keeps its pulley, each cable its attachment and tension bounds);
* ``t_max``: the maximum tension of every cable (one motor size for all), in a range: the
  smallest that meets the task is sought (motor sizing).

A :class:`DesignSpec` is the table as written (boxes may be offsets from the start robot's
points); :meth:`DesignSpec.resolve` turns it, for a start robot, into a :class:`DesignSpace`
of absolute bounds. The continuous part is searched in coordinates ``u`` in ``[0, 1]^d``: one
per anchor or attachment coordinate whose box is not a single value (``x = lo + u (hi - lo)``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec.model.cable_loss import check_lose
from cablewec.model.robot import Robot

#: What a layout search may vary.
VARIABLES = ("anchors", "attachments", "topology", "t_max")
#: What it maximises: the worst relative margin over the region, or the capable fraction.
OBJECTIVES = ("margin", "capable")
#: The continuous optimisers: CMA-ES (``cma``) or scipy's differential evolution.
METHODS = ("cma", "de")
#: Topologies are enumerated when there are at most this many (``m!``), else searched.
MAX_EXHAUSTIVE_TOPOLOGIES = 100_000


@dataclass(frozen=True)
class PointBoxes:
    """Boxes for a robot's anchors or attachments, as a task file gives them.

    Attributes
    ----------
    offset : dict of str to (lo, hi), or None
        The same box for every point, relative to the start robot's point (m); axes not given
        stay fixed.
    boxes : tuple, or None
        Absolute boxes: one ``{axis: (lo, hi)}`` for all points, or one per point.
    field : str
        Where it is in the file, for messages.
    """

    offset: dict | None = None
    boxes: tuple | None = None
    field: str = "design"

    def resolve(self, points: np.ndarray, axes: tuple[str, ...], source: str | None):
        """Absolute bounds ``(m, k, 2)`` around ``points`` ``(m, k)``; a box that does not hold
        its start point is refused (the search starts from the robot given)."""
        m, k = points.shape
        lo, hi = points.copy(), points.copy()
        boxes = ([self.offset] * m if self.offset is not None
                 else list(self.boxes) * m if len(self.boxes) == 1 else list(self.boxes))
        if len(boxes) != m:
            raise CablewecError(f"expected one box per cable ({m}) or one for all, got "
                                f"{len(boxes)}", source=source, field=self.field)
        for i, box in enumerate(boxes):
            for axis, (a, b) in box.items():
                if axis not in axes:
                    raise CablewecError(f"unknown axis '{axis}': this robot's points have "
                                        f"{', '.join(axes)}", source=source,
                                        field=f"{self.field}.{axis}")
                if a > b:
                    raise CablewecError(f"min {a} > max {b}", source=source,
                                        field=f"{self.field}.{axis}")
                j = axes.index(axis)
                if self.offset is not None:
                    if not a <= 0.0 <= b:
                        raise CablewecError(
                            f"an offset box [{a:g}, {b:g}] must hold 0 (the start robot's "
                            f"point: the search starts there)", source=source,
                            field=f"{self.field}.{axis}")
                    lo[i, j], hi[i, j] = points[i, j] + a, points[i, j] + b
                else:
                    lo[i, j], hi[i, j] = a, b
                    if not a <= points[i, j] <= b:
                        raise CablewecError(
                            f"cable {i + 1}: the start robot's {axis} = {points[i, j]:g} is "
                            f"outside the box [{a:g}, {b:g}]", source=source,
                            field=f"{self.field}.{axis}")
        return np.stack([lo, hi], axis=-1)


@dataclass(frozen=True)
class DesignSpec:
    """A task file's ``[design]`` table (all optional; the command line may override).

    Attributes
    ----------
    vary : tuple of str
        Of :data:`VARIABLES`.
    objective : str
        Of :data:`OBJECTIVES`.
    lose : int
        Optimise the worst case over every set of this many lost cables.
    anchors, attachments : PointBoxes or None
    t_max : (lo, hi) or None
        The range searched for the common maximum tension (N).
    method : str
    budget : int
        Candidate evaluations of the continuous search.
    seed : int
    source : str or None
    """

    vary: tuple[str, ...] = ()
    objective: str = "margin"
    lose: int = 0
    anchors: PointBoxes | None = None
    attachments: PointBoxes | None = None
    t_max: tuple[float, float] | None = None
    method: str = "cma"
    budget: int = 400
    seed: int = 0
    source: str | None = field(default=None, compare=False)

    def resolve(self, robot: Robot) -> DesignSpace:
        """The design space around ``robot`` (the start layout)."""
        src = self.source
        for v in self.vary:
            if v not in VARIABLES:
                raise CablewecError(f"unknown design variable {v!r}: one of "
                                    f"{', '.join(VARIABLES)}", source=src, field="design.vary")
        for i, v in enumerate(self.vary):
            if v in self.vary[:i]:
                raise CablewecError(f"{v!r} is named twice", source=src, field="design.vary")
        if not self.vary:
            raise CablewecError("nothing to vary: name at least one of "
                                f"{', '.join(VARIABLES)} (design.vary or --vary)", source=src,
                                field="design.vary")
        if self.objective not in OBJECTIVES:
            raise CablewecError(f"objective must be one of {', '.join(OBJECTIVES)}, got "
                                f"{self.objective!r}", source=src, field="design.objective")
        if self.method not in METHODS:
            raise CablewecError(f"method must be one of {', '.join(METHODS)}, got "
                                f"{self.method!r}", source=src, field="design.method")
        if self.budget < 1:
            raise CablewecError(f"budget must be at least 1 evaluation, got {self.budget}",
                                source=src, field="design.budget")
        if self.seed < 0:
            raise CablewecError(f"seed must be a whole number >= 0, got {self.seed}",
                                source=src, field="design.seed")
        try:
            check_lose(self.lose, robot.m)
        except CablewecError as e:
            raise CablewecError(e.message, source=src, field="design.lose") from None
        bounds = {}
        for name, spec, pts in (("anchors", self.anchors, robot.anchors),
                                ("attachments", self.attachments, robot.attachments)):
            if name not in self.vary:
                continue
            if spec is None:
                singular = name[:-1]
                raise CablewecError(f"varying {name} needs their boxes: design.{singular}_offset"
                                    f" = {{ x = [lo, hi], ... }} or design.{singular}_box",
                                    source=src, field=f"design.{singular}_offset")
            bounds[name] = spec.resolve(np.asarray(pts), robot.axis_names, src)
        t_range = None
        if "t_max" in self.vary:
            if self.t_max is None:
                raise CablewecError("sizing t_max needs its range: design.t_max = [lo, hi] (N)",
                                    source=src, field="design.t_max")
            lo, hi = self.t_max
            if not 0 < lo <= hi:
                raise CablewecError(f"the t_max range must have 0 < lo <= hi, got [{lo}, {hi}]",
                                    source=src, field="design.t_max")
            if lo < float(np.max(robot.t_min)):
                raise CablewecError(f"the t_max range starts at {lo:g} N, below the largest "
                                    f"t_min ({float(np.max(robot.t_min)):g} N)", source=src,
                                    field="design.t_max")
            t_range = (float(lo), float(hi))
        return DesignSpace(vary=tuple(v for v in VARIABLES if v in self.vary),
                           objective=self.objective, lose=self.lose,
                           anchor_bounds=bounds.get("anchors"),
                           attachment_bounds=bounds.get("attachments"), t_max_range=t_range,
                           method=self.method, budget=int(self.budget), seed=int(self.seed))

    def with_overrides(self, **given) -> DesignSpec:
        """A copy with each entry given (not None: ``vary``, ``objective``, ``lose``,
        ``method``, ``budget``, ``seed``) in place of the table's."""
        over = {k: tuple(v) if k == "vary" else v for k, v in given.items() if v is not None}
        return dataclasses.replace(self, **over)

    def to_dict(self) -> dict:
        def boxes(b):
            if b is None:
                return None
            return ({"offset": {k: list(v) for k, v in b.offset.items()}} if b.offset is not None
                    else {"boxes": [{k: list(v) for k, v in x.items()} for x in b.boxes]})
        return {"vary": list(self.vary), "objective": self.objective, "lose": self.lose,
                "anchors": boxes(self.anchors), "attachments": boxes(self.attachments),
                "t_max": None if self.t_max is None else list(self.t_max),
                "method": self.method, "budget": self.budget, "seed": self.seed}


def task_design(task) -> DesignSpec:
    """A task's ``[design]`` table, or an empty one (everything from overrides)."""
    return task.design if task.design is not None else DesignSpec(source=task.source)


@dataclass(frozen=True, eq=False)
class DesignSpace:
    """What a search changes, in absolute bounds around a start robot.

    Attributes
    ----------
    vary : tuple of str
    objective, method : str
    lose, budget, seed : int
    anchor_bounds, attachment_bounds : ndarray, shape (m, k, 2), or None
        ``[..., 0]`` the low ends, ``[..., 1]`` the high ends (m).
    t_max_range : (lo, hi) or None
    """

    vary: tuple[str, ...]
    objective: str
    lose: int
    anchor_bounds: np.ndarray | None
    attachment_bounds: np.ndarray | None
    t_max_range: tuple[float, float] | None
    method: str = "cma"
    budget: int = 400
    seed: int = 0

    def _parts(self):
        return [b for b in (self.anchor_bounds, self.attachment_bounds) if b is not None]

    @property
    def free(self) -> np.ndarray:
        """``(d,)`` flat indices (into the concatenated anchor then attachment coordinates of
        the varied kinds) of the coordinates whose box is not one value."""
        flat = np.concatenate([b.reshape(-1, 2) for b in self._parts()]) if self._parts() \
            else np.zeros((0, 2))
        return np.flatnonzero(flat[:, 1] > flat[:, 0])

    @property
    def dimension(self) -> int:
        """Continuous coordinates searched."""
        return int(self.free.size)

    def _flat_bounds(self) -> np.ndarray:
        return np.concatenate([b.reshape(-1, 2) for b in self._parts()])[self.free]

    def _flat(self, robot: Robot) -> np.ndarray:
        """The varied kinds' coordinates of ``robot``: anchors then attachments, flat."""
        parts = [np.asarray(pts, dtype=float).ravel()
                 for pts, b in ((robot.anchors, self.anchor_bounds),
                                (robot.attachments, self.attachment_bounds)) if b is not None]
        return np.concatenate(parts)

    def coordinates(self, u) -> np.ndarray:
        """The free coordinates (m) at unit coordinates ``u`` ``(..., d)`` (clipped to
        ``[0, 1]``)."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        b = self._flat_bounds() if self.dimension else np.zeros((0, 2))
        return b[:, 0] + u * (b[:, 1] - b[:, 0])

    def encode(self, robot: Robot) -> np.ndarray:
        """``(d,)`` the robot's free coordinates in ``[0, 1]``."""
        if self.dimension == 0:
            return np.zeros(0)
        b = self._flat_bounds()
        x = self._flat(robot)[self.free]
        return np.clip((x - b[:, 0]) / (b[:, 1] - b[:, 0]), 0.0, 1.0)

    def decode(self, robot: Robot, u) -> Robot:
        """The robot with its free coordinates at ``u`` ``(d,)`` in ``[0, 1]`` (clipped)."""
        if self.dimension == 0:
            return robot
        flat = self._flat(robot)
        flat[self.free] = self.coordinates(u)
        m, k = robot.anchors.shape
        kw = {}
        at = 0
        if self.anchor_bounds is not None:
            kw["anchors"] = flat[:m * k].reshape(m, k)
            at = m * k
        if self.attachment_bounds is not None:
            kw["attachments"] = flat[at:at + m * k].reshape(m, k)
        return robot.with_layout(**kw)

    def coordinate_names(self, robot: Robot) -> list[str]:
        """Names of the free coordinates: ``a3_x`` (anchor 3, x), ``b1_z`` (attachment 1, z)."""
        names = []
        for tag, b in (("a", self.anchor_bounds), ("b", self.attachment_bounds)):
            if b is not None:
                names += [f"{tag}{i + 1}_{ax}" for i in range(robot.m) for ax in robot.axis_names]
        return [names[i] for i in self.free]
