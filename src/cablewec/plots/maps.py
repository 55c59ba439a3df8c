"""WEC maps over a workspace as labelled isolines (paper Fig. 3b-d, 6 right, 8 right).

The isolines of the WEC (red: the highest values, as in the paper) are drawn only where it was
evaluated -- inside the workspace -- with the workspace's outline in green and the robot's frame
sketched in; a colour bar gives the scale (the isoline levels marked on it). Isolines are drawn
at positive levels only: the workspace points where the WEC is <= 0 (no force / torque along d
can be exerted there with the other components as asked) are shaded orange, those where the query
has no solution (no tensions within bounds) grey and hatched; outside the workspace is blank. A
legend under the axes names them. Robots compared side by side share one colour scale, one colour
bar and one set of levels (:func:`plot_comparison`). Spatial maps are drawn as horizontal
slices: stacked in one 3-D view (as Fig. 8) or side by side (``style="panels"``).
"""

from __future__ import annotations

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec.analyses.compare import Comparison, WorkspaceMap
from cablewec.plots.keys import (
    INFEASIBLE_STYLE,
    NONPOSITIVE_STYLE,
    boundary_handles,
    colorbar,
    legend_below,
    patch_handle,
    region,
)
from cablewec.plots.labels import map_title, unit_tex, wec_label
from cablewec.plots.point import draw_outlines
from cablewec.plots.robot_sketch import (
    draw_frame,
    draw_robot,
    frame_limits,
    label_axes,
    set_equal_3d,
)

DEFAULT_CMAP = "jet"


def nice_levels(vmin: float, vmax: float, count: int = 10) -> np.ndarray:
    """About ``count`` round isoline levels spanning ``[vmin, vmax]``."""
    from matplotlib.ticker import MaxNLocator

    if not (np.isfinite(vmin) and np.isfinite(vmax)):
        return np.array([])
    if vmax <= vmin:
        return np.array([vmin])
    lv = MaxNLocator(nbins=count).tick_values(vmin, vmax)
    inner = lv[(lv > vmin) & (lv < vmax)]
    return inner if inner.size >= 2 else np.linspace(vmin, vmax, count + 2)[1:-1]


def contour_field(ax, x: np.ndarray, y: np.ndarray, values: np.ndarray, *, levels=None,
                  vmin=None, vmax=None, cmap: str = DEFAULT_CMAP, fmt: str = "%.3g",
                  labels: bool = True, linewidths: float = 1.2):
    """Labelled isolines of ``values[i, j]`` at ``(x[i], y[j])`` (NaN = not drawn).

    Returns the contour set, or None when nothing finite is left to draw.
    """
    v = np.asarray(values, float)
    finite = np.isfinite(v)
    if finite.sum() < 4 or x.size < 2 or y.size < 2:
        return None
    lo = float(np.nanmin(v)) if vmin is None else float(vmin)
    hi = float(np.nanmax(v)) if vmax is None else float(vmax)
    lv = nice_levels(lo, hi) if levels is None else np.asarray(levels, float)
    if lv.size == 0:
        return None
    vv = np.ma.masked_invalid(v.T)
    if lv.size == 1:
        lv = np.array([lv[0]])
    cs = ax.contour(x, y, vv, levels=lv, cmap=cmap, vmin=lo, vmax=hi, linewidths=linewidths)
    if labels and len(cs.levels):
        for t in ax.clabel(cs, inline=False, fontsize=7, fmt=fmt):
            t.set_bbox({"boxstyle": "round,pad=0.1", "facecolor": "white", "edgecolor": "none",
                        "alpha": 0.8})
        # :func:`cablewec.plots.keys.declutter` drops the labels that collide with other text
        ax.cablewec_contours = [*getattr(ax, "cablewec_contours", []), cs]
    return cs


def positive_levels(levels: np.ndarray, vmax: float) -> np.ndarray:
    """The isoline levels above 0 when the map has positive values (the WEC <= 0 region is
    shaded instead, :func:`shade_status`); all of them otherwise."""
    lv = np.asarray(levels, float)
    if vmax is not None and np.isfinite(vmax) and vmax > 0 and np.any(lv > 0):
        return lv[lv > 0]
    return lv


def shade_status(ax, x, y, values, mask, *,
                 undefined: str = "no solution (tensions out of bounds)") -> list:
    """Shade the workspace points where the query has no solution (grey, hatched; legend
    ``undefined``) and those where the WEC is <= 0 (orange); returns the legend handles of what
    was drawn."""
    v = np.asarray(values, float)
    m = np.asarray(mask, bool)
    handles = []
    if not has_cell(np.where(m, 1.0, np.nan)):  # no interior (a line): its points show it
        return handles
    if region(ax, x, y, m & ~np.isfinite(v), INFEASIBLE_STYLE):
        handles.append(patch_handle(INFEASIBLE_STYLE, undefined))
    with np.errstate(invalid="ignore"):
        nonpos = m & np.isfinite(v) & (v <= 0)
    if np.any(v[np.isfinite(v)] > 0) and region(ax, x, y, nonpos, NONPOSITIVE_STYLE):
        handles.append(patch_handle(NONPOSITIVE_STYLE, r"WEC $\leq$ 0 (nothing exertable along d)"))
    return handles


def has_cell(values: np.ndarray) -> bool:
    """True when some 2 x 2 block of grid values is finite (isolines can pass through it)."""
    f = np.isfinite(np.asarray(values, float))
    if f.ndim != 2 or min(f.shape) < 2:
        return False
    return bool(np.any(f[:-1, :-1] & f[1:, :-1] & f[:-1, 1:] & f[1:, 1:]))


def scatter_values(ax, x, y, values, *, vmin=None, vmax=None, cmap: str = DEFAULT_CMAP,
                   unit: str = ""):
    """The finite values as coloured points, the largest one labelled: for a workspace too thin
    for isolines (e.g. a single column of grid points)."""
    v = np.asarray(values, float)
    idx = np.argwhere(np.isfinite(v))
    if not idx.size:
        return None
    px, py, pv = x[idx[:, 0]], y[idx[:, 1]], v[idx[:, 0], idx[:, 1]]
    sc = ax.scatter(px, py, c=pv, cmap=cmap, vmin=vmin, vmax=vmax, s=16, zorder=4,
                    edgecolors="none")
    k = int(np.argmax(pv))
    ax.annotate(f"max {pv[k]:.4g} {unit_tex(unit)} at ({px[k]:g}, {py[k]:g})",
                xy=(px[k], py[k]), xytext=(8, 0), textcoords="offset points", fontsize=8,
                va="center", zorder=9, bbox={"boxstyle": "round,pad=0.15", "facecolor": "white",
                                             "edgecolor": "none", "alpha": 0.85})
    return sc


def _axes_of(wmap: WorkspaceMap):
    g = wmap.grid
    if len(g.axes) < 2:
        raise CablewecError("a map figure needs a grid of at least two axes", field="grid")
    return g.axes[0], g.axes[1]


def _axis_label(g, name: str) -> str:
    return f"{name} ({'deg' if g.is_angle(name) else 'm'})"


def where_text(workspace) -> str:
    """``"over the SEW"``, ``"over the SFW"`` or ``"over the grid"``."""
    kind = workspace.kind
    return "over the grid" if kind == "grid" else f"over the {kind.upper()}"


def plot_map(wmap: WorkspaceMap, *, ax=None, levels=None, vmin=None, vmax=None,
             cmap: str = DEFAULT_CMAP, sketch: bool = True, outline: bool = True,
             title: str | None = None, slice_index: int | None = None, style: str = "3d",
             colour_bar: bool = True, legend: bool = True):
    """Isolines of a WEC map over its workspace, with a colour bar and a legend.

    Parameters
    ----------
    wmap : WorkspaceMap
        From :func:`cablewec.analyses.compare.workspace_map`. Planar: a 2-axis grid over the plane
        axes. Spatial: an ``x, y, z`` grid (its z values are the slices); see :func:`plot_slices`.
    ax : matplotlib axes, optional
    levels : array_like, optional
        Isoline levels (default: round values over ``[vmin, vmax]``; those <= 0 are not drawn
        when the map has positive values: that region is shaded).
    vmin, vmax : float, optional
        Colour scale (default the map's range). Give the same to maps compared.
    cmap : str
    sketch, outline : bool
        Draw the robot's frame / the workspace outline (green).
    title : str, optional
        Default: robot, the WEC's symbol (e.g. :math:`WEC^f_x`, paper Eq. 7) and unit, the
        workspace, and the query.
    slice_index : int, optional
        Spatial: draw only this z slice, on 2-D axes.
    style : {"3d", "panels"}
        Spatial without ``slice_index``: see :func:`plot_slices`.
    colour_bar, legend : bool
        A colour bar beside the axes; a legend (workspace boundary, shaded regions) below.

    Returns
    -------
    matplotlib axes (spatial panels: a list of axes)
    """
    import matplotlib.pyplot as plt

    robot = wmap.robot
    g = wmap.grid
    x, y = _axes_of(wmap)
    if wmap.values.ndim == 3 and slice_index is None:
        return plot_slices(wmap, ax=ax, levels=levels, vmin=vmin, vmax=vmax, cmap=cmap,
                           title=title, style=style, colour_bar=colour_bar)
    values = wmap.values
    mask = wmap.workspace.mask
    if values.ndim == 3:
        values = values[:, :, int(slice_index)]
        mask = mask[:, :, int(slice_index)]
    elif values.ndim != 2:
        raise CablewecError("a map figure needs a grid of two axes (planar) or x, y, z "
                            "(spatial slices)", field="grid")
    if ax is None:
        _, ax = plt.subplots(figsize=(6.0, 5.5))
    finite = values[np.isfinite(values)]
    lo = (float(finite.min()) if finite.size else None) if vmin is None else float(vmin)
    hi = (float(finite.max()) if finite.size else None) if vmax is None else float(vmax)
    on_plane = robot.planar and g.names[:2] == robot.axis_names
    if sketch:
        if on_plane:
            draw_frame(robot, ax)
        elif not robot.planar:
            a = np.asarray(robot.anchors, float)
            ax.plot(a[:, 0], a[:, 1], "s", color="0.2", markersize=4)
    handles = shade_status(ax, x, y, values, mask)
    lv = None
    if lo is not None:
        lv = nice_levels(lo, hi) if levels is None else np.asarray(levels, float)
        lv = positive_levels(lv, hi)
    cs = contour_field(ax, x, y, values, levels=lv, vmin=lo, vmax=hi, cmap=cmap)
    if not has_cell(values):
        scatter_values(ax, x, y, values, vmin=lo, vmax=hi, cmap=cmap, unit=wmap.unit)
    if outline and wmap.workspace.kind != "grid":
        if values is wmap.values:
            draw_outlines(ax, wmap.workspace, extra_wrench=wmap.query.extra_wrench)
        else:  # a slice of a spatial map: its boundary between grid points too
            from cablewec.analyses.boundary import refined_outline

            draw_outlines(ax, refined_outline(wmap.workspace, index=int(slice_index),
                                              extra_wrench=wmap.query.extra_wrench),
                          label=f"{wmap.workspace.kind.upper()} boundary")
    ax.set_xlabel(_axis_label(g, g.names[0]))
    ax.set_ylabel(_axis_label(g, g.names[1]))
    if sketch and on_plane:
        frame_limits(robot, ax, x, y)
    ax.set_aspect("equal", adjustable="box")
    if colour_bar:
        colorbar(ax, vmin=lo, vmax=hi, cmap=cmap, label=wec_label(robot, wmap.query),
                 levels=None if cs is None else cs.levels)
    if legend:
        legend_below(ax, boundary_handles(ax) + handles, ncol=2)
    if title is None:
        title = map_title(robot, wmap.query, where_text(wmap.workspace))
        if values is not wmap.values and g.axes[2:] and len(g.names) > 2:
            title = title.replace("\n", f", {g.names[2]} = {g.axes[2][int(slice_index)]:g}\n",
                                  1)
    ax.set_title(title, fontsize=9)
    return ax


def plot_slices(wmap: WorkspaceMap, *, ax=None, levels=None, vmin=None, vmax=None,
                cmap: str = DEFAULT_CMAP, title: str | None = None, style: str = "3d",
                colour_bar: bool = True):
    """A spatial map's horizontal slices: stacked in a 3-D view (``"3d"``, as Fig. 8) or side by
    side (``"panels"``, one colour bar for all; ``colour_bar=False``: none, e.g. when maps
    compared share one). Returns the 3-D axes, or the list of panel axes."""
    import matplotlib.pyplot as plt

    robot = wmap.robot
    g = wmap.grid
    if wmap.values.ndim != 3 or g.names[:3] != ("x", "y", "z"):
        raise CablewecError("slices need a spatial grid over x, y, z (z: the slice heights)",
                            field="grid")
    x, y, zs = g.axes
    finite = wmap.values[np.isfinite(wmap.values)]
    lo = float(finite.min()) if vmin is None and finite.size else vmin
    hi = float(finite.max()) if vmax is None and finite.size else vmax
    lv = (nice_levels(lo, hi) if (levels is None and lo is not None) else levels)
    if lv is not None:
        lv = positive_levels(lv, hi)
    if style == "panels":
        if ax is None:
            fig, axs = plt.subplots(1, len(zs), figsize=(4.2 * len(zs), 4.2), squeeze=False)
            axs = list(axs[0])
        else:
            axs = list(ax)
        for k, a in enumerate(axs):
            plot_map(wmap, ax=a, levels=lv, vmin=lo, vmax=hi, cmap=cmap, slice_index=k,
                     colour_bar=False, legend=k == len(axs) // 2)
        if colour_bar:
            colorbar(axs[-1], vmin=lo, vmax=hi, cmap=cmap, inset=True, levels=lv,
                     label=wec_label(robot, wmap.query) + " (all slices)")
        return axs
    if style != "3d":
        raise CablewecError(f"style must be '3d' or 'panels', got {style!r}", field="style")
    if ax is None:
        fig = plt.figure(figsize=(6.5, 6.0))
        ax = fig.add_subplot(1, 1, 1, projection="3d")
    from matplotlib.lines import Line2D

    from cablewec.analyses.boundary import refined_outline

    X, Y = np.meshgrid(x, y, indexing="ij")
    for k, z in enumerate(zs):
        v = wmap.values[:, :, k]
        if np.isfinite(v).sum() >= 4 and lv is not None and len(lv):
            ax.contour(X, Y, np.ma.masked_invalid(v), levels=lv, cmap=cmap, vmin=lo, vmax=hi,
                       offset=float(z), zdir="z", linewidths=1.0)
        for line in refined_outline(wmap.workspace, index=k,
                                    extra_wrench=wmap.query.extra_wrench):
            ax.plot(line[:, 0], line[:, 1], np.full(len(line), z), color="green", lw=1.0)
    draw_robot(robot, ax=ax, cables=False, platform=False)
    set_equal_3d(ax, np.asarray(robot.anchors, float))
    label_axes(robot, ax)
    if colour_bar and lo is not None and hi is not None:
        colorbar(ax, vmin=lo, vmax=hi, cmap=cmap, label=wec_label(robot, wmap.query),
                 levels=lv)
    kind = wmap.workspace.kind
    if kind != "grid":
        legend_below(ax, [Line2D([], [], color="green", lw=1.2,
                                 label=f"{kind.upper()} boundary (each slice)")])
    ax.set_title(title if title is not None else
                 map_title(robot, wmap.query, f"{where_text(wmap.workspace)} on slices z = "
                           f"{', '.join(f'{z:g}' for z in zs)}"), fontsize=9)
    return ax


def plot_comparison(comp: Comparison, *, axes=None, cmap: str = DEFAULT_CMAP, levels=None,
                    titles=None):
    """The maps of a comparison side by side, on one colour scale, one colour bar and one set
    of levels.

    Returns the list of axes (one per robot).
    """
    import matplotlib.pyplot as plt

    rng = comp.value_range()
    lo, hi = (None, None) if rng is None else rng
    lv = nice_levels(lo, hi) if (levels is None and rng is not None) else levels
    k = len(comp.maps)
    spatial = not comp.maps[0].robot.planar
    if axes is None:
        fig = plt.figure(figsize=(5.2 * k, 5.0))
        axes = [fig.add_subplot(1, k, i + 1, **({"projection": "3d"} if spatial else {}))
                for i in range(k)]
    for i, (m, a) in enumerate(zip(comp.maps, axes, strict=True)):
        t = None if titles is None else titles[i]
        plot_map(m, ax=a, levels=lv, vmin=lo, vmax=hi, cmap=cmap, title=t, colour_bar=False)
    if rng is not None:
        m0 = comp.maps[0]
        colorbar(axes[-1], vmin=lo, vmax=hi, cmap=cmap, inset=True,
                 levels=None if lv is None else positive_levels(lv, hi),
                 label=wec_label(m0.robot, m0.query) + " (all robots)")
    return list(axes)


def plot_workspace(ws, robot, *, ax=None, pose=None, title: str | None = None,
                   extra_wrench=None):
    """A workspace: member grid points shaded, the outline in green, the robot sketched in.

    Planar: 2-axis grid on 2-D axes (the platform drawn at ``pose``, default the grid's base
    pose). Spatial (x, y, z grid): each slice's outline at its height on 3-D axes. Outlines
    lie on the membership boundary between grid points
    (:func:`cablewec.analyses.boundary.refined_outline`; an SFW's with the ``extra_wrench`` it
    was computed with). Returns the axes.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from cablewec.analyses.boundary import refined_outline
    from cablewec.analyses.workspace import KIND_NAMES

    g = ws.grid
    if ws.mask.ndim == 3:
        if ax is None:
            fig = plt.figure(figsize=(6.5, 6.0))
            ax = fig.add_subplot(1, 1, 1, projection="3d")
        x, y, zs = g.axes
        for k, z in enumerate(zs):
            for line in refined_outline(ws, index=k, extra_wrench=extra_wrench):
                ax.plot(line[:, 0], line[:, 1], np.full(len(line), z), color="green", lw=1.4)
        draw_robot(robot, g.base if pose is None else pose, ax=ax)
        legend_below(ax, [Line2D([], [], color="green", lw=1.4,
                                 label=f"{ws.kind.upper()} boundary (each slice)")])
    else:
        if ws.mask.ndim != 2:
            raise CablewecError("a workspace figure needs a grid of two axes (planar) or x, y, "
                                "z (spatial slices)", field="grid")
        if ax is None:
            _, ax = plt.subplots(figsize=(6.0, 5.5))
        x, y = g.axes[0], g.axes[1]
        X, Y = np.meshgrid(x, y, indexing="ij")
        ax.scatter(X[ws.mask], Y[ws.mask], s=2, color="#9be39b", zorder=1,
                   label=f"grid points in the {ws.kind.upper()}")
        if robot.planar and g.names[:2] == robot.axis_names:
            draw_robot(robot, g.base if pose is None else pose, ax=ax, cable_color="0.6")
            frame_limits(robot, ax, x, y)
            ax.set_aspect("equal", adjustable="box")
        draw_outlines(ax, ws, extra_wrench=extra_wrench)
        ax.set_xlabel(_axis_label(g, g.names[0]))
        ax.set_ylabel(_axis_label(g, g.names[1]))
        legend_below(ax)
    if title is None:
        title = (f"{robot.name}: {KIND_NAMES.get(ws.kind, ws.kind)} "
                 f"({ws.size:.4g} {unit_tex(ws.unit)})")
    ax.set_title(title, fontsize=9)
    return ax
