"""The point figure (paper Fig. 3a, 6 left, 8 left): the robot at one pose, each cable's optimal
tension as an arrow along the cable, the WEC as an arrow (force, red) or an arc (planar torque) /
arrow (spatial torque, green) with its value written, and the external wrench's force (purple).

Forces share one scale (N -> m on the sketch), shown by a scale bar (planar) or in the legend
(spatial): the cable tension arrows, the WEC force and the external force are comparable at a
glance. A spatial torque has its own scale (N·m -> m). A legend under the axes names every
element.
"""

from __future__ import annotations

import numpy as np

from cablewec.evaluation.evaluate import wec
from cablewec.evaluation.result import WecResult
from cablewec.model.query import Query
from cablewec.model.robot import PLANE_AXES, Robot
from cablewec.model.wrench_matrix import cable_vectors, external_wrench
from cablewec.plots.keys import boundary_handles, legend_below, nice_length, scale_bar
from cablewec.plots.labels import unit_tex, wec_symbol
from cablewec.plots.robot_sketch import CABLE_COLOR, draw_robot, frame_size, new_axes, world_points

WEC_FORCE_COLOR = "red"
WEC_TORQUE_COLOR = "green"
TENSION_COLOR = "tab:blue"
EXTERNAL_COLOR = "tab:purple"
OUTLINE_COLOR = "green"
#: Arrow head length and width, and shaft width, as fractions of the frame size; a head is never
#: longer than 60 % of its arrow (a short arrow keeps its shaft and its direction).
HEAD_LENGTH = 0.045
HEAD_WIDTH = 0.032
SHAFT_WIDTH = 0.007
LABEL_BOX = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none",
             "alpha": 0.85}


def arrow2(ax, start, vec, color, *, size: float, label: str | None = None, zorder=5):
    """A 2-D arrow from ``start`` along ``vec`` (data units, tip exactly at ``start + vec``),
    head and shaft sized on ``size`` (the frame) and the head at most 60 % of the arrow.
    Returns the :class:`~matplotlib.patches.FancyArrow` (None for a zero vector)."""
    from matplotlib.patches import FancyArrow

    start = np.asarray(start, float)
    vec = np.asarray(vec, float)
    n = float(np.hypot(*vec))
    if not n > 1e-12 * size:
        return None
    hl = min(HEAD_LENGTH * size, 0.6 * n)
    hw = HEAD_WIDTH * size * hl / (HEAD_LENGTH * size)
    a = FancyArrow(start[0], start[1], vec[0], vec[1], width=SHAFT_WIDTH * size,
                   head_width=hw, head_length=hl, length_includes_head=True, color=color,
                   zorder=zorder, label=label, lw=0)
    ax.add_patch(a)
    ax.update_datalim([start, start + vec])
    return a


def arrow3(ax, start, vec, color, *, lw=2.0, label: str | None = None):
    """A 3-D arrow (quiver; the head a fixed fraction of the arrow)."""
    return ax.quiver(start[0], start[1], start[2], vec[0], vec[1], vec[2], color=color,
                     linewidth=lw, arrow_length_ratio=0.18, label=label)


def _arc2(ax, centre, radius, ccw: bool, color, lw=2.0, span_deg=270.0, label=None):
    """A circular arc with an arrow head at its end: the sense of a planar torque on the page."""
    start = 90.0 - span_deg / 2 if ccw else 90.0 + span_deg / 2
    t = np.radians(np.linspace(start, start + (span_deg if ccw else -span_deg), 60))
    x = centre[0] + radius * np.cos(t)
    y = centre[1] + radius * np.sin(t)
    ax.plot(x, y, color=color, lw=lw, zorder=5, label=label)
    ax.annotate("", xy=(x[-1], y[-1]), xytext=(x[-4], y[-4]), zorder=5,
                arrowprops={"arrowstyle": "-|>", "color": color, "lw": lw, "shrinkA": 0,
                            "shrinkB": 0, "mutation_scale": 12})


def outline_lines(workspace, *, extra_wrench=None, refine: bool = True) -> list[np.ndarray]:
    """The boundary of a planar workspace as polylines ``(K, 2)``: closed rings around its
    area (``refine``: their vertices moved onto the membership boundary between grid points,
    :func:`cablewec.analyses.boundary.refined_outline`, for the SFW with ``extra_wrench``), or --
    for a workspace without interior (:attr:`Workspace.thin`, e.g. the 2-cable SFW, a curve)
    lying on one grid column or row -- the segments through its grid points."""
    mask = np.asarray(workspace.mask, bool)
    if mask.ndim != 2 or not mask.any():
        return []
    x, y = workspace.grid.axes[0], workspace.grid.axes[1]
    cols = np.unique(np.argwhere(mask)[:, 0])
    rows = np.unique(np.argwhere(mask)[:, 1])
    if workspace.thin and (cols.size == 1 or rows.size == 1):
        along_y = cols.size == 1
        line = mask[cols[0]] if along_y else mask[:, rows[0]]
        idx = np.flatnonzero(line)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        out = []
        for r in runs:
            if along_y:
                out.append(np.array([[x[cols[0]], y[r[0]]], [x[cols[0]], y[r[-1]]]]))
            else:
                out.append(np.array([[x[r[0]], y[rows[0]]], [x[r[-1]], y[rows[0]]]]))
        return out
    if refine and getattr(workspace, "robot", None) is not None:
        from cablewec.analyses.boundary import refined_outline

        return refined_outline(workspace, extra_wrench=extra_wrench)
    return workspace.outline()


def draw_outlines(ax, outlines, color=OUTLINE_COLOR, lw=1.5, label=None, *,
                  extra_wrench=None, refine: bool = True) -> None:
    """Workspace outlines as solid lines: polylines ``(K, 2)``, or a planar
    :class:`~cablewec.analyses.workspace.Workspace` (:func:`outline_lines`: its boundary between
    grid points with ``refine``; a workspace that is a line is drawn as a line). Label default:
    "SEW boundary" / "SFW boundary"."""
    if hasattr(outlines, "mask"):
        if label is None and outlines.kind in ("sew", "sfw"):
            label = f"{outlines.kind.upper()} boundary"
        thin = outlines.thin
        outlines = outline_lines(outlines, extra_wrench=extra_wrench, refine=refine)
        if thin:
            lw = 2.6
    for k, line in enumerate(outlines or []):
        ax.plot(line[:, 0], line[:, 1], color=color, lw=lw, label=label if k == 0 else None,
                solid_capstyle="round", zorder=3)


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


def label_beyond(ax, text, tip, direction, color, *, fontsize=10, offset=9.0):
    """``text`` just beyond ``tip`` (2-D), outward along ``direction`` and aligned away from
    it, on a white box (no outline or line runs through it): an arrow's or a ray's value."""
    d = np.asarray(direction, float)
    n = float(np.hypot(*d))
    d = d / n if n > 0 else np.array([0.0, -1.0])
    ha = "left" if d[0] > 0.3 else "right" if d[0] < -0.3 else "center"
    va = "bottom" if d[1] > 0.3 else "top" if d[1] < -0.3 else "center"
    return ax.annotate(text, xy=tuple(tip), xytext=tuple(offset * d),
                       textcoords="offset points", ha=ha, va=va, color=color,
                       fontsize=fontsize, fontweight="bold", zorder=9, bbox=LABEL_BOX)


def plot_point(robot: Robot, pose, query: Query, *, result: WecResult | None = None, ax=None,
               outlines=None, scale: float | None = None, solver: str = "auto",
               title: str | None = None, show_frame_axes: bool = True, legend: bool = True):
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
    outlines : Workspace or list of ndarray (K, 2), optional
        The workspace (or its outline polylines) to draw in green (planar).
    scale : float, optional
        Metres per newton of the force arrows (default: the largest force drawn spans 35% of the
        frame). Give the same scale to compare point figures side by side.
    solver : {"auto", "engine", "highs"}
    title : str, optional
    show_frame_axes : bool
        Spatial: draw the direction frame (d red) at the bottom centre of the frame (as Fig. 8).
    legend : bool
        A legend under the axes (cables, tensions, WEC, external force, workspace boundary) with
        the force scale.

    Returns
    -------
    matplotlib axes
        With ``ax.cablewec_result`` set to the :class:`WecResult` drawn,
        ``ax.cablewec_scale`` to the force scale used and ``ax.cablewec_arrows`` to the
        tension arrows drawn, one per cable (None where the tension is 0).
    """
    from matplotlib.lines import Line2D

    ax = new_axes(robot, ax)
    pose = np.asarray(pose, float).ravel()
    res = wec(robot, pose, query, solver=solver) if result is None else result
    draw_robot(robot, pose, ax=ax, cable_color="0.55" if robot.planar else None)
    centre, attach, _ = world_points(robot, pose)
    anchors = np.asarray(robot.anchors, float)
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
    L = frame_size(robot)

    def arrow(start, vec, color, label=None, lw=2.0):
        if robot.planar:
            return arrow2(ax, start, vec, color, size=L, label=label)
        return arrow3(ax, start, vec, color, lw=lw, label=label)

    handles = [Line2D([], [], color="0.55" if robot.planar else CABLE_COLOR, lw=0.9,
                      label="cable")]
    arrows = []
    if res.tensions is not None:
        for i in range(robot.m):
            arrows.append(arrow(attach[i], u[i] * res.tensions[i] * s, TENSION_COLOR, lw=2.6))
        handles.append(Line2D([], [], color=TENSION_COLOR, lw=3,
                              label="cable tension (optimal)"))
    if np.linalg.norm(we_force) > 0:
        is_gravity = not np.any(query.extra_wrench) and robot.gravity
        name = "gravity" if is_gravity else "external force"
        arrow(centre, we_force * s, EXTERNAL_COLOR)
        handles.append(Line2D([], [], color=EXTERNAL_COLOR, lw=3,
                              label=f"{name} ({np.linalg.norm(we_force):.3g} N)"))
    d = query.frame[:dim, 0]
    unit = res.unit
    sym = wec_symbol(robot, query)
    direction = d
    if res.value is None:
        text = f"{sym}: {res.status.value}"
        tip = centre + 0.12 * L * (d if query.objective == "force" else np.zeros(dim))
        direction = d if query.objective == "force" else np.array([0.0, -1.0, 0.0][:dim])
    elif query.objective == "force":
        vec = d * res.value * s
        arrow(centre, vec, WEC_FORCE_COLOR, lw=2.2)
        tip = centre + vec
        text = f"{res.value:.4g} {unit_tex(unit)}"
        handles.append(Line2D([], [], color=WEC_FORCE_COLOR, lw=3, label=f"{sym} (force)"))
    elif robot.planar:
        sign = float(query.frame[2, 2]) * np.sign(res.value)
        page_ccw = sign * (-1.0 if robot.plane == "xz" else 1.0) > 0
        radius = 0.08 * L
        _arc2(ax, centre, radius, page_ccw, WEC_TORQUE_COLOR)
        tip = centre + np.array([0.0, -1.1 * radius])
        direction = np.array([0.0, -1.0])
        text = f"{res.value:.4g} {unit_tex(unit)}"
        handles.append(Line2D([], [], color=WEC_TORQUE_COLOR, lw=3, label=f"{sym} (torque)"))
    else:
        tl = 0.3 * L
        vec = d * np.sign(res.value) * tl
        arrow(centre, vec, WEC_TORQUE_COLOR, lw=2.2)
        tip = centre + vec
        text = f"{res.value:.4g} {unit_tex(unit)}"
        handles.append(Line2D([], [], color=WEC_TORQUE_COLOR, lw=3,
                              label=f"{sym} (torque axis, not to scale)"))
    color = WEC_FORCE_COLOR if query.objective == "force" else WEC_TORQUE_COLOR
    scale_note = None
    if robot.planar:
        label_beyond(ax, text, tip, direction, color)
        if outlines is not None:
            draw_outlines(ax, outlines, extra_wrench=query.extra_wrench)
        ax.plot([centre[0]], [centre[1]], "o", color="black", markersize=3)
        scale_bar(ax, s, "N", length=0.2 * L)
    else:
        ax.text(tip[0], tip[1], tip[2], " " + text, color=color, fontsize=10,
                fontweight="bold", zorder=9, bbox=LABEL_BOX)
        v = nice_length(0.2 * L / s)
        scale_note = f"force scale: {v:g} N = {v * s:.2g} m"
        if show_frame_axes:
            lo = anchors.min(axis=0)
            hi = anchors.max(axis=0)
            origin = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
            R = query.frame[:3, :3]
            for j, c in enumerate((WEC_FORCE_COLOR, "0.45", "0.45")):
                arrow3(ax, origin, R[:, j] * 0.25 * L, c, lw=1.5 if j else 2.0)
            ax.text(*(origin + R[:, 0] * 0.28 * L), "d", color=WEC_FORCE_COLOR)
    if legend:
        legend_below(ax, handles + boundary_handles(ax), ncol=3, title=scale_note)
    ax.set_title(title if title is not None else _default_title(robot, query, res), fontsize=9)
    ax.cablewec_result = res
    ax.cablewec_scale = s
    ax.cablewec_arrows = arrows
    return ax


def _default_title(robot: Robot, query: Query, res: WecResult) -> str:
    from cablewec.plots.labels import query_text

    pose = ", ".join(f"{v:g}" for v in res.pose[: robot.dim])
    return f"{robot.name}: {wec_symbol(robot, query)} at P({pose})\n{query_text(query)}"
