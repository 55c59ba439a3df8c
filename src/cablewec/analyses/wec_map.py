"""WEC maps: the WEC of one query at every pose of a grid (paper section 3, Fig. 3, 6 and 8).

At each pose of the grid (:mod:`cablewec.analyses.grid`) the LP of Eq. 7 is solved for the query's
direction::

    WEC(pose) = max  c_Gamma(tau)
                s.t. A [tau; 1] = w~_R,   lo <= B [tau; 1] <= hi,   tau_min <= tau <= tau_max

with the rows of ``T.T @ W(pose)`` (Eq. 1-3). Poses where the query is infeasible carry that status
and no value; they are the poses outside the feasible workspace of the query.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.resources import MAP_CHUNK, check_memory
from cablewec._base.views import Labelled, provided
from cablewec.analyses.grid import Grid
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import SOLVERS, STATUSES, BatchSummary, WecBatch
from cablewec.evaluation.runs import Checkpoint, run_chunks
from cablewec.model.query import Query
from cablewec.model.robot import Robot
from cablewec.solvers.choice import resolve

#: Poses per chunk of a map (:data:`cablewec._base.resources.MAP_CHUNK`).
DEFAULT_MAP_CHUNK = MAP_CHUNK
STATUS_NAMES = tuple(s.value for s in STATUSES)
#: Memory a kept map takes per pose: values, codes, poses and the chunks' concatenation (B).
KEPT_BYTES_PER_POSE = 120
#: ... and writing it to a file takes at most (measured: 250 B for a planar map to .mat, the
#: largest; spatial maps add their coordinate columns).
WRITTEN_BYTES_PER_POSE = 320


class MapResult(Labelled):
    """What a WEC map -- :class:`WecMap` or :class:`~cablewec.analyses.compare.WorkspaceMap` --
    gives a person: statuses as text, labelled data, its figure. Needs ``grid``, ``robot``,
    ``query``, ``workspace``, ``values``, ``status`` / ``solver`` codes and
    :attr:`status_categories`."""

    #: The status labels, ``status_categories[code]``.
    status_categories: ClassVar[tuple[str, ...]] = STATUS_NAMES
    #: Does the table have ``in_workspace`` (a map over a workspace)? A :class:`WecMap`
    #: evaluates the whole grid: it has not, and repeats the positions not gridded instead.
    workspace_column: ClassVar[bool] = True

    @property
    def unit(self) -> str:
        return self.query.unit

    def result_table(self):
        """The map's one table (:func:`cablewec.io.labelled.map_table`), which every output
        format, :meth:`to_xarray` and ``to_pandas()`` take."""
        map_table = provided("map_table")

        return map_table(self)

    @property
    def status_labels(self) -> np.ndarray:
        """Statuses as text (``"optimal"``, ``"infeasible"`` ...), shape ``grid.shape``."""
        return np.array(self.status_categories, dtype=str)[self.status]

    @property
    def solver_labels(self) -> np.ndarray:
        """Who answered, as text (``"engine"``, ``"highs"``), shape ``grid.shape``."""
        return np.array(SOLVERS, dtype=str)[self.solver_codes]

    def to_xarray(self, *, labels: bool = True):
        """The map as an :class:`xarray.Dataset` over the grid's axes, named after them
        (:func:`cablewec.io.labelled.map_dataset`): ``wec`` (unit in its attributes; NaN where
        not optimal), ``status`` and ``solver`` (text), ``in_workspace``; each of shape
        ``grid.shape``; the robot, the query and the grid in the attributes.
        ``labels=False``: ``status`` / ``solver`` as ``int8`` codes with the CF ``flag_values``
        / ``flag_meanings``, the data set the ``.nc`` / ``.zarr`` outputs hold
        (:mod:`cablewec.io.gridded`)."""
        map_dataset = provided("map_dataset")

        return map_dataset(self, labels=labels)

    def plot(self, *, style: str = "3d"):
        """The figure of ``cablewec plot map``: isolines of the WEC over the workspace, its
        outline in green, the robot's frame sketched in.

        Parameters
        ----------
        style : {"3d", "panels"}
            Spatial maps: the slices stacked in 3-D (with a colour bar) or side by side.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from cablewec._base import arguments
        draw_map, make_figure = provided("draw_map", "make_figure")
        from cablewec.analyses.pose_list import no_figure_of

        arguments.text(style, "style", choices=("3d", "panels"))
        no_figure_of(self.grid, "a map")
        return make_figure(lambda fig: draw_map(fig, self, style))


@dataclass(frozen=True)
class WecMap(MapResult):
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
    lose : int
        Cable failure (:mod:`cablewec.model.cable_loss`): the worst case over every set of ``lose``
        cables lost at each pose (0: the intact robot); the sets in ``batch.lost``.
    worst_sets : list of dict or None
        With ``lose``: how often each set is the worst (``{"lost", "count"}``, most frequent
        first), in ``to_dict()``.
    """

    grid: Grid
    batch: WecBatch | None
    query: Query
    robot: Robot
    resumed_chunks: int = 0
    summary: BatchSummary | None = None
    seconds: float = 0.0
    lose: int = 0
    worst_sets: list | None = None

    workspace_column: ClassVar[bool] = False

    def _kept(self) -> WecBatch:
        if self.batch is None:
            raise CablewecError("this map kept only its summary (wec_map(..., keep=False)); "
                                "compute it with keep=True for per-pose values", field="keep")
        return self.batch

    @property
    def values(self) -> np.ndarray:
        """WEC values shaped like the grid, ``grid.shape``; NaN where not optimal."""
        return self._kept().values[:, 0].reshape(self.grid.shape)

    @property
    def status(self) -> np.ndarray:
        """Status codes shaped like the grid (``cablewec.evaluation.result.STATUSES[code]``; as
        text:
        :attr:`status_labels`)."""
        return self._kept().status[:, 0].reshape(self.grid.shape)

    @property
    def solver_codes(self) -> np.ndarray:
        """Who answered, ``cablewec.evaluation.result.SOLVERS[code]``, shaped like the grid."""
        return self._kept().solver[:, 0].reshape(self.grid.shape)

    @property
    def lost_grid(self) -> np.ndarray | None:
        """With cable failure: the worst set's cables (1-based) at each pose,
        ``grid.shape + (lose,)``; else None."""
        batch = self._kept()
        if batch.lost is None:
            return None
        return batch.lost[:, 0].reshape(self.grid.shape + (batch.lost.shape[-1],))

    @property
    def workspace(self):
        """The whole grid (:func:`cablewec.analyses.workspace.whole_grid`): a map evaluates
        every pose."""
        from cablewec.analyses.workspace import whole_grid

        return whole_grid(self.robot, self.grid)

    def columns(self, *, categorical: bool = False) -> dict[str, np.ndarray]:
        """Table columns for :func:`cablewec.io.output.write_table`, one row per pose.

        Position coordinates (``x, y`` / ``x, z`` / ``y, z`` / ``x, y, z``, m) and any gridded
        angle (degrees), then ``wec`` (NaN where not optimal), ``status`` and ``solver`` as
        text (``categorical``: as :class:`cablewec.io.output.Categorical`, written the same and
        faster); a map over a :class:`~cablewec.analyses.pose_list.PoseList` starts with
        ``pose``, the index of the pose in its file; with cable failure (``lose``) ``lost``
        follows ``wec``: the worst set's cables, 1-based, as text ``"2 5"``.
        """
        return self.result_table().columns(categorical=categorical)

    def meta(self) -> dict:
        """Deterministic metadata for output files: robot, query, grid, unit (no timings)."""
        return {"analysis": "wec_map", "robot": self.robot.to_dict(),
                "query": self.query.to_dict(), "grid": self.grid.to_dict(),
                "unit": self.query.unit, **({"lose": self.lose} if self.lose else {})}

    def to_dict(self) -> dict:
        """Summary: :meth:`WecBatch.to_dict` (count, feasible, min, max, mean ...) plus the grid."""
        d = self.summary.to_dict(self.query.unit, self.seconds)
        d["grid"] = self.grid.to_dict()
        d["query"] = self.query.to_dict()
        d["resumed_chunks"] = int(self.resumed_chunks)
        if self.lose:
            d["lose"] = int(self.lose)
            d["worst_sets"] = self.worst_sets
        return d


def wec_map(robot: Robot, grid: Grid, query: Query, *, solver: str = "auto",
            progress: Callable[[int, int], None] | None = None,
            chunk_size: int = DEFAULT_MAP_CHUNK, checkpoint: Checkpoint | None = None,
            keep: bool = True, lose: int = 0, runner=None) -> WecMap:
    """The WEC of ``query`` (Eq. 7, the query's own direction) at every pose of ``grid``.

    Parameters
    ----------
    robot : Robot
    grid : Grid or PoseList
        From :func:`cablewec.analyses.grid.parse_grid` for this robot, or a list of poses
        (:func:`cablewec.analyses.pose_list.read_pose_list`), evaluated in its order.
    query : Query
    solver : {"auto", "engine", "highs"}
    progress : callable(done, total), optional
        Called after each chunk with the number of poses done.
    chunk_size : int
        Poses per chunk; memory of the LP work, progress and checkpoints go by chunk.
    checkpoint : Checkpoint, optional
        Resume from / save finished chunks to it (:mod:`cablewec.evaluation.runs`).
    keep : bool
        Keep the per-pose values (default). With False only the summary is kept (count,
        statuses, min, max, mean): memory stays that of one chunk whatever the grid's size.
    lose : int
        Cable failure: 1 or 2, the worst case over every set of that many cables lost at each
        pose (:mod:`cablewec.model.cable_loss`); 0 (default) the intact robot.
    runner : cablewec.evaluation.distribute.Runner, optional
        Where the chunks are computed (:func:`cablewec.evaluation.distribute.runner`: a local pool
        of
        processes, a Dask cluster); None: in this process, whose kernels already use every
        core. The values are the same bytes whichever computes them.

    Returns
    -------
    WecMap
        Values ``(P, 1)`` in the grid's C order (``batch`` None unless ``keep``); the values do
        not depend on ``chunk_size``.
    """
    if grid.pose_names != robot.pose_names:
        raise CablewecError(f"the grid is over {', '.join(grid.pose_names)}, not this robot's "
                            f"pose ({', '.join(robot.pose_names)})", field="grid")
    if keep:
        check_memory(grid.size * KEPT_BYTES_PER_POSE, f"keeping the values of {grid.size} poses",
                     field="grid", hint="use a coarser grid, split it, or keep=False (summary "
                     "only)")
    from cablewec.model.cable_loss import check_lose

    sets = math.comb(robot.m, check_lose(lose, robot.m))
    solver = resolve(solver, grid.size * sets)  # once for the whole map, not per chunk
    t0 = time.perf_counter()

    def compute(start: int, stop: int) -> dict[str, np.ndarray]:
        b = evaluate(robot, grid.pose_chunk(start, stop), query, solver=solver,
                     chunk_size=stop - start, lose=lose)
        out = {"values": b.values, "status": b.status, "solver": b.solver}
        if lose:
            out["lost"] = b.lost
        return out

    summary = BatchSummary()
    worst: list = []

    def on_chunk(a):
        summary.add(a["values"], a["status"], a["solver"])
        if lose:
            from cablewec.model.cable_loss import merge_counts, set_counts

            worst[:] = merge_counts(worst, set_counts(a["lost"]))

    run = run_chunks(grid.size, compute, chunk_size=chunk_size, checkpoint=checkpoint,
                     progress=progress, keep=keep, on_chunk=on_chunk, runner=runner)
    seconds = time.perf_counter() - t0
    batch = None
    if keep:
        a = run.arrays
        batch = WecBatch(values=a["values"], status=a["status"].astype(np.int8),
                         solver=a["solver"].astype(np.int8), poses=grid.poses(),
                         frames=query.frame[None], unit=query.unit, seconds=seconds,
                         lost=a.get("lost"))
    return WecMap(grid=grid, batch=batch, query=query, robot=robot,
                  resumed_chunks=run.resumed_chunks, summary=summary, seconds=seconds,
                  lose=lose, worst_sets=worst if lose else None)
