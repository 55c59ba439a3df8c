"""WEC maps over a workspace as labelled isolines (paper Fig. 3b-d, 6 right, 8 right).

The isolines of the WEC (red: the highest values, as in the paper) are drawn only where it was
evaluated -- inside the workspace -- with the workspace's outline in green and the robot's frame
sketched in. Robots compared side by side share one colour scale and one set of levels
(:func:`plot_comparison`). Spatial maps are drawn as horizontal slices: stacked in one 3-D view
(as Fig. 8) or side by side (``style="panels"``).
"""

from __future__ import annotations

import numpy as np

from ..analyses.compare import Comparison, WorkspaceMap
from ..errors import CablewecError
from .point import draw_outlines
from .robot_sketch import draw_frame, draw_robot, label_axes, set_equal_3d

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
        ax.clabel(cs, inline=True, fontsize=7, fmt=fmt)
    return cs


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
    sc = ax.scatter(px, py, c=pv, cmap=cmap, vmin=vmin, vmax=vmax, s=10, zorder=3)
    k = int(np.argmax(pv))
    ax.annotate(f"max {pv[k]:.4g} {unit} at ({px[k]:g}, {py[k]:g})", xy=(px[k], py[k]),
                xytext=(8, 0), textcoords="offset points", fontsize=8, va="center")
    return sc


def _axes_of(wmap: WorkspaceMap):
    g = wmap.grid
    if len(g.axes) < 2:
        raise CablewecError("a map figure needs a grid of at least two axes", field="grid")
    return g.axes[0], g.axes[1]


def plot_map(wmap: WorkspaceMap, *, ax=None, levels=None, vmin=None, vmax=None,
             cmap: str = DEFAULT_CMAP, sketch: bool = True, outline: bool = True,
             title: str | None = None, slice_index: int | None = None, style: str = "3d"):
    """Isolines of a WEC map over its workspace.

    Parameters
    ----------
    wmap : WorkspaceMap
        From :func:`cablewec.analyses.compare.workspace_map`. Planar: a 2-axis grid over the plane
        axes. Spatial: an ``x, y, z`` grid (its z values are the slices); see :func:`plot_slices`.
    ax : matplotlib axes, optional
    levels : array_like, optional
        Isoline levels (default: round values over ``[vmin, vmax]``).
    vmin, vmax : float, optional
        Colour scale (default the map's range). Give the same to maps compared.
    cmap : str
    sketch, outline : bool
        Draw the robot's frame / the workspace outline (green).
    title : str, optional
    slice_index : int, optional
        Spatial: draw only this z slice, on 2-D axes.
    style : {"3d", "panels"}
        Spatial without ``slice_index``: see :func:`plot_slices`.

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
                           title=title, style=style)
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
    if sketch:
        if robot.planar and g.names[:2] == robot.axis_names:
            draw_frame(robot, ax)
        elif not robot.planar:
            a = np.asarray(robot.anchors, float)
            ax.plot(a[:, 0], a[:, 1], "s", color="0.2", markersize=4)
    contour_field(ax, x, y, values, levels=levels, vmin=vmin, vmax=vmax, cmap=cmap)
    if not has_cell(values):
        scatter_values(ax, x, y, values, vmin=vmin, vmax=vmax, cmap=cmap, unit=wmap.unit)
    if outline and wmap.workspace.kind != "grid":
        from ..analyses.workspace import mask_outline

        draw_outlines(ax, mask_outline(x, y, mask))
    ax.set_xlabel(f"{g.names[0]} ({'deg' if g.is_angle(g.names[0]) else 'm'})")
    ax.set_ylabel(f"{g.names[1]} ({'deg' if g.is_angle(g.names[1]) else 'm'})")
    ax.set_aspect("equal", adjustable="box")
    if title is None:
        title = f"{robot.name}: WEC ({wmap.unit})"
        if values is not wmap.values and g.axes[2:] and len(g.names) > 2:
            title += f", {g.names[2]} = {g.axes[2][int(slice_index)]:g}"
    ax.set_title(title, fontsize=9)
    return ax


def plot_slices(wmap: WorkspaceMap, *, ax=None, levels=None, vmin=None, vmax=None,
                cmap: str = DEFAULT_CMAP, title: str | None = None, style: str = "3d"):
    """A spatial map's horizontal slices: stacked in a 3-D view (``"3d"``, as Fig. 8) or side by
    side (``"panels"``). Returns the 3-D axes, or the list of panel axes."""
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
    if style == "panels":
        if ax is None:
            fig, axs = plt.subplots(1, len(zs), figsize=(4.2 * len(zs), 4.2), squeeze=False)
            axs = list(axs[0])
        else:
            axs = list(ax)
        for k, a in enumerate(axs):
            plot_map(wmap, ax=a, levels=lv, vmin=lo, vmax=hi, cmap=cmap, slice_index=k)
        return axs
    if style != "3d":
        raise CablewecError(f"style must be '3d' or 'panels', got {style!r}", field="style")
    if ax is None:
        fig = plt.figure(figsize=(6.5, 6.0))
        ax = fig.add_subplot(1, 1, 1, projection="3d")
    from ..analyses.workspace import mask_outline

    X, Y = np.meshgrid(x, y, indexing="ij")
    for k, z in enumerate(zs):
        v = wmap.values[:, :, k]
        if np.isfinite(v).sum() >= 4 and lv is not None and len(lv):
            ax.contour(X, Y, np.ma.masked_invalid(v), levels=lv, cmap=cmap, vmin=lo, vmax=hi,
                       offset=float(z), zdir="z", linewidths=1.0)
        for line in mask_outline(x, y, wmap.workspace.mask[:, :, k]):
            ax.plot(line[:, 0], line[:, 1], np.full(len(line), z), color="green", lw=1.0)
    draw_robot(robot, ax=ax, cables=False, platform=False)
    set_equal_3d(ax, np.asarray(robot.anchors, float))
    label_axes(robot, ax)
    if lo is not None and hi is not None and hi > lo:
        import matplotlib as mpl

        sm = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(lo, hi), cmap=cmap)
        ax.figure.colorbar(sm, ax=ax, shrink=0.6, pad=0.1, label=f"WEC ({wmap.unit})")
    ax.set_title(title if title is not None else
                 f"{robot.name}: WEC ({wmap.unit}) on slices z = "
                 f"{', '.join(f'{z:g}' for z in zs)}", fontsize=9)
    return ax


def plot_comparison(comp: Comparison, *, axes=None, cmap: str = DEFAULT_CMAP, levels=None,
                    titles=None):
    """The maps of a comparison side by side, on one colour scale and one set of levels.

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
        plot_map(m, ax=a, levels=lv, vmin=lo, vmax=hi, cmap=cmap, title=t)
    return list(axes)


def plot_workspace(ws, robot, *, ax=None, pose=None, title: str | None = None):
    """A workspace: member grid points shaded, the outline in green, the robot sketched in.

    Planar: 2-axis grid on 2-D axes (the platform drawn at ``pose``, default the grid's base
    pose). Spatial (x, y, z grid): each slice's outline at its height on 3-D axes.
    Returns the axes.
    """
    import matplotlib.pyplot as plt

    from ..analyses.workspace import KIND_NAMES, mask_outline

    g = ws.grid
    if ws.mask.ndim == 3:
        if ax is None:
            fig = plt.figure(figsize=(6.5, 6.0))
            ax = fig.add_subplot(1, 1, 1, projection="3d")
        x, y, zs = g.axes
        for k, z in enumerate(zs):
            for line in mask_outline(x, y, ws.mask[:, :, k]):
                ax.plot(line[:, 0], line[:, 1], np.full(len(line), z), color="green", lw=1.4)
        draw_robot(robot, g.base if pose is None else pose, ax=ax)
    else:
        if ws.mask.ndim != 2:
            raise CablewecError("a workspace figure needs a grid of two axes (planar) or x, y, "
                                "z (spatial slices)", field="grid")
        if ax is None:
            _, ax = plt.subplots(figsize=(6.0, 5.5))
        x, y = g.axes[0], g.axes[1]
        X, Y = np.meshgrid(x, y, indexing="ij")
        ax.scatter(X[ws.mask], Y[ws.mask], s=2, color="#9be39b", zorder=1)
        if robot.planar and g.names[:2] == robot.axis_names:
            draw_robot(robot, g.base if pose is None else pose, ax=ax, cable_color="0.6")
        draw_outlines(ax, mask_outline(x, y, ws.mask))
        ax.set_xlabel(f"{g.names[0]} ({'deg' if g.is_angle(g.names[0]) else 'm'})")
        ax.set_ylabel(f"{g.names[1]} ({'deg' if g.is_angle(g.names[1]) else 'm'})")
    if title is None:
        title = (f"{robot.name}: {KIND_NAMES.get(ws.kind, ws.kind)} "
                 f"({ws.size:.4g} {ws.unit})")
    ax.set_title(title, fontsize=9)
    return ax
