"""Index maps (paper Fig. 4b-d): the minimum force guaranteed along every direction, isotropy
(minimum / maximum over directions) and the Tension Factor, as labelled isolines over the
workspace, with its outline in green and the robot's frame sketched in."""

from __future__ import annotations

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec.analyses.indices import IndexMaps
from cablewec.plots.keys import boundary_handles, colorbar, legend_below
from cablewec.plots.labels import unit_tex
from cablewec.plots.maps import (
    DEFAULT_CMAP,
    contour_field,
    nice_levels,
    positive_levels,
    shade_status,
    where_text,
)
from cablewec.plots.point import draw_outlines
from cablewec.plots.robot_sketch import draw_frame, draw_robot, frame_limits

INDEX_NAMES = {
    "min": r"minimum guaranteed {what}: $\mathrm{{min}}_d\,\mathrm{{WEC}}_d$ ({unit})",
    "max": r"maximum {what} over directions: $\mathrm{{max}}_d\,\mathrm{{WEC}}_d$ ({unit})",
    "isotropy": (r"isotropy: $\mathrm{{min}}_d\,\mathrm{{WEC}}_d\,/\,"
                 r"\mathrm{{max}}_d\,\mathrm{{WEC}}_d$"),
    "tf": r"Tension Factor: $\mathrm{{min}}_i\,\tau_i\,/\,\mathrm{{max}}_i\,\tau_i$",
}
#: Colour bar labels.
INDEX_KEYS = {"min": "min WEC ({unit})", "max": "max WEC ({unit})", "isotropy": "isotropy",
              "tf": "Tension Factor"}
INDICES = tuple(INDEX_NAMES)


def index_values(imaps: IndexMaps, which: str) -> np.ndarray:
    """The grid of one index: ``"min"``, ``"max"``, ``"isotropy"`` or ``"tf"``."""
    if which not in INDEX_NAMES:
        raise CablewecError(f"index must be one of {', '.join(INDICES)}, got {which!r}",
                            field="index")
    return {"min": imaps.min_value, "max": imaps.max_value, "isotropy": imaps.isotropy,
            "tf": imaps.tf}[which]


def plot_index_map(imaps: IndexMaps, which: str, *, robot=None, ax=None, levels=None,
                   vmin=None, vmax=None, cmap: str = DEFAULT_CMAP, title: str | None = None):
    """Isolines of one index over the workspace of ``imaps`` (planar, 2-axis grid).

    Parameters
    ----------
    imaps : IndexMaps
        From :func:`cablewec.analyses.indices.index_maps`.
    which : {"min", "max", "isotropy", "tf"}
    robot : Robot, optional
        To sketch its frame.
    ax, levels, vmin, vmax, cmap, title
        As :func:`cablewec.plots.maps.plot_map`.

    Returns
    -------
    matplotlib axes
    """
    import matplotlib.pyplot as plt

    v = index_values(imaps, which)
    g = imaps.workspace.grid
    if v.ndim != 2:
        raise CablewecError("index maps are drawn over a 2-axis grid (planar robots, or one "
                            "spatial slice)", field="grid")
    if ax is None:
        _, ax = plt.subplots(figsize=(6.0, 5.5))
    x, y = g.axes[0], g.axes[1]
    ws = imaps.workspace
    on_plane = robot is not None and robot.planar and g.names[:2] == robot.axis_names
    if on_plane:
        draw_frame(robot, ax)
        # the platform at the grid's base pose, faint: the sketch of the robot analysed
        draw_robot(robot, g.base, ax=ax, frame=False, cable_color="0.75", alpha=0.45)
    fmt = "%.3g" if which in ("min", "max") else "%.2f"
    finite = v[np.isfinite(v)]
    lo = (float(finite.min()) if finite.size else None) if vmin is None else float(vmin)
    hi = (float(finite.max()) if finite.size else None) if vmax is None else float(vmax)
    handles = shade_status(ax, x, y, v, ws.mask,
                           undefined="undefined (some direction has no solution)")
    lv = None
    if lo is not None:
        lv = positive_levels(nice_levels(lo, hi) if levels is None else levels, hi)
    cs = contour_field(ax, x, y, v, levels=lv, vmin=lo, vmax=hi, cmap=cmap, fmt=fmt)
    if ws.kind != "grid":
        # the SEW's boundary refined (no tension bounds or wrench in it); an SFW's as gridded
        draw_outlines(ax, ws, refine=ws.kind == "sew")
    ax.set_xlabel(f"{g.names[0]} (m)")
    ax.set_ylabel(f"{g.names[1]} (m)")
    if on_plane:
        frame_limits(robot, ax, x, y)
    ax.set_aspect("equal", adjustable="box")
    unit = unit_tex(imaps.extremes.unit)
    colorbar(ax, vmin=lo, vmax=hi, cmap=cmap, label=INDEX_KEYS[which].format(unit=unit),
             levels=None if cs is None else cs.levels)
    legend_below(ax, boundary_handles(ax) + handles, ncol=2)
    what = imaps.extremes.objective
    name = INDEX_NAMES[which].format(what=what, unit=unit)
    if robot is not None:
        name = f"{robot.name}: {name} {where_text(ws)}"
    ax.set_title(title if title is not None else name, fontsize=9)
    return ax

