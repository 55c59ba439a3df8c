"""Structure matrix S (Eq. 1) and wrench matrix W = [S w_e] (Eq. 2), batched over poses.

Column i of S is ``[u_i; r_i x u_i]`` with ``u_i`` the unit vector from the platform attachment
point toward the frame anchor and ``r_i`` the attachment point relative to the centre of mass, in
world axes. ``w = S tau + w_e = W [tau; 1]`` is the total wrench on the platform.

Planar robots are embedded in space (plane ``"xy"``: ``z = 0``; plane ``"xz"``: ``y = 0``), their
spatial S is computed and the rows ``[f_p, f_q, t]`` are kept: ``[f_x, f_y, t_z]`` for ``"xy"`` and
``[f_x, f_z, t_y]`` for ``"xz"``.
"""

from __future__ import annotations

import numpy as np

from . import tolerances as tol
from .errors import InvalidPoseError
from .pose import as_poses, embed, orientation, position
from .robot import Robot


def planar_rows(robot: Robot) -> list[int]:
    """Rows of the spatial wrench ``[f_x,f_y,f_z,t_x,t_y,t_z]`` that a planar robot keeps."""
    return [0, 1, 5] if robot.plane == "xy" else [0, 2, 4]


def cable_vectors(robot: Robot, poses) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-axis cable geometry for poses ``(P, pose_dim)`` (radians).

    Returns
    -------
    u : ndarray, shape (P, m, 3)
        Unit vectors from attachment point toward anchor.
    r : ndarray, shape (P, m, 3)
        Attachment points relative to the centre of mass, world axes.
    length : ndarray, shape (P, m)
        Cable lengths (straight line, m). A length of zero (below ZERO_CABLE_LENGTH_RTOL = 1e-6
        of the robot's scale, where rounding leaves ``u`` worse than 1e-10) leaves ``u``
        undefined: the rows of ``u`` are then NaN.
    """
    poses = as_poses(robot, poses)
    Q = orientation(robot, poses)  # (P,3,3)
    b = embed(robot, robot.attachments)  # (m,3)
    a = embed(robot, robot.anchors)  # (m,3)
    r = np.einsum("pij,mj->pmi", Q, b)
    vec = a[None, :, :] - position(robot, poses)[:, None, :] - r
    length = np.linalg.norm(vec, axis=-1)
    zero = length <= tol.ZERO_CABLE_LENGTH_RTOL * robot.length_scale
    with np.errstate(invalid="ignore", divide="ignore"):
        u = vec / np.where(zero, np.nan, length)[..., None]
    return u, r, length


def invalid_poses(robot: Robot, poses) -> np.ndarray:
    """Mask ``(P,)`` of poses at which some cable has zero length (attachment on its anchor)."""
    _, _, length = cable_vectors(robot, poses)
    return np.any(length <= tol.ZERO_CABLE_LENGTH_RTOL * robot.length_scale, axis=1)


def structure_matrix(robot: Robot, poses, *, strict: bool = True) -> np.ndarray:
    """Structure matrix S of Eq. 1 at each pose, shape ``(P, n, m)``.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim) or (pose_dim,)
        Poses, angles in radians (see :mod:`cablewec.pose`).
    strict : bool
        If True, a pose with a zero-length cable raises :class:`InvalidPoseError`; if False its
        matrix is NaN (batch callers mark such poses).

    Examples
    --------
    A point platform at the origin with one cable toward (1, 0): column ``[1, 0, 0]``.

    >>> from cablewec.robot import Robot
    >>> r = Robot(model="planar", plane="xy", anchors=[[1, 0], [0, 1]],
    ...           attachments=[[0, 0], [0, 0]], t_min=0, t_max=1)
    >>> structure_matrix(r, [0, 0, 0])[0].tolist()
    [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]
    """
    u, r, length = cable_vectors(robot, poses)
    bad = np.isnan(u[..., 0])
    if strict and bad.any():
        p, i = np.argwhere(bad)[0]
        where = "this pose" if bad.shape[0] == 1 else f"pose index {p}"
        raise InvalidPoseError(
            f"the attachment point of cable {i + 1} lies on its anchor at {where} "
            f"(zero-length cable, shorter than {tol.ZERO_CABLE_LENGTH_RTOL:g} of the robot's "
            f"size): its direction is undefined", field="pose")
    t = np.cross(r, u)
    # entries below their own rounding error are exact zeros of the geometry (a cable through
    # the centre of mass has r x u = 0, not 1e-17): keep them zero, so that a rank-deficient S
    # stays exactly rank-deficient instead of gaining rows of rounding noise
    eps = np.finfo(float).eps
    ends = (np.linalg.norm(embed(robot, robot.anchors), axis=-1)[None, :]
            + np.linalg.norm(position(robot, as_poses(robot, poses)), axis=-1)[:, None]
            + 2.0 * np.linalg.norm(r, axis=-1))
    with np.errstate(invalid="ignore", divide="ignore"):  # zero-length cables: NaN columns
        u_err = 16.0 * eps * ends / length  # (P, m), relative to |u| = 1
        u = np.where(np.abs(u) <= u_err[..., None], 0.0, u)
        t = np.where(np.abs(t) <= (np.linalg.norm(r, axis=-1) * u_err)[..., None], 0.0, t)
    S6 = np.concatenate([u, t], axis=-1).transpose(0, 2, 1)  # (P,6,m)
    if robot.planar:
        return S6[:, planar_rows(robot), :]
    return S6


def external_wrench(robot: Robot, n_poses: int, extra=None) -> np.ndarray:
    """External wrench w_e at the centre of mass, world axes, shape ``(P, n)``.

    Gravity ``-mass * gravity`` along world -z (no torque: the centre of mass is the reference
    point), plus the robot's ``external_wrench``, plus ``extra`` (shape ``(n,)``) if given. In plane
    ``"xy"`` gravity is normal to the plane and has no in-plane component.
    """
    w6 = np.zeros(6)
    w6[2] = -robot.mass * robot.gravity
    w = w6[planar_rows(robot)] if robot.planar else w6
    w = w + robot.external_wrench
    if extra is not None:
        w = w + np.asarray(extra, float)
    return np.broadcast_to(w, (n_poses, robot.n)).copy()


def wrench_matrix(robot: Robot, poses, *, extra_wrench=None, strict: bool = True) -> np.ndarray:
    """Wrench matrix W = [S w_e] of Eq. 2, shape ``(P, n, m + 1)``: ``w = W @ [tau; 1]``."""
    S = structure_matrix(robot, poses, strict=strict)
    we = external_wrench(robot, S.shape[0], extra_wrench)
    return np.concatenate([S, we[:, :, None]], axis=2)


def structure_rank(S: np.ndarray) -> np.ndarray:
    """Numerical rank of each structure matrix ``(P, n, m)`` -> ``(P,)`` (RANK_RTOL)."""
    sv = np.linalg.svd(np.nan_to_num(S), compute_uv=False)
    top = sv[:, :1]
    return np.sum(sv > tol.RANK_RTOL * np.maximum(top, 1e-300), axis=1)
