"""The tables and xarray / pandas views of results (:mod:`cablewec._base.views`): what a result's
``result_table()``, ``to_xarray()`` and ``to_pandas()`` return, built by
:mod:`cablewec.io.labelled`."""

from __future__ import annotations

from cablewec.io import labelled

#: The views this module provides, by name (:func:`cablewec._base.views.provided`).
PROVIDED = {name: getattr(labelled, name) for name in (
    "check_dataset", "check_frame", "comparison_dataset", "frame", "history_dataset",
    "map_dataset", "map_table", "point_dataset", "sweep_dataset", "sweep_table",
    "workspace_dataset", "workspace_table")}
