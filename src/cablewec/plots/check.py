"""The figure of ``cablewec check``: the capable workspace over the map of the worst margin.

Colour: the worst relative margin over the requirements at each point
(:attr:`cablewec.analyses.check.CheckResult.worst_margin`: ``(value - min) / |min|``, so 0 is
"just met", -0.2 "20 % short"), clipped to +-1, red short, green with room to spare; grey where
a requirement is not optimal (infeasible somewhere: it cannot be met). The capable workspace
(every requirement met) is outlined in black. A grid of two position axes is one panel; of three,
up to four slices along the last axis; of one, a curve; the points of a poses file are drawn as
dots (the first two position axes).
"""

from __future__ import annotations

import numpy as np

#: The colour scale's ends (relative margin).
MARGIN_CLIP = 1.0
CMAP = "RdYlGn"
NOT_OPTIMAL_COLOR = "0.6"
MAX_SLICES = 4
#: Marker size of the points of a poses file (points^2).
POINT_SIZE = 60


def _varying(grid):
    """The grid's axes of more than one point: (names, values, position in the grid's shape)."""
    keep = [j for j, a in enumerate(grid.axes) if a.size > 1]
    return [grid.names[j] for j in keep], [grid.axes[j] for j in keep], keep


def grid_arrays(result):
    """A check's grid part on its axes of more than one point: ``(names, values, margin,
    capable)``, the arrays shaped by those axes; ``([], [], None, None)`` without a grid."""
    reg = result.region
    g = reg.grid_size
    if not g:
        return [], [], None, None
    names, values, keep = _varying(reg.grid)
    squeeze = tuple(j for j in range(len(reg.grid.shape)) if j not in keep)
    m = np.squeeze(result.worst_margin[:g].reshape(reg.grid.shape), axis=squeeze)
    c = np.squeeze(result.capable[:g].reshape(reg.grid.shape), axis=squeeze)
    return names, values, m, c


def _panel(ax, x, y, margin, capable, mappable_kw):
    import matplotlib

    cmap = matplotlib.colormaps[CMAP].with_extremes(bad=NOT_OPTIMAL_COLOR)
    shown = np.where(np.isfinite(margin), np.clip(margin, -MARGIN_CLIP, MARGIN_CLIP), np.nan)
    mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(shown.T), cmap=cmap, shading="nearest",
                         **mappable_kw)
    if capable.any() and not capable.all() and min(capable.shape) >= 2:
        ax.contour(x, y, capable.T.astype(float), levels=[0.5], colors="k", linewidths=1.6)
    ax.set_aspect("equal", adjustable="box")
    return mesh


def _layout(fig, count: int):
    """``count`` panels (at most 2 per row) and a narrow colour-bar column, in one gridspec (the
    figure's tight layout places them all)."""
    cols = min(count, 2)
    rows = -(-count // cols)
    gs = fig.add_gridspec(rows, cols + 1, width_ratios=[1.0] * cols + [0.05])
    axes = [fig.add_subplot(gs[i // cols, i % cols]) for i in range(count)]
    return axes, fig.add_subplot(gs[:, -1])


def _file_points(ax, result, near=None):
    """The poses file's points on ``ax`` (the first two position axes), coloured by margin,
    capable ones edged in black; ``near = (axis, value, half)``: only those within ``half`` of
    ``value`` along position ``axis``."""
    reg = result.region
    g = reg.grid_size
    pos = reg.poses[g:, 0, :result.robot.dim]
    sel = np.ones(pos.shape[0], bool)
    if near is not None:
        j, value, half = near
        sel = np.abs(pos[:, j] - value) <= half
    shown = np.clip(result.worst_margin[g:], -MARGIN_CLIP, MARGIN_CLIP)
    ok = np.isfinite(shown) & sel
    bad = ~np.isfinite(shown) & sel
    ax.scatter(pos[bad, 0], pos[bad, 1], c=NOT_OPTIMAL_COLOR, s=POINT_SIZE, zorder=4)
    return ax.scatter(pos[ok, 0], pos[ok, 1], c=shown[ok], cmap=CMAP, s=POINT_SIZE, zorder=4,
                      edgecolors=np.where(result.capable[g:][ok], "k", "none"),
                      vmin=-MARGIN_CLIP, vmax=MARGIN_CLIP)


def margin_colorbar(fig, mesh, cax) -> None:
    """The worst margin's colour bar in ``cax`` (hidden without a ``mesh``)."""
    if mesh is None:
        cax.set_axis_off()
        return
    cb = fig.colorbar(mesh, cax=cax)
    cb.set_label("worst margin, fraction of the required minimum (grey: not feasible)")


def draw_check(fig, result) -> None:
    """Fill ``fig`` with the check's figure (see the module docstring)."""
    reg = result.region
    kw = {"vmin": -MARGIN_CLIP, "vmax": MARGIN_CLIP}
    files = reg.size > reg.grid_size
    names_all = result.robot.axis_names
    mesh = None
    names, values, m, c = grid_arrays(result)
    if len(names) == 3:
        k = values[2].size
        picks = np.unique(np.linspace(0, k - 1, min(k, MAX_SLICES)).round().astype(int))
        axes, cax = _layout(fig, len(picks))
        half = 0.5 * abs(values[2][-1] - values[2][0]) / max(k - 1, 1)
        for ax, s in zip(axes, picks, strict=True):
            mesh = _panel(ax, values[0], values[1], m[:, :, s], c[:, :, s], kw)
            ax.set_title(f"{names[2]} = {values[2][s]:g} m", fontsize=9)
            if files:
                _file_points(ax, result, (names_all.index(names[2]), values[2][s], half))
    else:
        axes, cax = _layout(fig, 1)
        ax = axes[0]
        if len(names) == 2:
            mesh = _panel(ax, values[0], values[1], m, c, kw)
        elif len(names) == 1:
            shown = np.where(np.isfinite(m), np.clip(m, -MARGIN_CLIP, MARGIN_CLIP), np.nan)
            ax.plot(values[0], shown, "k-", lw=1.2)
            ax.fill_between(values[0], -MARGIN_CLIP, MARGIN_CLIP, where=c, color="tab:green",
                            alpha=0.2, label="capable")
            ax.axhline(0.0, color="tab:red", lw=0.8)
            ax.set_ylabel("worst relative margin")
            ax.legend(loc="best", fontsize=8)
        if files:
            mesh = _file_points(ax, result) if mesh is None else mesh
            if len(names) == 2:
                _file_points(ax, result)
    for ax in axes:
        x_name = names[0] if names else names_all[0]
        ax.set_xlabel(f"{x_name} (m)")
        if len(names) != 1:
            ax.set_ylabel(f"{names[1] if len(names) >= 2 else names_all[1]} (m)")
    margin_colorbar(fig, mesh, cax)
    fig.suptitle(f"{result.task.name}: {result.verdict.upper()}, capable "
                 f"{100 * result.capable_fraction:.1f} %"
                 + (f" (any {result.lose} cable{'s' if result.lose > 1 else ''} lost)"
                    if result.lose else ""), fontsize=10)
