"""The figures of results (:mod:`cablewec._base.views`): what a result's ``plot()`` draws."""

from __future__ import annotations

from cablewec._base.errors import CablewecError
from cablewec.analyses.workspace import Workspace
from cablewec.plots import check, figures, optimise


def check_workspace(workspace) -> None:
    """Refuse a ``workspace`` (``WecResult.plot(workspace=...)``) that is not a Workspace."""
    if not isinstance(workspace, Workspace):
        raise CablewecError(f"workspace must be a Workspace (cablewec.workspace) or None, got "
                            f"{type(workspace).__name__}", field="workspace")


#: The views this module provides, by name (:func:`cablewec._base.views.provided`).
PROVIDED = {
    "check_workspace": check_workspace,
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
