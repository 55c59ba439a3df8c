"""The direction frame of Eq. 3: the direction of interest d and its completion o1, o2.

The frame is kept as the ``n x n`` matrix ``T`` whose columns are the frame's axes in world
components, so that the frame components of a wrench are ``T.T @ w`` (Eq. 3):

* spatial: ``T = blockdiag(R, R)`` with ``R = [d o1 o2]`` a rotation matrix; components
  ``f_d f_o1 f_o2 t_d t_o1 t_o2``;
* planar: ``T = blockdiag(R2, s)`` with ``R2 = [d o]``, ``o`` being ``d`` turned by +90 degrees in
  the ``(p, q)`` plane, and ``s = +1`` (or ``-1`` for a torque about the negative normal);
  components ``f_d f_o t``.

Completion rule (spatial, when only d is given): ``o2`` is world ``+z`` made orthogonal to d and
normalised, ``o1 = o2 x d``; when d is within about 2.6 degrees of the vertical
(``|d_z| > DIRECTION_VERTICAL_COS``) world ``+x`` is the reference instead: ``o1`` is ``+x`` made
orthogonal to d, ``o2 = d x o1``. So ``d = -y`` gives ``R = Rz(-90 deg)`` as in the paper's
Section 3.3, and ``d = +x`` gives the identity.
"""

from __future__ import annotations

import math

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.numbers import BLANKS, read_float
from cablewec.model.pose import cos_sin, rot_x, rot_y, rot_z
from cablewec.model.robot import PLANE_AXES, Robot

SPATIAL_COMPONENTS = ("f_d", "f_o1", "f_o2", "t_d", "t_o1", "t_o2")
PLANAR_COMPONENTS = ("f_d", "f_o", "t")


def component_names(robot: Robot) -> tuple[str, ...]:
    """Names of the direction-frame wrench components for this robot's model."""
    return PLANAR_COMPONENTS if robot.planar else SPATIAL_COMPONENTS


def complete_frame(d) -> np.ndarray:
    """Rotation matrices ``R = [d o1 o2]`` for directions ``d`` ``(..., 3)`` -> ``(..., 3, 3)``.

    Examples
    --------
    >>> (np.round(complete_frame([0.0, -1.0, 0.0]), 12) + 0.0).tolist()  # + 0.0: no -0.0
    [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    d = np.asarray(d, float)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    vertical = np.abs(d[..., 2]) > tol.DIRECTION_VERTICAL_COS
    ez = np.array([0.0, 0.0, 1.0])
    ex = np.array([1.0, 0.0, 0.0])
    # regular case: o2 from +z
    o2 = ez - d[..., 2:3] * d
    o2 = o2 / np.maximum(np.linalg.norm(o2, axis=-1, keepdims=True), 1e-300)
    o1 = np.cross(o2, d)
    # near-vertical case: o1 from +x
    o1v = ex - d[..., 0:1] * d
    o1v = o1v / np.maximum(np.linalg.norm(o1v, axis=-1, keepdims=True), 1e-300)
    o2v = np.cross(d, o1v)
    o1 = np.where(vertical[..., None], o1v, o1)
    o2 = np.where(vertical[..., None], o2v, o2)
    return np.stack([d, o1, o2], axis=-1)


def planar_frames(angles, sign=1.0) -> np.ndarray:
    """Planar frames ``T`` ``(D, 3, 3)`` for direction angles (rad) measured from +p toward +q."""
    a = np.atleast_1d(np.asarray(angles, float))
    c, s = cos_sin(a)  # exact at multiples of 90 degrees
    return _planar_frames_cs(c, s, sign)


def _planar_frames_cs(c, s, sign=1.0) -> np.ndarray:
    """Planar frames ``(D, 3, 3)`` from the cosines and sines ``(D,)`` of the direction angle."""
    T = np.zeros((c.size, 3, 3))
    T[:, 0, 0], T[:, 1, 0] = c, s
    T[:, 0, 1], T[:, 1, 1] = -s, c
    T[:, 2, 2] = sign
    return T


def spatial_frames(R) -> np.ndarray:
    """Spatial frames ``T = blockdiag(R, R)`` ``(D, 6, 6)`` from rotations ``(D, 3, 3)``."""
    R = np.asarray(R, float).reshape(-1, 3, 3)
    T = np.zeros((R.shape[0], 6, 6))
    T[:, :3, :3] = R
    T[:, 3:, 3:] = R
    return T


def frames_from_directions(robot: Robot, directions) -> np.ndarray:
    """Direction frames ``(D, n, n)`` for direction vectors ``(D, dim)`` (any non-zero length).

    Planar directions may also be given as angles in radians, shape ``(D,)``.
    """
    d = np.asarray(directions, float)
    if robot.planar and d.ndim == 1:
        return planar_frames(d)
    d = np.atleast_2d(d)
    if d.shape[1] != robot.dim:
        raise CablewecError(f"directions must have {robot.dim} components, got {d.shape[1]}",
                            field="direction")
    with np.errstate(invalid="ignore", divide="ignore"):  # scale first: 1e308 or 1e-320 parts
        big = np.max(np.abs(d), axis=1, keepdims=True)
        d = np.where(big > 0, d / np.where(big > 0, big, 1.0), d)
    norm = np.linalg.norm(d, axis=1)
    if not np.all(np.isfinite(norm)) or np.any(norm == 0):
        raise CablewecError("directions must be finite and non-zero", field="direction")
    if robot.planar:  # cosine and sine straight from d: exact for axis-aligned directions
        return _planar_frames_cs(d[:, 0] / norm, d[:, 1] / norm)
    return spatial_frames(complete_frame(d / norm[:, None]))


def frame_direction(robot: Robot, T: np.ndarray) -> np.ndarray:
    """World direction d of a frame ``(n, n)``: shape ``(dim,)``."""
    return T[: robot.dim, 0].copy()


_AXES = {"x": 0, "y": 1, "z": 2}


def _named_axis(text: str):
    t = text.strip().lower()
    sign = -1.0 if t.startswith("-") else 1.0
    t = t.lstrip("+-")
    if t in _AXES:
        return sign, _AXES[t]
    return None


def _is_rotation(R: np.ndarray) -> bool:
    k = R.shape[0]
    return bool(np.all(np.isfinite(R)) and np.allclose(R.T @ R, np.eye(k), atol=tol.ROTATION_ATOL)
                and np.linalg.det(R) > 0)


def _rotation_checked(R: np.ndarray, label: str) -> np.ndarray:
    if not _is_rotation(R):
        raise CablewecError(f"is not a rotation matrix (orthonormal to {tol.ROTATION_ATOL:g}, "
                            f"determinant +1); for rounded values use a form like rz:-90",
                            field=label)
    return R


def check_frame(robot: Robot, T, *, label: str = "direction") -> np.ndarray:
    """Validate a direction frame ``T`` ``(n, n)`` given directly; return it as a float array.

    Spatial frames must be ``blockdiag(R, R)`` with ``R`` a rotation; planar frames
    ``blockdiag(R2, s)`` with ``R2`` a 2-D rotation and ``s = +1`` or ``-1`` (see the module
    docstring). Orthonormality is checked to ``ROTATION_ATOL``.
    """
    T = np.asarray(T, dtype=float)
    n = robot.n
    if T.shape != (n, n):
        raise CablewecError(f"a {robot.model} direction frame has shape ({n}, {n}), got "
                            f"{T.shape}", field=label)
    return check_frames(robot, T[None], label=label)[0]


def check_frames(robot: Robot, T, *, label: str = "directions") -> np.ndarray:
    """Validate a batch of direction frames ``(D, n, n)`` (vectorised :func:`check_frame`)."""
    T = np.asarray(T, dtype=float)
    n = robot.n
    if T.ndim != 3 or T.shape[1:] != (n, n):
        raise CablewecError(f"{robot.model} direction frames have shape (D, {n}, {n}), got "
                            f"{T.shape}", field=label)
    atol = tol.ROTATION_ATOL
    k = 2 if robot.planar else 3
    R = T[:, :k, :k]
    with np.errstate(invalid="ignore", over="ignore"):
        ok = np.all(np.isfinite(T.reshape(T.shape[0], -1)), axis=1)
        ok &= np.all(np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(k)) <= atol, axis=(1, 2))
        ok &= np.linalg.det(np.where(np.isfinite(R), R, 0.0)) > 0
        ok &= np.all(np.abs(T[:, :k, k:]) <= atol, axis=(1, 2))
        ok &= np.all(np.abs(T[:, k:, :k]) <= atol, axis=(1, 2))
        if robot.planar:
            ok &= np.abs(np.abs(T[:, 2, 2]) - 1) <= atol
            what = "blockdiag(R2, +-1) with R2 a 2-D rotation"
        else:
            ok &= np.all(np.abs(T[:, 3:, 3:] - R) <= atol, axis=(1, 2))
            what = "blockdiag(R, R) with R a rotation"
    if not np.all(ok):
        which = "" if T.shape[0] == 1 else f" (frame {int(np.flatnonzero(~ok)[0])})"
        raise CablewecError(f"a {robot.model} direction frame must be {what}{which}", field=label)
    return T


def parse_direction(robot: Robot, text: str | None, *, torque: bool = False,
                    label: str = "direction") -> np.ndarray:
    """Direction frame ``T`` ``(n, n)`` from how people write a direction.

    Accepted forms
    --------------
    * a named world axis: ``+x``, ``-y``, ``z`` ...;
    * comma-separated components of d: ``1,0,0`` (spatial) or ``1,1`` (planar, in ``(p, q)``);
    * planar only: an angle in degrees from +p toward +q, e.g. ``30``; for a torque, the plane's
      normal axis (``+z``/``-z`` for ``"xy"``, ``+y``/``-y`` for ``"xz"``, ``+x``/``-x`` for
      ``"yz"``) picks its sign;
    * spatial only: a full rotation ``R = [d o1 o2]`` as 9 comma-separated numbers (row-major), or
      elementary rotations such as ``rz:-90`` or ``rz:-90,rx:30`` (degrees, applied left to right
      as a product ``Rz(-90) @ Rx(30)``).

    The default (``None``) is ``+x`` (force) or, for a planar torque, the positive normal.
    """
    if text is None or text.strip(BLANKS) == "":
        return planar_frames([0.0])[0] if robot.planar else np.eye(6)
    t = text.strip(BLANKS)  # ASCII blanks only, as around every number
    named = _named_axis(t)
    if robot.planar:
        normal = "xyz"[PLANE_AXES[robot.plane][2]]
        if named is not None:
            sign, ax = named
            axname = "xyz"[ax]
            if axname == normal:
                if not torque:
                    raise CablewecError(f"'{t}' is normal to the plane {robot.plane}: a planar "
                                        f"force direction lies in the plane", field=label)
                return planar_frames([0.0], sign=sign)[0]
            angle = 0.0 if axname == robot.plane[0] else math.pi / 2
            if sign < 0:
                angle += math.pi
            return planar_frames([angle])[0]
        vals = _numbers(t, label)
        if len(vals) == 1:
            return planar_frames([math.radians(vals[0])])[0]
        if len(vals) == 2:
            return frames_from_directions(robot, np.array([vals]))[0]
        raise CablewecError(f"a planar direction is an angle in degrees, two components or a "
                            f"named axis, got {len(vals)} numbers", field=label)
    if named is not None:
        d = np.zeros(3)
        d[named[1]] = named[0]
        return spatial_frames(complete_frame(d))[0]
    if ":" in t:
        R = np.eye(3)
        for part in t.split(","):
            axis, _, ang = part.partition(":")
            axis = axis.strip().lower()
            fn = {"rx": rot_x, "ry": rot_y, "rz": rot_z}.get(axis)
            if fn is None:
                raise CablewecError(f"unknown elementary rotation {axis!r} (use rx, ry, rz)",
                                    field=label)
            deg = _numbers(ang, label)
            if len(deg) != 1 or abs(deg[0]) > tol.MAX_INPUT_MAGNITUDE:
                raise CablewecError(f"an elementary rotation takes one angle in degrees, at "
                                    f"most {tol.MAX_INPUT_MAGNITUDE:g} in magnitude, got "
                                    f"{ang.strip()!r}", field=label)
            R = R @ fn(math.radians(deg[0]))
        return spatial_frames(R)[0]
    vals = _numbers(t, label)
    if len(vals) == 3:
        return frames_from_directions(robot, np.array([vals]))[0]
    if len(vals) == 9:
        R = _rotation_checked(np.array(vals).reshape(3, 3), label)
        return spatial_frames(R)[0]
    raise CablewecError(f"a spatial direction is a named axis, 3 components, 9 numbers of a "
                        f"rotation matrix or rotations like rz:-90, got {len(vals)} numbers",
                        field=label)


def _numbers(text: str, label: str) -> list[float]:
    try:
        vals = [read_float(v) for v in text.split(",")]
    except ValueError:
        raise CablewecError(f"cannot read {text!r} as a direction", field=label) from None
    if not all(math.isfinite(v) for v in vals):
        raise CablewecError("direction components must be finite", field=label)
    if len(vals) in (2, 3) and all(v == 0 for v in vals):
        raise CablewecError("direction must be non-zero", field=label)
    return vals
