"""Swivel pulleys at the frame anchors: where a cable leaves its pulley for the platform.

The model is the standard swivel-pulley inverse kinematics: Pott, *Cable-Driven Parallel Robots:
Theory and Application* (Springer 2018), the section on pulley kinematics of its kinematics
chapter; Pott, "Influence of pulley kinematics on cable-driven parallel robots" (Advances in
Robot Kinematics 2012); Bruckmann et al., "Wire robots part I: kinematics, analysis & design"
(2008). The pulley frame there has its z-axis on the swivel axis, the wheel turned by the swivel
angle gamma so that its plane holds the attachment point, and the wrap angle beta from the
tangent condition; this module writes the same construction in closed form without the
rotation matrices. For cable i, with anchor ``a_i`` (world), unit swivel axis ``k_i`` and wheel
radius ``R_i > 0``:

* **Conventions.** The cable comes from its winch along the swivel axis and reaches the anchor
  point ``a_i`` running in the direction ``+k_i``: ``a_i`` is the point of the swivel axis where
  the cable meets the wheel (tangentially). The pulley swivels about the axis through ``a_i`` so
  that the wheel lies in the plane containing the axis and the attachment point ``b`` (world
  position of the platform's attachment point at the pose), on the side of ``b``: the wheel's
  centre is ``M = a_i + R_i e_r``, ``e_r`` the unit vector perpendicular to ``k_i`` from the axis
  toward ``b``. The cable wraps the wheel from ``a_i`` onward (first along ``+k_i``, bending
  toward ``e_r``) through the *wrap angle* ``beta`` and leaves it tangentially at ``C`` toward
  ``b``. A platform straight ahead along ``+k_i`` gets a straight cable (``beta = 0``, ``C = a_i``);
  one level with the wheel's top, far out along ``e_r``, ``beta = 90 deg``.
* **(a) swivel angle.** ``gamma = atan2(v . y_i, v . x_i)``, ``v = b - a_i`` and ``(x_i, y_i,
  k_i)`` the right-handed frame of :func:`swivel_frames` (``x_i``: the world axis least aligned
  with ``k_i``, made orthogonal to it).
* **(b) leaving point.** In the wheel's plane, with coordinates ``s`` along ``e_r`` and ``z``
  along ``k_i`` measured from ``a_i``, ``b = (s, z)`` (``s = |v - (v . k_i) k_i|``, ``z = v . k_i``)
  and ``M = (R, 0)``. With ``d = b - M = (s - R, z)`` and the free length ``l = sqrt(|d|^2 - R^2)``
  (the tangent from ``b`` to the wheel), the wrap angle follows from
  ``d = l (sin beta, cos beta) + R (-cos beta, sin beta)`` (``C = M + R (-cos beta, sin beta)``, the
  cable leaving ``C`` along ``(sin beta, cos beta)``)::

      sin beta = (l (s - R) + R z) / |d|^2,   cos beta = (l z - R (s - R)) / |d|^2,

  ``beta`` in ``[0, 2 pi)``, and ``C = a_i + R (1 - cos beta) e_r + R sin beta k_i``. The
  cable's unit vector of Eq. 1 is ``u_i = (C - b) / |C - b| = -(sin beta e_r + cos beta k_i)``:
  the point model with the anchor replaced by ``C``.
* **(c) length.** ``L = R beta + l``: the arc wrapped on the wheel plus the free part (the part of
  the cable before ``a_i``, toward the winch, does not change with the pose and is not counted).

``R -> 0`` gives ``C = a_i``: the point model (exactly, for ``R = 0``). A wrap angle above 180 deg
means the cable runs back across its own incoming part; there is no collision check (nor is
there for the point model).

**Degenerate poses** (no direction, a status and never a number): the attachment point on or
inside the wheel's circle (``l`` at most ZERO_CABLE_LENGTH_RTOL of the robot's size: no tangent),
and the attachment point on the swivel axis behind the anchor (``s`` at most that length and
``z <= 0``: every swivel angle gives another direction). On the axis ahead of the anchor
(``z > 0``) the cable is straight, ``u_i = -k_i``, whatever the swivel angle.

Planar robots: ``k_i`` lies in the plane of motion, so the wheel lies in it too, on the side of
the axis' line where the attachment point is; its centre stays fixed while the attachment point
stays on that side (a fixed pulley in the plane, the leaving point moving round the wheel), and it
turns over (swivels by 180 deg) when the attachment point crosses the line ahead of the anchor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cablewec._base.errors import CablewecError

#: Degeneracy codes of :class:`PulleyGeometry`: none, the attachment point on or inside the
#: wheel's circle, on the swivel axis behind the anchor.
OK, INSIDE_WHEEL, ON_AXIS = 0, 1, 2
#: One line for each degeneracy code, for messages.
DEGENERACY = {INSIDE_WHEEL: "lies on or inside the circle of its pulley's wheel (no tangent)",
              ON_AXIS: "lies on its pulley's swivel axis behind the anchor (the swivel angle, "
                       "and so the cable's direction, is undefined)"}


def unit_axis(axis, *, source=None, field=None) -> np.ndarray:
    """The unit vector along a swivel axis given as numbers of any non-zero length; a
    :class:`CablewecError` naming ``field`` if it is not finite or has zero length."""
    a = np.asarray(axis, float)
    if not np.all(np.isfinite(a)):
        raise CablewecError("values must be finite numbers", source=source, field=field)
    big = float(np.max(np.abs(a), initial=0.0))
    if big == 0.0:
        raise CablewecError("the swivel axis has zero length: give its direction, the way the "
                            "cable runs as it reaches the anchor (e.g. [0, 0, -1])",
                            source=source, field=field)
    return (a / big) / np.linalg.norm(a / big)


def swivel_frames(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reference axes ``x_i, y_i`` ``(m, 3)`` perpendicular to the unit swivel axes ``k_i``
    ``(m, 3)``, ``(x_i, y_i, k_i)`` right-handed: ``x_i`` is the world axis least aligned with
    ``k_i`` (the first of them on a tie) made orthogonal to it. The swivel angle is measured from
    ``x_i`` toward ``y_i``; a zero row of ``axes`` gives zero rows."""
    axes = np.asarray(axes, float)
    ref = np.eye(3)[np.argmin(np.abs(axes), axis=1)]
    x = ref - np.sum(ref * axes, axis=1, keepdims=True) * axes
    nx = np.linalg.norm(x, axis=1, keepdims=True)
    x = np.where(np.sum(axes * axes, axis=1, keepdims=True) > 0, x / np.maximum(nx, 1e-300), 0.0)
    return x, np.cross(axes, x)


@dataclass(frozen=True)
class PulleyGeometry:
    """Swivel-pulley geometry at each pose and cable (:func:`pulley_geometry`).

    Attributes
    ----------
    leaving : ndarray, shape (P, m, 3)
        The point ``C`` where the cable leaves its wheel for the platform, world coordinates (the
        anchor for cables without a pulley); NaN where degenerate.
    degenerate : ndarray of int8, shape (P, m)
        :data:`OK`, :data:`INSIDE_WHEEL` or :data:`ON_AXIS`.
    centre : ndarray, shape (P, m, 3), or None
        The wheel's centre ``M = a + R e_r`` (the anchor without a pulley); NaN where degenerate.
    swivel : ndarray, shape (P, m), or None
        Swivel angle ``gamma`` (rad) about the axis from ``x_i`` (:func:`swivel_frames`); 0
        without a pulley, NaN where degenerate.
    wrap : ndarray, shape (P, m), or None
        Wrap angle ``beta`` (rad) in ``[0, 2 pi)``; 0 without a pulley, NaN where degenerate.
    free_length : ndarray, shape (P, m), or None
        Straight part ``l = |C - b|`` (m); NaN where degenerate.
    length : ndarray, shape (P, m), or None
        Cable length from the anchor, ``R beta + l`` (m); NaN where degenerate.

    The last five are None when only the leaving points were asked for (``full=False``).
    """

    leaving: np.ndarray
    degenerate: np.ndarray
    centre: np.ndarray | None = None
    swivel: np.ndarray | None = None
    wrap: np.ndarray | None = None
    free_length: np.ndarray | None = None
    length: np.ndarray | None = None


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Row-wise dot products of ``(P, m, 3)`` arrays (``y`` may be ``(1, m, 3)``)."""
    return np.einsum("pmi,pmi->pm", x, np.broadcast_to(y, x.shape))


def pulley_geometry(anchors: np.ndarray, axes: np.ndarray, radius: np.ndarray,
                    points: np.ndarray, *, zero_length: float,
                    full: bool = True) -> PulleyGeometry:
    """Swivel-pulley kinematics (Pott 2018; the module docstring), batched over poses.

    Parameters
    ----------
    anchors : ndarray, shape (m, 3)
        Anchor points ``a_i`` (world), where each cable reaches its wheel on the swivel axis.
    axes : ndarray, shape (m, 3)
        Unit swivel axes ``k_i`` (world), pointing the way the cable runs as it reaches ``a_i``.
    radius : ndarray, shape (m,)
        Wheel radii ``R_i >= 0``; a cable with ``R_i = 0`` leaves at its anchor (point model).
    points : ndarray, shape (P, m, 3)
        World positions of the platform's attachment points ``b_i`` at each pose.
    zero_length : float
        Lengths at most this (m) count as zero (degenerate; see the module docstring).
    full : bool
        Also the wheels' centres, the swivel and wrap angles and the lengths; False: the leaving
        points and the degeneracy codes only (all Eq. 1 needs).

    Returns
    -------
    PulleyGeometry
    """
    points = np.asarray(points, float)
    a = np.asarray(anchors, float)[None]
    k = np.asarray(axes, float)[None]
    R = np.asarray(radius, float)
    pulley = R > 0
    R = R[None]
    v = points - a  # (P, m, 3)
    z = _dot(v, k)
    radial = v - z[..., None] * k
    s = np.sqrt(_dot(radial, radial))
    xref, yref = swivel_frames(np.asarray(axes, float))
    with np.errstate(invalid="ignore", divide="ignore"):
        e_r = np.divide(radial, s[..., None], out=radial)  # (in place: radial is not used again)
        on = s == 0.0
        if on.any():  # on the axis (ahead of the anchor) any e_r will do: sin beta is 0 there
            e_r[on] = np.broadcast_to(xref[None], e_r.shape)[on]
        ds = s - R
        dd = ds * ds + z * z
        lf = np.sqrt(np.maximum(s * (s - 2.0 * R) + z * z, 0.0))
        sin_b = (lf * ds + R * z) / dd
        cos_b = (lf * z - R * ds) / dd
    inside = pulley & (lf <= zero_length)
    on_axis = pulley & ~inside & (s <= zero_length) & (z <= 0.0)
    bad = inside | on_axis
    leaving = a + (R * (1.0 - cos_b))[..., None] * e_r + (R * sin_b)[..., None] * k
    # cables without a pulley leave at their anchor, exactly (the point model of Eq. 1)
    point = ~pulley
    leaving[:, point] = a[0, point]
    any_bad = bool(bad.any())
    if any_bad:
        leaving[bad] = np.nan
    code = np.zeros(bad.shape, np.int8)
    code[inside] = INSIDE_WHEEL
    code[on_axis] = ON_AXIS
    if not full:
        return PulleyGeometry(leaving=leaving, degenerate=code)
    beta = np.arctan2(sin_b, cos_b)
    beta[beta < 0] += 2.0 * np.pi
    centre = a + R[..., None] * e_r
    gamma = np.arctan2(_dot(e_r, yref[None]), _dot(e_r, xref[None]))
    centre[:, point] = a[0, point]
    beta[:, point] = 0.0
    gamma[:, point] = 0.0
    if any_bad:
        centre[bad] = np.nan
        beta[bad] = np.nan
        gamma[bad] = np.nan
    free = np.sqrt(_dot(points - leaving, points - leaving))
    return PulleyGeometry(leaving=leaving, degenerate=code, centre=centre, swivel=gamma,
                          wrap=beta, free_length=free, length=R * beta + free)
