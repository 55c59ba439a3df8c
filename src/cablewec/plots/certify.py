"""Certified boxes drawn over the sampled WEC map (:mod:`cablewec.analyses.certify`).

Proven boxes green, refuted grey, undecided orange, outlined over the sampled WEC (colour) with
its ``min_value`` isoline. Two axes: the plane of the region. More (spatial regions): slices
across the third axis (at its quarter points, the other axes at their middle), each showing
the boxes that contain the slice.
"""

from __future__ import annotations

import numpy as np

COLOURS = {1: "#2ca02c", 2: "#7f7f7f", 0: "#ff7f0e"}
LABELS = {1: "proven", 2: "refuted", 0: "undecided"}


def _slices(res) -> list[dict]:
    """The slices to draw: ``{"fixed": {axis_index: value}, "title": str}``."""
    k = len(res.axes)
    if k <= 2:
        return [{"fixed": {}, "title": ""}]
    r = res.region
    rest = {a: 0.5 * (r.lo[a] + r.hi[a]) for a in range(3, k)}
    out = []
    for frac in (0.25, 0.5, 0.75):
        val = r.lo[2] + frac * (r.hi[2] - r.lo[2])
        fixed = {2: val, **rest}
        title = ", ".join(f"{res.axes[a]} = {v:.3g}" for a, v in fixed.items())
        out.append({"fixed": fixed, "title": title})
    return out


def _sample_slice(res, fixed: dict):
    """The sampled map's values on a slice, ``(n0, n1)``, or None."""
    vals, grid = res.sample_values, res.sample_grid
    if vals is None or grid is None:
        return None
    idx = [slice(None), slice(None)]
    for a in range(2, len(res.axes)):
        ax = grid.axes[a]
        idx.append(int(np.argmin(np.abs(ax - fixed[a]))))
    return vals[tuple(idx)]


def _title(res) -> str:
    """``robot: WEC >= v N, proven / refuted / undecided boxes`` (mathtext)."""
    from cablewec.plots.labels import unit_tex

    return (rf"{res.robot}: WEC $\geq$ {res.min_value:g} {unit_tex(res.unit)}: proven, refuted "
            "and undecided boxes")


def draw_certify(fig, res) -> None:
    """Fill ``fig`` with the boxes of a :class:`~cablewec.analyses.certify.CertifyResult`."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Patch, Rectangle

    panels = _slices(res)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    if len(res.axes) == 1:
        raise ValueError("a figure needs at least two axes")
    for ax, panel in zip(axes, panels, strict=True):
        fixed = panel["fixed"]
        sel = np.ones(res.lo.shape[0], bool)
        for a, v in fixed.items():
            sel &= (res.lo[:, a] <= v) & (v <= res.hi[:, a])
        vals = _sample_slice(res, fixed)
        if vals is not None:
            g = res.sample_grid
            x, y = g.axes[0], g.axes[1]
            mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(vals.T), shading="nearest",
                                 cmap="viridis", alpha=0.55)
            if np.isfinite(vals).sum() > 4 and np.nanmin(vals) < res.min_value < np.nanmax(vals):
                ax.contour(x, y, np.ma.masked_invalid(vals.T), levels=[res.min_value],
                           colors="k", linewidths=0.8)
            fig.colorbar(mesh, ax=ax, shrink=0.8, label=f"WEC ({res.unit})")
        for code in (2, 0, 1):
            m = sel & (res.verdict == code)
            rects = [Rectangle((a[0], a[1]), b[0] - a[0], b[1] - a[1])
                     for a, b in zip(res.lo[m], res.hi[m], strict=True)]
            if rects:
                ax.add_collection(PatchCollection(rects, facecolor=COLOURS[code], alpha=0.45,
                                                  edgecolor=COLOURS[code], linewidth=0.3))
        ax.set_xlim(res.region.lo[0], res.region.hi[0])
        ax.set_ylim(res.region.lo[1], res.region.hi[1])
        ax.set_aspect("equal" if not any(res.region.is_angle(n) for n in res.axes[:2])
                      else "auto")
        unit = ["deg" if res.region.is_angle(n) else "m" for n in res.axes[:2]]
        ax.set_xlabel(f"{res.axes[0]} ({unit[0]})")
        ax.set_ylabel(f"{res.axes[1]} ({unit[1]})")
        ax.set_title(panel["title"] or _title(res), fontsize=9)
    if len(panels) > 1:
        fig.suptitle(_title(res), fontsize=10)
    axes[0].legend(handles=[Patch(color=COLOURS[c], alpha=0.6, label=LABELS[c])
                            for c in (1, 2, 0)], loc="lower left", fontsize=7)
