"""WEC maps: the WEC of one query at every pose of a grid (paper section 3, Fig. 3, 6 and 8).

At each pose of the grid (:mod:`cablewec.analyses.grid`) the LP of Eq. 7 is solved for the query's
direction::

    WEC(pose) = max  c_Gamma(tau)
                s.t. A [tau; 1] = w~_R,   lo <= B [tau; 1] <= hi,   tau_min <= tau <= tau_max

with the rows of ``T.T @ W(pose)`` (Eq. 1-3). Poses where the query is infeasible carry that status
and no value; they are the poses outside the feasible workspace of the query.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import CablewecError
from ..evaluate import evaluate
from ..io.runs import Checkpoint, run_chunks
from ..query import Query
from ..result import SOLVERS, STATUSES, WecBatch
from ..robot import Robot
from .grid import Grid

#: Poses per chunk of a map (progress, checkpoints and interruption act per chunk).
DEFAULT_MAP_CHUNK = 16384
STATUS_NAMES = tuple(s.value for s in STATUSES)


@dataclass(frozen=True)
class WecMap:
    """The WEC of one query over a grid of poses.

    Attributes
    ----------
    grid : Grid
    batch : WecBatch
        values, status and solver codes of shape ``(P, 1)``, poses ``(P, pose_dim)`` in the grid's
        C order.
    query : Query
    robot : Robot
    resumed_chunks : int
        Chunks loaded from a checkpoint rather than computed.
    """

    grid: Grid
    batch: WecBatch
    query: Query
    robot: Robot
    resumed_chunks: int = 0

    @property
    def values(self) -> np.ndarray:
        """WEC values shaped like the grid, ``grid.shape``; NaN where not optimal."""
        return self.batch.values[:, 0].reshape(self.grid.shape)

    @property
    def status(self) -> np.ndarray:
        """Status codes shaped like the grid (``cablewec.result.STATUSES[code]``)."""
        return self.batch.status[:, 0].reshape(self.grid.shape)

    def columns(self) -> dict[str, np.ndarray]:
        """Table columns for :func:`cablewec.io.output.write_table`, one row per pose.

        Position coordinates (``x, y`` / ``x, z`` / ``x, y, z``, m) and any gridded angle
        (degrees), then ``wec`` (NaN where not optimal), ``status`` and ``solver`` as text.
        """
        g = self.grid
        coords = g.coordinates()
        cols: dict[str, np.ndarray] = {}
        for j, name in enumerate(g.pose_names):
            if name in coords:
                cols[name] = coords[name]
            elif j < g.dim:
                cols[name] = np.full(g.size, g.base[j])
        cols["wec"] = self.batch.values[:, 0]
        cols["status"] = np.array(STATUS_NAMES, dtype=str)[self.batch.status[:, 0]]
        cols["solver"] = np.array(SOLVERS, dtype=str)[self.batch.solver[:, 0]]
        return cols

    def meta(self) -> dict:
        """Deterministic metadata for output files: robot, query, grid, unit (no timings)."""
        return {"analysis": "wec_map", "robot": self.robot.to_dict(),
                "query": self.query.to_dict(), "grid": self.grid.to_dict(),
                "unit": self.batch.unit}

    def to_dict(self) -> dict:
        """Summary: :meth:`WecBatch.to_dict` (count, feasible, min, max, mean ...) plus the grid."""
        d = self.batch.to_dict()
        d["grid"] = self.grid.to_dict()
        d["query"] = self.query.to_dict()
        d["resumed_chunks"] = int(self.resumed_chunks)
        return d


def wec_map(robot: Robot, grid: Grid, query: Query, *, solver: str = "auto",
            progress: Callable[[int, int], None] | None = None,
            chunk_size: int = DEFAULT_MAP_CHUNK, checkpoint: Checkpoint | None = None) -> WecMap:
    """The WEC of ``query`` (Eq. 7, the query's own direction) at every pose of ``grid``.

    Parameters
    ----------
    robot : Robot
    grid : Grid
        From :func:`cablewec.analyses.grid.parse_grid` for this robot.
    query : Query
    solver : {"auto", "highs"}
    progress : callable(done, total), optional
        Called after each chunk with the number of poses done.
    chunk_size : int
        Poses per chunk; memory of the LP work, progress and checkpoints go by chunk.
    checkpoint : Checkpoint, optional
        Resume from / save finished chunks to it (:mod:`cablewec.io.runs`).

    Returns
    -------
    WecMap
        Values ``(P, 1)`` in the grid's C order; the result does not depend on ``chunk_size``.
    """
    if grid.pose_names != robot.pose_names:
        raise CablewecError(f"the grid is over {', '.join(grid.pose_names)}, not this robot's "
                            f"pose ({', '.join(robot.pose_names)})", field="grid")
    t0 = time.perf_counter()

    def compute(start: int, stop: int) -> dict[str, np.ndarray]:
        b = evaluate(robot, grid.pose_chunk(start, stop), query, solver=solver,
                     chunk_size=stop - start)
        return {"values": b.values, "status": b.status, "solver": b.solver}

    run = run_chunks(grid.size, compute, chunk_size=chunk_size, checkpoint=checkpoint,
                     progress=progress)
    a = run.arrays
    batch = WecBatch(values=a["values"], status=a["status"].astype(np.int8),
                     solver=a["solver"].astype(np.int8), poses=grid.poses(),
                     frames=query.frame[None], unit=query.unit,
                     seconds=time.perf_counter() - t0)
    return WecMap(grid=grid, batch=batch, query=query, robot=robot,
                  resumed_chunks=run.resumed_chunks)
