"""Orientations as people have them: Euler angles in any of 24 conventions, and quaternions.

Inside cablewec a spatial pose carries the angles ``(rx, ry, rz)`` of ``Q = Rz(rz) Ry(ry) Rx(rx)``
(:mod:`cablewec.model.pose`). Other tools use other conventions; this module turns theirs into that
one.

Euler sequences follow scipy's naming (:meth:`scipy.spatial.transform.Rotation.from_euler`): three
axis letters, upper case for *intrinsic* rotations (about the body's axes as they turn), lower
case for *extrinsic* ones (about the fixed world axes). For angles ``(a, b, c)``:

* intrinsic ``"ABC"``: ``Q = R_A(a) @ R_B(b) @ R_C(c)`` -- e.g. ``"XYZ"``, CASPR's
  ``SPATIAL_EULER_XYZ``, is ``Rx(a) Ry(b) Rz(c)``;
* extrinsic ``"abc"``: ``Q = R_c(c) @ R_b(b) @ R_a(a)`` -- e.g. ``"xyz"`` is ``Rz(c) Ry(b) Rx(a)``,
  cablewec's own convention (:data:`DEFAULT_EULER`).

Twelve axis sequences (:data:`AXIS_SEQUENCES`: the six Tait-Bryan ones such as ``XYZ`` and the
six proper Euler ones such as ``ZXZ``), each intrinsic or extrinsic, make 24 conventions.

Quaternions are ``(w, x, y, z)``, scalar first, ``Q`` the rotation of the unit quaternion
``q / |q|``; ``q`` and ``-q`` give the same ``Q``. A zero quaternion is no rotation and is refused.
"""

from __future__ import annotations

import math

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError

#: The axis sequences: six Tait-Bryan (three distinct axes), six proper Euler (first = last).
AXIS_SEQUENCES = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX",
                  "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ")
#: cablewec's own convention: extrinsic x, y, z = ``Rz(rz) Ry(ry) Rx(rx)``.
DEFAULT_EULER = "xyz"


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


_ROT = {"x": rot_x, "y": rot_y, "z": rot_z}


def check_sequence(seq: str, *, field: str = "euler") -> str:
    """``seq`` if it names a supported Euler convention, else a :class:`CablewecError`.

    Examples
    --------
    >>> check_sequence("XYZ")
    'XYZ'
    """
    s = str(seq).strip()
    if s.upper() in AXIS_SEQUENCES and (s.isupper() or s.islower()):
        return s
    raise CablewecError(f"unknown Euler sequence {str(seq)!r}: give three axes such as XYZ "
                        f"(upper case: intrinsic, about the turning body's axes) or xyz (lower "
                        f"case: extrinsic, about the world axes); the axis sequences are "
                        f"{', '.join(AXIS_SEQUENCES)}", field=field)


def euler_matrix(seq: str, angles) -> np.ndarray:
    """Rotation matrices ``(P, 3, 3)`` of Euler angles ``(P, 3)`` (radians) in convention ``seq``.

    Examples
    --------
    >>> import math
    >>> Q = euler_matrix("XYZ", [[0.0, 0.0, math.pi / 2]])[0]
    >>> (Q @ [1.0, 0.0, 0.0]).tolist()
    [0.0, 1.0, 0.0]
    """
    seq = check_sequence(seq)
    a = np.atleast_2d(np.asarray(angles, float))
    mats = [_ROT[ax.lower()](a[:, i]) for i, ax in enumerate(seq)]
    if seq.isupper():  # intrinsic: R_A(a) R_B(b) R_C(c)
        return mats[0] @ mats[1] @ mats[2]
    return mats[2] @ mats[1] @ mats[0]  # extrinsic: R_c(c) R_b(b) R_a(a)


def default_angles(Q) -> np.ndarray:
    """The angles ``(rx, ry, rz)`` ``(P, 3)`` (radians) with ``Rz(rz) Ry(ry) Rx(rx) = Q``.

    ``ry`` in ``[-pi/2, pi/2]``. At ``ry = +-pi/2`` (gimbal lock) only ``rx -+ rz`` is defined:
    ``rz`` is read first and ``rx`` from what is left, ``Rx(rx) = Ry(ry)^T Rz(rz)^T Q``, so the
    angles give ``Q`` back to rounding whatever ``rz`` is.
    """
    Q = np.asarray(Q, float).reshape(-1, 3, 3)
    ry = np.arctan2(-Q[:, 2, 0], np.hypot(Q[:, 0, 0], Q[:, 1, 0]))
    rz = np.arctan2(Q[:, 1, 0], Q[:, 0, 0])
    M = np.swapaxes(rot_z(rz) @ rot_y(ry), -1, -2) @ Q  # = Rx(rx) up to rounding
    rx = np.arctan2(M[:, 2, 1], M[:, 1, 1])
    return np.stack([rx, ry, rz], axis=-1) + 0.0  # no -0.0 in what people read


def quaternion_matrix(q, *, field: str = "quat") -> np.ndarray:
    """The rotation matrix ``(3, 3)`` of a quaternion ``(w, x, y, z)``, normalised first.

    Raises
    ------
    CablewecError
        ``q`` is not 4 finite numbers, or its norm is below ``QUATERNION_MIN_NORM``.

    Examples
    --------
    >>> quaternion_matrix([2.0, 0.0, 0.0, 0.0]).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    q = np.asarray(q, float).ravel()
    if q.size != 4:
        raise CablewecError(f"a quaternion has 4 numbers (w,x,y,z), got {q.size}", field=field)
    if not np.all(np.isfinite(q)):
        raise CablewecError("quaternion components must be finite numbers", field=field)
    norm = float(np.linalg.norm(q))
    if not norm > tol.QUATERNION_MIN_NORM:
        raise CablewecError(f"a zero quaternion (norm {norm:g}) is no rotation: give w,x,y,z "
                            f"with w = 1 for none", field=field)
    w, x, y, z = q / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])
