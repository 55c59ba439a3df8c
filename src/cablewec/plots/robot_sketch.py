"""The robot drawn to scale: frame (cable output points joined by dash-dot lines), cables, platform.

Planar robots are drawn in their plane's coordinates ``(p, q)`` -- ``(x, y)`` or ``(x, z)``, the
second axis up -- on ordinary 2-D axes; spatial robots on 3-D axes. A robot file gives only the
attachment points, not the platform's outline: the platform is drawn as the convex hull of its
attachment points and their reflections through the centre of mass (for the paper's robots this is
exactly the rectangle / box of the paper, also for the suspended robots attached at the top only).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from cablewec.model.pose import as_poses, orientation
from cablewec.model.robot import PLANE_AXES, Robot

FRAME_STYLE = {"color": "0.35", "linestyle": "-.", "linewidth": 1.0}
CABLE_COLOR = "tab:blue"
CABLE_COLOR_SPATIAL = "#6ab7ff"
PLATFORM_STYLE = {"color": "black", "linewidth": 1.6}


def world_points(robot: Robot, pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre ``(dim,)``, attachment points ``(m, dim)`` and the points the cables leave the
    frame from ``(m, dim)`` at ``pose``: the anchors, or for a cable over a swivel pulley the
    point where it leaves the wheel (:func:`cablewec.model.wrench_matrix.cable_exits`; NaN, so not
    drawn, where the pulley is degenerate).

    Coordinates are the robot's own: planar ``(p, q)``, spatial ``(x, y, z)``.
    """
    p = as_poses(robot, pose)[0]
    ends = np.asarray(robot.anchors, float)
    if robot.has_pulleys:
        from cablewec.model.wrench_matrix import cable_exits

        ends = cable_exits(robot, p[None])[0]
        if robot.planar:
            ends = ends[:, list(PLANE_AXES[robot.plane][:2])]
    Q = orientation(robot, p[None])[0]
    if robot.planar:
        idx = list(PLANE_AXES[robot.plane][:2])
        Q2 = Q[np.ix_(idx, idx)]
        centre = p[:2]
        attach = centre + robot.attachments @ Q2.T
    else:
        centre = p[:3]
        attach = centre + robot.attachments @ Q.T
    return centre, attach, ends


def platform_outline(robot: Robot, pose) -> np.ndarray:
    """Planar platform polygon ``(K + 1, 2)`` (closed), world plane coordinates."""
    centre, attach, _ = world_points(robot, pose)
    pts = np.vstack([attach, 2 * centre - attach])
    try:
        hull = ConvexHull(pts)
        ring = pts[hull.vertices]
    except (QhullError, ValueError):  # collinear: a bar
        d = pts - centre
        if np.allclose(d, 0):
            return centre[None, :]
        axis = d[np.argmax(np.linalg.norm(d, axis=1))]
        axis = axis / np.linalg.norm(axis)
        s = d @ axis
        ring = np.array([centre + s.min() * axis, centre + s.max() * axis])
    return np.vstack([ring, ring[:1]])


def hull_edges(points: np.ndarray) -> list[np.ndarray]:
    """Edges ``(2, 3)`` of the convex hull of 3-D points, without the diagonals of flat faces."""
    pts = np.asarray(points, float)
    try:
        hull = ConvexHull(pts)
    except (QhullError, ValueError):
        return []
    eqs = hull.equations
    edges = []
    for s, simplex in enumerate(hull.simplices):
        for k in range(3):
            a, b = simplex[k], simplex[(k + 1) % 3]
            nb = hull.neighbors[s][(k + 2) % 3]
            if nb < s:
                continue
            if np.allclose(eqs[s], eqs[nb], atol=1e-9):
                continue  # coplanar neighbour: a face diagonal
            edges.append(pts[[a, b]])
    return edges


def _frame_ring(anchors: np.ndarray) -> np.ndarray:
    """Distinct planar anchors in angular order around their centroid, closed."""
    uniq = np.unique(np.round(anchors, 12), axis=0)
    if len(uniq) <= 2:
        return uniq
    c = uniq.mean(axis=0)
    ang = np.arctan2(uniq[:, 1] - c[1], uniq[:, 0] - c[0])
    ring = uniq[np.argsort(ang)]
    return np.vstack([ring, ring[:1]])


def new_axes(robot: Robot, ax=None, *, figsize=(6.0, 5.5)):
    """The given axes, or new 2-D (planar) / 3-D (spatial) axes on a new figure."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=figsize)
    if robot.planar:
        return fig.add_subplot(1, 1, 1)
    return fig.add_subplot(1, 1, 1, projection="3d")


def label_axes(robot: Robot, ax) -> None:
    """Axis labels in metres; on 3-D axes, few and small tick labels (they would run together
    in the foreshortened view)."""
    names = robot.axis_names
    ax.set_xlabel(f"{names[0]} (m)")
    ax.set_ylabel(f"{names[1]} (m)")
    if not robot.planar:
        from matplotlib.ticker import MaxNLocator

        ax.set_zlabel("z (m)")
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(nbins=4))
        ax.tick_params(labelsize=7, pad=0)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.label.set_size(8)


def frame_limits(robot: Robot, ax, x=None, y=None, margin: float = 0.04) -> None:
    """Planar: limits spanning the frame's anchors (and the grid axes ``x``, ``y`` if given),
    with a margin, so that the frame drawn on the edge of a grid stays visible."""
    a = np.asarray(robot.anchors, float)
    xs = [a[:, 0]] + ([np.asarray(x, float)] if x is not None else [])
    ys = [a[:, 1]] + ([np.asarray(y, float)] if y is not None else [])
    lo = np.array([min(v.min() for v in xs), min(v.min() for v in ys)])
    hi = np.array([max(v.max() for v in xs), max(v.max() for v in ys)])
    pad = margin * float((hi - lo).max())
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)


def draw_frame(robot: Robot, ax) -> None:
    """The cable output points joined by dash-dot lines, with their labels A, B, C ..."""
    anchors = np.asarray(robot.anchors, float)
    if robot.planar:
        ring = _frame_ring(anchors)
        ax.plot(ring[:, 0], ring[:, 1], **FRAME_STYLE)
        uniq = np.unique(np.round(anchors, 12), axis=0)
        ax.plot(uniq[:, 0], uniq[:, 1], "s", color="0.2", markersize=4)
        return
    for e in hull_edges(anchors):
        ax.plot(e[:, 0], e[:, 1], e[:, 2], **FRAME_STYLE)
    uniq = np.unique(np.round(anchors, 12), axis=0)
    ax.scatter(uniq[:, 0], uniq[:, 1], uniq[:, 2], color="0.2", s=8, marker="s")


def draw_robot(robot: Robot, pose=None, *, ax=None, frame: bool = True, cables: bool = True,
               platform: bool = True, cable_color: str | None = None, alpha: float = 1.0):
    """Draw the robot at ``pose`` (radians; default the origin) and return the axes.

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (pose_dim,), optional
    ax : matplotlib axes, optional
        2-D for planar robots, 3-D (``projection="3d"``) for spatial ones; new if omitted.
    frame, cables, platform : bool
        What to draw.
    cable_color : str, optional
    alpha : float

    Returns
    -------
    matplotlib axes
    """
    ax = new_axes(robot, ax)
    pose = np.zeros(robot.pose_dim) if pose is None else pose
    centre, attach, ends = world_points(robot, pose)
    anchors = np.asarray(robot.anchors, float)
    if frame:
        draw_frame(robot, ax)
    if robot.planar:
        color = cable_color or CABLE_COLOR
        if cables:
            for b, a in zip(attach, ends, strict=True):
                ax.plot([b[0], a[0]], [b[1], a[1]], color=color, linewidth=0.9, alpha=alpha)
        if platform:
            ring = platform_outline(robot, pose)
            ax.plot(ring[:, 0], ring[:, 1], alpha=alpha, **PLATFORM_STYLE)
            ax.plot([centre[0]], [centre[1]], "o", color="black", markersize=3, alpha=alpha)
        ax.set_aspect("equal", adjustable="datalim")
    else:
        color = cable_color or CABLE_COLOR_SPATIAL
        if cables:
            for b, a in zip(attach, ends, strict=True):
                ax.plot([b[0], a[0]], [b[1], a[1]], [b[2], a[2]], color=color, linewidth=0.9,
                        alpha=alpha)
        if platform:
            pts = np.vstack([attach, 2 * centre - attach])
            for e in hull_edges(pts):
                ax.plot(e[:, 0], e[:, 1], e[:, 2], alpha=alpha, **PLATFORM_STYLE)
        set_equal_3d(ax, anchors)
    label_axes(robot, ax)
    return ax


def set_equal_3d(ax, points: np.ndarray, margin: float = 0.05) -> None:
    """Equal scale on the three axes of a 3-D plot around ``points`` ``(K, 3)``."""
    pts = np.asarray(points, float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c = (lo + hi) / 2
    r = (hi - lo).max() / 2 * (1 + margin)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:  # pragma: no cover
        pass


def frame_size(robot: Robot) -> float:
    """Largest extent of the anchors (m), at least the platform's: the sketch's length scale."""
    a = np.asarray(robot.anchors, float)
    ext = float((a.max(axis=0) - a.min(axis=0)).max())
    return max(ext, 2 * float(np.abs(robot.attachments).max()), 1e-9)
