"""The point figure (paper Fig. 3a, 6 left, 8 left): the robot at one pose, each cable's optimal
tension as an arrow along the cable, the WEC as an arrow (force, red) or an arc (planar torque) /
arrow (spatial torque, green) with its value written, and the external wrench's force (green).

Forces share one scale (N -> m on the sketch): the cable tension arrows, the WEC force and the
external force are comparable at a glance. A spatial torque has its own scale (N·m -> m).
"""

from __future__ import annotations

import numpy as np

from ..evaluate import wec
from ..query import Query
from ..result import WecResult
from ..robot import PLANE_AXES, Robot
from ..wrench_matrix import cable_vectors, external_wrench
from .robot_sketch import draw_robot, frame_size, new_axes, world_points

WEC_FORCE_COLOR = "red"
WEC_TORQUE_COLOR = "green"
TENSION_COLOR = "tab:blue"
EXTERNAL_COLOR = "green"
OUTLINE_COLOR = "green"


def _arrow2(ax, start, vec, color, lw=2.0, zorder=5):
    start = np.asarray(start, float)
    end = start + np.asarray(vec, float)
    ax.annotate("", xy=tuple(end), xytext=tuple(start), zorder=zorder,
                arrowprops={"arrowstyle": "-|>", "color": color, "lw": lw,
                            "shrinkA": 0, "shrinkB": 0, "mutation_scale": 12})
    ax.plot([start[0], end[0]], [start[1], end[1]], color=color, lw=0, alpha=0)  # autoscale


def _arrow3(ax, start, vec, color, lw=2.0):
    ax.quiver(start[0], start[1], start[2], vec[0], vec[1], vec[2], color=color, linewidth=lw,
              arrow_length_ratio=0.18)


def _arc2(ax, centre, radius, ccw: bool, color, lw=2.0, span_deg=270.0):
    """A circular arc with an arrow head at its end: the sense of a planar torque on the page."""
    start = 90.0 - span_deg / 2 if ccw else 90.0 + span_deg / 2
    t = np.radians(np.linspace(start, start + (span_deg if ccw else -span_deg), 60))
    x = centre[0] + radius * np.cos(t)
    y = centre[1] + radius * np.sin(t)
    ax.plot(x, y, color=color, lw=lw, zorder=5)
    ax.annotate("", xy=(x[-1], y[-1]), xytext=(x[-4], y[-4]), zorder=5,
                arrowprops={"arrowstyle": "-|>", "color": color, "lw": lw, "shrinkA": 0,
                            "shrinkB": 0, "mutation_scale": 12})


def draw_outlines(ax, outlines, color=OUTLINE_COLOR, lw=1.5, label=None) -> None:
    """Workspace outlines (polylines ``(K, 2)``) as solid lines."""
    for k, line in enumerate(outlines or []):
        ax.plot(line[:, 0], line[:, 1], color=color, lw=lw, label=label if k == 0 else None)


def force_scale(robot: Robot, res: WecResult | None, we_force: np.ndarray,
                length: float | None = None) -> float:
    """Metres per newton so that the largest force drawn is ``length`` (default 35% of the
    frame)."""
    length = 0.35 * frame_size(robot) if length is None else length
    big = [float(np.abs(we_force).max()) if we_force.size else 0.0]
    if res is not None and res.tensions is not None:
        big.append(float(np.max(res.tensions)))
        if res.objective == "force" and res.value is not None:
            big.append(abs(res.value))
    top = max(big)
    return length / top if top > 0 else 1.0


def plot_point(robot: Robot, pose, query: Query, *, result: WecResult | None = None, ax=None,
               outlines=None, scale: float | None = None, solver: str = "auto",
               title: str | None = None, show_frame_axes: bool = True):
    """The point figure at ``pose`` for ``query`` (Fig. 3a, 6 left, 8 left).

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (pose_dim,)
        Radians.
    query : Query
    result : WecResult, optional
        The WEC at the pose (computed with ``solver`` if omitted).
    ax : matplotlib axes, optional
        2-D (planar) or 3-D (spatial); new if omitted.
    outlines : list of ndarray (K, 2), optional
        Workspace outlines to draw in green (planar).
    scale : float, optional
        Metres per newton of the force arrows (default: the largest force drawn spans 35% of the
        frame). Give the same scale to compare point figures side by side.
    solver : {"auto", "engine", "highs"}
    title : str, optional
    show_frame_axes : bool
        Spatial: draw the direction frame (d red) at the bottom centre of the frame (as Fig. 8).

    Returns
    -------
    matplotlib axes
        With ``ax.cablewec_result`` set to the :class:`WecResult` drawn and
        ``ax.cablewec_scale`` to the force scale used.
    """
    ax = new_axes(robot, ax)
    pose = np.asarray(pose, float).ravel()
    res = wec(robot, pose, query, solver=solver) if result is None else result
    draw_robot(robot, pose, ax=ax, cable_color="0.55" if robot.planar else None)
    centre, attach, anchors = world_points(robot, pose)
    u, _, _ = cable_vectors(robot, pose[None])
    u = u[0]
    we = external_wrench(robot, pose[None], query.extra_wrench)[0]
    dim = robot.dim
    if robot.planar:
        u = u[:, list(PLANE_AXES[robot.plane][:2])]
        we_force = we[:2]
    else:
        we_force = we[:3]
    s = force_scale(robot, res, we_force) if scale is None else float(scale)
    arrow = _arrow2 if robot.planar else _arrow3
    if res.tensions is not None:
        for i in range(robot.m):
            arrow(ax, attach[i], u[i] * res.tensions[i] * s, TENSION_COLOR, lw=2.6)
    if np.linalg.norm(we_force) > 0:
        arrow(ax, centre, we_force * s, EXTERNAL_COLOR, lw=2.0)
    d = query.frame[:dim, 0]
    unit = res.unit
    L = frame_size(robot)
    if res.value is None:
        text = f"WEC: {res.status.value}"
        tip = centre + 0.12 * L * (d if query.objective == "force" else np.zeros(dim))
    elif query.objective == "force":
        vec = d * res.value * s
        arrow(ax, centre, vec, WEC_FORCE_COLOR, lw=2.2)
        tip = centre + vec
        text = f"{res.value:.4g} {unit}"
    elif robot.planar:
        sign = float(query.frame[2, 2]) * np.sign(res.value)
        page_ccw = sign * (-1.0 if robot.plane == "xz" else 1.0) > 0
        radius = 0.08 * L
        _arc2(ax, centre, radius, page_ccw, WEC_TORQUE_COLOR)
        tip = centre + np.array([0.0, -1.6 * radius])
        text = f"{res.value:.4g} {unit}"
    else:
        tl = 0.3 * L
        vec = d * np.sign(res.value) * tl
        arrow(ax, centre, vec, WEC_TORQUE_COLOR, lw=2.2)
        tip = centre + vec
        text = f"{res.value:.4g} {unit}"
    color = WEC_FORCE_COLOR if query.objective == "force" else WEC_TORQUE_COLOR
    if robot.planar:
        ax.annotate(text, xy=tuple(tip), xytext=(0, -14), textcoords="offset points",
                    ha="center", va="top", color=color, fontsize=10, fontweight="bold",
                    zorder=6)
        draw_outlines(ax, outlines)
        ax.plot([centre[0]], [centre[1]], "o", color="black", markersize=3)
    else:
        ax.text(tip[0], tip[1], tip[2], "  " + text, color=color, fontsize=10,
                fontweight="bold")
        if show_frame_axes:
            lo = anchors.min(axis=0)
            hi = anchors.max(axis=0)
            origin = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
            R = query.frame[:3, :3]
            for j, c in enumerate((WEC_FORCE_COLOR, "0.45", "0.45")):
                _arrow3(ax, origin, R[:, j] * 0.25 * L, c, lw=1.5 if j else 2.0)
            ax.text(*(origin + R[:, 0] * 0.28 * L), "d", color=WEC_FORCE_COLOR)
    ax.set_title(title if title is not None else _default_title(robot, query, res), fontsize=9)
    ax.cablewec_result = res
    ax.cablewec_scale = s
    return ax


def _default_title(robot: Robot, query: Query, res: WecResult) -> str:
    pose = ", ".join(f"{v:g}" for v in res.pose[: robot.dim])
    what = "force along d" if query.objective == "force" else "torque about d"
    return f"{robot.name}\nWEC ({what}) at P({pose})"
