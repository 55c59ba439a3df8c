"""Writing a command's outputs: its figures and tables, all or none (an output transaction), in
the API and the command line alike."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path


def split_outs(outs: list[Path] | None, inputs=()) -> tuple[list[Path], list[Path]]:
    """Figures and data files among ``--out`` paths, validated before any work (distinct, none
    an input of the command)."""
    from cablewec.io.output import SUFFIXES, check_outputs
    from cablewec.plots import FIGURE_SUFFIXES

    paths = check_outputs(outs or [], inputs=inputs, suffixes=FIGURE_SUFFIXES + SUFFIXES)
    figs = [p for p in paths if p.suffix.lower() in FIGURE_SUFFIXES]
    return figs, [p for p in paths if p not in figs]


def figure_from(draw: Callable[[object], None], size: tuple[float, float] | None = None):
    """The maker, for :func:`write_outputs`, of a new figure of ``size`` inches (default
    :data:`cablewec.plots.figures.FIGURE_SIZE`) that ``draw(fig)`` fills (tight layout)."""

    def make():
        from cablewec.plots.figures import FIGURE_SIZE, make_figure

        return make_figure(draw, FIGURE_SIZE if size is None else size)

    return make


def write_outputs(figs: list[Path], tables: list[Path], figure: Callable[[], object] | None,
                  columns: Callable[[], dict], meta: dict | None = None,
                  categories: dict | None = None,
                  dataset: Callable[[], object] | None = None) -> list[str]:
    """Draw (once) and save the figures, write the tables, all or none; returns the paths
    written. ``dataset``: makes the gridded data set that ``.nc`` and ``.zarr`` tables hold
    (called once, if one is asked for)."""
    from cablewec._base.atomic import output_transaction

    with output_transaction():
        return _write_outputs(figs, tables, figure, columns, meta, categories, dataset)


def once(make: Callable[[], object] | None) -> Callable[[], object] | None:
    """``make`` called at most once: later calls return its first result."""
    if make is None:
        return None
    kept: list = []

    def get():
        if not kept:
            kept.append(make())
        return kept[0]

    return get


def _write_outputs(figs, tables, figure, columns, meta, categories, dataset) -> list[str]:
    from cablewec.io.output import write_table
    from cablewec.plots import save_figure

    written = []
    if tables:
        cols = once(columns)
        ds = once(dataset)
        for p in tables:
            gridded = ds is not None and p.suffix.lower() in (".nc", ".zarr")
            write_table(p, {} if gridded else cols(), meta=meta, categories=categories,
                        dataset=ds)
            written.append(str(p))
    if figs and figure is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = figure()
        try:
            for p in figs:
                save_figure(fig, p)
                written.append(str(p))
        finally:
            plt.close(fig)
    return written
