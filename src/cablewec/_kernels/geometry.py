"""The wrench matrix ``W = [S w_e]`` of one pose (Eq. 1-2), in compiled code.

The same conventions as :mod:`cablewec.model.wrench_matrix` (which stays the reference): column i
of S
(Eq. 1) is ``[u_i; r_i x u_i]`` with ``r_i = Q (b_i - p_w)`` the attachment point relative to the
wrench point ``p_w`` in world axes and ``u_i`` the unit vector from the attachment point
``p_W + r_i`` toward the anchor, ``p_W = p + Q p_w`` the wrench point's world position; w_e
(Eq. 2) is the constant part ``we`` plus the weight's torque about the wrench point
``(Q l) x (0, 0, -1)``, ``l = m g (c - p_w)``; a planar robot keeps the rows ``rows`` of the
spatial wrench. Orientation ``Q``: planar ``"xy"`` Rz(angle), ``"xz"`` Ry(angle), ``"yz"``
Rx(angle), spatial ``Rz(rz) @ Ry(ry) @ Rx(rx)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from cablewec._kernels import entry

#: Geometry modes handed to :func:`pose_wrench`.
MODE_XY, MODE_XZ, MODE_SPATIAL, MODE_YZ = 0, 1, 2, 3


def geometry_arrays(robot):
    """Arrays :func:`pose_wrench` takes for ``robot``: ``(mode, anchors3 (m,3), attach3 (m,3),
    rows (n,), limits)``: ``attach3`` the attachment points relative to the wrench point
    (``b_i - p_w``, platform frame), ``limits = [zero cable length (m), ANGLE_SNAP_ULPS,
    p_w (3), l (3)]`` with the wrench point ``p_w`` and the weight's lever ``l = m g (c - p_w)``
    (platform frame, :func:`cablewec.model.wrench_matrix.weight_lever`)."""
    from cablewec._base import tolerances as tol
    from cablewec.model.pose import embed
    from cablewec.model.wrench_matrix import planar_rows, weight_lever

    if robot.planar:
        mode = {"xy": MODE_XY, "xz": MODE_XZ, "yz": MODE_YZ}[robot.plane]
        rows = np.array(planar_rows(robot), dtype=np.int64)
    else:
        mode = MODE_SPATIAL
        rows = np.arange(6, dtype=np.int64)
    a3 = np.ascontiguousarray(embed(robot, robot.anchors), dtype=np.float64)
    b3 = np.ascontiguousarray(embed(robot, robot.attachments - robot.wrench_point),
                              dtype=np.float64)
    limits = np.concatenate([[tol.ZERO_CABLE_LENGTH_RTOL * robot.length_scale,
                              tol.ANGLE_SNAP_ULPS], embed(robot, robot.wrench_point),
                             weight_lever(robot)])
    return mode, a3, b3, rows, limits


@njit(cache=True)
def cos_sin(a, snap_ulps):
    """``(cos a, sin a)``, exact at multiples of 90 degrees: as
    :func:`cablewec.model.pose.cos_sin`."""
    k = math.floor(a / (math.pi / 2) + 0.5)
    if abs(a - k * (math.pi / 2)) <= snap_ulps * 2.220446049250313e-16 * abs(a):
        q = int(k % 4.0)
        return (1.0, 0.0) if q == 0 else (0.0, 1.0) if q == 1 else (
            (-1.0, 0.0) if q == 2 else (0.0, -1.0))
    return math.cos(a), math.sin(a)


@njit(cache=True)
def pose_wrench(mode, pose, a3, b3, rows, we, limits, Wp):
    """Fill ``Wp`` ``(n, m + 1)`` with ``[S w_e]`` at ``pose``; False (and NaN) if a cable has
    zero length (``limits`` as :func:`geometry_arrays` gives it)."""
    zero_length, snap = limits[0], limits[1]
    m = a3.shape[0]
    n = rows.shape[0]
    q = np.empty((3, 3))
    px = pose[0]
    if mode == MODE_SPATIAL:
        py = pose[1]
        pz = pose[2]
        cx, sx = cos_sin(pose[3], snap)
        cy, sy = cos_sin(pose[4], snap)
        cz, sz = cos_sin(pose[5], snap)
        q[0, 0] = cz * cy
        q[1, 0] = sz * cy
        q[2, 0] = -sy
        q[0, 1] = -sz * cx + cz * sy * sx
        q[1, 1] = cz * cx + sz * sy * sx
        q[2, 1] = cy * sx
        q[0, 2] = sz * sx + cz * sy * cx
        q[1, 2] = -cz * sx + sz * sy * cx
        q[2, 2] = cy * cx
    else:
        c, s = cos_sin(pose[2], snap)
        for i in range(3):
            for j in range(3):
                q[i, j] = 0.0
        if mode == MODE_XY:
            py = pose[1]
            pz = 0.0
            q[0, 0] = c
            q[0, 1] = -s
            q[1, 0] = s
            q[1, 1] = c
            q[2, 2] = 1.0
        elif mode == MODE_YZ:
            px = 0.0
            py = pose[0]
            pz = pose[1]
            q[0, 0] = 1.0
            q[1, 1] = c
            q[1, 2] = -s
            q[2, 1] = s
            q[2, 2] = c
        else:
            py = 0.0
            pz = pose[1]
            q[0, 0] = c
            q[0, 2] = s
            q[1, 1] = 1.0
            q[2, 0] = -s
            q[2, 2] = c
    # the wrench point's world position p + Q p_w (the origin's when p_w = 0, exactly)
    wx, wy, wz = limits[2], limits[3], limits[4]
    if wx != 0.0 or wy != 0.0 or wz != 0.0:
        px += q[0, 0] * wx + q[0, 1] * wy + q[0, 2] * wz
        py += q[1, 0] * wx + q[1, 1] * wy + q[1, 2] * wz
        pz += q[2, 0] * wx + q[2, 1] * wy + q[2, 2] * wz
    col = np.empty(6)
    ok = True
    pn = math.sqrt(px * px + py * py + pz * pz)
    eps = 2.220446049250313e-16
    for i in range(m):
        bx, by, bz = b3[i, 0], b3[i, 1], b3[i, 2]
        rx = q[0, 0] * bx + q[0, 1] * by + q[0, 2] * bz
        ry = q[1, 0] * bx + q[1, 1] * by + q[1, 2] * bz
        rz = q[2, 0] * bx + q[2, 1] * by + q[2, 2] * bz
        vx = a3[i, 0] - px - rx
        vy = a3[i, 1] - py - ry
        vz = a3[i, 2] - pz - rz
        ln = math.sqrt(vx * vx + vy * vy + vz * vz)
        if not (ln > zero_length):
            ok = False
            for j in range(n):
                Wp[j, i] = np.nan
            continue
        ux, uy, uz = vx / ln, vy / ln, vz / ln
        col[0] = ux
        col[1] = uy
        col[2] = uz
        col[3] = ry * uz - rz * uy
        col[4] = rz * ux - rx * uz
        col[5] = rx * uy - ry * ux
        # entries below their own rounding error are exact zeros of the geometry, as in
        # wrench_matrix.structure_matrix (a cable through the centre of mass has r x u = 0)
        rn = math.sqrt(rx * rx + ry * ry + rz * rz)
        an = math.sqrt(a3[i, 0] * a3[i, 0] + a3[i, 1] * a3[i, 1] + a3[i, 2] * a3[i, 2])
        u_err = 16.0 * eps * (an + pn + 2.0 * rn) / ln
        for j in range(3):
            if abs(col[j]) <= u_err:
                col[j] = 0.0
            if abs(col[3 + j]) <= rn * u_err:
                col[3 + j] = 0.0
        for j in range(n):
            Wp[j, i] = col[rows[j]]
    for j in range(n):
        Wp[j, m] = we[j]
    lx, ly, lz = limits[5], limits[6], limits[7]
    if lx != 0.0 or ly != 0.0 or lz != 0.0:
        # the weight's torque about the wrench point: (Q l) x (0, 0, -1) = (-(Ql)_y, (Ql)_x, 0)
        for j in range(6):
            col[j] = 0.0
        col[3] = -(q[1, 0] * lx + q[1, 1] * ly + q[1, 2] * lz)
        col[4] = q[0, 0] * lx + q[0, 1] * ly + q[0, 2] * lz
        for j in range(n):
            Wp[j, m] += col[rows[j]]
    return ok


@entry(8)
@njit(cache=True, parallel=True)
def wrench_batch(poses, mode, a3, b3, rows, we, limits, nchunks, W):
    """Fill ``W`` ``(P, n, m + 1)`` with the wrench matrices of ``poses`` ``(P, pose_dim)``."""
    P = poses.shape[0]
    for ch in prange(nchunks):
        start = (ch * P) // nchunks
        stop = ((ch + 1) * P) // nchunks
        for p in range(start, stop):
            pose_wrench(mode, poses[p], a3, b3, rows, we, limits, W[p])


@njit(cache=True)
def rotate_rows(T, Wp, noise, Mp):
    """``Mp = T.T @ Wp`` (Eq. 3) for one pose, an entry at most ``noise * sum_j |T_ji| |Wp_jk|``
    (its rounding bound) set to 0, as :func:`cablewec.model.query.frame_rows` does."""
    n, m1 = Wp.shape
    for i in range(n):
        for k in range(m1):
            s = 0.0
            a = 0.0
            for j in range(n):
                s += T[j, i] * Wp[j, k]
                a += abs(T[j, i] * Wp[j, k])
            Mp[i, k] = 0.0 if abs(s) <= noise * a else s


@entry(4)
@njit(cache=True, parallel=True)
def frame_rows_batch(W, T, noise, nchunks, M):
    """Fill ``M`` ``(P, n, m + 1)`` with ``T.T @ W[p]`` (Eq. 3) for a frame ``T`` ``(n, n)``."""
    P = W.shape[0]
    for ch in prange(nchunks):
        start = (ch * P) // nchunks
        stop = ((ch + 1) * P) // nchunks
        for p in range(start, stop):
            rotate_rows(T, W[p], noise, M[p])


@entry(10)
@njit(cache=True, parallel=True)
def frame_wrench_batch(poses, mode, a3, b3, rows, we, limits, T, noise, nchunks, M):
    """Fill ``M`` ``(P, n, m + 1)`` with ``T.T @ W`` (Eq. 3) straight from the poses, W being
    built per pose in a local buffer (one pass over memory)."""
    P = poses.shape[0]
    n = rows.shape[0]
    m1 = a3.shape[0] + 1
    for ch in prange(nchunks):
        start = (ch * P) // nchunks
        stop = ((ch + 1) * P) // nchunks
        Wp = np.empty((n, m1))
        for p in range(start, stop):
            pose_wrench(mode, poses[p], a3, b3, rows, we, limits, Wp)
            rotate_rows(T, Wp, noise, M[p])
