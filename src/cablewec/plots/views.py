"""The figures of results (:mod:`cablewec._base.views`): what a result's ``plot()`` draws."""

from __future__ import annotations

from cablewec.plots import check, figures, optimise

#: The views this module provides, by name (:func:`cablewec._base.views.provided`).
PROVIDED = {
    "draw_check": check.draw_check,
    "comparison_size": figures.comparison_size,
    "draw_comparison": figures.draw_comparison,
    "draw_map": figures.draw_map,
    "draw_point": figures.draw_point,
    "draw_polar": figures.draw_polar,
    "draw_workspace": figures.draw_workspace,
    "make_figure": figures.make_figure,
    "draw_convergence": optimise.draw_convergence,
    "draw_start_vs_best": optimise.draw_start_vs_best,
}
