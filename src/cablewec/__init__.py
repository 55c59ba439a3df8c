"""cablewec: the Wrench Exertion Capability (WEC) of cable-driven parallel robots.

Pipeline, one folder per stage, imports only pointing down (an import-linter contract):
``_base`` (errors, numbers, tolerances, status codes) -> ``model`` (robot, pulleys, poses, the
wrench matrix of Eq. 1-2, direction frames of Eq. 3, queries of Eq. 4-7, tasks, designs) ->
``_kernels`` (compiled) -> ``solvers`` (the engine, HiGHS) -> ``evaluation`` (results, batches,
runners) -> ``analyses`` -> ``io`` / ``plots`` -> ``api`` -> ``cli``.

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

import lazy_loader as lazy

from cablewec._base.errors import AngleWarning, CablewecError, CablewecWarning, InvalidPoseError

# Public names and the modules they live in, imported on first use (lazy_loader, PEP 562), so
# that ``import cablewec`` -- and the command line's start-up -- does not load numpy, scipy,
# pydantic or numba before they are needed. No module is named like a public function, so
# importing a submodule never shadows one.
__getattr__, __dir__, _ = lazy.attach(__name__, submodules=["api", "analyses", "io", "model",
                                                            "plots", "solvers", "evaluation"],
                                      submod_attrs={
    "api": ["wec", "map", "sweep", "workspace", "compare", "check", "optimise"],
    "io.task_file": ["load_task"],
    "io.robot_file": ["load_robot", "robot_from_dict"],
    "io.robot_toml": ["write_robot"],
    "io.caspr": ["read_caspr", "write_caspr"],
    "analyses.check": ["CheckResult"],
    "analyses.optimise": ["OptimiseResult"],
    "analyses.grid": ["Grid", "parse_grid"],
    "analyses.wec_map": ["WecMap"],
    "analyses.sweep": ["WecSweep"],
    "analyses.workspace": ["Workspace"],
    "analyses.compare": ["Comparison", "WorkspaceMap"],
    "evaluation.evaluate": ["evaluate"],
    "evaluation.result": ["Status", "WecBatch", "WecResult"],
    "model.pose": ["parse_pose"],
    "model.query": ["Kind", "Query", "make_query"],
    "model.robot": ["Robot"],
    "model.wrench_matrix": ["structure_matrix", "wrench_matrix"],
})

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
