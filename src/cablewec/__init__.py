"""cablewec: the Wrench Exertion Capability (WEC) of cable-driven parallel robots.

Pipeline: robot model (:mod:`robot`, :mod:`io.robot_file`) -> poses (:mod:`pose`) -> structure and
wrench matrices S, W (:mod:`wrench_matrix`, Eq. 1-2) -> direction frame (:mod:`direction`, Eq. 3)
-> query (:mod:`query`, Eq. 4-7) -> solvers (:mod:`solvers.highs` HiGHS, :mod:`solvers.engine`)
-> results (:mod:`result`) -> analyses, plots, io, cli.

Boschetti, G.; Trevisani, A. Cable Robot Performance Evaluation by Wrench Exertion Capability.
Robotics 2018, 7, 15.
"""

from .errors import CablewecError, InvalidPoseError
from .evaluate import evaluate, wec
from .io.robot_file import load_robot, robot_from_dict
from .pose import parse_pose
from .query import Kind, Query, make_query
from .result import Status, WecBatch, WecResult
from .robot import Robot
from .wrench_matrix import structure_matrix, wrench_matrix

__version__ = "0.1.0"

__all__ = [
    "CablewecError",
    "InvalidPoseError",
    "Kind",
    "Query",
    "Robot",
    "Status",
    "WecBatch",
    "WecResult",
    "evaluate",
    "load_robot",
    "make_query",
    "parse_pose",
    "robot_from_dict",
    "structure_matrix",
    "wec",
    "wrench_matrix",
]
