"""Task files (TOML): schema, validation with one-line messages naming the file and the field,
loading into a :class:`~cablewec.model.task.Task` (issue 13; the format is in ``docs/tasks.md``)::

    name = "pick and place, level platform"
    robot_kind = "spatial"                  # "planar" or "spatial"
    required_fraction = 1.0                 # optional: "pass" if this fraction is capable

    [region]
    grid = { x = [-0.5, 0.5, 21], y = [-0.5, 0.5, 21], z = [0.0, 0.0, 1] }  # start, stop, count
    poses = "stations.csv"                  # optional (or instead): a poses CSV, relative to
                                            # this file (cablewec.analyses.pose_list)
    euler = "xyz"                           # optional: the CSV's angle convention
    orientation = [0.0, 0.0, 0.0]           # degrees (planar [angle]); or a list of them

    [[requirement]]
    name = "push 50 N horizontally"
    objective = "force"                     # or "torque"
    directions = "plane:xy"                 # "all", "+x", "rz:-90", or a list ["+x", [0, 1, 0]]
    min = 50.0                              # N (N.m for a torque)
    fix = { t_d = 0.0 }                     # fix / bound / free as on the command line
    bound = { f_o2 = [0.0, 20.0] }
    free = ["t_o1"]
    tension = [0.5, 10.0]                   # optional, N, overriding the robot's
    external_wrench = [0, 0, -5, 0, 0, 0]   # optional, world axes

The messages follow :mod:`cablewec.io.robot_file` (whose helpers they reuse).
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path
from typing import Any, Literal

from pydantic import ValidationError

from cablewec._base import arguments
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec.io.robot_file import _message, _short, _Strict, read_toml
from cablewec.model.query_spec import QueryOptions
from cablewec.model.task import ALL, PLANE_PREFIX, Region, Requirement, Task

PLANES = ("xy", "xz", "yz")
POSITION_AXES = ("x", "y", "z")


class _Region(_Strict):
    grid: dict[str, list[float]] | None = None
    poses: str | None = None
    euler: str | None = None
    orientation: Any = None


class _Requirement(_Strict):
    name: str
    objective: Literal["force", "torque"] = "force"
    directions: Any
    min: float
    fix: dict[str, float] | None = None
    bound: dict[str, list[float]] | None = None
    free: list[str] | None = None
    tension: list[float] | None = None
    external_wrench: list[float] | None = None


class _Design(_Strict):
    vary: list[str] | str | None = None
    objective: str | None = None
    lose: int = 0
    anchor_offset: dict[str, list[float]] | None = None
    anchor_box: Any = None
    attachment_offset: dict[str, list[float]] | None = None
    attachment_box: Any = None
    t_max: list[float] | None = None
    method: str | None = None
    budget: int | None = None
    seed: int | None = None


class _TaskFile(_Strict):
    name: str | None = None
    robot_kind: Literal["planar", "spatial"]
    required_fraction: float = 1.0
    region: _Region
    requirement: list[_Requirement]
    design: _Design | None = None


_KEYS = {
    (): list(_TaskFile.model_fields),
    ("region",): list(_Region.model_fields),
    ("requirement",): list(_Requirement.model_fields),
    ("design",): list(_Design.model_fields),
}


def _pydantic_message(err: dict) -> tuple[str, str]:
    if err["type"] == "missing" and tuple(err["loc"]) == ("requirement",):
        return "requirement", ("no requirements: add one [[requirement]] table (name, "
                               "directions, min) per requirement")
    return _message(err, _KEYS)


class _Reader:
    """Validation of the parts pydantic leaves open, each error naming the file and field."""

    def __init__(self, source: str, kind: str):
        self.source, self.kind = source, kind

    def fail(self, field: str, message: str):
        raise CablewecError(message, source=self.source, field=field)

    def number(self, v, field: str, *, allow_inf: bool = False) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            self.fail(field, f"expected a number, got {_short(v)}")
        v = float(v)
        if math.isnan(v) or (math.isinf(v) and not allow_inf):
            self.fail(field, f"must be a finite number, got {v}")
        if math.isfinite(v) and abs(v) > tol.MAX_INPUT_MAGNITUDE:
            self.fail(field, f"values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in magnitude, "
                             f"got {v:g}")
        return v

    def vector(self, vals, k: int, field: str, what: str) -> list[float]:
        if not isinstance(vals, list) or len(vals) != k:
            n = len(vals) if isinstance(vals, list) else "no list"
            self.fail(field, f"expected {k} numbers for {what}, got {n}")
        return [self.number(v, field) for v in vals]

    def grid(self, grid: dict) -> tuple:
        out = []
        for axis, spec in grid.items():
            fld = f"region.grid.{axis}"
            if axis not in POSITION_AXES:
                close = difflib.get_close_matches(axis, POSITION_AXES, n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                self.fail(fld, f"unknown axis '{axis}': the grid is over positions "
                               f"({', '.join(POSITION_AXES)}; the orientation is region."
                               f"orientation){hint}")
            if len(spec) != 3:
                self.fail(fld, f"expected [start, stop, count], got {len(spec)} numbers")
            lo, hi = (self.number(v, fld) for v in spec[:2])
            count = spec[2]
            if float(count) != int(count) or int(count) < 1:
                self.fail(fld, f"count must be a whole number >= 1, got {_short(count)}")
            count = int(count)
            if count == 1 and lo != hi:
                self.fail(fld, "count 1 needs start == stop (a single value)")
            out.append((axis, lo, hi, count))
        return tuple(out)

    def orientations(self, val) -> list[list[float]]:
        k = 1 if self.kind == "planar" else 3
        what = "an orientation (angle, degrees)" if k == 1 else "an orientation (rx, ry, rz, " \
                                                                "degrees)"
        if val is None:
            return [[0.0] * k]
        if isinstance(val, list) and val and all(isinstance(v, list) for v in val):
            return [self.vector(v, k, f"region.orientation[{i + 1}]", what)
                    for i, v in enumerate(val)]
        if self.kind == "planar" and not isinstance(val, list):
            return [[self.number(val, "region.orientation")]]
        return [self.vector(val, k, "region.orientation", what)]

    def directions(self, val, field: str):
        if isinstance(val, str):
            text = val.strip()
            if not text:
                self.fail(field, "empty: give \"all\", \"plane:xy\", a direction (\"+x\") or a "
                                 "list of directions")
            if text == ALL:
                return ALL
            if text.startswith(PLANE_PREFIX):
                plane = text[len(PLANE_PREFIX):]
                if self.kind == "planar":
                    self.fail(field, "every direction of a planar robot is in its plane: use "
                                     "directions = \"all\"")
                if plane not in PLANES:
                    self.fail(field, f"the plane is one of {', '.join(PLANES)} "
                                     f"(\"plane:xy\"), got {_short(plane)}")
                return PLANE_PREFIX + plane
            return (text,)
        if not isinstance(val, list) or not val:
            self.fail(field, f"expected \"all\", \"plane:xy\", a direction (\"+x\") or a list "
                             f"of directions, got {_short(val)}")
        out = []
        for i, d in enumerate(val):
            fld = f"{field}[{i + 1}]"
            if isinstance(d, str):
                if not d.strip():
                    self.fail(fld, "an empty direction")
                if d.strip() == ALL or d.strip().startswith(PLANE_PREFIX):
                    self.fail(fld, f"{d!r} is a set of directions of its own: give it alone, "
                                   f"directions = {d!r}")
                out.append(d.strip())
            elif isinstance(d, list):
                k = 2 if self.kind == "planar" else 3
                vec = tuple(self.vector(d, k, fld, "a direction vector"))
                if not any(vec):
                    self.fail(fld, "a direction vector must not be zero")
                out.append(vec)
            else:
                self.fail(fld, f"expected a direction (\"+x\") or a vector, got {_short(d)}")
        return tuple(out)

    def requirement(self, i: int, r: _Requirement) -> Requirement:
        fld = f"requirement[{i + 1}]"
        if not r.name.strip() or not r.name.isprintable():
            self.fail(f"{fld}.name", "a name is printable, non-empty text")
        minimum = self.number(r.min, f"{fld}.min")
        bound = None
        if r.bound is not None:
            bound = {}
            for k, v in r.bound.items():
                if len(v) != 2:
                    self.fail(f"{fld}.bound.{k}", f"expected [lo, hi], got {len(v)} numbers")
                lo, hi = (self.number(x, f"{fld}.bound.{k}", allow_inf=True) for x in v)
                bound[k] = (lo, hi)
        fix = None if r.fix is None else {k: self.number(v, f"{fld}.fix.{k}")
                                          for k, v in r.fix.items()}
        tension = None
        if r.tension is not None:
            tension = tuple(self.vector(r.tension, 2, f"{fld}.tension",
                                        "tension bounds [min, max] (N)"))
        ext = None
        if r.external_wrench is not None:
            n = 3 if self.kind == "planar" else 6
            ext = self.vector(r.external_wrench, n, f"{fld}.external_wrench",
                              f"the extra external wrench of a {self.kind} robot")
        opts = QueryOptions(fix=fix, bound=bound, free=r.free, tension=tension,
                            external_wrench=ext)
        return Requirement(name=r.name.strip(), objective=r.objective,
                           directions=self.directions(r.directions, f"{fld}.directions"),
                           minimum=minimum, options=opts, field=fld)


    def ranges(self, val, field: str) -> dict:
        """``{axis: (lo, hi)}`` from ``{ x = [lo, hi], ... }``."""
        if not isinstance(val, dict) or not val:
            self.fail(field, f"expected a table of axes {{ x = [lo, hi], ... }}, got "
                             f"{_short(val)}")
        out = {}
        for axis, v in val.items():
            if not isinstance(v, list) or len(v) != 2:
                self.fail(f"{field}.{axis}", f"expected [lo, hi], got {_short(v)}")
            lo, hi = (self.number(x, f"{field}.{axis}") for x in v)
            if lo > hi:
                self.fail(f"{field}.{axis}", f"min {lo:g} > max {hi:g}")
            out[axis] = (lo, hi)
        return out

    def point_boxes(self, d, which: str):
        from cablewec.model.design import PointBoxes

        offset, box = getattr(d, f"{which}_offset"), getattr(d, f"{which}_box")
        if offset is not None and box is not None:
            self.fail(f"design.{which}_box", f"give {which}_offset or {which}_box, not both")
        if offset is not None:
            fld = f"design.{which}_offset"
            return PointBoxes(offset=self.ranges(offset, fld), field=fld)
        if box is not None:
            fld = f"design.{which}_box"
            items = box if isinstance(box, list) else [box]
            if not items:
                self.fail(fld, "an empty list of boxes")
            return PointBoxes(boxes=tuple(self.ranges(b, f"{fld}[{i + 1}]" if isinstance(
                box, list) else fld) for i, b in enumerate(items)), field=fld)
        return None

    def design(self, d: _Design):
        from cablewec.model.design import DesignSpec

        t_max = None
        if d.t_max is not None:
            t_max = tuple(self.vector(d.t_max, 2, "design.t_max", "the t_max range [lo, hi] (N)"))
        kw = {k: getattr(d, k) for k in ("objective", "method", "budget", "seed")
              if getattr(d, k) is not None}
        vary = [d.vary] if isinstance(d.vary, str) else (d.vary or [])
        return DesignSpec(vary=tuple(vary), lose=d.lose,
                          anchors=self.point_boxes(d, "anchor"),
                          attachments=self.point_boxes(d, "attachment"), t_max=t_max,
                          source=self.source, **kw)


def task_from_dict(data: dict, *, source: str = "<task>") -> Task:
    """Validate a parsed task file (a dict as ``tomllib`` returns it) into a :class:`Task`;
    a poses file is found relative to ``source``'s folder."""
    arguments.text(source, "source")
    if not isinstance(data, dict):
        raise CablewecError(f"a task file's contents are a dict (as tomllib.load returns), got "
                            f"{arguments.describe(data)}", source=source)
    if isinstance(data, dict) and "requirement" not in data and {"model", "cable"} & set(data):
        raise CablewecError("this is a robot file, not a task file (the robot file comes first: "
                            "cablewec check ROBOT TASK)", source=source)
    try:
        f = _TaskFile.model_validate(data)
    except ValidationError as e:
        errs = sorted(e.errors(), key=lambda err: err["type"] != "extra_forbidden")
        field, msg = _pydantic_message(errs[0])
        raise CablewecError(msg, source=source, field=field or None) from None
    rd = _Reader(source, f.robot_kind)
    if f.name is not None and not f.name.isprintable():
        rd.fail("name", "a name is printable text")
    frac = rd.number(f.required_fraction, "required_fraction")
    if not 0.0 <= frac <= 1.0:
        rd.fail("required_fraction", f"must be between 0 and 1, got {frac}")
    reg = f.region
    if not reg.grid and reg.poses is None:
        rd.fail("region", "give the region as grid = { x = [start, stop, count], ... } and/or "
                          "poses = \"FILE.csv\"")
    grid = rd.grid(reg.grid) if reg.grid else None
    poses = None
    if reg.poses is not None:
        poses = Path(reg.poses)
        if not poses.is_absolute():
            poses = Path(source).parent / poses
    if reg.euler is not None and reg.poses is None:
        rd.fail("region.euler", "euler is the angle convention of a poses file: give poses too")
    if reg.euler is not None:  # checked here, so that the message names this file's field
        from cablewec.model.orientations import DEFAULT_EULER, check_sequence

        try:
            check_sequence(reg.euler)
        except CablewecError as e:
            rd.fail("region.euler", e.message)
        if f.robot_kind == "planar" and reg.euler.strip() != DEFAULT_EULER:
            rd.fail("region.euler", "a planar robot has one angle, about the plane's normal: "
                                    "Euler conventions are for spatial robots")
    orients = rd.orientations(reg.orientation)
    if not f.requirement:
        rd.fail("requirement", "no requirements: add one [[requirement]] table per requirement")
    reqs = tuple(rd.requirement(i, r) for i, r in enumerate(f.requirement))
    names = [r.name for r in reqs]
    for i, n in enumerate(names):
        if n in names[:i]:
            rd.fail(f"requirement[{i + 1}].name", f"the name {n!r} is given twice")
    import numpy as np

    region = Region(grid=grid, poses=poses, euler=reg.euler,
                    orientations=np.array(orients, dtype=float))
    name = f.name if f.name is not None else Path(source).stem
    design = None if f.design is None else rd.design(f.design)
    return Task(name=name, robot_kind=f.robot_kind, region=region, requirements=reqs,
                required_fraction=frac, source=source, design=design)


def load_task(path) -> Task:
    """Read and validate a task file.

    Raises
    ------
    CablewecError
        One line naming the file, the field and the problem.
    """
    arguments.path(path, "path", "task file")
    return task_from_dict(read_toml(path, "a task file"), source=str(path))
