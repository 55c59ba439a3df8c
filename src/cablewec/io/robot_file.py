"""Robot files (TOML): schema, validation with one-line messages, loading into a :class:`Robot`.

Format (see ``examples/``)::

    name = "planar 4 cables, crossed"     # free text (default: the file name)
    model = "planar"                      # "planar" (3 dof) or "spatial" (6 dof)
    plane = "xy"                          # planar only: "xy", "xz" or "yz"
    gravity = 9.81                        # optional, m/s^2, along world -z

    [platform]
    mass = 0.0                            # kg
    com = [0.0, 0.0]                      # optional centre of mass, platform frame (default the
                                          # origin: the point poses place)
    wrench_point = [0.0, 0.0]             # optional point the WEC's torques are taken about,
                                          # platform frame (default the centre of mass)
    external_wrench = [0, 0, 0]           # optional, about the wrench point, world axes

    [tension]                             # N, default bounds of every cable
    min = 5.0
    max = 100.0

    [[cable]]
    anchor = [-1.0, -1.0]                 # on the frame, world coordinates
    attachment = [0.2, -0.1]              # on the platform, platform frame
    tension = [5.0, 100.0]                # optional per-cable override
    pulley = { radius = 0.05, axis = [0.0, 1.0] }  # optional swivel pulley at the anchor: the
                                          # wheel's radius (m) and the swivel axis, the way the
                                          # cable runs as it reaches the anchor (world axes)

    [poses]                               # optional named poses, usable as --pose NAME
    home = [0.0, 0.0, 0.0]                # as --pose takes them (m, degrees)

Planar files give 2-vectors in the plane's coordinates, spatial files 3-vectors. Without ``com`` and
``wrench_point`` the platform frame's origin is the centre of mass and the reference point of every
wrench, as in the paper (see :mod:`cablewec.model.wrench_matrix` for the math of the offsets). With
a ``pulley`` the anchor is the point of the swivel axis where the cable meets the wheel
(:mod:`cablewec.model.pulleys`).
"""

from __future__ import annotations

import difflib
import math
import tomllib
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from cablewec._base import arguments
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.reading import read_text
from cablewec.model.pulleys import unit_axis
from cablewec.model.robot import Robot


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class _Platform(_Strict):
    mass: float = 0.0
    com: list[float] | None = None
    wrench_point: list[float] | None = None
    external_wrench: list[float] | None = None


class _Tension(_Strict):
    min: float
    max: float


class _Pulley(_Strict):
    radius: float
    axis: list[float]


class _Cable(_Strict):
    anchor: list[float]
    attachment: list[float]
    tension: list[float] | None = None
    pulley: _Pulley | None = None


class _RobotFile(_Strict):
    name: str | None = None

    @field_validator("name")
    @classmethod
    def _printable(cls, v):
        """A name is printed on terminals: control characters (ESC, BEL ...) are refused."""
        if v is not None and not v.isprintable():
            bad = next(c for c in v if not c.isprintable())
            raise ValueError(f"contains the control character U+{ord(bad):04X}; a name is "
                             f"printable text")
        return v
    model: Literal["planar", "spatial"]
    plane: Literal["xy", "xz", "yz"] | None = None
    gravity: float = 9.81
    platform: _Platform = _Platform()
    tension: _Tension | None = None
    cable: list[_Cable]
    poses: dict[str, list[float]] | None = None


_KEYS = {
    (): list(_RobotFile.model_fields),
    ("platform",): list(_Platform.model_fields),
    ("tension",): list(_Tension.model_fields),
    ("cable",): list(_Cable.model_fields),
    ("cable", "pulley"): list(_Pulley.model_fields),
}


def _field(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part + 1}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _short(x) -> str:
    """``repr`` of an offending value, cut to keep the message one readable line."""
    r = repr(x)
    return r if len(r) <= 60 else r[:57] + "..."


def _message(err: dict, keys: dict | None = None) -> tuple[str, str]:
    """(field, message) of a pydantic error; ``keys``: the valid keys of each table (default
    the robot file's), for the suggestion after an unknown key."""
    loc = tuple(err["loc"])
    typ = err["type"]
    if typ == "extra_forbidden":
        parent = tuple(p for p in loc[:-1] if not isinstance(p, int))
        valid = (_KEYS if keys is None else keys).get(parent, [])
        close = difflib.get_close_matches(str(loc[-1]), valid, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else f" (valid keys: {', '.join(valid)})"
        where = f" in [{_field(loc[:-1])}]" if len(loc) > 1 else ""
        return _field(loc), f"unknown key '{loc[-1]}'{where}{hint}"
    if typ == "missing":
        if loc == ("cable",):
            return "cable", "no cables: add one [[cable]] table (anchor, attachment) per cable"
        return _field(loc), "required key is missing"
    if typ in ("float_type", "float_parsing", "finite_number"):
        return _field(loc), f"expected a number, got {_short(err.get('input'))}"
    if typ == "list_type":
        if loc == ("cable",):
            return "cable", ("expected an array of tables: one [[cable]] (double brackets) per "
                             "cable")
        return _field(loc), f"expected a list of numbers, got {_short(err.get('input'))}"
    if typ == "literal_error":
        return _field(loc), f"{err['msg'].lower()}, got {_short(err.get('input'))}"
    if typ in ("string_type",):
        return _field(loc), f"expected text, got {_short(err.get('input'))}"
    if typ in ("model_type", "dict_type"):
        return _field(loc), "expected a table"
    return _field(loc), err["msg"]


def _vec(vals, k: int, src: str, field: str, what: str) -> list[float]:
    if len(vals) != k:
        raise CablewecError(f"expected {k} numbers for {what}, got {len(vals)}", source=src,
                            field=field)
    if not all(math.isfinite(v) for v in vals):
        raise CablewecError(f"values must be finite numbers, got {vals}", source=src,
                            field=field)
    for v in vals:
        _limit(v, src, field)
    return list(vals)


def _limit(val: float, src: str, field: str) -> None:
    if abs(val) > tol.MAX_INPUT_MAGNITUDE:
        raise CablewecError(f"values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in magnitude, "
                            f"got {val:g}", source=src, field=field)


def _finite(val: float, src: str, field: str) -> float:
    if not math.isfinite(val):
        raise CablewecError(f"must be a finite number, got {val}", source=src, field=field)
    _limit(val, src, field)
    return val


def robot_from_dict(data: dict, *, source: str = "<robot>") -> Robot:
    """Validate a parsed robot file (a dict as ``tomllib`` returns it) into a :class:`Robot`."""
    arguments.text(source, "source")
    if not isinstance(data, dict):
        raise CablewecError(f"a robot file's contents are a dict (as tomllib.load returns), got "
                            f"{arguments.describe(data)}", source=source)
    if isinstance(data, dict) and "model" not in data and {"requirement", "region"} & set(data):
        raise CablewecError("this is a task file, not a robot file (the robot file comes first: "
                            "cablewec check ROBOT TASK)", source=source)
    try:
        f = _RobotFile.model_validate(data)
    except ValidationError as e:
        errs = e.errors()
        # an unknown key usually is a misspelt valid one: report it (with its suggestion) before
        # the "missing" error for the key it was meant to be
        errs = sorted(errs, key=lambda err: err["type"] != "extra_forbidden")
        field, msg = _message(errs[0])
        raise CablewecError(msg, source=source, field=field or None) from None
    planar = f.model == "planar"
    if planar and f.plane is None:
        raise CablewecError("a planar robot needs plane = \"xy\", \"xz\" or \"yz\"",
                            source=source, field="plane")
    if not planar and f.plane is not None:
        raise CablewecError("only planar robots have a plane; remove it or set "
                            "model = \"planar\"", source=source, field="plane")
    k = 2 if planar else 3
    what = (f"a planar robot (coordinates in plane {f.plane})" if planar
            else "a spatial robot (x, y, z)")
    if len(f.cable) < 2:
        raise CablewecError(f"a robot needs at least 2 cables, got {len(f.cable)}",
                            source=source, field="cable")
    _finite(f.gravity, source, "gravity")
    if f.gravity < 0:
        raise CablewecError("gravity must be >= 0 (it acts along world -z)", source=source,
                            field="gravity")
    mass = _finite(f.platform.mass, source, "platform.mass")
    if mass < 0:
        raise CablewecError(f"mass must be >= 0, got {mass}", source=source,
                            field="platform.mass")
    n = 3 if planar else 6
    ext = None
    if f.platform.external_wrench is not None:
        ext = _vec(f.platform.external_wrench, n, source, "platform.external_wrench",
                   f"the external wrench of a {f.model} robot")
    points = {}
    for key in ("com", "wrench_point"):
        val = getattr(f.platform, key)
        if val is not None:
            points[key] = _vec(val, k, source, f"platform.{key}",
                               f"a point of the platform of {what}")
    poses = {}
    for pname, vals in (f.poses or {}).items():
        fld = f"poses.{pname}"
        if not pname.isprintable():
            raise CablewecError("a pose name is printable text", source=source, field="poses")
        full = n
        if len(vals) not in (k, full):
            names = "p,q[,angle]" if planar else "x,y,z[,rx,ry,rz]"
            raise CablewecError(f"a {f.model} pose has {k} or {full} numbers ({names}; m, "
                                f"degrees), got {len(vals)}", source=source, field=fld)
        vals = _vec(vals, len(vals), source, fld, "a pose")
        poses[pname] = [*vals[:k], *(math.radians(v) for v in vals[k:])]
    anchors, attachments, t_min, t_max = [], [], [], []
    radius, axis = [], []
    if f.tension is not None:
        _finite(f.tension.min, source, "tension.min")
        _finite(f.tension.max, source, "tension.max")
        if f.tension.min < 0:
            raise CablewecError(f"tension min must be >= 0 (cables only pull), got "
                                f"{f.tension.min}", source=source, field="tension.min")
        if f.tension.min > f.tension.max:
            raise CablewecError(f"tension min {f.tension.min} > max {f.tension.max}",
                                source=source, field="tension")
    for i, c in enumerate(f.cable):
        tag = f"cable[{i + 1}]"
        anchors.append(_vec(c.anchor, k, source, f"{tag}.anchor", what))
        attachments.append(_vec(c.attachment, k, source, f"{tag}.attachment", what))
        if c.tension is not None:
            lo, hi = _vec(c.tension, 2, source, f"{tag}.tension", "a tension range [min, max]")
            if lo < 0:
                raise CablewecError(f"tension min must be >= 0, got {lo}", source=source,
                                    field=f"{tag}.tension")
            if lo > hi:
                raise CablewecError(f"tension min {lo} > max {hi}", source=source,
                                    field=f"{tag}.tension")
        elif f.tension is not None:
            lo, hi = f.tension.min, f.tension.max
        else:
            raise CablewecError("no tension bounds: give a [tension] table with min and max, "
                                "or a tension = [min, max] for every cable", source=source,
                                field=f"{tag}.tension")
        t_min.append(lo)
        t_max.append(hi)
        if c.pulley is None:
            radius.append(0.0)
            axis.append([0.0] * k)
        else:
            radius.append(_finite(c.pulley.radius, source, f"{tag}.pulley.radius"))
            axis.append(unit_axis(_vec(c.pulley.axis, k, source, f"{tag}.pulley.axis",
                                       f"a swivel axis of {what}"),
                                  source=source, field=f"{tag}.pulley.axis"))
    if any(c.pulley is not None for c in f.cable):
        points.update(pulley_radius=radius, pulley_axis=axis)
    name = f.name if f.name is not None else Path(source).stem
    return Robot(model=f.model, plane=f.plane, anchors=anchors, attachments=attachments,
                 t_min=t_min, t_max=t_max, mass=mass, gravity=f.gravity, external_wrench=ext,
                 name=name, source=source, named_poses=poses, **points)


def read_toml(path, what: str) -> dict:
    """The parsed TOML of an input file (``what`` it should be, e.g. "a robot file"), a
    :class:`CablewecError` naming the file if it cannot be read or parsed."""
    src = str(path)
    text = read_text(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CablewecError(f"not valid TOML: {e}", source=src) from None
    except RecursionError:
        raise CablewecError(f"not {what}: arrays or tables nested too deeply to read",
                            source=src) from None


def load_robot(path) -> Robot:
    """Read and validate a robot file.

    Raises
    ------
    CablewecError
        One line naming the file, the field and the problem.

    Examples
    --------
    >>> r = load_robot("examples/planar_crossed.toml")
    >>> r.m, r.plane
    (4, 'xy')
    """
    arguments.path(path, "path", "robot file")
    return robot_from_dict(read_toml(path, "a robot file"), source=str(path))
