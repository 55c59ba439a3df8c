"""The polar figure (paper Fig. 4a): the WEC along every direction at a point, drawn to scale
around it, with the maximum and the minimum marked (green) and their values written.

Planar: the polygon ``P + s WEC(d) d`` over the swept directions (red), on the robot's sketch.
Spatial: the surface ``P + s WEC(d) d`` over the sphere of directions (triangulated by the convex
hull of the unit directions), coloured by the WEC. Directions whose query is infeasible, and
negative values, have no point on the polygon / surface (they are counted in the title).
"""

from __future__ import annotations

import numpy as np

from cablewec.analyses.sweep import WecSweep
from cablewec.evaluation.result import OPTIMAL
from cablewec.plots.keys import colorbar, legend_below, scale_bar
from cablewec.plots.labels import unit_tex
from cablewec.plots.robot_sketch import draw_robot, frame_size, label_axes, new_axes, set_equal_3d

POLYGON_COLOR = "red"
EXTREME_COLOR = "green"


def _unit_directions(sweep: WecSweep) -> np.ndarray:
    if sweep.robot.planar:
        a = np.radians(np.asarray(sweep.directions, float))
        return np.column_stack([np.cos(a), np.sin(a)])
    return np.asarray(sweep.directions, float)


def plot_polar(sweep: WecSweep, *, ax=None, scale: float | None = None, sketch: bool = True,
               title: str | None = None):
    """Draw a :class:`~cablewec.analyses.sweep.WecSweep` around its pose.

    Parameters
    ----------
    sweep : WecSweep
        From :func:`cablewec.analyses.sweep.wec_sweep`.
    ax : matplotlib axes, optional
        2-D (planar) or 3-D (spatial); new if omitted.
    scale : float, optional
        Metres per N (N·m) on the sketch; default: the largest value spans 40% of the frame.
    sketch : bool
        Draw the robot at the pose.
    title : str, optional

    Returns
    -------
    matplotlib axes
        With ``ax.cablewec_extremes = {"min": (value, direction), "max": (...)}``.
    """
    robot = sweep.robot
    ax = new_axes(robot, ax)
    pose = sweep.pose
    centre = pose[: robot.dim]
    dirs = _unit_directions(sweep)
    v = np.asarray(sweep.values, float)
    ok = (np.asarray(sweep.status) == OPTIMAL) & np.isfinite(v)
    pos = ok & (v >= 0)
    top = float(np.max(np.abs(v[ok]))) if ok.any() else 0.0
    s = (0.4 * frame_size(robot) / top if top > 0 else 1.0) if scale is None else float(scale)
    if sketch:
        draw_robot(robot, pose, ax=ax, cable_color="0.6", alpha=0.8)
    extremes = {}
    if ok.any():
        j_max = int(np.flatnonzero(ok)[np.argmax(v[ok])])
        j_min = int(np.flatnonzero(ok)[np.argmin(v[ok])])
        extremes = {"max": (float(v[j_max]), dirs[j_max]), "min": (float(v[j_min]), dirs[j_min])}
    unit = sweep.batch.unit
    from cablewec.plots.point import LABEL_BOX, label_beyond

    if robot.planar:
        pts = centre + (np.where(pos, v, np.nan) * s)[:, None] * dirs
        ring = np.vstack([pts, pts[:1]])
        ax.plot(ring[:, 0], ring[:, 1], color=POLYGON_COLOR, lw=1.6, zorder=4,
                label=r"$P + s\,\mathrm{WEC}_d\,d$ over the directions d")
        for key, (val, d) in extremes.items():
            end = centre + max(val, 0.0) * s * d
            ax.plot([centre[0], end[0]], [centre[1], end[1]], color=EXTREME_COLOR, lw=1.8,
                    zorder=5, label="maximum and minimum" if key == "max" else None)
            # outward along d, clear of the ray, the polygon's inside and the platform
            label_beyond(ax, f"{key} {val:.4g} {unit_tex(unit)}", end, d, EXTREME_COLOR,
                         fontsize=9, offset=8.0)
        ax.set_aspect("equal", adjustable="datalim")
        # the polygon is a force drawn on metre axes: its scale (N per m of the sketch)
        scale_bar(ax, s, unit_tex(unit), length=0.2 * frame_size(robot))
        legend_below(ax, ncol=2)
    else:
        from scipy.spatial import ConvexHull

        r = np.where(pos, v, 0.0) * s
        pts = centre + r[:, None] * dirs
        tri = ConvexHull(dirs).simplices
        keep = np.all(pos[tri], axis=1)
        if keep.any():
            import matplotlib as mpl

            vals = v[tri[keep]].mean(axis=1)
            norm = mpl.colors.Normalize(float(v[ok].min()), float(v[ok].max()))
            surf = ax.plot_trisurf(pts[:, 0], pts[:, 1], pts[:, 2], triangles=tri[keep],
                                   cmap="jet", linewidth=0, alpha=0.55, shade=False)
            surf.set_array(vals)
            surf.set_norm(norm)
            colorbar(ax, vmin=norm.vmin, vmax=norm.vmax, cmap="jet",
                     label=rf"$\mathrm{{WEC}}_d$ ({unit_tex(unit)})")
        for key, (val, d) in extremes.items():
            end = centre + max(val, 0.0) * s * d
            ax.plot([centre[0], end[0]], [centre[1], end[1]], [centre[2], end[2]],
                    color=EXTREME_COLOR, lw=2.0)
            ax.text(end[0], end[1], end[2], f" {key} {val:.4g} {unit_tex(unit)}",
                    color=EXTREME_COLOR, fontsize=9, fontweight="bold", zorder=9,
                    bbox=LABEL_BOX)
        set_equal_3d(ax, np.asarray(robot.anchors, float))
        label_axes(robot, ax)
    missing = int(np.sum(~pos))
    if title is None:
        p = ", ".join(f"{c:g}" for c in centre)
        sup = "f" if sweep.batch.unit == "N" else "t"
        title = (f"{robot.name}: $\\mathrm{{WEC}}^{{{sup}}}_d$ along {len(v)} directions at "
                 f"P({p})")
        if missing:
            title += f" ({missing} infeasible or negative, not drawn)"
    ax.set_title(title, fontsize=9)
    ax.cablewec_extremes = extremes
    return ax
