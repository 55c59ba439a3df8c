"""Flat ``.nc`` and ``.zarr`` tables: a table without a grid (``compare --table``, a point's
cables) as an :class:`xarray.Dataset` over one dimension ``row``, written as the gridded data
sets are (:func:`cablewec.io.gridded.write_dataset`: NetCDF 3 through xarray's scipy engine,
or a Zarr store).

One variable per column: text as integer codes with the CF attributes ``flag_values`` /
``flag_meanings`` (:func:`cablewec.io.columns.categorical`), booleans as ``int8`` (0/1),
integers as ``int32`` (``int8`` kept), floats as ``float64`` (NaN where there is no value);
the metadata as global attributes (numbers and text as they are, anything else as JSON text).
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.extras import require
from cablewec.io.columns import categorical, flag_attrs


def _attr(v):
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, str | int | float):
        return v
    return json.dumps(v, allow_nan=False)


def _variables(cols: dict[str, np.ndarray], categories: Mapping[str, Sequence[str]],
               target: Path) -> Iterator[tuple[str, np.ndarray, dict]]:
    """The variables ``(name, data, attrs)`` of a flat table's columns."""
    for name, arr in cols.items():
        cat = categorical(arr, categories.get(name), name=name, target=target)
        attrs = {}
        if cat is not None:
            data = cat.codes
            attrs = flag_attrs(cat.labels, data.dtype)
        elif arr.dtype.kind == "b":
            data = arr.astype(np.int8)
        elif arr.dtype.kind in "iu":
            if arr.size and (arr.min() < -(2**31) or arr.max() >= 2**31):
                raise CablewecError(f"column {name!r} does not fit NetCDF int32",
                                    source=str(target))
            data = arr.astype(np.int8 if arr.dtype.itemsize == 1 else np.int32)
        else:
            data = arr.astype(np.float64)
        yield name, data, attrs


def table_dataset(cols: dict[str, np.ndarray], meta: dict | None,
                  categories: Mapping[str, Sequence[str]], target: Path):
    """A flat table as an :class:`xarray.Dataset` over ``row``, encoded as ``.nc`` and
    ``.zarr`` store it."""
    xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

    if target.suffix.lower() == ".nc" and next(iter(cols.values())).shape[0] == 0:
        raise CablewecError("a NetCDF table needs at least one row", source=str(target))
    data = {name: ("row", d, attrs) for name, d, attrs in _variables(cols, categories, target)}
    return xr.Dataset(data, attrs={k: _attr(v) for k, v in (meta or {}).items()})


def write_flat(target: Path, cols: dict[str, np.ndarray], meta: dict | None,
               categories: Mapping[str, Sequence[str]]) -> None:
    """Write the flat table ``cols`` (and ``meta``) to ``target`` (``.nc`` or ``.zarr``)
    atomically."""
    from cablewec.io.gridded import write_dataset

    write_dataset(target, table_dataset(cols, meta, categories, target))
