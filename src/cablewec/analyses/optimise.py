"""Choosing the layout for a task: a seeded, resumable search over a design space (issue 13).

A search starts from a robot and changes what its task's design space
(:class:`~cablewec.model.design.DesignSpace`) names, maximising a
:class:`~cablewec.analyses.layout_score.LayoutScorer` score (the worst margin over the region,
or the capable fraction; with ``lose`` the worst case over the lost cable sets). It runs in
stages, each starting from the best layout so far:

1. **topology** -- which anchor each cable runs to. With at most
   :data:`~cablewec.model.design.MAX_EXHAUSTIVE_TOPOLOGIES` permutations (``m!``) every one is
   evaluated, in lexicographic order (the start's first), in blocks: a layout is first scored
   on a few *hard points* (the worst points of the layouts fully evaluated so far); if that
   upper bound of its score (:meth:`LayoutScorer.bound`) does not beat the best of the blocks
   before, it cannot be the best and is skipped ("pruned"), else it is scored everywhere. The
   result is the exact best over all permutations (ties: the first in that order). With more
   permutations, a seeded search: random permutations, then swaps of two cables from the best.
2. **anchors / attachments** -- each coordinate in its box, searched in ``[0, 1]^d`` by CMA-ES
   (``cma``, from the start layout, step 0.3) or scipy's differential evolution, seeded, each
   generation a batch, within ``budget`` evaluations.
3. **t_max** -- the layout is searched with every cable's ``t_max`` at the top of the range (the
   largest motor); then the smallest ``t_max`` in the range for which the task passes (its
   verdict, ``required_fraction``) is found by bisection to :data:`T_MAX_RTOL` (the WEC cannot
   decrease as ``t_max`` grows: the LP's feasible set grows). ``t_max`` alone is sized exactly
   so; with geometry it is sized for the geometry found at the top of the range.

Every batch is a list of candidates evaluated independently (in order, on a
:class:`cablewec.evaluation.distribute` runner if given: local processes or a Dask cluster, the same
numbers whichever way), and with a checkpoint each finished batch is saved, so an interrupted
search resumed with the same inputs replays the same candidates and ends with the same result.
The best layout and the start are checked in full by :func:`cablewec.analyses.check.check`: the
numbers the result reports are those checks'.
"""

from __future__ import annotations

import dataclasses
import enum
import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from cablewec._base.extras import require
from cablewec._base.views import provided
from cablewec.analyses.check import CheckResult, check, region_poses
from cablewec.analyses.layout_score import LayoutScorer, Score
from cablewec.model.design import MAX_EXHAUSTIVE_TOPOLOGIES, DesignSpace
from cablewec.model.robot import Robot
from cablewec.model.task import Task

#: Topologies per batch of the exhaustive search: the first, doubling up to the largest (a
#: batch prunes against the best of the batches before it).
TOPOLOGY_FIRST_BLOCK = 16
TOPOLOGY_BLOCK = 720
#: Hard points a topology is first scored on, then a spread sample of others.
HARD_POINTS = 12
SAMPLE_POINTS = 64
#: Relative precision of the smallest t_max.
T_MAX_RTOL = 1e-6
#: CMA-ES's initial step in the unit box.
CMA_SIGMA0 = 0.3
#: Candidate-points from which the command line scores candidates in a pool of processes.
POOL_MIN_WORK = 2_000_000
#: Differential evolution's population per coordinate.
DE_POPULATION = 10


class OptimiseStatus(enum.Enum):
    """How a search ended."""

    IMPROVED = "improved"            #: a layout better than the start was found
    NOT_IMPROVED = "not_improved"    #: the start layout is the best found


@dataclass(frozen=True)
class Candidate:
    """One layout: anchor order, unit coordinates, common t_max (None: the robot's)."""

    order: tuple[int, ...]
    u: tuple[float, ...]
    t_max: float | None = None


def build(base: Robot, space: DesignSpace, c: Candidate) -> Robot:
    """The robot of candidate ``c`` (``base``: the start robot)."""
    r = base.with_anchor_order(c.order) if c.order != tuple(range(base.m)) else base
    r = space.decode(r, np.array(c.u)) if space.dimension else r
    if c.t_max is not None:
        r = r.with_tension(t_max=np.full(r.m, c.t_max))
    return r


def _evaluate(args) -> list[Score]:
    """Score a list of candidates (a task of a batch: picklable, runs anywhere); with
    ``stages`` each is evaluated stage by stage and skipped once it cannot beat ``best``."""
    scorer, base, space, cands, stages, best = args
    out = []
    for c in cands:
        r = build(base, space, c)
        out.append(scorer.score(r) if stages is None else scorer.staged(r, stages, best))
    return out


def pruning_stages(N: int, hard, seed: int = 0) -> list[np.ndarray]:
    """The stages of a pruned evaluation over ``N`` points: the hard points, then a spread
    sample of :data:`SAMPLE_POINTS` others (seeded), then the rest (each sorted)."""
    hard = np.unique(np.asarray(hard, dtype=np.int64))
    rest = np.setdiff1d(np.arange(N), hard)
    if rest.size <= 2 * SAMPLE_POINTS:
        return [hard, rest]
    rng = np.random.default_rng(seed)
    sample = np.sort(rng.choice(rest, size=SAMPLE_POINTS, replace=False))
    return [hard, sample, np.setdiff1d(rest, sample)]


@dataclass(frozen=True, eq=False)
class OptimiseResult:
    """A finished search (:func:`optimise`).

    Attributes
    ----------
    task : Task
    space : DesignSpace
    start, best : Robot
    start_check, best_check : CheckResult
        The full checks of both layouts (what is reported).
    best_candidate : Candidate
    status : OptimiseStatus
    history : dict of str to ndarray
        One row per evaluation (see :meth:`columns`).
    topologies : dict
        ``count``, ``exhaustive``, ``evaluated`` (all points), ``pruned``.
    t_max_sizing : dict or None
        ``status`` ("sized", "lowest_passes", "range_too_small"), ``t_max``, ``evaluations``.
    seconds : float
    """

    task: Task
    space: DesignSpace
    start: Robot
    best: Robot
    start_check: CheckResult
    best_check: CheckResult
    best_candidate: Candidate
    status: OptimiseStatus
    history: dict
    topologies: dict | None
    t_max_sizing: dict | None
    start_score: float
    best_score: float
    resumed_batches: int = 0
    ran_on: dict = field(default_factory=lambda: {"kind": "serial", "workers": 1})
    seconds: float = field(default=0.0, compare=False)

    @property
    def evaluations(self) -> int:
        return int(self.history["eval"].size)

    def _layout(self, robot: Robot, res: CheckResult, score: float) -> dict:
        d = res.to_dict()
        worst = float(np.min(res.worst_margin))
        return {"score": score, "worst_margin": worst if math.isfinite(worst) else None,
                "capable_fraction": res.capable_fraction, "verdict": res.verdict,
                "capable_measure": d["capable_measure"], "requirements": d["requirements"],
                "anchors": robot.anchors.tolist(), "attachments": robot.attachments.tolist(),
                "t_max": robot.t_max.tolist()}

    def to_dict(self) -> dict:
        c = self.best_candidate
        best = self._layout(self.best, self.best_check, self.best_score)
        best["anchor_order"] = [i + 1 for i in c.order]
        return {"task": self.task.name, "robot": self.start.name, "status": self.status.value,
                "vary": list(self.space.vary), "objective": self.space.objective,
                "lose": self.space.lose, "method": self.space.method, "seed": self.space.seed,
                "budget": self.space.budget, "evaluations": self.evaluations,
                "pruned": int(np.sum(self.history["complete"] == 0)),
                "topologies": self.topologies, "t_max_sizing": self.t_max_sizing,
                "start": self._layout(self.start, self.start_check, self.start_score),
                "best": best, "resumed_batches": self.resumed_batches, "ran_on": self.ran_on,
                "seconds": float(self.seconds)}

    def columns(self) -> dict[str, np.ndarray]:
        """The history: ``eval``, ``stage``, ``anchor_order`` (1-based), the free coordinates
        (m, named ``a3_x`` / ``b1_z``), ``t_max``, ``score`` (an upper bound where
        ``complete`` is 0: the layout was pruned), ``worst_margin``, ``capable_fraction``,
        ``infeasible_points``, ``complete``, ``best_score`` (the best so far)."""
        return dict(self.history)

    def to_xarray(self, *, labels: bool = True):
        """The history as a Dataset over ``evaluation``
        (:func:`cablewec.io.labelled.history_dataset`)."""
        history_dataset = provided("history_dataset")

        return history_dataset(self, labels=labels)

    def to_pandas(self):
        """The history as a DataFrame, one row per evaluation (index ``evaluation``; the
        columns of ``BEST.history.csv``, ``stage`` a categorical)."""
        frame = provided("frame")

        return frame(self.to_xarray())

    def plot(self, which: str = "convergence"):
        """The figure ``cablewec optimise`` writes: ``"convergence"`` (``BEST.convergence.png``,
        :func:`cablewec.plots.optimise.draw_convergence`) or ``"compare"``
        (``BEST.compare.png``: the start's check figure beside the best's)."""
        from cablewec._base.errors import CablewecError
        make_figure = provided("make_figure")
        draw_convergence, draw_start_vs_best = provided("draw_convergence", "draw_start_vs_best")

        if which == "convergence":
            return make_figure(lambda fig: draw_convergence(fig, self), (8.0, 4.6))
        if which == "compare":
            return make_figure(lambda fig: draw_start_vs_best(fig, self),
                               (11.0, 5.4 if self.start.planar else 9.0))
        raise CablewecError(f"which figure: \"convergence\" or \"compare\", got {which!r}",
                            field="which")

    def meta(self) -> dict:
        return {"analysis": "optimise", "task": self.task.to_dict(),
                "robot": self.start.to_dict(), "vary": list(self.space.vary),
                "objective": self.space.objective, "lose": self.space.lose,
                "method": self.space.method, "seed": self.space.seed,
                "budget": self.space.budget}


#: The fields of a Score, each one array of a checkpointed batch.
SCORE_FIELDS = tuple(f.name for f in dataclasses.fields(Score))
#: The stages of a search, in order (the history's ``stage``).
STAGES = ("start", "topology", "layout", "t_max")


class _Search:
    """The state of a search: history, best, batches (checkpointed)."""

    def __init__(self, scorer, base, space, runner, checkpoint, progress, total_evals):
        self.scorer, self.base, self.space = scorer, base, space
        self.runner, self.checkpoint, self.progress = runner, checkpoint, progress
        self.total = total_evals
        self.rows: list[tuple] = []
        self.best: Candidate | None = None
        self.best_score = -math.inf
        self.batch = 0
        self.resumed = 0

    # -- one batch -------------------------------------------------------------------------
    def _key(self, cands: list[Candidate]) -> np.ndarray:
        d = self.space.dimension
        return np.array([[*c.order, *c.u, np.nan if c.t_max is None else c.t_max]
                         for c in cands], dtype=float).reshape(len(cands), self.base.m + d + 1)

    def run(self, stage: str, cands: list[Candidate], hard=None) -> list[Score]:
        """Evaluate a batch (pruning against the best before it when ``hard`` points are
        given: :func:`pruning_stages`)."""
        key = self._key(cands)
        got = None
        if self.checkpoint is not None:
            got = self.checkpoint.load(self.batch, len(cands))
            if got is not None and not np.array_equal(got["key"], key, equal_nan=True):
                got = None
        if got is not None:
            self.resumed += 1
            scores = [Score(**{n: got[n][i].item() for n in SCORE_FIELDS})
                      for i in range(len(cands))]
        else:
            scores = self._compute(cands, hard)
            if self.checkpoint is not None:
                self.checkpoint.save(self.batch, {"key": key, **{
                    n: np.array([getattr(sc, n) for sc in scores]) for n in SCORE_FIELDS}})
        self.batch += 1
        for c, s in zip(cands, scores, strict=True):
            if s.complete and s.score > self.best_score:
                self.best, self.best_score = c, s.score
            self.rows.append((stage, c, s, self.best_score))
        if self.progress is not None:
            self.progress(min(len(self.rows), self.total), self.total)
        return scores

    def _compute(self, cands, hard) -> list[Score]:
        stages = None if hard is None else pruning_stages(self.scorer.N, hard, self.space.seed)
        args = (self.scorer, self.base, self.space)
        workers = 1 if self.runner is None else max(1, int(getattr(self.runner, "workers", 1)))
        parts = max(1, min(len(cands), workers * 4 if workers > 1 else 1))
        bounds = np.linspace(0, len(cands), parts + 1).astype(int)
        tasks = [(*args, cands[a:b], stages, self.best_score)
                 for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]
        results = (map(_evaluate, tasks) if self.runner is None
                   else self.runner.map(_evaluate, tasks))
        return [s for part in results for s in part]

    # -- the history -----------------------------------------------------------------------
    def history(self, robot: Robot) -> dict[str, np.ndarray]:
        space = self.space
        names = space.coordinate_names(robot)
        rows = self.rows
        x = space.coordinates(np.array([r[1].u for r in rows], dtype=float)
                              .reshape(len(rows), space.dimension))
        cols: dict[str, np.ndarray] = {
            "eval": np.arange(len(rows)),
            "stage": np.array([r[0] for r in rows], dtype=str),
            "anchor_order": np.array([" ".join(str(i + 1) for i in r[1].order) for r in rows],
                                     dtype=str)}
        for j, n in enumerate(names):
            cols[n] = x[:, j]
        cols["t_max"] = np.array([np.nan if r[1].t_max is None else r[1].t_max for r in rows])
        cols["score"] = np.array([r[2].score for r in rows])
        cols["worst_margin"] = np.array([r[2].worst_margin for r in rows])
        cols["capable_fraction"] = np.array([r[2].capable_fraction for r in rows])
        cols["infeasible_points"] = np.array([r[2].infeasible for r in rows], dtype=np.int64)
        cols["complete"] = np.array([int(r[2].complete) for r in rows], dtype=np.int8)
        cols["best_score"] = np.array([r[3] for r in rows])
        return cols


# -- the stages ----------------------------------------------------------------------------------
def _topology_exhaustive(s: _Search, start: Candidate, start_worst: int) -> dict:
    m = s.base.m
    hard: list[int] = [start_worst]
    perms = itertools.permutations(range(m))
    next(perms)  # the identity: the start, evaluated already
    count = math.factorial(m)
    full = 1
    size = TOPOLOGY_FIRST_BLOCK
    while True:
        block = [Candidate(p, start.u, start.t_max) for p in itertools.islice(perms, size)]
        size = min(TOPOLOGY_BLOCK, 2 * size)
        if not block:
            break
        used = hard[-HARD_POINTS:]
        scores = s.run("topology", block, hard=used)
        for sc in scores:
            full += sc.complete
            # the worst point of a layout scored past the hard points is a new hard point
            if sc.points > len(used) and sc.worst_point not in hard:
                hard.append(sc.worst_point)
    return {"count": count, "exhaustive": True, "evaluated": full, "pruned": count - full}


def _topology_search(s: _Search, start: Candidate, rng: np.random.Generator) -> dict:
    m, budget = s.base.m, s.space.budget
    first = [Candidate(tuple(int(i) for i in rng.permutation(m)), start.u, start.t_max)
             for _ in range(max(1, budget // 2))]
    s.run("topology", first)
    left = budget - len(first)
    while left > 0:
        best = list(s.best.order)
        swaps = [(i, j) for i in range(m) for j in range(i + 1, m)]
        rng.shuffle(swaps)
        batch = []
        for i, j in swaps[:min(left, len(swaps))]:
            o = best.copy()
            o[i], o[j] = o[j], o[i]
            batch.append(Candidate(tuple(o), s.best.u, s.best.t_max))
        before = s.best_score
        s.run("topology", batch)
        left -= len(batch)
        if s.best_score <= before:
            break
    return {"count": math.factorial(m), "exhaustive": False,
            "evaluated": sum(1 for r in s.rows if r[0] == "topology"), "pruned": 0}


def _continuous(s: _Search, rng: np.random.Generator) -> None:
    space, d = s.space, s.space.dimension
    start = s.best
    x0 = np.array(start.u, dtype=float)
    budget = space.budget

    def batch(U) -> np.ndarray:
        cands = [Candidate(start.order, tuple(float(v) for v in np.clip(u, 0.0, 1.0)),
                           start.t_max) for u in U]
        return np.array([-sc.score for sc in s.run("layout", cands)])

    if space.method == "de" or d == 1:
        _de(batch, d, x0, DE_POPULATION, budget, int(rng.integers(2**31)))
        return
    cma = require("cma", "the CMA-ES search (method = \"cma\"; method = \"de\" needs no extra)")
    es = cma.CMAEvolutionStrategy(x0, CMA_SIGMA0,
                                  {"bounds": [0.0, 1.0], "seed": int(rng.integers(1, 2**31)),
                                   "maxfevals": budget, "verbose": -9})
    used = 0
    while not es.stop() and used < budget:
        X = es.ask()
        X = X[:budget - used] if len(X) > budget - used else X
        f = batch(np.array(X))
        used += len(X)
        if len(X) < es.popsize:
            break
        es.tell(X, f.tolist())


def _de(batch, d, x0, pop, budget, seed) -> None:
    """scipy's differential evolution, each generation one batch, stopped before a generation
    would take it past ``budget`` evaluations."""
    from scipy.optimize import differential_evolution

    pop = min(pop, budget // (2 * d))  # the first population and generation fit the budget
    size = pop * d
    used = 0

    def vec(x):
        nonlocal used
        used += np.asarray(x).shape[1]
        return batch(np.atleast_2d(np.asarray(x).T))

    def enough(*_args, **_kw) -> bool:
        return used + size > budget

    if size < 5:  # scipy's smallest population: the budget is too small for a search
        return
    differential_evolution(vec, [(0.0, 1.0)] * d, popsize=pop, maxiter=10**6, seed=seed,
                           polish=False, tol=0.0, atol=0.0, x0=x0, updating="deferred",
                           vectorized=True, callback=enough)


def _passes(s: _Search, sc: Score) -> bool:
    return sc.complete and sc.capable_fraction >= s.scorer.task.required_fraction


def _size_t_max(s: _Search) -> dict:
    lo, hi = s.space.t_max_range
    best = s.best
    evals = 0

    def at(t: float) -> bool:
        nonlocal evals
        evals += 1
        (sc,) = s.run("t_max", [Candidate(best.order, best.u, float(t))])
        return _passes(s, sc)

    if at(lo):
        return {"status": "lowest_passes", "t_max": lo, "evaluations": evals}
    if not at(hi):
        return {"status": "range_too_small", "t_max": None, "evaluations": evals}
    a, b = lo, hi  # fails at a, passes at b
    while b - a > T_MAX_RTOL * b:
        mid = 0.5 * (a + b)
        if at(mid):
            b = mid
        else:
            a = mid
    return {"status": "sized", "t_max": b, "evaluations": evals}


def expected_evaluations(robot: Robot, space: DesignSpace) -> int:
    """An upper bound of a search's evaluations (for progress and the checkpoint)."""
    n = 1
    if "topology" in space.vary:
        f = math.factorial(robot.m)
        n += f if f <= MAX_EXHAUSTIVE_TOPOLOGIES else 2 * space.budget
    if space.dimension:
        n += space.budget + 64
    if "t_max" in space.vary:
        lo, hi = space.t_max_range
        n += 2 + max(0, math.ceil(math.log2(max(1.0, (hi - lo) / (T_MAX_RTOL * lo))))) + 1
    return n


def default_workers(robot: Robot, task: Task, space: DesignSpace) -> int:
    """Processes the command line scores candidates in by default: one per core for a search of
    at least :data:`POOL_MIN_WORK` candidate-points (a pool takes seconds to start, which only a
    large search repays: docs/performance.md), else 1 (this process)."""
    import os

    reg = task.region
    points = (math.prod(n for *_, n in reg.grid) if reg.grid else 0) + (
        0 if reg.poses is None else 1000)
    work = expected_evaluations(robot, space) * points * reg.orientations.shape[0]
    cores = os.cpu_count() or 1
    return cores if cores > 1 and work >= POOL_MIN_WORK else 1


def optimise(robot: Robot, task: Task, space: DesignSpace, *, runner=None,
             checkpoint=None, progress: Callable[[int, int], None] | None = None,
             solver: str = "auto") -> OptimiseResult:
    """Search the layout of ``robot`` for ``task`` within ``space``.

    Parameters
    ----------
    robot : Robot
        The start layout.
    task : Task
    space : DesignSpace
        From ``task.design.resolve(robot)`` (:mod:`cablewec.model.design`), maybe overridden.
    runner : cablewec.evaluation.distribute.Runner, optional
        Where batches run (default: in this process).
    checkpoint : cablewec.evaluation.runs.Checkpoint, optional
        Finished batches are saved to / replayed from it.
    progress : callable(done, total), optional
    solver : {"auto", "engine", "highs"}
        For requirements with listed directions, decided once for the whole search.

    Returns
    -------
    OptimiseResult
    """
    from cablewec.analyses.check import check_requirement
    from cablewec.model.cable_loss import check_lose
    from cablewec.solvers.choice import check_solver, resolve

    t0 = time.perf_counter()
    check_solver(solver)
    task.check_robot(robot)
    lose = check_lose(space.lose, robot.m)
    for req in task.requirements:
        check_requirement(robot, req, source=task.source)
    region = region_poses(robot, task)
    total = expected_evaluations(robot, space)
    lps = total * region.size * region.poses.shape[1] * max(1, math.comb(robot.m, lose))
    scorer = LayoutScorer(task, region.poses, objective=space.objective, lose=lose,
                          solver=resolve(solver, lps))
    base = robot
    if "t_max" in space.vary:
        base = robot.with_tension(t_max=np.full(robot.m, space.t_max_range[1]))
    s = _Search(scorer, base, space, runner, checkpoint, progress, total)
    rng = np.random.default_rng(space.seed)
    start = Candidate(tuple(range(robot.m)), tuple(float(v) for v in space.encode(robot)))
    if "t_max" in space.vary:
        start = Candidate(start.order, start.u, float(space.t_max_range[1]))
    (first,) = s.run("start", [start])
    topo = None
    if "topology" in space.vary:
        if math.factorial(robot.m) <= MAX_EXHAUSTIVE_TOPOLOGIES:
            topo = _topology_exhaustive(s, start, first.worst_point)
        else:
            topo = _topology_search(s, start, rng)
    if space.dimension:
        _continuous(s, rng)
    sizing = _size_t_max(s) if "t_max" in space.vary else None
    if progress is not None:
        progress(total, total)  # the search is done (the total was an upper bound)
    best_c = s.best
    if sizing is not None and sizing["t_max"] is not None:
        best_c = Candidate(best_c.order, best_c.u, sizing["t_max"])
    best = robot
    if best_c != start or "t_max" in space.vary:
        best = dataclasses.replace(build(base, space, best_c),
                                   name=f"{robot.name or 'robot'}, optimised for {task.name}")
    start_check = check(robot, task, lose=lose, solver=scorer.solver)
    best_check = check(best, task, lose=lose, solver=scorer.solver)
    start_score = scorer._score(start_check.worst_margin, True).score
    best_score = scorer._score(best_check.worst_margin, True).score
    improved = best_score > start_score or (
        sizing is not None and sizing["t_max"] is not None
        and sizing["t_max"] < float(np.max(robot.t_max)) and best_check.verdict == "pass")
    return OptimiseResult(
        task=task, space=space, start=robot, best=best, start_check=start_check,
        best_check=best_check, best_candidate=best_c,
        status=OptimiseStatus.IMPROVED if improved else OptimiseStatus.NOT_IMPROVED,
        history=s.history(robot), topologies=topo, t_max_sizing=sizing,
        start_score=start_score, best_score=best_score, resumed_batches=s.resumed,
        ran_on={"kind": getattr(runner, "kind", "serial"),
                "workers": int(getattr(runner, "workers", 1))},
        seconds=time.perf_counter() - t0)
