"""Public entry points: the WEC at one pose (:func:`wec`) and over poses x directions
(:func:`evaluate`), with the solver chosen by name.

``solver="highs"`` runs the reference (:mod:`cablewec.solvers.highs`), one HiGHS LP per pose
and direction. ``solver="engine"`` runs the exact engine (:mod:`cablewec.solvers.engine`), which
hands any case it cannot answer exactly to HiGHS and marks it (``WecBatch.solver``).
``solver="auto"`` (the default) is the engine, except that a small job goes to HiGHS whole
(:mod:`cablewec.solvers.choice`).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from cablewec._base import arguments
from cablewec._base.errors import CablewecError
from cablewec._base.exact import exact_matvec
from cablewec.evaluation.result import (
    BY_HIGHS,
    OPTIMAL,
    SOLVERS,
    STATUSES,
    WecBatch,
    WecResult,
    worst_of,
)
from cablewec.model.cable_loss import check_lose, lost_sets, query_without, without_cables
from cablewec.model.direction import check_frames, frames_from_directions
from cablewec.model.pose import as_poses, pose_to_degrees
from cablewec.model.query import Query, frame_rows
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import structure_rank, wrench_matrix
from cablewec.solvers.choice import check_solver, resolve
from cablewec.solvers.highs import reference_batch

#: Poses per chunk in :func:`evaluate`: bounds memory whatever the number of poses.
DEFAULT_CHUNK = 65536


def _check_query(robot: Robot, query: Query) -> None:
    """Refuse a query built for another robot (other n or m)."""
    if query.frame.shape != (robot.n, robot.n) or query.t_min.shape != (robot.m,):
        raise CablewecError(f"the query was built for another robot (n={query.frame.shape[0]}, "
                            f"m={query.t_min.shape[0]}); this one has n={robot.n}, m={robot.m}: "
                            f"build it with make_query(robot, ...)", field="query")


def frames_for(robot: Robot, query: Query, directions) -> np.ndarray:
    """Direction frames ``(D, n, n)``: the query's own, or validated ones from ``directions``."""
    if directions is None:
        return query.frame[None]
    arr = arguments.floats(directions, "directions")
    if arr.ndim == 3:
        return check_frames(robot, arr, label="directions")
    return frames_from_directions(robot, arr)


def evaluate(robot: Robot, poses, query: Query, *, directions=None, solver: str = "auto",
             tensions: bool = False, chunk_size: int = DEFAULT_CHUNK,
             progress: Callable[[int, int], None] | None = None, lose: int = 0) -> WecBatch:
    """The WEC of ``query`` at every pose and along every direction.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim)
        Poses, angles in radians. A single pose is a batch of one.
    query : Query
        The query (Eq. 7). Its own direction is used unless ``directions`` is given.
    directions : array_like, optional
        Directions ``(D, dim)`` (planar: or angles in radians ``(D,)``), or frames ``(D, n, n)``.
        Each direction's frame is completed by the rule of :mod:`cablewec.model.direction`.
    solver : {"auto", "engine", "highs"}
        Who answers (:mod:`cablewec.solvers.choice`); ``"auto"`` decides once for the whole
        batch, by its size.
    tensions : bool
        Also return the optimal tensions ``(P, D, m)``.
    chunk_size : int
        Poses per chunk; memory stays bounded by it.
    progress : callable(done, total), optional
        Called after each chunk with the number of poses done.
    lose : int
        Cable failure: 0 (default) the intact robot; 1 or 2, the worst case over every set of
        that many cables lost (:mod:`cablewec.model.cable_loss`), its cables in ``lost``.

    Returns
    -------
    WecBatch
        values ``(P, D)``, status ``(P, D)``, solver ``(P, D)``; with ``lose``, ``lost``
        ``(P, D, lose)``.
    """
    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    arguments.instance(query, Query, "query", "cablewec.make_query(robot, ...)")
    check_solver(solver)
    _check_query(robot, query)
    arguments.boolean(tensions, "tensions")
    chunk_size = max(1, arguments.integer(chunk_size, "chunk_size"))
    arguments.callback(progress)
    if check_lose(lose, robot.m):
        return evaluate_lost(robot, poses, query, lose=lose, directions=directions,
                             solver=solver, tensions=tensions, chunk_size=chunk_size,
                             progress=progress)
    t0 = time.perf_counter()
    poses = as_poses(robot, poses)
    frames = frames_for(robot, query, directions)
    P, D, m = poses.shape[0], frames.shape[0], robot.m
    solver = resolve(solver, P * D)
    values = np.empty((P, D))
    status = np.empty((P, D), dtype=np.int8)
    who = np.empty((P, D), dtype=np.int8)
    tens = np.empty((P, D, m)) if tensions else None
    if solver == "engine":
        from cablewec.solvers.engine import solve_poses
    for start in range(0, P, chunk_size):
        stop = min(P, start + chunk_size)
        if solver == "highs":
            W = wrench_matrix(robot, poses[start:stop], extra_wrench=query.extra_wrench,
                              strict=False)
            v, s, t = reference_batch(W, frames, query, want_tensions=tensions)
            w = np.full(s.shape, BY_HIGHS, dtype=np.int8)
        else:
            # the engine builds W in compiled code (wrench_matrix for the cases it hands over)
            v, s, w, t = solve_poses(robot, poses[start:stop], frames, query,
                                     want_tensions=tensions)
        values[start:stop], status[start:stop], who[start:stop] = v, s, w
        if tensions:
            tens[start:stop] = t
        if progress is not None:
            progress(stop, P)
    values[status != OPTIMAL] = np.nan
    return WecBatch(values=values, status=status, solver=who, poses=poses, frames=frames,
                    unit=query.unit, tensions=tens, seconds=time.perf_counter() - t0)


def wec(robot: Robot, pose, query: Query, *, solver: str = "auto", lose: int = 0) -> WecResult:
    """The WEC (Eq. 7) at one pose, with the tensions that achieve it.

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (pose_dim,) or (1, pose_dim)
        Angles in radians (use :func:`cablewec.model.pose.parse_pose` for degrees).
    query : Query
    solver : {"auto", "engine", "highs"}
        ``"auto"`` is HiGHS here (one LP is a small job, :mod:`cablewec.solvers.choice`).
    lose : int
        Cable failure (:mod:`cablewec.model.cable_loss`): 0 (default) the intact robot; 1 or 2, the
        smallest WEC over every set of that many cables lost (or ``infeasible`` where a set
        makes the query infeasible), the set in ``lost``; a lost cable's tension is 0.

    Raises
    ------
    InvalidPoseError
        If a cable has zero length at the pose.

    Examples
    --------
    >>> from cablewec.model.robot import Robot
    >>> from cablewec.model.query import make_query
    >>> r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1], [0, -1]],
    ...           attachments=[[0, 0]] * 4, t_min=0, t_max=10)
    >>> q = make_query(r, direction="+x", free=["t"])
    >>> round(wec(r, [0, 0, 0], q, solver="highs").value, 9)
    10.0
    """
    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    arguments.instance(query, Query, "query", "cablewec.make_query(robot, ...)")
    check_solver(solver)
    _check_query(robot, query)
    poses = as_poses(robot, pose)
    if poses.shape[0] != 1:
        raise CablewecError("wec() takes one pose; use evaluate() for a batch", field="pose")
    W = wrench_matrix(robot, poses, extra_wrench=query.extra_wrench, strict=True)
    batch = evaluate(robot, poses, query, solver=solver, tensions=True, lose=lose)
    lost = None if batch.lost is None else tuple(int(c) for c in batch.lost[0, 0])
    S = W[:, :, :-1]
    if lost:
        S = np.delete(S, np.asarray(lost) - 1, axis=2)
    st = STATUSES[int(batch.status[0, 0])]
    tau = batch.tensions[0, 0] if st == STATUSES[OPTIMAL] else None
    wrench = comps = None
    value = None
    if tau is not None:
        wrench = exact_matvec(W[0], np.append(tau, 1.0))
        comps = exact_matvec(frame_rows(W, query)[0], np.append(tau, 1.0))
        value = float(batch.values[0, 0])
    return WecResult(status=st, value=value, tensions=tau, wrench=wrench, components=comps,
                     objective=query.objective, unit=query.unit, names=query.names,
                     pose=pose_to_degrees(robot, poses)[0],
                     rank=int(structure_rank(S)[0]), n=robot.n, m=robot.m,
                     solver=SOLVERS[int(batch.solver[0, 0])], query=query.to_dict(),
                     robot=robot, query_object=query, lost=lost)


def evaluate_lost(robot: Robot, poses, query: Query, *, lose: int, directions=None,
                  solver: str = "auto", tensions: bool = False, chunk_size: int | None = None,
                  progress: Callable[[int, int], None] | None = None) -> WecBatch:
    """:func:`evaluate` with any ``lose`` cables lost: the worst case over every lost
    set at each pose and direction.

    Parameters are those of :func:`cablewec.evaluation.evaluate` (poses ``(P, pose_dim)`` in
    radians);
    ``solver="auto"`` decides once for all the sets' LPs (``P * D * C(m, lose)``).

    Returns
    -------
    WecBatch
        ``values`` / ``status`` / ``solver`` ``(P, D)`` of the worst case and ``lost``
        ``(P, D, lose)``, its cables (1-based); ``tensions`` ``(P, D, m)`` with 0 on the lost
        cables.
    """
    sets = lost_sets(robot.m, lose)
    poses = as_poses(robot, poses)
    frames = frames_for(robot, query, directions)
    P, D, S = poses.shape[0], frames.shape[0], sets.shape[0]
    solver = resolve(solver, P * D * S)
    vals = np.empty((S, P, D))
    stat = np.empty((S, P, D), dtype=np.int8)
    who = np.empty((S, P, D), dtype=np.int8)
    tens = np.zeros((S, P, D, robot.m)) if tensions else None
    seconds = 0.0
    for s, lost in enumerate(sets):
        cb = None if progress is None else (lambda done, total, s=s: progress(s * P + done, S * P))
        b = evaluate(without_cables(robot, lost), poses, query_without(query, lost),
                     directions=frames, solver=solver, tensions=tensions,
                     chunk_size=DEFAULT_CHUNK if chunk_size is None else chunk_size,
                     progress=cb)
        vals[s], stat[s], who[s] = b.values, b.status, b.solver
        seconds += b.seconds
        if tensions:
            keep = np.setdiff1d(np.arange(robot.m), lost)
            tens[s][..., keep] = b.tensions
    value, status, idx = worst_of(vals, stat)
    pick = idx[None]
    solver_codes = np.take_along_axis(who, pick, axis=0)[0]
    chosen = None
    if tensions:
        chosen = np.take_along_axis(tens, pick[..., None], axis=0)[0]
        chosen[status != OPTIMAL] = np.nan
    return WecBatch(values=value, status=status, solver=solver_codes, poses=poses,
                    frames=frames, unit=query.unit, tensions=chosen, seconds=seconds,
                    lost=sets[idx] + 1)
