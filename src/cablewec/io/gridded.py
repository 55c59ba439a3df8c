"""Gridded data sets as files: CF NetCDF (``.nc``) and Zarr (``.zarr``), through xarray.

A map, a workspace, a comparison or a sweep is written as its labelled data set
(:mod:`cablewec.io.labelled`, ``labels=False``): one dimension per grid axis with coordinate
variables (``units`` ``m`` / ``degree``, ``long_name``, ``axis``), ``wec`` in N or N m with NaN
(``_FillValue``) where not optimal, ``status`` and ``solver`` as ``int8`` codes with
``flag_values`` / ``flag_meanings``, the robot, the query and the grid in global attributes
(``Conventions = "CF-1.8"``). A table without a grid (``compare --table``, a point's cables)
keeps the flat layout of :mod:`cablewec.io.netcdf_table` (one dimension ``row``), written
here as well.

``.nc`` is written with ``xarray.Dataset.to_netcdf(engine="scipy")``: NetCDF 3 with 64-bit
offsets, which xarray, Panoply, MATLAB's ``ncread`` and every netCDF library read, and which
records no time: the same input gives the same bytes. NetCDF 4 (HDF5) was measured too: with
h5netcdf 1.x / h5py 3.16 two writes of one map gave the same bytes as well (h5py does not track
object times by default), but it adds an HDF5 library (h5py) to the dependencies for nothing a
map needs (float64 and int8 variables, text attributes), and HDF5's byte layout depends on the
library versions; NetCDF 3 is written by scipy, already a dependency.

``.zarr`` is a directory store (``xarray.Dataset.to_zarr``, Zarr format 2 -- the one most Zarr
readers open: zarr-python 2 and 3, MATLAB's ``zarrread`` -- with consolidated metadata): its
chunks are separate files, for maps too large to handle as one file; its content is the same
for the same input (compressed chunks and JSON metadata, no time).

Both are atomic as every output (:mod:`cablewec._base.atomic`): a ``.nc`` through
:func:`~cablewec._base.atomic.atomic_path`, a ``.zarr`` written into a temporary directory beside
the target and renamed over it when complete (:func:`~cablewec._base.atomic.atomic_directory`; an
existing store is replaced; a path that exists but is not a Zarr store is refused before any
work, :func:`check_store`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cablewec._base.atomic import atomic_directory, atomic_path
from cablewec._base.errors import CablewecError
from cablewec._base.extras import require

#: Suffixes of the files written as data sets.
DATASET_SUFFIXES = (".nc", ".zarr")
_ZARR_MARKERS = ("zarr.json", ".zgroup", ".zattrs")


def is_zarr_store(path) -> bool:
    """Is ``path`` a directory holding a Zarr store (format 2 or 3)?"""
    p = Path(path)
    return p.is_dir() and any((p / m).is_file() for m in _ZARR_MARKERS)


def check_store(target: Path) -> None:
    """Refuse a ``.zarr`` output over something that is not a Zarr store (a file, a directory
    of other things): replacing it would destroy it."""
    if target.exists() and not is_zarr_store(target):
        what = "a directory" if target.is_dir() else "a file"
        raise CablewecError(f"exists and is {what}, not a Zarr store: it would be replaced; "
                            f"choose another output name", source=str(target))


def _encoding(ds) -> dict:
    """Per-variable encoding: coordinates without ``_FillValue`` (CF: coordinate variables
    have no missing values), float data with NaN as ``_FillValue``."""
    enc = {}
    for name, var in ds.variables.items():
        if name in ds.coords:
            enc[name] = {"_FillValue": None}
        elif var.dtype.kind == "f":
            enc[name] = {"_FillValue": np.nan}
    return enc


def write_dataset(path, ds) -> Path:
    """Write the data set ``ds`` to ``path`` (``.nc`` or ``.zarr``) atomically.

    Parameters
    ----------
    path : str or Path
        ``.nc``: NetCDF 3 (64-bit offsets); ``.zarr``: a Zarr directory store.
    ds : xarray.Dataset
        As :mod:`cablewec.io.labelled` makes it with ``labels=False`` (no text data variables
        with many values; attributes numbers, text or lists of numbers).

    Returns
    -------
    Path
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix == ".nc":
        with atomic_path(target) as tmp:
            ds.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT", encoding=_encoding(ds))
    elif suffix == ".zarr":
        check_store(target)
        with atomic_directory(target) as tmp:
            ds.to_zarr(tmp, mode="w", encoding=_encoding(ds), consolidated=True,
                       zarr_format=2)
    else:
        raise CablewecError(f"not a data set format {target.suffix!r}; use one of "
                            f"{', '.join(DATASET_SUFFIXES)}", source=str(target))
    return target


def read_dataset(path, *, labels: bool = False):
    """Open a ``.nc`` or ``.zarr`` file written by cablewec as a loaded (in memory)
    :class:`xarray.Dataset`; ``labels``: flag codes as text (:func:`decode_flags`)."""
    xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

    target = Path(path)
    if target.suffix.lower() == ".zarr":
        with xr.open_zarr(target) as ds:
            out = ds.load()
    else:
        with xr.open_dataset(target, engine="scipy") as ds:
            out = ds.load()
    return decode_flags(out) if labels else out


def decode_flags(ds):
    """``ds`` with every variable carrying ``flag_values`` / ``flag_meanings`` as text labels
    (and a ``categories`` attribute), as ``to_xarray()`` of the result gives them."""
    ds = ds.copy()
    for name in list(ds.variables):
        var = ds[name]
        meanings = var.attrs.get("flag_meanings")
        if meanings is None:
            continue
        labels = meanings.split(" ")
        attrs = {k: v for k, v in var.attrs.items() if k not in ("flag_values", "flag_meanings")}
        text = np.array(labels, dtype=str)[np.asarray(var.values).astype(np.intp)]
        ds[name] = (var.dims, text, {"categories": meanings, **attrs})
    return ds


def table_columns(ds) -> dict[str, np.ndarray]:
    """A data set as table columns, one row per point of its data variables' dimensions in C
    order (the first slowest, as ``--out FILE.csv`` writes a map): every coordinate (broadcast;
    a scalar one repeated), then every data variable, each raveled; a set-valued variable
    (over :data:`~cablewec.io.labelled.LOST_DIM`, the worst lost set) as the flat tables'
    text ``"2 5"``. The rows are the points of the data variable with the most dimensions
    (whatever the variables' order in the file)."""
    xr = require("xarray", "a .nc / .zarr output, to_xarray() or to_pandas()")

    from cablewec.io.labelled import LOST_DIM

    names = list(ds.data_vars)
    if not names:
        return {}

    def row_dims(name):
        return tuple(d for d in ds[name].dims if d != LOST_DIM)

    widest = max(names, key=lambda n: len(row_dims(n)))  # the first of the most dimensions
    dims = row_dims(widest)
    ref = ds[widest].isel({LOST_DIM: 0}) if LOST_DIM in ds[widest].dims else ds[widest]
    out: dict[str, np.ndarray] = {}
    for name in [*ds.coords, *names]:
        var = ds[name]
        if set(var.dims) - set(dims) - {LOST_DIM}:
            continue
        if LOST_DIM in var.dims:
            from cablewec.model.cable_loss import set_labels

            full = xr.broadcast(var, ref)[0].transpose(*dims, LOST_DIM)
            out[name] = set_labels(np.asarray(full.values)).ravel()
            continue
        full = xr.broadcast(var, ref)[0].transpose(*dims)
        out[name] = np.asarray(full.values).ravel()
    return out
