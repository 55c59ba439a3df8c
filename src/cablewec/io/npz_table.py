"""``.npz`` tables: one ``.npy`` member per column, read with ``numpy.load`` (no pickles).

A text column of few values (status, solver ...) is two members: ``NAME`` (``int8`` codes) and
``NAME_labels`` (its labels, an array of text), ``labels[code]`` being the row's text
(:func:`cablewec.io.columns.categorical`); the metadata is JSON text in ``cablewec_meta``.

The archive is what ``np.savez`` / ``np.savez_compressed`` write (``zipfile`` and
``numpy.lib.format.write_array``, ZIP64 allowed), but for two things: each member is deflated
(zlib's default level, as ``np.savez_compressed``) only where that shrinks it many times
(:func:`cablewec.io.columns.worth_compressing`: coordinates and codes; a column of WEC values
is stored), and every member carries one fixed date (1980-01-01) and mode 0644, so the same
table gives the same bytes (``np.savez`` stamps the current time).
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from cablewec._base.atomic import atomic_open
from cablewec.io.columns import META_NAME, coded_entries, decoded, worth_compressing

#: The one date of every member (zip's earliest): no write time in the file.
ZIP_DATE = (1980, 1, 1, 0, 0, 0)


def _member(name: str, arr: np.ndarray) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name + ".npy", date_time=ZIP_DATE)
    info.create_system = 3  # Unix, wherever it is written (the default depends on the platform)
    info.external_attr = 0o644 << 16
    info.compress_type = zipfile.ZIP_DEFLATED if worth_compressing(arr) else zipfile.ZIP_STORED
    return info


def write_npz(target: Path, cols: dict[str, np.ndarray], meta: dict | None,
              categories: Mapping[str, Sequence[str]]) -> None:
    """Write the table ``cols`` (and ``meta``) to the ``.npz`` file ``target`` atomically."""
    entries = coded_entries(cols, categories, target)
    if meta is not None:
        entries[META_NAME] = np.array(json.dumps(meta, allow_nan=False))
    with atomic_open(target, "wb") as f, zipfile.ZipFile(f, "w", allowZip64=True) as zf:
        for name, arr in entries.items():
            with zf.open(_member(name, arr), "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asarray(arr), allow_pickle=False)


def read_npz(target: Path) -> dict[str, np.ndarray]:
    """The columns of a ``.npz`` table, coded text decoded (for tests and scripts)."""
    with np.load(target, allow_pickle=False) as z:
        return decoded({k: z[k] for k in z.files})
