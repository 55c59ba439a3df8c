"""Platform poses and their orientation convention.

Poses are batch-first arrays:

* planar, shape ``(P, 3)``: ``(p, q, angle)`` with ``(p, q)`` the platform frame's origin in the
  plane's coordinates (``(x, y)``, ``(x, z)`` or ``(y, z)``) in m and ``angle`` in **radians**
  about the plane's normal axis (``+z`` for ``"xy"``, ``+y`` for ``"xz"``, ``+x`` for ``"yz"``);
* spatial, shape ``(P, 6)``: ``(x, y, z, rx, ry, rz)``, the platform frame's origin in m and three
  angles in **radians**, the platform orientation being ``Q = Rz(rz) @ Ry(ry) @ Rx(rx)`` (roll
  about world x, then pitch about world y, then yaw about world z; fixed axes; scipy's extrinsic
  ``"xyz"``, the intrinsic ``"ZYX"``).

The platform frame's origin is the centre of mass unless the robot says otherwise
(:attr:`cablewec.model.robot.Robot.com`). People give angles in degrees (files, CLI), and other
orientation conventions (:mod:`cablewec.model.orientations`); :func:`parse_pose` converts them.
"""

from __future__ import annotations

import math

import numpy as np

from cablewec._base import arguments
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.numbers import read_float
from cablewec.model.orientations import (
    DEFAULT_EULER,
    check_sequence,
    cos_sin,
    default_angles,
    euler_matrix,
    quaternion_matrix,
    rot_x,
    rot_y,
    rot_z,
)
from cablewec.model.robot import PLANE_AXES, Robot

__all__ = ["cos_sin", "rot_x", "rot_y", "rot_z", "orientation", "embed", "position",
           "wrench_point_position", "as_poses", "parse_pose", "pose_to_degrees", "spatial_angles"]


def orientation(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """Platform rotation matrices in world axes ``(P, 3, 3)`` for poses ``(P, pose_dim)``."""
    poses = np.asarray(poses, float)
    if robot.planar:
        ang = poses[:, 2]
        return {"xy": rot_z, "xz": rot_y, "yz": rot_x}[robot.plane](ang)
    return rot_z(poses[:, 5]) @ rot_y(poses[:, 4]) @ rot_x(poses[:, 3])


def embed(robot: Robot, points: np.ndarray) -> np.ndarray:
    """Planar ``(..., 2)`` coordinates to world ``(..., 3)``; spatial points pass through."""
    points = np.asarray(points, float)
    if not robot.planar:
        return points
    out = np.zeros((*points.shape[:-1], 3))
    i, j, _ = PLANE_AXES[robot.plane]
    out[..., i] = points[..., 0]
    out[..., j] = points[..., 1]
    return out


def position(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """Positions of the platform frame's origin in world coordinates, shape ``(P, 3)``."""
    poses = np.asarray(poses, float)
    return embed(robot, poses[:, : robot.dim])


def wrench_point_position(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """World positions ``p + Q p_w`` of the wrench point, shape ``(P, 3)`` (the origin's
    positions, exactly, when the wrench point is the origin)."""
    poses = np.asarray(poses, float)
    p = position(robot, poses)
    if not np.any(robot.wrench_point != 0.0):
        return p
    return p + orientation(robot, poses) @ embed(robot, robot.wrench_point)


def as_poses(robot: Robot, poses) -> np.ndarray:
    """Validate a pose or batch of poses (radians) into shape ``(P, pose_dim)``.

    Missing trailing angles are 0: a planar ``(p, q)`` or spatial ``(x, y, z)`` is accepted.
    """
    arr = arguments.floats(poses, "pose", finite=None, what="pose values")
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


def _numbers(text: str, field: str) -> list[float] | None:
    """Comma-separated numbers (one trailing comma is harmless), or None if some are not."""
    parts = text.replace(" ", "").split(",")
    if parts and parts[-1] == "":
        parts = parts[:-1]
    try:
        return [read_float(v) for v in parts]
    except ValueError:
        return None


def _check_values(vals, field: str, unit: str) -> None:
    if not all(math.isfinite(v) for v in vals):
        raise CablewecError("pose values must be finite numbers", field=field)
    if any(abs(v) > tol.MAX_INPUT_MAGNITUDE for v in vals):
        raise CablewecError(f"pose values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in "
                            f"magnitude{unit}", field=field)


def spatial_angles(angles_deg=None, *, euler: str | None = None, quats=None) -> np.ndarray:
    """The angles ``(rx, ry, rz)`` ``(P, 3)`` in **radians** of cablewec's convention (``Rz Ry Rx``)
    of orientations people give: Euler angles ``(P, 3)`` in **degrees** in the convention
    ``euler`` (:mod:`cablewec.model.orientations`; None: cablewec's own, returned as they are), or
    quaternions ``(P, 4)`` ``(w, x, y, z)``.

    Examples
    --------
    >>> np.degrees(spatial_angles([[90.0, 0.0, 0.0]], euler="ZYX")).round(9).tolist()
    [[0.0, 0.0, 90.0]]
    """
    if quats is not None:
        Q = np.stack([quaternion_matrix(q) for q in np.atleast_2d(np.asarray(quats, float))])
        return default_angles(Q)
    rad = np.radians(np.atleast_2d(np.asarray(angles_deg, float)))
    if euler is None or check_sequence(euler) == DEFAULT_EULER:
        return rad
    return default_angles(euler_matrix(euler, rad))


def parse_pose(robot: Robot, text: str, *, euler: str | None = None,
               quat: str | None = None) -> np.ndarray:
    """Parse a pose as people write it into ``(1, pose_dim)`` (angles in radians).

    Parameters
    ----------
    robot : Robot
    text : str
        Comma-separated numbers, angles in degrees: planar ``"p,q[,angle]"``, spatial
        ``"x,y,z[,rx,ry,rz]"``; or the name of one of the robot's named poses
        (:attr:`cablewec.model.robot.Robot.named_poses`, e.g. ``"home"``).
    euler : str, optional
        Spatial robots: the Euler convention of the three angles
        (:mod:`cablewec.model.orientations`,
        e.g. ``"XYZ"``, intrinsic ``Rx Ry Rz``); default cablewec's ``"xyz"`` (``Rz Ry Rx``).
    quat : str, optional
        Spatial robots: the orientation as a quaternion ``"w,x,y,z"`` (normalised); ``text`` then
        gives the position only.

    Examples
    --------
    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="spatial", anchors=[[1, 0, 0], [0, 1, 0]], attachments=[[0, 0, 0]] * 2,
    ...           t_min=0, t_max=1)
    >>> np.degrees(parse_pose(r, "0,0,0", quat="0,0,0,1")[0, 3:]).round(9).tolist()
    [0.0, 0.0, 180.0]
    """
    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    arguments.text(text, "pose")
    arguments.text(euler, "euler", optional=True)
    arguments.text(quat, "quat", optional=True)
    name = text.strip()
    if name in robot.named_poses:
        for given, flag in ((euler, "euler"), (quat, "quat")):
            if given is not None:
                raise CablewecError(f"the named pose '{name}' has its orientation in the robot "
                                    f"file; give its numbers to use another convention",
                                    field=flag)
        return np.array(robot.named_poses[name], float)[None, :]
    vals = _numbers(text, "pose")
    if vals is None:
        if name.replace("_", "").replace("-", "").isalnum() and not name[:1].isdigit():
            known = ", ".join(robot.named_poses) or "none; add a [poses] table"
            raise CablewecError(f"no pose named {name!r} in the robot file (its named poses: "
                                f"{known})", field="pose")
        raise CablewecError(f"expected comma-separated numbers, got {text!r}",
                            field="pose") from None
    if robot.planar:
        for given, flag in ((euler, "euler"), (quat, "quat")):
            if given is not None:
                raise CablewecError("a planar robot has one angle, about the plane's normal: "
                                    "Euler conventions and quaternions are for spatial robots",
                                    field=flag)
    if quat is not None:
        if euler is not None:
            raise CablewecError("give the orientation once: Euler angles or a quaternion",
                                field="quat")
        if len(vals) != robot.dim:
            raise CablewecError(f"with a quaternion the pose is the position only (x,y,z), got "
                                f"{len(vals)} numbers", field="pose")
        _check_values(vals, "pose", " (m)")
        q = _numbers(quat, "quat")
        if q is None:
            raise CablewecError(f"expected comma-separated numbers w,x,y,z, got {quat!r}",
                                field="quat")
        return np.concatenate([vals, spatial_angles(quats=[q])[0]])[None, :]
    if len(vals) not in (robot.dim, robot.pose_dim):
        names = ",".join(robot.pose_names)
        raise CablewecError(f"a {robot.model} pose takes {robot.dim} or {robot.pose_dim} numbers "
                            f"({names}; angles in degrees), got {len(vals)}", field="pose")
    _check_values(vals, "pose", " (m, degrees)")
    vals += [0.0] * (robot.pose_dim - len(vals))
    pose = np.array(vals, float)
    if robot.planar:
        pose[robot.dim:] = np.radians(pose[robot.dim:])
    else:
        pose[3:] = spatial_angles(pose[None, 3:], euler=euler)[0]
    return pose[None, :]


def pose_to_degrees(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """Copy of poses ``(P, pose_dim)`` with angles in degrees, for output."""
    out = np.array(poses, float, copy=True)
    out[:, robot.dim:] = np.degrees(out[:, robot.dim:])
    return out
