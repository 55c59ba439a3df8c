"""Optional dependencies: the extras a feature needs, and the one line when one is missing.

``pip install cablewec`` brings the core (numpy, scipy, highspy, the kernels, matplotlib,
typer, rich, pydantic). The rest comes with an extra:

* ``data`` -- xarray, pandas, zarr: ``.nc`` / ``.zarr`` outputs, ``to_xarray()``,
  ``to_pandas()``;
* ``optimise`` -- cma: ``cablewec optimise`` with ``method = "cma"``;
* ``distributed`` -- Dask ``distributed``: ``--scheduler``.

:func:`require` imports a module of an extra, or raises the library's one-line error naming the
extra to install (exit status 2 on the command line), never an ``ImportError``.
"""

from __future__ import annotations

import importlib

from cablewec._base.errors import CablewecError

#: The extra each optional module comes with.
EXTRA_OF = {"xarray": "data", "pandas": "data", "zarr": "data", "cma": "optimise",
            "distributed": "distributed"}


def require(module: str, what: str, *, field: str | None = None):
    """``importlib.import_module(module)``, or a :class:`CablewecError` naming the extra.

    Parameters
    ----------
    module : str
        A key of :data:`EXTRA_OF` (or a submodule of one, e.g. ``"distributed.comm"``).
    what : str
        What needs it, for the message (e.g. ``"a .nc output"``).
    field : str, optional
        The parameter or flag that asked for it (default: the extra's name).
    """
    extra = EXTRA_OF[module.split(".")[0]]
    try:
        return importlib.import_module(module)
    except ImportError:
        raise CablewecError(f"{what} needs the optional package {module.split('.')[0]!r}: "
                            f"pip install 'cablewec[{extra}]'", field=field or extra) from None
