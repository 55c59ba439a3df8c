"""What a reader needs to read a figure: colour bars, legends (workspace outline, infeasible
area, gravity, cables ...), the force scale of arrows (newtons per metre of the sketch), and the
removal of isoline labels that would collide with other text."""

from __future__ import annotations

import numpy as np

#: Colour and hatch of grid points inside the workspace where the query has no solution.
INFEASIBLE_STYLE = {"facecolor": "0.82", "edgecolor": "0.55", "hatch": "xx"}
#: ... and of those where the WEC is <= 0 (a force along d cannot be exerted there).
NONPOSITIVE_STYLE = {"facecolor": "#fde2c8", "edgecolor": "#d9822b", "hatch": ".."}


def colorbar(ax, *, vmin: float, vmax: float, cmap: str, label: str, levels=None,
             inset: bool = False):
    """A colour bar of ``[vmin, vmax]`` beside ``ax``, the isoline ``levels`` marked on it.
    ``inset``: as an inset just right of ``ax``, taking no room from it (for maps side by side
    on one scale: beside the last, all keep one size). Returns it (None when the range is
    empty)."""
    import matplotlib as mpl

    if vmin is None or vmax is None or not (np.isfinite(vmin) and np.isfinite(vmax)):
        return None
    if vmax <= vmin:
        vmax = vmin + (abs(vmin) or 1.0) * 1e-6
    sm = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(vmin, vmax), cmap=cmap)
    spatial = getattr(ax, "name", "") == "3d"
    if not inset:
        cb = ax.figure.colorbar(sm, ax=ax, shrink=0.6 if spatial else 0.9,
                                pad=0.1 if spatial else 0.03, fraction=0.05)
    else:
        # the tight layout makes room for the inset (a child of the axes)
        cax = ax.inset_axes([1.12, 0.2, 0.045, 0.6] if spatial else [1.04, 0.0, 0.045, 1.0])
        cax.set_label("<colorbar>")
        cb = ax.figure.colorbar(sm, cax=cax)
    cb.set_label(label, fontsize=8)
    cb.ax.tick_params(labelsize=7)
    levels = [float(v) for v in (() if levels is None else levels) if vmin <= v <= vmax]
    if levels:  # the isoline levels, as thin dark lines across the bar
        cb.add_lines(levels, colors=["0.15"] * len(levels), linewidths=[1.0] * len(levels))
    return cb


def region(ax, x, y, member: np.ndarray, style: dict, label: str | None = None) -> bool:
    """Shade the grid points ``member[i, j]`` at ``(x[i], y[j])`` (boundaries halfway between
    grid points, holes left open); a legend entry ``label``. Returns True when something was
    drawn; the filled contour set is kept in ``ax.cablewec_regions``."""
    m = np.asarray(member, bool)
    if not m.any() or x.size < 2 or y.size < 2:
        return False
    from cablewec.analyses.workspace import padded_mask

    xp, yp, z = padded_mask(x, y, m)
    cs = ax.contourf(xp, yp, z.T, levels=[0.5, 1.5], colors=[style["facecolor"]],
                     hatches=[style["hatch"]], alpha=0.9, zorder=1)
    cs.set_edgecolor(style["edgecolor"])
    cs.set_linewidth(0.0)
    if label:
        cs.set_label(label)
    ax.cablewec_regions = [*getattr(ax, "cablewec_regions", []), cs]
    return True


def patch_handle(style: dict, label: str):
    """A legend handle for a shaded region drawn with ``style``."""
    from matplotlib.patches import Patch

    return Patch(label=label, **style)


def boundary_handles(ax) -> list:
    """The legend handles of the workspace outlines drawn on ``ax`` (labels ``... boundary``)."""
    return [h for h in ax.get_legend_handles_labels()[0] if h.get_label().endswith("boundary")]


def legend_below(ax, handles=None, *, ncol: int = 3, title: str | None = None):
    """A legend under the axes (outside the drawing: it covers nothing). Returns it, or None
    when there is nothing to list."""
    if handles is None:
        handles, _ = ax.get_legend_handles_labels()
    handles = [h for h in handles if h.get_label() and not h.get_label().startswith("_")]
    if not handles:
        return None
    spatial = getattr(ax, "name", "") == "3d"
    # below the tick and axis labels: a pad in font sizes, whatever the axes' height
    return ax.legend(handles=handles, loc="upper center",
                     bbox_to_anchor=(0.5, 0.0), borderaxespad=2.2 if spatial else 4.6,
                     ncol=ncol, fontsize=7, title=title, title_fontsize=7, frameon=False,
                     handlelength=1.6, columnspacing=1.0)


def nice_length(target: float) -> float:
    """The round number (1, 2, 5 x 10^k) nearest below ``target`` (> 0)."""
    if not (target > 0 and np.isfinite(target)):
        return 0.0
    e = np.floor(np.log10(target))
    for f in (5.0, 2.0, 1.0):
        if f * 10 ** e <= target:
            return float(f * 10 ** e)
    return float(10 ** e)


def scale_bar(ax, metres_per_unit: float, unit: str, *, length: float):
    """A bar of ``length`` metres of the sketch labelled with the force (torque) it stands for,
    rounded: the scale of the arrows drawn with ``metres_per_unit``. 2-D axes only.
    Returns ``(bar artist, value)``."""
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    value = nice_length(length / metres_per_unit) if metres_per_unit > 0 else 0.0
    if value <= 0:
        return None, 0.0
    bar = AnchoredSizeBar(ax.transData, value * metres_per_unit, f"{value:g} {unit}",
                          loc="lower left", pad=0.3, borderpad=0.4, sep=3, frameon=True,
                          size_vertical=0, fontproperties={"size": 7})
    bar.patch.set_alpha(0.85)
    bar.patch.set_edgecolor("0.7")
    bar.set_zorder(8)
    ax.add_artist(bar)
    return bar, value


def _clabel_texts(fig) -> list:
    out = []
    for ax in fig.axes:
        for cs in getattr(ax, "cablewec_contours", ()):
            out.extend(getattr(cs, "labelTexts", ()))
    return out


def declutter(fig) -> int:
    """Remove the isoline labels that overlap another text of ``fig`` (title, axis and tick
    labels, annotations, legends) or an isoline label kept before them. Call after the layout
    is final. Returns how many were removed."""
    from matplotlib.text import Text

    labels = _clabel_texts(fig)
    if not labels or not hasattr(fig.canvas, "get_renderer"):  # no labels / no raster canvas
        return 0
    fig.draw_without_rendering()  # lays out every text (ticks included) without rasterizing
    renderer = fig.canvas.get_renderer()
    ids = {id(t) for t in labels}
    kept = []
    for t in fig.findobj(Text):
        if id(t) in ids or not t.get_visible() or not t.get_text().strip():
            continue
        kept.append(t.get_window_extent(renderer))
    for lg in [a.get_legend() for a in fig.axes if a.get_legend() is not None]:
        kept.append(lg.get_window_extent(renderer))
    removed = 0
    for t in labels:
        box = t.get_window_extent(renderer).expanded(1.05, 1.1)
        if any(box.overlaps(b) for b in kept):
            t.set_visible(False)
            removed += 1
        else:
            kept.append(box)
    return removed
