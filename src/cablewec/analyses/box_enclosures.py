"""Interval enclosures, over a box of poses, of the wrench matrix in the direction frame (Eq. 1-3).

For a box of poses (position intervals in m, angle intervals in degrees) these functions return
intervals that contain, at **every** pose of the box, the exact (real-number) value of

* the cable directions ``u_i`` and the columns ``[u_i; r_i x u_i]`` of S (Eq. 1),
* the external wrench ``w_e`` (Eq. 2; its only pose-dependent part is the weight's torque about
  the wrench point),
* the frame rows ``A = T^T S`` and ``b = T^T w_e`` (Eq. 3, :func:`cablewec.model.query.frame_rows`),

computed by the outward-rounded interval arithmetic of :mod:`cablewec._base.intervals`. The robot's
numbers (anchors, attachments, the constant part of ``w_e``, the frame ``T``) are taken as the
exact doubles the tool holds. Used by :mod:`cablewec.analyses.certify`; the argument is in
``docs/certify.md``.

The unit vector ``u = v / |v|`` (``v`` the cable vector) is not enclosed as an interval quotient
(which loses the dependency between ``v`` and ``|v|``) but by its monotonicity: ``u_k`` increases
with ``v_k``, and for ``v_k > 0`` (``< 0``) decreases (increases) with ``s = sum_{j != k} v_j^2``,
so over a box of ``v`` its extremes are at the box's corners ``(v_k, s)`` named in
:func:`unit_vectors`: tight up to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cablewec._base import intervals as iv
from cablewec._base import tolerances as tol
from cablewec._base.intervals import Interval
from cablewec.model.features import ALL
from cablewec.model.pose import embed
from cablewec.model.robot import PLANE_AXES, Robot
from cablewec.model.wrench_matrix import constant_wrench, planar_rows, weight_lever

#: The robot features (:mod:`cablewec.model.features`) these enclosures cover: all of them (point
#: anchors and swivel pulleys, a centre of mass and a wrench point off the origin, a constant
#: external wrench).
SUPPORTED = ALL


def _rotation(axis: str, c: Interval, s: Interval) -> Interval:
    """Elementary rotation matrices ``(B, 3, 3)`` from enclosures of cos and sin ``(B,)``."""
    one = Interval(np.ones(c.shape))
    zero = Interval(np.zeros(c.shape))
    ms = -s
    rows = {"x": [[one, zero, zero], [zero, c, ms], [zero, s, c]],
            "y": [[c, zero, s], [zero, one, zero], [ms, zero, c]],
            "z": [[c, ms, zero], [s, c, zero], [zero, zero, one]]}[axis]
    return iv.stack([iv.stack(r, -1) for r in rows], -2)


def _elementary(axis: str, deg: Interval) -> Interval:
    """Rotation about ``axis`` by an angle interval in degrees; exact for the point 0."""
    if np.all(deg.lo == 0.0) and np.all(deg.hi == 0.0):
        return Interval(np.broadcast_to(np.eye(3), (*deg.shape, 3, 3)))
    rad = iv.radians(deg)
    return _rotation(axis, iv.cos(rad), iv.sin(rad))


def orientation(robot: Robot, angles_deg: Interval) -> Interval:
    """Enclosure of the platform rotation ``Q`` ``(B, 3, 3)``
    (:func:`cablewec.model.pose.orientation`)
    over angle intervals in degrees ``(B, 1)`` planar, ``(B, 3)`` spatial ``(rx, ry, rz)``."""
    if robot.planar:
        axis = {"xy": "z", "xz": "y", "yz": "x"}[robot.plane]
        return _elementary(axis, angles_deg[:, 0])
    Q = _elementary("x", angles_deg[:, 0])
    Q = iv.matmul(_elementary("y", angles_deg[:, 1]), Q)
    return iv.matmul(_elementary("z", angles_deg[:, 2]), Q)


def embed_interval(robot: Robot, p: Interval) -> Interval:
    """Planar position intervals ``(B, 2)`` to world ``(B, 3)`` (the normal coordinate 0)."""
    if not robot.planar:
        return p
    B = p.shape[0]
    lo, hi = np.zeros((B, 3)), np.zeros((B, 3))
    i, j, _ = PLANE_AXES[robot.plane]
    lo[:, i], hi[:, i] = p.lo[:, 0], p.hi[:, 0]
    lo[:, j], hi[:, j] = p.lo[:, 1], p.hi[:, 1]
    return Interval(lo, hi)


def unit_vectors(v: Interval) -> tuple[Interval, Interval]:
    """Enclosures of ``v / |v|`` and of ``|v|`` over boxes of vectors ``v`` ``(..., 3)``.

    ``u_k = f(v_k, s) = v_k / sqrt(v_k^2 + s)``, ``s = sum_{j != k} v_j^2``: ``f`` increases in
    ``v_k``; in ``s`` it decreases where ``v_k > 0`` and increases where ``v_k < 0``. Hence
    ``max u_k = f(hi_k, s_lo)`` if ``hi_k >= 0`` else ``f(hi_k, s_hi)``, and
    ``min u_k = f(lo_k, s_hi)`` if ``lo_k >= 0`` else ``f(lo_k, s_lo)``; each ``f`` evaluated in
    interval arithmetic. A box of ``v`` that contains 0 gives NaN bounds (the direction is
    undefined there).
    """
    sq = v.sqr()
    length = sq.sum(-1).sqrt()
    ulo = np.empty(v.shape)
    uhi = np.empty(v.shape)
    for k in range(v.shape[-1]):
        others = [j for j in range(v.shape[-1]) if j != k]
        s = sq[..., others[0]] + sq[..., others[1]]
        vk = v[..., k]

        def f(t, srest):
            t = Interval(t)
            return t / (t.sqr() + Interval(srest.lo, srest.hi)).sqrt()

        hi_k, lo_k = vk.hi, vk.lo
        s_for_max = Interval(np.where(hi_k >= 0, s.lo, s.hi))
        s_for_min = Interval(np.where(lo_k >= 0, s.hi, s.lo))
        with np.errstate(invalid="ignore", divide="ignore"):
            top = f(hi_k, s_for_max)
            bottom = f(lo_k, s_for_min)
        ulo[..., k] = np.maximum(bottom.lo, -1.0)
        uhi[..., k] = np.minimum(top.hi, 1.0)
    bad = ~(length.lo > 0)
    ulo[bad] = np.nan
    uhi[bad] = np.nan
    return Interval(ulo, uhi), length


def cross(a: Interval, b: Interval) -> Interval:
    """``a x b`` for interval vectors ``(..., 3)``."""
    def c(i, j):
        return a[..., i] * b[..., j] - a[..., j] * b[..., i]

    return iv.stack([c(1, 2), c(2, 0), c(0, 1)], -1)


def pulley_cable_vectors(robot: Robot, v: Interval, min_length: float) -> Interval:
    """Enclosures of the cable vectors ``C_i - b_i`` ``(B, m, 3)`` of a robot with swivel
    pulleys, from enclosures of the point-model vectors ``v_i = a_i - b_i`` (``b_i`` the
    attachment point's world position): the free part of each cable, from the point ``C_i``
    where it leaves its wheel to the platform (:mod:`cablewec.model.pulleys`, Pott 2018).

    With ``w = b - a = -v``, ``z = w . k``, the radial part ``w - z k`` of length ``s`` and unit
    vector ``e_r``, ``ds = s - R``, ``|d|^2 = ds^2 + z^2``, ``l = sqrt(|d|^2 - R^2)``::

        sin beta = (l ds + R z) / |d|^2,   cos beta = (l z - R ds) / |d|^2,
        C - b = v + R (1 - cos beta) e_r + R sin beta k,

    each step in outward-rounded interval arithmetic (``e_r`` by the monotone enclosure of
    :func:`unit_vectors`, ``sin beta`` and ``cos beta`` met with ``[-1, 1]``), so the result
    contains the exact vector at every pose of the box. A cable whose box may reach the
    engine's degenerate poses -- the attachment point within ``min_length`` of the swivel axis
    (where ``e_r`` is undefined, or the pulley turns over) or with a free length ``l`` of at
    most ``min_length`` (on or inside the wheel) -- gets NaN rows: the box is then undecided.
    Cables without a pulley keep ``v``."""
    pul = np.flatnonzero(robot.pulley_radius > 0)
    k = embed(robot, robot.pulley_axis)[pul]  # (q, 3) unit swivel axes, exact doubles
    R = Interval(robot.pulley_radius[pul])  # (q,)
    vp = v[:, pul]
    w = -vp
    z = (w * Interval(k)).sum(-1)  # (B, q)
    radial = w - iv.expand(z, (Ellipsis, None)) * Interval(k)
    e_r, s = unit_vectors(radial)
    ds = s - R
    dd = ds.sqr() + z.sqr()
    l2 = dd - R.sqr()
    lf = l2.sqrt()
    with np.errstate(invalid="ignore", divide="ignore"):
        inv = dd.reciprocal()
        sin_b = (lf * ds + R * z) * inv
        cos_b = (lf * z - R * ds) * inv
    sin_b = Interval(np.maximum(sin_b.lo, -1.0), np.minimum(sin_b.hi, 1.0))
    cos_b = Interval(np.maximum(cos_b.lo, -1.0), np.minimum(cos_b.hi, 1.0))
    E = (Ellipsis, None)
    out = vp + iv.expand(R * (1.0 - cos_b), E) * e_r + iv.expand(R * sin_b, E) * Interval(k)
    bad = ~((s.lo > min_length) & (l2.lo > min_length * min_length) & out.finite().all(-1))
    lo, hi = v.lo.copy(), v.hi.copy()
    plo, phi = out.lo.copy(), out.hi.copy()
    plo[bad] = np.nan
    phi[bad] = np.nan
    lo[:, pul], hi[:, pul] = plo, phi
    return Interval(lo, hi)


def frame_matrices(robot: Robot, frame: np.ndarray, box_lo: np.ndarray, box_hi: np.ndarray,
                   extra_wrench=None) -> tuple[Interval, Interval, Interval]:
    """Enclosures over pose boxes of the frame rows ``A = T^T S`` and ``b = T^T w_e`` (Eq. 1-3).

    Parameters
    ----------
    robot : Robot
    frame : ndarray, shape (n, n)
        Direction frame T of the query.
    box_lo, box_hi : ndarray, shape (B, pose_dim)
        Pose boxes, positions in m, angles in **degrees**.
    extra_wrench : array_like, shape (n,), optional
        The query's extra external wrench.

    Returns
    -------
    BoxRows
        ``A`` ``(B, n, m)``, ``b`` ``(B, n)``, ``length`` ``(B, m)`` (m), and the cable vectors
        ``v`` and levers ``r`` ``(B, m, 3)`` that :func:`row_ranges` needs.
    """
    B = box_lo.shape[0]
    box = Interval(box_lo, box_hi)
    dim = robot.dim
    min_length = tol.ZERO_CABLE_LENGTH_RTOL * robot.length_scale
    p = embed_interval(robot, box[:, :dim])
    Q = orientation(robot, box[:, dim:])
    pw = Interval(embed(robot, robot.wrench_point))
    b_rel = Interval(embed(robot, robot.attachments - robot.wrench_point))  # (m, 3)
    anchors = embed(robot, robot.anchors)  # (m, 3)
    Qe = Interval(Q.lo[:, None], Q.hi[:, None])  # (B, 1, 3, 3)
    r = iv.matvec(Qe, Interval(b_rel.lo[None], b_rel.hi[None]))  # (B, m, 3)
    if np.any(robot.wrench_point != 0.0):
        p = p + iv.matvec(Q, Interval(np.broadcast_to(pw.lo, (B, 3))))
    pe = Interval(p.lo[:, None, :], p.hi[:, None, :])
    v = Interval(anchors[None]) - pe - r  # (B, m, 3)
    if robot.has_pulleys:
        v = pulley_cable_vectors(robot, v, min_length)
    u, length = unit_vectors(v)
    t = cross(r, u)
    S6 = iv.stack([u[..., k] for k in range(3)] + [t[..., k] for k in range(3)], -2)  # (B,6,m)
    S = S6[:, planar_rows(robot), :] if robot.planar else S6
    we = Interval(np.broadcast_to(constant_wrench(robot, extra_wrench), (B, robot.n)))
    lever = weight_lever(robot)
    if np.any(lever != 0.0):
        ql = iv.matvec(Q, Interval(np.broadcast_to(lever, (B, 3))))  # (B, 3)
        zero = Interval(np.zeros(B))
        t6 = iv.stack([zero, zero, zero, -ql[:, 1], ql[:, 0], zero], -1)
        tw = t6[:, planar_rows(robot)] if robot.planar else t6
        we = we + tw
    Tt = np.asarray(frame, float).T
    A = iv.point_matmul(Tt, S)
    b = iv.point_matmul(Tt, Interval(we.lo[..., None], we.hi[..., None]))
    b = Interval(b.lo[..., 0], b.hi[..., 0])
    return BoxRows(A=A, b=b, length=length, v=v, r=r, u=u)


@dataclass(frozen=True, eq=False)
class BoxRows:
    """Enclosures over B pose boxes: frame rows ``A`` ``(B, n, m)``, ``b`` ``(B, n)``, cable
    lengths ``(B, m)``, cable vectors ``v = a_i - p_W - r_i``, levers ``r_i`` and directions
    ``u_i`` ``(B, m, 3)``."""

    A: Interval
    b: Interval
    length: Interval
    v: Interval
    r: Interval
    u: Interval


def _norm(x: Interval) -> Interval:
    return x.sqr().sum(-1).sqrt()


def _abs_cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``|a| x |b|`` with every sign +: a bound of ``|(a x b)_k|`` for ``|a|, |b|`` bounds."""
    return np.stack([a[..., 1] * b[..., 2] + a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] + a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] + a[..., 1] * b[..., 0]], -1)


def _lever_rows(tn: Interval, r: Interval) -> tuple[np.ndarray, np.ndarray]:
    """``w = f + t x r`` (``tn = [f; t]`` ``(B, J, 6)``, ``r`` ``(B, m, 3)``) in midpoint-radius
    form: the point ``w_m`` ``(B, J, m, 3)`` and a bound ``(B, J, m)`` of ``|w - w_m|`` for every
    ``f, t, r`` in their enclosures.

    ``w - w_m = (f - f_m) + (t - t_m) x r + t_m x (r - r_m) + (rounding of w_m)``: bounded by
    ``rad f + |rad t| x |mag r| + |t_m| x |rad r|`` (``x`` with every sign +), and the rounding of
    ``f_m + (a b - c d)`` by ``3 u (|f_m| + |t_m| x |r_m|)``; the sum is taken times
    ``1 + 8 eps`` (the rounding of the bound's own four terms) plus 1e-300, then its Euclidean
    norm, enclosed."""
    f, t = tn[..., :3], tn[..., 3:]
    fm, tm = f.mid(), t.mid()
    frad = iv.up(np.maximum(f.hi - fm, fm - f.lo))
    trad = iv.up(np.maximum(t.hi - tm, tm - t.lo))
    rm = r.mid()
    rrad = iv.up(np.maximum(r.hi - rm, rm - r.lo))
    E = (slice(None), slice(None), None)  # (B, J, 1, 3)
    R = (slice(None), None)  # (B, 1, m, 3)
    wm = fm[E] + np.cross(tm[E], rm[R])
    bound = (frad[E] + _abs_cross(trad[E], r.mag()[R]) + _abs_cross(np.abs(tm)[E], rrad[R])
             + 1.5 * iv.EPS * (np.abs(fm)[E] + _abs_cross(np.abs(tm)[E], np.abs(rm)[R])))
    bound = bound * (1.0 + 8.0 * iv.EPS) + 1e-300
    return wm, _norm(Interval(bound)).hi


def row_ranges(robot: Robot, frame: np.ndarray, rows: BoxRows, nu: Interval) -> Interval:
    """Enclosures of ``nu . A_i(p)`` over each box, for row vectors ``nu`` ``(B, J, n)`` (known to
    a few ulps), shape ``(B, J, m)``: tighter than ``nu @ A`` with ``A`` enclosed entry by entry,
    because the entries of a cable's column move together.

    ``nu . A_i = (T nu) . S_i = w_i . u_i`` with ``w_i = (T nu)_f + (T nu)_t x r_i`` (a . (b x c)
    = c . (a x b)); over the box, ``u_i`` is the direction of a vector of the ball of centre
    ``v_c`` (the middle of the cable vector's enclosure) and radius ``rho`` (its half diagonal),
    so it lies in the cone of axis ``v_c`` and half-angle ``alpha``, ``sin alpha = rho / |v_c|``.
    With ``theta`` the angle between ``w_m`` (the middle of ``w``'s enclosure) and ``v_c``,
    ``w_m . u`` lies in ``|w_m| [cos(min(theta + alpha, pi)), cos(max(theta - alpha, 0))]``
    and ``(w - w_m) . u`` in ``[-|rad w|, |rad w|]``; every quantity enclosed in interval
    arithmetic, each case decided conservatively (``theta <= alpha`` when
    ``cos theta >= cos alpha`` may hold; ``theta + alpha >= pi`` when ``sin(theta + alpha) <= 0``
    may hold, valid as ``theta + alpha <= 3 pi / 2``). A ball that may reach the origin gives
    ``[-|w|, |w|]``.
    """
    T = np.asarray(frame, float)
    tn = iv.point_matmul(T, Interval(np.swapaxes(nu.lo, -1, -2), np.swapaxes(nu.hi, -1, -2)))
    tn = Interval(np.swapaxes(tn.lo, -1, -2), np.swapaxes(tn.hi, -1, -2))  # (B, J, n) world
    B, J = nu.shape[0], nu.shape[1]
    if robot.planar:
        lo6, hi6 = np.zeros((B, J, 6)), np.zeros((B, J, 6))
        lo6[..., planar_rows(robot)], hi6[..., planar_rows(robot)] = tn.lo, tn.hi
        tn = Interval(lo6, hi6)
    wm, wrad = _lever_rows(tn, rows.r)
    vc = rows.v.mid()  # (B, m, 3)
    rho = _norm(Interval(iv.up(np.maximum(rows.v.hi - vc, vc - rows.v.lo)))).hi
    vlen = _norm(Interval(vc))
    with np.errstate(invalid="ignore", divide="ignore"):
        sa = (Interval(rho) / vlen).hi  # >= sin(alpha), a point
        ok_cone = sa < 1.0
        sa = np.where(ok_cone, sa, 0.5)
        sa_i = Interval(sa)[:, None, :]
        ca_i = (1.0 - Interval(sa).sqr()).sqrt()
        ca_i = iv.expand(ca_i, (slice(None), None))
        wlen = _norm(Interval(wm))  # (B, J, m)
        vce = iv.expand(Interval(vc), (slice(None), None))
        ct = (Interval(wm) * vce).sum(-1) / (wlen * iv.expand(vlen, (slice(None), None)))
        ct = Interval(np.maximum(ct.lo, -1.0), np.minimum(ct.hi, 1.0))
        st = (1.0 - ct.sqr()).sqrt()
        hi_cos = (ct * ca_i + st * sa_i).hi
        hi_cos = np.where(ct.hi >= ca_i.lo, 1.0, np.minimum(hi_cos, 1.0))
        s_sum = (st * ca_i + ct * sa_i).lo
        lo_cos = (ct * ca_i - st * sa_i).lo
        lo_cos = np.where(s_sum <= 0.0, -1.0, np.maximum(lo_cos, -1.0))
        good = ok_cone[:, None, :] & (wlen.lo > 0) & np.isfinite(hi_cos) & np.isfinite(lo_cos)
        lo_cos = np.where(good, lo_cos, -1.0)
        hi_cos = np.where(good, hi_cos, 1.0)
        cone = wlen * Interval(lo_cos, hi_cos) + Interval(-wrad, wrad)
    return cone
