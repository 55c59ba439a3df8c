"""Writing result tables (CSV, NPZ, NetCDF, MATLAB, Zarr) atomically and deterministically:
the format chosen by the file's suffix, one module per format.

* ``.csv`` -- :mod:`cablewec.io.csv_table`: a header row, then one row per entry, text as its
  words; ``meta`` is not written.
* ``.npz`` -- :mod:`cablewec.io.npz_table`: one array per column, text of few values as
  ``int8`` codes ``NAME`` and its labels ``NAME_labels``, ``meta`` as JSON in
  ``cablewec_meta``; read with ``numpy.load`` (no pickles).
* ``.mat`` -- :mod:`cablewec.io.mat_table`: MATLAB 5 (``scipy.io.savemat``), the same
  variables, labels as a cellstr.
* ``.nc`` / ``.zarr`` -- results over a grid (``write_table(..., dataset=...)``) as a gridded CF
  data set (:mod:`cablewec.io.gridded`), other tables over the dimension ``row``
  (:mod:`cablewec.io.netcdf_table`); text as CF flag codes (``flag_values`` /
  ``flag_meanings``), ``meta`` as global attributes.

Every file is written through :mod:`cablewec._base.atomic` (a temporary beside the target, moved
over it when complete; all or none inside an ``output_transaction``), and the same input gives
the same bytes: no format records a time. The columns are checked and text coded once, for
every format, by :mod:`cablewec.io.columns`; :func:`read_table` reads any of them back, coded
text as its words.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from cablewec._base.atomic import check_directory, new_temporary
from cablewec._base.errors import CablewecError
from cablewec.io import csv_table, mat_table, netcdf_table, npz_table
from cablewec.io.columns import check_columns, jsonable

SUFFIXES = (".csv", ".npz", ".nc", ".mat", ".zarr")


def _same_file(a: Path, b: Path) -> bool:
    """Do ``a`` and ``b`` name one file (also through links)?"""
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def check_outputs(paths: Iterable, *, inputs: Iterable = (),
                  suffixes: Sequence[str] = SUFFIXES, what: str = "output") -> list[Path]:
    """Validate every output path of a command before any work.

    Each path needs a suffix among ``suffixes`` and an existing directory; no two may name the
    same file, and none may be (or link to) one of the ``inputs`` (robot files, task files):
    writing a map over its own robot file would destroy the robot.

    Raises
    ------
    CablewecError
        Naming the path and the problem; nothing has been written then.
    """
    out: list[Path] = []
    ins = [Path(p) for p in inputs]
    for p in paths:
        target = Path(p)
        if target.suffix.lower() not in suffixes:
            raise CablewecError(f"unknown {what} format {target.suffix or '(no suffix)'!r}; use "
                                f"one of {', '.join(suffixes)}", source=str(target))
        if target.suffix.lower() == ".zarr":
            from cablewec.io.gridded import check_store

            if not target.parent.is_dir():
                check_directory(target)
            check_store(target)
        else:
            check_directory(target)
        for src in ins:
            if _same_file(target, src):
                raise CablewecError(f"is an input of this command ({src}); writing it would "
                                    f"destroy it: choose another output name",
                                    source=str(target))
        for prev in out:
            if _same_file(target, prev):
                raise CablewecError(f"is given twice as an output (also as {prev})",
                                    source=str(target))
        out.append(target)
    # An output directory nothing can be created in (read-only, a pseudo file system such as
    # /sys, no permission) is refused before any work: one temporary is made in each and
    # removed, with the error the write itself would give (exit status 1), only sooner.
    probed = set()
    for target in out:
        if target.parent not in probed:
            probed.add(target.parent)
            with contextlib.suppress(OSError):
                os.unlink(new_temporary(target))
    return out


def write_table(path, columns: Mapping[str, np.ndarray], *, meta: Mapping | None = None,
                categories: Mapping[str, Sequence[str]] | None = None,
                dataset=None) -> Path:
    """Write a table of columns to ``path``, the format chosen by its suffix, atomically.

    Parameters
    ----------
    path : str or Path
        Target file; its suffix is one of ``.csv``, ``.npz``, ``.nc``, ``.mat`` or ``.zarr``
        (a directory store).
    columns : mapping of str to ndarray (or :class:`~.columns.Categorical`), each shape (R,)
        Column name (a letter, then letters, digits or ``_``) to values: float (NaN for "no
        value"), integer, boolean or text.
    meta : mapping, optional
        JSON-serialisable metadata (robot, query, grid ...); stored by ``.npz``, ``.nc`` and
        ``.mat``, not by ``.csv``.
    categories : mapping of str to sequence of str, optional
        For text columns: the list of possible values, whose index is the stored code in
        ``.npz``, ``.mat``, ``.nc`` and ``.zarr`` (default: the sorted distinct values present;
        :func:`cablewec.io.columns.categorical`).
    dataset : xarray.Dataset or callable returning one, optional
        The same data over a grid (:mod:`cablewec.io.labelled`, ``labels=False``): ``.nc`` and
        ``.zarr`` write it (:func:`cablewec.io.gridded.write_dataset`) rather than the flat
        columns over one dimension ``row``; the callable is called only for those formats.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    CablewecError
        Unknown suffix, missing directory, or malformed columns; nothing is written then.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = write_table(p, {"x": np.array([0.1, 2.0]), "wec": np.array([np.nan, 3.5])})
    >>> p.read_text()
    'x,wec\\n0.1,\\n2.0,3.5\\n'
    """
    (target,) = check_outputs([path])
    suffix = target.suffix.lower()
    if dataset is not None and suffix in (".nc", ".zarr"):
        from cablewec.io.gridded import write_dataset

        return write_dataset(target, dataset() if callable(dataset) else dataset)
    cols = check_columns(columns, target)
    meta_d = None if meta is None else jsonable(meta)
    if suffix == ".csv":
        csv_table.write_csv(target, cols)
    elif suffix == ".npz":
        npz_table.write_npz(target, cols, meta_d, categories or {})
    elif suffix == ".mat":
        mat_table.write_mat(target, cols, meta_d, categories or {})
    else:
        netcdf_table.write_flat(target, cols, meta_d, categories or {})
    return target


def read_table(path) -> dict[str, np.ndarray]:
    """Read back a table written by :func:`write_table` (columns only), for tests and scripts.

    CSV columns come back as float where every field parses as a number (empty -> NaN), else
    as text. Coded text comes back as its words: NPZ and MATLAB codes through their
    ``NAME_labels``, NetCDF and Zarr codes through their ``flag_meanings``; a data set over a
    grid comes back as rows in C order (:func:`cablewec.io.gridded.table_columns`).
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix == ".csv":
        return csv_table.read_csv(target)
    if suffix == ".npz":
        return npz_table.read_npz(target)
    if suffix == ".mat":
        return mat_table.read_mat(target)
    if suffix in (".nc", ".zarr"):
        from cablewec.io.gridded import read_dataset, table_columns

        return table_columns(read_dataset(target, labels=True))
    raise CablewecError(f"unknown output format {target.suffix!r}; use one of "
                        f"{', '.join(SUFFIXES)}", source=str(target))
