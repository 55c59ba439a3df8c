"""Views of results in other libraries -- tables and xarray / pandas (:mod:`cablewec.io`),
figures (:mod:`cablewec.plots`) -- reached without an upward import.

A result's ``result_table()``, ``to_xarray()``, ``to_pandas()`` and ``plot()`` are methods of
the result (so they are documented and found where a user looks), but what they build lives in
the layers above it: :mod:`cablewec.io.views` and :mod:`cablewec.plots.views` each publish the
functions they provide in a ``PROVIDED`` mapping. :func:`provided` looks names up there at call
time, importing a provider module only when a name is first asked for -- the way pandas finds
its plotting backend -- so the import graph points down (import-linter's layer contract) and the
command line's start-up loads neither xarray nor matplotlib.
"""

from __future__ import annotations

import importlib

#: The modules that provide views, in the order they are searched.
PROVIDERS = ("cablewec.io.views", "cablewec.plots.views")

_FOUND: dict = {}


def provided(*names: str):
    """The functions ``names`` from the view providers: one object for one name, else a tuple
    in the order given. A name no provider has is a programming error (``LookupError``)."""
    missing = [n for n in names if n not in _FOUND]
    for module in PROVIDERS:
        if not missing:
            break
        table = importlib.import_module(module).PROVIDED
        for n in list(missing):
            if n in table:
                _FOUND[n] = table[n]
                missing.remove(n)
    if missing:
        raise LookupError(f"no view provider has {missing}")
    out = tuple(_FOUND[n] for n in names)
    return out[0] if len(out) == 1 else out


class Labelled:
    """Mixin of results with ``to_xarray()``: ``to_pandas()`` is that Dataset as a DataFrame
    (``io.labelled.frame``; pandas imported only then)."""

    def to_pandas(self):
        """The result's :meth:`to_xarray` as a :class:`pandas.DataFrame`: one row per point of
        its dimensions (a MultiIndex over the grid axes for maps), ``status`` and ``solver`` as
        categoricals, ``attrs`` those of the Dataset. A result with a table
        (``result_table()``) has every column of its flat files (the index's among them)."""
        frame = provided("frame")
        make = getattr(self, "result_table", None)
        if make is None:
            return frame(self.to_xarray())
        table = make()
        return frame(table.dataset(labels=True), keep=table.row_coords)
