"""The figures of ``cablewec optimise``: the search's convergence, and start vs best.

* **convergence**: every evaluation's score (dots; layouts skipped by the exhaustive topology
  search, whose score is only an upper bound, are not drawn) and the best so far (line), one
  colour per stage, the start's score dashed; the t_max stage's evaluations are drawn against
  their t_max on a second panel (a pass is green, a fail red).
* **compare**: the check figure (capable workspace over the worst margin,
  :mod:`cablewec.plots.check`) of the start layout beside that of the best one.
"""

from __future__ import annotations

import numpy as np

OBJECTIVE_NAMES = {"margin": "worst margin", "capable": "capable fraction"}
STAGE_COLORS = {"start": "k", "topology": "tab:blue", "layout": "tab:orange",
                "t_max": "tab:purple"}


def draw_convergence(fig, result) -> None:
    """Fill ``fig`` with the convergence figure of an :class:`OptimiseResult`."""
    h = result.history
    stage = h["stage"]
    sized = np.any(stage == "t_max")
    searched = np.any((stage != "t_max") & (stage != "start"))
    if sized and not searched:  # t_max alone: the bisection is the whole search
        _draw_sizing(fig.add_subplot(1, 1, 1), result)
        fig.suptitle(f"{result.task.name}: the smallest t_max that passes, "
                     f"{result.evaluations} evaluations", fontsize=10)
        return
    gs = fig.add_gridspec(1, 2 if sized else 1, width_ratios=[2, 1] if sized else [1])
    ax = fig.add_subplot(gs[0, 0])
    search = stage != "t_max"
    ev, score, best = h["eval"][search], h["score"][search], h["best_score"][search]
    done = h["complete"][search] == 1
    for name, color in STAGE_COLORS.items():
        sel = (stage[search] == name) & done & np.isfinite(score)
        if np.any(sel):
            ax.plot(ev[sel], score[sel], ".", color=color, ms=3, alpha=0.6,
                    label=f"{name} ({int(np.sum(stage == name))})")
    ax.step(ev, best, where="post", color="tab:green", lw=1.6, label="best so far")
    ax.axhline(result.start_score, color="0.4", ls="--", lw=0.9,
               label="start as given" if sized else "start")
    pruned = int(np.sum(~done))
    ax.set_xlabel("evaluation")
    ax.set_ylabel("worst relative margin" if result.space.objective == "margin"
                  else "capable fraction (+ a tie-breaker <= 0.001)")
    lo = min(np.nanmin(best), result.start_score)
    hi = np.nanmax(best)
    pad = 0.1 * max(hi - lo, 1e-9)
    ax.set_ylim(lo - pad, hi + pad)
    ax.legend(loc="lower right", fontsize=7,
              title=f"{pruned} skipped (bound)" if pruned else None, title_fontsize=7)
    if sized:
        _draw_sizing(fig.add_subplot(gs[0, 1]), result)
    fig.suptitle(f"{result.task.name}: {OBJECTIVE_NAMES[result.space.objective]}, varying "
                 f"{', '.join(result.space.vary)}; {result.evaluations} evaluations",
                 fontsize=10)


def _draw_sizing(ax, result) -> None:
    """The t_max bisection: each step's t_max, green where the task passes, red where not."""
    h = result.history
    sel = h["stage"] == "t_max"
    t = h["t_max"][sel]
    ok = h["capable_fraction"][sel] >= result.task.required_fraction
    steps = np.arange(t.size)
    ax.plot(steps[ok], t[ok], "o", color="tab:green", ms=4, label="passes")
    ax.plot(steps[~ok], t[~ok], "o", color="tab:red", ms=4, label="fails")
    ax.set_xlabel("bisection step")
    ax.set_ylabel("t_max (N)")
    ax.legend(loc="best", fontsize=7)
    s = result.t_max_sizing
    ax.set_title(f"t_max {s['t_max']:.6g} N" if s["t_max"] is not None
                 else "no t_max in the range passes", fontsize=9)


def _map_slice(res):
    """The worst margin and capability on two position axes of a check's grid (a 3-axis grid:
    its slice of the lowest worst margin along the last axis): (names, x, y, margin, capable,
    title) or None without a 2-axis grid."""
    from cablewec.plots.check import grid_arrays

    names, values, m, c = grid_arrays(res)
    if len(names) < 2:
        return None
    title = ""
    if m.ndim == 3:
        k = int(np.argmin(np.min(np.where(np.isfinite(m), m, -np.inf), axis=(0, 1))))
        m, c = m[:, :, k], c[:, :, k]
        title = f", {names[2]} = {values[2][k]:g} m"
    return names[:2], values[0], values[1], m, c, title


def draw_start_vs_best(fig, result) -> None:
    """Fill ``fig`` with the start and the best layout side by side: each drawn over the map
    of its worst relative margin on the task's grid (one colour scale for both, grey where a
    requirement is not feasible; the capable workspace outlined in black); a spatial robot's
    3-D sketch above its map slice."""
    import matplotlib
    from matplotlib.colors import TwoSlopeNorm

    from cablewec.plots.check import margin_colorbar
    from cablewec.plots.robot_sketch import draw_robot

    checks = [result.start_check, result.best_check]
    slices = [_map_slice(c) for c in checks]
    vals = np.concatenate([s[3][np.isfinite(s[3])].ravel() for s in slices if s is not None]
                          or [np.zeros(1)])
    lo, hi = (float(vals.min()), float(vals.max())) if vals.size else (-1.0, 1.0)
    lo, hi = min(lo, -1e-9), max(hi, 1e-9)
    norm = TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi)
    cmap = matplotlib.colormaps["RdYlGn"].with_extremes(bad="0.6")
    spatial = not result.start.planar
    rows = 2 if spatial else 1
    gs = fig.add_gridspec(rows, 3, width_ratios=[1, 1, 0.05])
    mesh = None
    for j, (name, robot, chk, sl) in enumerate(zip(("start", "best"), (result.start,
                                                   result.best), checks, slices, strict=True)):
        pose = chk.region.poses[chk.region.size // 2, 0]
        if spatial:
            ax3 = fig.add_subplot(gs[0, j], projection="3d")
            draw_robot(robot, pose, ax=ax3)
            ax3.set_title(name, fontsize=9)
        ax = fig.add_subplot(gs[rows - 1, j])
        if sl is not None:
            names, x, y, m, c, where = sl
            mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(np.where(np.isfinite(m), m,
                                                                     np.nan)).T,
                                 cmap=cmap, norm=norm, shading="nearest")
            if c.any() and not c.all() and min(c.shape) >= 2:
                ax.contour(x, y, c.T.astype(float), levels=[0.5], colors="k", linewidths=1.4)
            ax.set_xlabel(f"{names[0]} (m)")
            ax.set_ylabel(f"{names[1]} (m)")
        else:
            where = ""
        if not spatial:
            draw_robot(robot, pose, ax=ax, cable_color="0.25", alpha=0.8)
        # "box": the extent set below is kept (with "datalim" matplotlib would move one limit
        # again, and say so on stderr)
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(f"{name}: worst margin {float(np.min(chk.worst_margin)):.4g}, capable "
                     f"{100 * chk.capable_fraction:.1f} %{where}", fontsize=9)
    maps = [a for a in fig.axes if a.name != "3d"]
    if not spatial and len(maps) == 2:  # one extent for both layouts
        for get, put in (("get_xlim", "set_xlim"), ("get_ylim", "set_ylim")):
            lims = np.array([getattr(a, get)() for a in maps])
            for a in maps:
                getattr(a, put)(lims[:, 0].min(), lims[:, 1].max())
    margin_colorbar(fig, mesh, fig.add_subplot(gs[:, 2]))
    fig.suptitle(f"{result.task.name}: start vs best ({OBJECTIVE_NAMES[result.space.objective]},"
                 f" varying {', '.join(result.space.vary)})", fontsize=10)
