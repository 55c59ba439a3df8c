"""Platform poses and their orientation convention.

Poses are batch-first arrays:

* planar, shape ``(P, 3)``: ``(p, q, angle)`` with ``(p, q)`` the centre of mass in the plane's
  coordinates (``(x, y)`` or ``(x, z)``) in m and ``angle`` in **radians** about the plane's normal
  axis (``+z`` for ``"xy"``, ``+y`` for ``"xz"``);
* spatial, shape ``(P, 6)``: ``(x, y, z, rx, ry, rz)``, the centre of mass in m and three angles in
  **radians**, the platform orientation being ``Q = Rz(rz) @ Ry(ry) @ Rx(rx)`` (roll about world x,
  then pitch about world y, then yaw about world z; fixed axes).

People give angles in degrees (files, CLI); :func:`parse_pose` converts them.
"""

from __future__ import annotations

import math

import numpy as np

from . import tolerances as tol
from .errors import CablewecError
from .numbers import read_float
from .robot import Robot


def cos_sin(a):
    """``(cos a, sin a)`` of angle(s) ``a`` (rad), exact at multiples of 90 degrees.

    ``math.radians(90)`` is the double nearest pi/2, whose cosine is 6.1e-17, not 0: a platform
    turned by 90 degrees or a direction along a named axis would carry rounding noise that a
    singular robot's LP reads as a constraint (issue 9). An angle within ``ANGLE_SNAP_ULPS``
    units of ``eps * |a|`` of ``k * pi / 2`` gets the exact values 0 and +-1.

    Examples
    --------
    >>> [float(v) for v in cos_sin(math.radians(90.0))]
    [0.0, 1.0]
    >>> [float(v) for v in cos_sin(math.radians(-180.0))]
    [-1.0, 0.0]
    """
    a = np.asarray(a, float)
    c, s = np.cos(a), np.sin(a)
    with np.errstate(invalid="ignore"):
        k = np.floor(a / (math.pi / 2) + 0.5)
        ulps = tol.ANGLE_SNAP_ULPS * np.finfo(float).eps
        snap = np.abs(a - k * (math.pi / 2)) <= ulps * np.abs(a)
    if np.any(snap):
        q = np.mod(k, 4.0)
        c = np.where(snap, np.select([q == 0, q == 2], [1.0, -1.0], 0.0), c)
        s = np.where(snap, np.select([q == 1, q == 3], [1.0, -1.0], 0.0), s)
    return c, s


def rot_x(a):
    """Elementary rotation about x by angle(s) ``a`` (rad); shape ``(..., 3, 3)``."""
    a = np.asarray(a, float)
    c, s = cos_sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1),
                     np.stack([z, s, c], -1)], -2)


def rot_y(a):
    """Elementary rotation about y by angle(s) ``a`` (rad); shape ``(..., 3, 3)``."""
    a = np.asarray(a, float)
    c, s = cos_sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1),
                     np.stack([-s, z, c], -1)], -2)


def rot_z(a):
    """Elementary rotation about z by angle(s) ``a`` (rad); shape ``(..., 3, 3)``.

    Examples
    --------
    >>> (rot_z(np.pi / 2) @ [1.0, 0.0, 0.0]).tolist()
    [0.0, 1.0, 0.0]
    """
    a = np.asarray(a, float)
    c, s = cos_sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


def orientation(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """Platform rotation matrices in world axes ``(P, 3, 3)`` for poses ``(P, pose_dim)``."""
    poses = np.asarray(poses, float)
    if robot.planar:
        ang = poses[:, 2]
        return rot_z(ang) if robot.plane == "xy" else rot_y(ang)
    return rot_z(poses[:, 5]) @ rot_y(poses[:, 4]) @ rot_x(poses[:, 3])


def embed(robot: Robot, points: np.ndarray) -> np.ndarray:
    """Planar ``(..., 2)`` coordinates to world ``(..., 3)``; spatial points pass through."""
    points = np.asarray(points, float)
    if not robot.planar:
        return points
    out = np.zeros((*points.shape[:-1], 3))
    out[..., 0] = points[..., 0]
    out[..., 1 if robot.plane == "xy" else 2] = points[..., 1]
    return out


def position(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """Centre-of-mass positions in world coordinates, shape ``(P, 3)``."""
    poses = np.asarray(poses, float)
    return embed(robot, poses[:, : robot.dim])


def as_poses(robot: Robot, poses) -> np.ndarray:
    """Validate a pose or batch of poses (radians) into shape ``(P, pose_dim)``.

    Missing trailing angles are 0: a planar ``(p, q)`` or spatial ``(x, y, z)`` is accepted.
    """
    arr = np.asarray(poses, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2:
        raise CablewecError(f"poses must have shape (P, {robot.pose_dim}), got {arr.shape}",
                            field="pose")
    k = arr.shape[1]
    if k not in (robot.dim, robot.pose_dim):
        names = ",".join(robot.pose_names)
        raise CablewecError(f"a {robot.model} pose has {robot.dim} or {robot.pose_dim} numbers "
                            f"({names}), got {k}", field="pose")
    if k < robot.pose_dim:
        arr = np.concatenate([arr, np.zeros((arr.shape[0], robot.pose_dim - k))], axis=1)
    if not np.all(np.isfinite(arr)):
        raise CablewecError("pose values must be finite numbers", field="pose")
    if np.any(np.abs(arr) > tol.MAX_INPUT_MAGNITUDE):
        raise CablewecError(f"pose values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in "
                            f"magnitude", field="pose")
    return arr


def parse_pose(robot: Robot, text: str) -> np.ndarray:
    """Parse a comma-separated pose as people write it (angles in degrees) into ``(1, pose_dim)``.

    Examples
    --------
    Planar ``"p,q[,angle_deg]"``; spatial ``"x,y,z[,rx,ry,rz]"`` (degrees).
    """
    parts = text.replace(" ", "").split(",")
    if parts and parts[-1] == "":  # one trailing comma is harmless
        parts = parts[:-1]
    try:
        vals = [read_float(v) for v in parts]
    except ValueError:
        raise CablewecError(f"expected comma-separated numbers, got {text!r}",
                            field="pose") from None
    if len(vals) not in (robot.dim, robot.pose_dim):
        names = ",".join(robot.pose_names)
        raise CablewecError(f"a {robot.model} pose takes {robot.dim} or {robot.pose_dim} numbers "
                            f"({names}; angles in degrees), got {len(vals)}", field="pose")
    if not all(math.isfinite(v) for v in vals):
        raise CablewecError("pose values must be finite numbers", field="pose")
    if any(abs(v) > tol.MAX_INPUT_MAGNITUDE for v in vals):
        raise CablewecError(f"pose values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in "
                            f"magnitude (m, degrees)", field="pose")
    vals += [0.0] * (robot.pose_dim - len(vals))
    pose = np.array(vals, float)
    pose[robot.dim:] = np.radians(pose[robot.dim:])
    return pose[None, :]


def pose_to_degrees(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """Copy of poses ``(P, pose_dim)`` with angles in degrees, for output."""
    out = np.array(poses, float, copy=True)
    out[:, robot.dim:] = np.degrees(out[:, robot.dim:])
    return out
