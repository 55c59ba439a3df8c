"""Index maps (paper Fig. 4b-d): the minimum force guaranteed along every direction, isotropy
(minimum / maximum over directions) and the Tension Factor, as labelled isolines over the
workspace, with its outline in green and the robot's frame sketched in."""

from __future__ import annotations

import numpy as np

from ..analyses.indices import IndexMaps
from ..analyses.workspace import mask_outline
from ..errors import CablewecError
from .maps import DEFAULT_CMAP, contour_field
from .point import draw_outlines
from .robot_sketch import draw_frame

INDEX_NAMES = {
    "min": "minimum guaranteed {what} (min over directions of WEC) ({unit})",
    "max": "maximum {what} over directions ({unit})",
    "isotropy": "isotropy: min / max WEC over directions",
    "tf": "Tension Factor (min / max tension)",
}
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
    if robot is not None and robot.planar:
        draw_frame(robot, ax)
    fmt = "%.3g" if which in ("min", "max") else "%.2f"
    contour_field(ax, x, y, v, levels=levels, vmin=vmin, vmax=vmax, cmap=cmap, fmt=fmt)
    if imaps.workspace.kind != "grid":
        draw_outlines(ax, mask_outline(x, y, imaps.workspace.mask))
    ax.set_xlabel(f"{g.names[0]} (m)")
    ax.set_ylabel(f"{g.names[1]} (m)")
    ax.set_aspect("equal", adjustable="box")
    what = imaps.extremes.objective
    name = INDEX_NAMES[which].format(what=what, unit=imaps.extremes.unit)
    ax.set_title(title if title is not None else name, fontsize=9)
    return ax
