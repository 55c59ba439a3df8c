"""cablewec: the Wrench Exertion Capability (WEC) of cable-driven parallel robots.

Pipeline: robot model (:mod:`robot`, :mod:`io.robot_file`) -> poses (:mod:`pose`) -> structure and
wrench matrices S, W (:mod:`wrench_matrix`, Eq. 1-2) -> direction frame (:mod:`direction`, Eq. 3)
-> query (:mod:`query`, Eq. 4-7) -> solvers (:mod:`solvers.highs` HiGHS, :mod:`solvers.engine`)
-> results (:mod:`result`) -> analyses, plots, io, cli.

The Python API (:mod:`api`) reads like the command line::

    import cablewec as cw
    m = cw.map("examples/planar_crossed.toml", {"x": (-1, 1, 81), "y": (-1, 1, 81)},
               direction="+y")
    m.plot(); ds = m.to_xarray()

``cw.wec``, ``cw.map``, ``cw.sweep``, ``cw.workspace``, ``cw.compare``: the robot (or its file),
then the pose or grid, then the query as keywords named after the flags; angles in degrees
unless ``degrees=False``.

Boschetti, G.; Trevisani, A. Cable Robot Performance Evaluation by Wrench Exertion Capability.
Robotics 2018, 7, 15.
"""

import sys
import types

from .errors import AngleWarning, CablewecError, CablewecWarning, InvalidPoseError

#: Public names and the modules they live in: imported on first use (PEP 562), so that
#: ``import cablewec`` -- and the command line's start-up -- does not load numpy, scipy,
#: pydantic or numba before they are needed.
_LAZY = {
    "wec": "api", "map": "api", "sweep": "api", "workspace": "api", "compare": "api",
    "check": "api", "load_task": "io.task_file", "CheckResult": "analyses.check",
    "optimise": "api", "OptimiseResult": "analyses.optimise",
    "evaluate": "evaluate",
    "Grid": "analyses.grid", "parse_grid": "analyses.grid",
    "WecMap": "analyses.wec_map", "WecSweep": "analyses.sweep",
    "Workspace": "analyses.workspace", "Comparison": "analyses.compare",
    "WorkspaceMap": "analyses.compare",
    "load_robot": "io.robot_file", "robot_from_dict": "io.robot_file",
    "write_robot": "io.robot_toml", "read_caspr": "io.caspr", "write_caspr": "io.caspr",
    "parse_pose": "pose",
    "Kind": "query", "Query": "query", "make_query": "query",
    "Status": "result", "WecBatch": "result", "WecResult": "result",
    "Robot": "robot",
    "structure_matrix": "wrench_matrix", "wrench_matrix": "wrench_matrix",
}


def _load(name: str):
    import importlib

    return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'cablewec' has no attribute {name!r}")
    value = _load(name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


def _function_named_like_its_module(name: str) -> property:
    """``cablewec.evaluate`` and ``cablewec.wrench_matrix`` are the functions, as they were when
    this package imported them eagerly: importing the submodule of the same name sets the
    package's attribute to the module, which this property ignores (the module stays in
    ``sys.modules``)."""
    return property(lambda self: _load(name), lambda self, value: None)


class _Package(types.ModuleType):
    evaluate = _function_named_like_its_module("evaluate")
    wrench_matrix = _function_named_like_its_module("wrench_matrix")


sys.modules[__name__].__class__ = _Package

__version__ = "0.1.0"

__all__ = [
    "AngleWarning",
    "CablewecError",
    "CheckResult",
    "CablewecWarning",
    "Comparison",
    "Grid",
    "InvalidPoseError",
    "Kind",
    "OptimiseResult",
    "Query",
    "Robot",
    "Status",
    "WecBatch",
    "WecMap",
    "WecResult",
    "WecSweep",
    "Workspace",
    "WorkspaceMap",
    "check",
    "compare",
    "evaluate",
    "load_robot",
    "load_task",
    "make_query",
    "map",
    "optimise",
    "parse_grid",
    "parse_pose",
    "read_caspr",
    "robot_from_dict",
    "structure_matrix",
    "sweep",
    "wec",
    "workspace",
    "write_caspr",
    "write_robot",
    "wrench_matrix",
]
