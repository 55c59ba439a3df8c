"""Whole figures, one per analysis: what ``cablewec plot ...``, ``workspace`` and ``compare``
write with ``--out`` and what each result's ``.plot()`` returns -- the same drawing for both.

Each ``draw_*`` fills a new matplotlib figure; :func:`make_figure` creates the figure (size in
inches), calls it, applies the tight layout and drops the isoline labels that collide with other
text (:func:`cablewec.plots.keys.declutter`).
"""

from __future__ import annotations

from collections.abc import Callable

#: Size (inches) of a one-panel figure.
FIGURE_SIZE = (6.4, 5.8)
STYLES = ("3d", "panels")


def make_figure(draw: Callable[[object], None], size: tuple[float, float] = FIGURE_SIZE):
    """A new figure of ``size`` inches that ``draw(fig)`` fills (tight layout, no isoline label
    over another text)."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=size)
    draw(fig)
    finish(fig)
    return fig


def finish(fig) -> None:
    """The final layout of ``fig``: tight, then isoline labels that collide with other text
    removed."""
    import warnings

    from cablewec.plots.keys import declutter

    with warnings.catch_warnings():
        # colour bars and 3-D axes: tight_layout may not fit them exactly; it still helps
        warnings.simplefilter("ignore", UserWarning)
        fig.tight_layout()
    declutter(fig)


def _axes(fig, spatial: bool):
    return fig.add_subplot(1, 1, 1, **({"projection": "3d"} if spatial else {}))


def draw_point(fig, robot, pose, query, result, outlines=None) -> None:
    """The point figure (``plot point``): :func:`cablewec.plots.point.plot_point`; ``pose``
    ``(pose_dim,)`` in radians; ``outlines``: a workspace (or its outline polylines)."""
    from cablewec.plots.point import plot_point

    plot_point(robot, pose, query, result=result, ax=_axes(fig, not robot.planar),
               outlines=outlines)


def draw_map(fig, wmap, style: str = "3d") -> None:
    """A WEC map (``plot map``): :func:`cablewec.plots.maps.plot_map`; a spatial map's slices
    stacked in 3-D (``"3d"``) or side by side (``"panels"``)."""
    from cablewec._base.errors import CablewecError
    from cablewec.plots.maps import plot_map

    if style not in STYLES:
        raise CablewecError(f"style must be 3d or panels, got {style!r}", field="style")
    if wmap.values.ndim == 3 and style == "panels":
        k = wmap.values.shape[2]
        fig.set_size_inches(4.2 * k, 4.4)
        axs = [fig.add_subplot(1, k, i + 1) for i in range(k)]
        plot_map(wmap, ax=axs, style="panels")
    else:
        plot_map(wmap, ax=_axes(fig, wmap.values.ndim == 3))


def draw_polar(fig, sweep) -> None:
    """A sweep (``plot polar``): :func:`cablewec.plots.polar.plot_polar`."""
    from cablewec.plots.polar import plot_polar

    plot_polar(sweep, ax=_axes(fig, not sweep.robot.planar))


def draw_workspace(fig, ws, robot, extra_wrench=None) -> None:
    """A workspace (``workspace --out``): :func:`cablewec.plots.maps.plot_workspace` (an SFW
    with the ``extra_wrench`` it was computed with)."""
    from cablewec.plots.maps import plot_workspace

    plot_workspace(ws, robot, ax=_axes(fig, ws.mask.ndim == 3), extra_wrench=extra_wrench)


def comparison_size(comp) -> tuple[float, float]:
    """Size (inches) of a comparison's figure: one panel per robot."""
    return (5.0 * len(comp.maps), 5.2)


def draw_comparison(fig, comp) -> None:
    """A comparison (``compare --out``): :func:`cablewec.plots.maps.plot_comparison`."""
    from cablewec.plots.maps import plot_comparison

    k = len(comp.maps)
    spatial = not comp.maps[0].robot.planar
    axes = [fig.add_subplot(1, k, i + 1, **({"projection": "3d"} if spatial else {}))
            for i in range(k)]
    plot_comparison(comp, axes=axes)
