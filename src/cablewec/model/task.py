"""A task: where the robot must work and what it must be able to exert there (issue 13).

A :class:`Task` is a region -- grid axes, a poses CSV file, or both, at one or more platform
orientations -- and a list of :class:`Requirement` s. Each requirement is a WEC query (Eq. 7:
objective force or torque, fixed / bounded / free components as on the command line) over a
set of directions, with a required minimum:

* ``"+x"``, ``"rz:-90"``, ``"1,0,0"`` ... or a list of them: the smallest WEC over those
  directions, each direction's frame completed by the rule of :mod:`cablewec.model.direction`;
* ``"all"``: the exact minimum over every direction (:func:`cablewec.solvers.extremes.min_wec`,
  the distance from 0 to the nearest facet of the available wrench set's section -- the
  minimum guaranteed force of the paper's Fig. 4b), no sampling;
* ``"plane:xy"`` (``xz``, ``yz``; spatial robots): the exact minimum over every direction in
  that world plane (a great circle: the section of Z by the plane,
  ``min_wec(..., plane="xy")``).

``all`` and ``plane:`` are exact for the paper's form of the query only -- every component but
the objective fixed at 0 -- because only then is the WEC along d the radial function of one
section of Z whatever d is; a requirement that fixes a component at another value, bounds it or
frees it must list its directions.

The task is checked against a robot by :func:`cablewec.analyses.check.check`; the file format is
read by :mod:`cablewec.io.task_file`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec.model.query_spec import QueryOptions
from cablewec.model.robot import Robot

#: The direction sets a requirement may name besides explicit directions.
ALL = "all"
PLANE_PREFIX = "plane:"


@dataclass(frozen=True)
class Requirement:
    """One requirement: a WEC query over a set of directions and its required minimum.

    Attributes
    ----------
    name : str
    objective : {"force", "torque"}
    directions : str or tuple
        ``"all"``, ``"plane:xy"`` / ``"plane:xz"`` / ``"plane:yz"``, or a tuple of directions
        as ``--direction`` reads them (text, or a vector as a tuple of numbers).
    minimum : float
        The required WEC, N (force) or N·m (torque).
    options : QueryOptions
        fix / bound / free / tension / external_wrench, as on the command line (no direction).
    field : str
        Where it is in its file (``requirement[2]``), for messages.
    """

    name: str
    objective: str
    directions: str | tuple
    minimum: float
    options: QueryOptions = QueryOptions()
    field: str = "requirement"

    @property
    def mode(self) -> str:
        """``"all"``, ``"plane"`` or ``"list"``."""
        if self.directions == ALL:
            return "all"
        if isinstance(self.directions, str) and self.directions.startswith(PLANE_PREFIX):
            return "plane"
        return "list"

    @property
    def plane(self) -> str | None:
        return self.directions[len(PLANE_PREFIX):] if self.mode == "plane" else None

    @property
    def unit(self) -> str:
        return "N" if self.objective == "force" else "N·m"

    def query(self, robot: Robot, direction=None, *, source: str | None = None):
        """The :class:`~cablewec.model.query.Query` for ``robot`` along ``direction`` (default: the
        first listed, or +x for ``all`` / ``plane``); errors name this requirement's field."""
        opts = QueryOptions(direction=direction, torque=self.objective == "torque",
                            fix=self.options.fix, bound=self.options.bound,
                            free=self.options.free, tension=self.options.tension,
                            external_wrench=self.options.external_wrench)
        try:
            return opts.query(robot)
        except CablewecError as e:
            # "query": the k-rule of Eq. 7, about the requirement as a whole
            sub = {"direction": "directions", "query": None}.get(e.field or "", e.field)
            raise CablewecError(f"{self.name!r}: {e.message}", source=source,
                                field=f"{self.field}.{sub}" if sub else self.field) from None

    def directions_text(self) -> str | list:
        """The directions as the file gave them (for output)."""
        if isinstance(self.directions, str):
            return self.directions
        if len(self.directions) == 1 and isinstance(self.directions[0], str):
            return self.directions[0]
        return [d if isinstance(d, str) else list(d) for d in self.directions]

    def to_dict(self) -> dict:
        return {"name": self.name, "objective": self.objective,
                "directions": self.directions_text(), "min": self.minimum, "unit": self.unit}


@dataclass(frozen=True)
class Region:
    """Where a task is checked.

    Attributes
    ----------
    grid : tuple of (axis, start, stop, count), or None
        Position axes (m), ends included; the axes not given are 0.
    poses : Path or None
        A poses CSV file (:mod:`cablewec.analyses.pose_list`), rows in file order.
    euler : str or None
        The Euler convention of the CSV file's angles.
    orientations : ndarray, shape (O, angles)
        Platform orientations (degrees: planar ``(angle,)``, spatial ``(rx, ry, rz)``): every
        point must meet the requirements at each of them (a CSV row that gives its own angles
        is evaluated at those).
    """

    grid: tuple | None
    poses: Path | None
    euler: str | None
    orientations: np.ndarray

    def grid_specs(self) -> list[str]:
        """The grid as ``--grid`` texts."""
        return [f"{a}={lo!r}:{hi!r}:{n}" for a, lo, hi, n in (self.grid or ())]

    def measure(self) -> tuple[float | None, int]:
        """The grid box's length / area / volume (the product of ``|stop - start|`` over the
        axes of more than one point: a descending axis, ``[0.5, -0.5, n]``, spans what the
        ascending one does) and its dimension; ``(None, 0)`` without a grid. Computed exactly
        from the ends' decimals (as :meth:`grid_specs` gives them) and rounded once: ``x =
        [0.4, -0.2, n], y = [-0.1, 0.3, n]`` measures 0.24."""
        if not self.grid:
            return None, 0
        spans = [abs(Fraction(repr(hi)) - Fraction(repr(lo))) for _, lo, hi, n in self.grid
                 if n > 1]
        return (float(math.prod(spans)) if spans else 0.0), len(spans)

    def to_dict(self) -> dict:
        return {"grid": None if not self.grid else {a: [lo, hi, n] for a, lo, hi, n in self.grid},
                "poses": None if self.poses is None else str(self.poses),
                "orientations": self.orientations.tolist()}


@dataclass(frozen=True)
class Task:
    """A task file's content (:func:`cablewec.io.task_file.load_task`).

    Attributes
    ----------
    name : str
    robot_kind : {"planar", "spatial"}
        The robot model the task is written for (checked against the robot).
    region : Region
    requirements : tuple of Requirement
    required_fraction : float
        The verdict is "pass" when at least this fraction of the region is capable (default 1:
        everywhere).
    source : str
    design : DesignSpec or None
        The file's ``[design]`` table (:mod:`cablewec.model.design`): what ``cablewec optimise`` may
        change; unused by ``check``.
    """

    name: str
    robot_kind: str
    region: Region
    requirements: tuple[Requirement, ...]
    required_fraction: float = 1.0
    source: str = field(default="<task>", compare=False)
    design: object = None

    def check_robot(self, robot: Robot) -> None:
        """Refuse a robot of another kind than the task's."""
        if robot.model != self.robot_kind:
            raise CablewecError(f"the task is for a {self.robot_kind} robot; "
                                f"{robot.name or 'the robot'} is {robot.model}",
                                source=self.source, field="robot_kind")

    def to_dict(self) -> dict:
        return {"name": self.name, "robot_kind": self.robot_kind,
                "region": self.region.to_dict(), "required_fraction": self.required_fraction,
                "requirements": [r.to_dict() for r in self.requirements]}
