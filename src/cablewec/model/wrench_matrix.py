"""Structure matrix S (Eq. 1) and wrench matrix W = [S w_e] (Eq. 2), batched over poses.

A pose places the platform frame: its origin at ``p`` and its axes turned by ``Q``
(:mod:`cablewec.model.pose`). On the platform, in the platform frame, are the attachment points
``b_i``,
the centre of mass ``c`` and the wrench point ``p_w`` (:class:`cablewec.model.robot.Robot`; by
default
``c = p_w = 0``). Every wrench is taken about the wrench point, whose world position is
``p_W = p + Q p_w``, in world axes:

* Eq. 1: column i of S is ``[u_i; r_i x u_i]`` with ``r_i = Q (b_i - p_w)`` the attachment point
  relative to the wrench point and ``u_i = (a_i - p - Q b_i) / |a_i - p - Q b_i|
  = (a_i - p_W - r_i) / |...|`` the unit vector from the attachment point toward the frame anchor
  ``a_i``: a cable's force is ``tau_i u_i``, its torque about the wrench point
  ``r_i x tau_i u_i``.
* Eq. 2: ``w_e = [m g; (Q (c - p_w)) x m g] + w_x`` with ``g = (0, 0, -gravity)``: the weight
  acts at the centre of mass, so about the wrench point it has the torque of the lever
  ``Q (c - p_w)``, which turns with the platform (the only part of ``w_e`` that depends on the
  pose); ``w_x`` is the robot's ``external_wrench`` plus a query's extra wrench, both wrenches
  about the wrench point in world axes. ``w = S tau + w_e = W [tau; 1]`` is the total wrench on
  the platform about the wrench point.

A cable over a swivel pulley (:mod:`cablewec.model.pulleys`) leaves the frame from the point ``C_i``
where it leaves its wheel, which moves with the pose: ``u_i`` points from the attachment point
toward ``C_i`` instead of ``a_i`` (:func:`cable_exits`); the rest is unchanged.

With ``c = p_w = 0`` (every robot file without ``com``/``wrench_point``) this is the paper's model
with the reference point at the centre of mass, to the last bit. A robot whose wrench point is its
centre of mass is the robot with attachments ``b_i - c`` posed at ``p + Q c``: moving the
reference point changes the torque rows, not the set of cable forces.

Planar robots are embedded in space (plane ``"xy"``: ``z = 0``; ``"xz"``: ``y = 0``; ``"yz"``:
``x = 0``), their spatial S is computed and the rows ``[f_p, f_q, t]`` are kept:
``[f_x, f_y, t_z]`` for ``"xy"``, ``[f_x, f_z, t_y]`` for ``"xz"`` and ``[f_y, f_z, t_x]`` for
``"yz"``.
"""

from __future__ import annotations

import numpy as np

from cablewec._base import arguments
from cablewec._base import tolerances as tol
from cablewec._base.errors import InvalidPoseError
from cablewec.model.pose import as_poses, embed, orientation, wrench_point_position
from cablewec.model.pulleys import DEGENERACY, OK, PulleyGeometry, pulley_geometry
from cablewec.model.robot import Robot


def planar_rows(robot: Robot) -> list[int]:
    """Rows of the spatial wrench ``[f_x,f_y,f_z,t_x,t_y,t_z]`` that a planar robot keeps."""
    return {"xy": [0, 1, 5], "xz": [0, 2, 4], "yz": [1, 2, 3]}[robot.plane]


def cable_exits(robot: Robot, poses, points=None) -> np.ndarray:
    """The points the cables leave the frame from toward the platform, world coordinates:
    the anchors ``(1, m, 3)`` for a robot without pulleys, else the pulleys' leaving points
    ``(P, m, 3)`` at poses ``(P, pose_dim)`` (:func:`cablewec.model.pulleys.pulley_geometry`; NaN
    where
    a pulley is degenerate). ``points``: the attachment points' world positions ``(P, m, 3)``
    when the caller has them."""
    a = embed(robot, robot.anchors)[None]
    if not robot.has_pulleys:
        return a
    return pulley_state(robot, poses, points, full=False).leaving


def pulley_state(robot: Robot, poses, points=None, *, full: bool = True) -> PulleyGeometry:
    """Swivel-pulley geometry of ``robot`` (which has pulleys) at poses ``(P, pose_dim)``:
    leaving points, wheel centres, swivel and wrap angles, lengths (:mod:`cablewec.model.pulleys`;
    ``full=False``: the leaving points and degeneracy codes only)."""
    if points is None:
        poses = as_poses(robot, poses)
        Q = orientation(robot, poses)
        b = embed(robot, robot.attachments - robot.wrench_point)
        points = (wrench_point_position(robot, poses)[:, None, :]
                  + np.einsum("pij,mj->pmi", Q, b))
    return pulley_geometry(embed(robot, robot.anchors), embed(robot, robot.pulley_axis),
                           robot.pulley_radius, points,
                           zero_length=tol.ZERO_CABLE_LENGTH_RTOL * robot.length_scale,
                           full=full)


def _cable_geometry(robot: Robot, poses):
    """``u, r, length`` of :func:`cable_vectors` and the points the cables leave the frame from
    (:func:`cable_exits`)."""
    poses = as_poses(robot, poses)
    Q = orientation(robot, poses)  # (P,3,3)
    b = embed(robot, robot.attachments - robot.wrench_point)  # (m,3), from the wrench point
    r = np.einsum("pij,mj->pmi", Q, b)
    pw = wrench_point_position(robot, poses)[:, None, :]
    a = cable_exits(robot, poses, pw + r if robot.has_pulleys else None)  # (1 or P, m, 3)
    vec = a - pw - r
    length = np.linalg.norm(vec, axis=-1)
    with np.errstate(invalid="ignore"):  # NaN leaving points of degenerate pulleys
        zero = ~(length > tol.ZERO_CABLE_LENGTH_RTOL * robot.length_scale)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = vec / np.where(zero, np.nan, length)[..., None]
    return u, r, length, a


def cable_vectors(robot: Robot, poses) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-axis cable geometry for poses ``(P, pose_dim)`` (radians).

    Returns
    -------
    u : ndarray, shape (P, m, 3)
        Unit vectors from attachment point toward anchor (with a swivel pulley: toward the point
        the cable leaves the pulley, :mod:`cablewec.model.pulleys`).
    r : ndarray, shape (P, m, 3)
        Attachment points relative to the wrench point, world axes: ``Q (b_i - p_w)``.
    length : ndarray, shape (P, m)
        Cable lengths (straight line from the anchor or the pulley's leaving point, m). A length
        of zero (below ZERO_CABLE_LENGTH_RTOL = 1e-6 of the robot's scale, where rounding leaves
        ``u`` worse than 1e-10) leaves ``u`` undefined: the rows of ``u`` are then NaN, as they
        are where a pulley is degenerate (length NaN).
    """
    u, r, length, _ = _cable_geometry(robot, poses)
    return u, r, length


def invalid_poses(robot: Robot, poses) -> np.ndarray:
    """Mask ``(P,)`` of poses at which some cable has zero length (attachment on its anchor) or
    a degenerate pulley."""
    u, _, _ = cable_vectors(robot, poses)
    return np.any(np.isnan(u[..., 0]), axis=1)


def structure_matrix(robot: Robot, poses, *, strict: bool = True) -> np.ndarray:
    """Structure matrix S of Eq. 1 at each pose, shape ``(P, n, m)``.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim) or (pose_dim,)
        Poses, angles in radians (see :mod:`cablewec.model.pose`).
    strict : bool
        If True, a pose with a zero-length cable raises :class:`InvalidPoseError`; if False its
        matrix is NaN (batch callers mark such poses).

    Examples
    --------
    A point platform at the origin with one cable toward (1, 0): column ``[1, 0, 0]``.

    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xy", anchors=[[1, 0], [0, 1]],
    ...           attachments=[[0, 0], [0, 0]], t_min=0, t_max=1)
    >>> structure_matrix(r, [0, 0, 0])[0].tolist()
    [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]
    """
    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    arguments.boolean(strict, "strict")
    u, r, length, a = _cable_geometry(robot, poses)
    bad = np.isnan(u[..., 0])
    if strict and bad.any():
        p, i = np.argwhere(bad)[0]
        where = "this pose" if bad.shape[0] == 1 else f"pose index {p}"
        code = (pulley_state(robot, as_poses(robot, poses)[p:p + 1],
                             full=False).degenerate[0, i]
                if robot.has_pulleys else OK)
        if code != OK:
            raise InvalidPoseError(f"the attachment point of cable {i + 1} {DEGENERACY[code]} "
                                   f"at {where}", field="pose")
        raise InvalidPoseError(
            f"the attachment point of cable {i + 1} lies on its anchor at {where} "
            f"(zero-length cable, shorter than {tol.ZERO_CABLE_LENGTH_RTOL:g} of the robot's "
            f"size): its direction is undefined", field="pose")
    t = np.cross(r, u)
    # entries below their own rounding error are exact zeros of the geometry (a cable through
    # the centre of mass has r x u = 0, not 1e-17): keep them zero, so that a rank-deficient S
    # stays exactly rank-deficient instead of gaining rows of rounding noise
    eps = np.finfo(float).eps
    ends = (np.linalg.norm(a, axis=-1)
            + np.linalg.norm(wrench_point_position(robot, as_poses(robot, poses)),
                             axis=-1)[:, None]
            + 2.0 * np.linalg.norm(r, axis=-1))
    with np.errstate(invalid="ignore", divide="ignore"):  # zero-length cables: NaN columns
        u_err = 16.0 * eps * ends / length  # (P, m), relative to |u| = 1
        u = np.where(np.abs(u) <= u_err[..., None], 0.0, u)
        t = np.where(np.abs(t) <= (np.linalg.norm(r, axis=-1) * u_err)[..., None], 0.0, t)
    S6 = np.concatenate([u, t], axis=-1).transpose(0, 2, 1)  # (P,6,m)
    if robot.planar:
        return S6[:, planar_rows(robot), :]
    return S6


def constant_wrench(robot: Robot, extra=None) -> np.ndarray:
    """The part of w_e (Eq. 2) that no pose changes, shape ``(n,)``: the weight's force
    ``-mass * gravity`` along world -z, plus the robot's ``external_wrench``, plus ``extra``
    (shape ``(n,)``) if given. In plane ``"xy"`` gravity is normal to the plane and has no in-plane
    component."""
    w6 = np.zeros(6)
    w6[2] = -robot.mass * robot.gravity
    w = w6[planar_rows(robot)] if robot.planar else w6
    w = w + robot.external_wrench
    if extra is not None:
        w = w + np.asarray(extra, float)
    return w


def weight_lever(robot: Robot) -> np.ndarray:
    """``mass * gravity * (c - p_w)``, platform frame, shape ``(3,)``: the weight's torque about the
    wrench point is ``(Q l) x (0, 0, -1)`` for this ``l`` (zero when the wrench point is the centre
    of mass)."""
    return robot.mass * robot.gravity * embed(robot, robot.com - robot.wrench_point)


def weight_torque(robot: Robot, poses) -> np.ndarray | None:
    """The weight's torque about the wrench point at each pose, rows of the robot's wrench, shape
    ``(P, n)``; None if it is zero at every pose (the wrench point is the centre of mass, or the
    weight is zero)."""
    lever = weight_lever(robot)
    if not np.any(lever != 0.0):
        return None
    poses = as_poses(robot, poses)
    ql = orientation(robot, poses) @ lever  # (P, 3)
    t6 = np.zeros((poses.shape[0], 6))
    # (Q l) x (0, 0, -1) = (-(Ql)_y, (Ql)_x, 0)
    t6[:, 3] = -ql[:, 1]
    t6[:, 4] = ql[:, 0]
    return t6[:, planar_rows(robot)] if robot.planar else t6


def external_wrench(robot: Robot, poses, extra=None) -> np.ndarray:
    """External wrench w_e of Eq. 2 about the wrench point, world axes, shape ``(P, n)``.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim), or int
        The poses (radians). A count P is enough for a robot whose w_e does not depend on the
        pose (its weight has no torque about the wrench point); for any other it is refused.
    extra : array_like, shape (n,), optional
        A query's extra wrench.

    Notes
    -----
    :func:`constant_wrench` plus :func:`weight_torque`.
    """
    w = constant_wrench(robot, extra)
    if isinstance(poses, (int, np.integer)):
        if np.any(weight_lever(robot) != 0.0):
            raise ValueError("this robot's w_e depends on the pose (its weight has a torque about "
                             "the wrench point): pass the poses, not their count")
        return np.broadcast_to(w, (int(poses), robot.n)).copy()
    torque = weight_torque(robot, poses)
    P = as_poses(robot, poses).shape[0]
    out = np.broadcast_to(w, (P, robot.n)).copy()
    if torque is not None:
        out += torque
    return out


def wrench_matrix(robot: Robot, poses, *, extra_wrench=None, strict: bool = True) -> np.ndarray:
    """Wrench matrix W = [S w_e] of Eq. 2, shape ``(P, n, m + 1)``: ``w = W @ [tau; 1]``."""
    S = structure_matrix(robot, poses, strict=strict)
    if extra_wrench is not None:
        extra_wrench = arguments.floats(extra_wrench, "extra_wrench",
                                        what="external wrench values")
        if extra_wrench.shape != (robot.n,):
            arguments.fail("extra_wrench", f"the extra external wrench has {robot.n} components "
                                           f"for a {robot.model} robot, got shape "
                                           f"{extra_wrench.shape}")
    we = external_wrench(robot, poses, extra_wrench)
    return np.concatenate([S, we[:, :, None]], axis=2)


def structure_rank(S: np.ndarray) -> np.ndarray:
    """Numerical rank of each structure matrix ``(P, n, m)`` -> ``(P,)`` (RANK_RTOL)."""
    sv = np.linalg.svd(np.nan_to_num(S), compute_uv=False)
    top = sv[:, :1]
    return np.sum(sv > tol.RANK_RTOL * np.maximum(top, 1e-300), axis=1)
