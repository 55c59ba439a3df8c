"""Writing a :class:`~cablewec.model.robot.Robot` as a robot file (TOML), the format
:mod:`cablewec.io.robot_file` reads.

Every number is written as Python's ``repr`` of the double: the shortest decimal text that reads
back to the same double, so :func:`cablewec.io.robot_file.load_robot` of the written file gives
the robot's numbers bit for bit. Named poses are stored in radians and written in degrees, as the
file takes them; each angle is written as the shortest degree value whose conversion back to
radians gives the stored angle exactly when one exists within a few units in the last place
(always, for a pose that came from a robot file).

Keys with default values are left out (``com`` and ``wrench_point`` at the origin, a zero
``external_wrench``); tensions common to every cable go into ``[tension]``, others into a
``tension = [min, max]`` per cable. ``header`` lines become ``#`` comments at the top (where the
robot came from).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from cablewec._base import arguments
from cablewec._base.atomic import atomic_write_bytes
from cablewec._base.errors import CablewecError
from cablewec.model.robot import Robot

__all__ = ["degrees_exact", "robot_to_toml", "write_robot"]

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
#: How many neighbouring doubles of ``degrees(a)`` are tried for one that reads back to ``a``.
_DEGREE_SEARCH_ULPS = 4


def _num(x: float) -> str:
    """A finite double as TOML text that reads back to the same double."""
    x = float(x)
    if not math.isfinite(x):  # a Robot holds finite numbers only
        raise ValueError(f"cannot write the non-finite number {x!r}")
    return repr(x + 0.0)  # no "-0.0" in a file people read


def _vec(values) -> str:
    return "[" + ", ".join(_num(v) for v in np.asarray(values, float).ravel()) + "]"


def _text(s: str) -> str:
    """A TOML basic string (JSON's escapes are TOML's; DEL, which JSON leaves as it is, is not
    allowed in TOML text and is escaped too)."""
    return json.dumps(str(s), ensure_ascii=False).replace("\x7f", "\\u007f")


def _printable(text: str, field: str) -> None:
    """Refuse a name that :func:`cablewec.io.robot_file.load_robot` would refuse (it is printed
    on terminals): the file written would not read back."""
    bad = next((c for c in str(text) if not c.isprintable()), None)
    if bad is not None:
        raise CablewecError(f"{str(text)!r} contains the control character U+{ord(bad):04X}; a "
                            f"name is printable text (the robot file would not read back)",
                            field=field)


def _key(name: str) -> str:
    return name if _BARE_KEY.match(name) else _text(name)


def _comment(line: str) -> str:
    clean = "".join(c if c.isprintable() else "?" for c in str(line))
    return f"# {clean}".rstrip()


def degrees_exact(a: float) -> float:
    """A degree value ``d`` with ``math.radians(d) == a``, the nearest to ``degrees(a)`` found
    within a few ulps; ``degrees(a)`` itself if there is none (the file then holds the angle
    to within an ulp).

    Examples
    --------
    >>> degrees_exact(math.radians(10.0))
    10.0
    """
    d = math.degrees(a)
    if math.radians(d) == a:
        return d
    lo = hi = d
    for _ in range(_DEGREE_SEARCH_ULPS):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
        for c in (lo, hi):
            if math.radians(c) == a:
                return c
    return d


def _pose_degrees(robot: Robot, pose: np.ndarray) -> list[float]:
    k = robot.dim
    return [*(float(v) for v in pose[:k]), *(degrees_exact(float(v)) for v in pose[k:])]


def robot_to_toml(robot: Robot, *, header: Iterable[str] = ()) -> str:
    """The robot file (TOML text) of ``robot``.

    Parameters
    ----------
    robot : Robot
    header : iterable of str
        Comment lines written first, e.g. the source the robot was converted from.

    Returns
    -------
    str
        Text that :func:`cablewec.io.robot_file.load_robot` reads back into a robot with the
        same numbers.
    """
    _printable(robot.name, "name")
    for pose_name in robot.named_poses or {}:
        _printable(pose_name, "named_poses")
    lines = [_comment(h) for h in header]
    lines.append(f"name = {_text(robot.name)}")
    lines.append(f"model = {_text(robot.model)}")
    if robot.planar:
        lines.append(f"plane = {_text(robot.plane)}")
    lines.append(f"gravity = {_num(robot.gravity)}")
    lines += ["", "[platform]", f"mass = {_num(robot.mass)}"]
    if np.any(robot.com != 0.0):
        lines.append(f"com = {_vec(robot.com)}")
    if np.any(robot.wrench_point != robot.com):
        lines.append(f"wrench_point = {_vec(robot.wrench_point)}")
    if np.any(robot.external_wrench != 0.0):
        lines.append(f"external_wrench = {_vec(robot.external_wrench)}")
    common = bool(np.all(robot.t_min == robot.t_min[0]) and np.all(robot.t_max == robot.t_max[0]))
    if common:
        lines += ["", "[tension]", f"min = {_num(robot.t_min[0])}",
                  f"max = {_num(robot.t_max[0])}"]
    for i in range(robot.m):
        lines += ["", f"[[cable]]  # cable {i + 1}", f"anchor = {_vec(robot.anchors[i])}",
                  f"attachment = {_vec(robot.attachments[i])}"]
        if not common:
            lines.append(f"tension = {_vec([robot.t_min[i], robot.t_max[i]])}")
        if robot.pulley_radius is not None and robot.pulley_radius[i] > 0:
            lines.append(f"pulley = {{ radius = {_num(robot.pulley_radius[i])}, "
                         f"axis = {_vec(robot.pulley_axis[i])} }}")
    if robot.named_poses:
        units = "p, q (m), angle (deg)" if robot.planar else "x, y, z (m), rx, ry, rz (deg)"
        lines += ["", f"[poses]  # {units}"]
        for name, pose in robot.named_poses.items():
            lines.append(f"{_key(name)} = {_vec(_pose_degrees(robot, pose))}")
    return "\n".join(lines) + "\n"


def write_robot(robot: Robot, path, *, header: Iterable[str] = ()) -> Path:
    """Write ``robot`` as a robot file at ``path``, atomically (:mod:`cablewec._base.atomic`).

    Returns the path. An existing file is replaced only once the new one is complete.
    """
    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    arguments.path(path, "path", "robot file to write")
    header = arguments.names(header, "header", optional=False)
    return atomic_write_bytes(path, robot_to_toml(robot, header=header).encode("utf-8"))
