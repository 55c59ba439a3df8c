"""How good a layout is for a task: the score a layout search maximises.

For a candidate robot, each point ``i`` of the task's region has, per requirement ``r``, the
value :func:`cablewec.analyses.check.requirement_values` checks (the smallest WEC over the
requirement's directions, the worst over the orientations and, with ``lose``, over the lost
sets), and its relative margin ``(value - min) / |min|`` (the margin itself when ``min`` is 0);
the point's margin is the smallest over the requirements, ``-inf`` where one is not optimal
(infeasible there). From those margins ``mu_i``:

* objective ``margin``: the worst margin ``min_i mu_i`` -- the layout meets the task everywhere
  iff it is >= 0. Where some point is infeasible that is ``-inf``, and layouts are ranked by
  the fraction ``phi`` of infeasible points instead: the score is
  ``-PENALTY * (1 + phi)``, below every feasible layout's score (margins are clipped at
  ``-PENALTY``);
* objective ``capable``: the capable fraction (points with ``mu_i >= 0``) plus a tie-breaker of
  at most ``TIE_WEIGHT`` that grows with the mean clipped margin, so that a search can move
  across layouts of equal capable fraction.

:meth:`LayoutScorer.bound` gives, from a subset of the points, an upper bound of the score over
all of them (a minimum over more points can only be smaller; an infeasible or incapable point
stays so), which lets an exhaustive search skip a layout without evaluating it everywhere and
still return the exact best.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cablewec.evaluation.result import OPTIMAL, worst_of
from cablewec.model.robot import Robot
from cablewec.model.task import Task

#: Margins are clipped below at -PENALTY; an infeasible layout scores -PENALTY (1 + phi).
PENALTY = 10.0
#: The largest share of the ``capable`` score given to the mean margin (a tie-breaker).
TIE_WEIGHT = 1e-3


@dataclass(frozen=True)
class Score:
    """A layout's score over (some of) the region's points.

    Attributes
    ----------
    score : float
        What the search maximises (see the module docstring).
    worst_margin : float
        ``min_i mu_i`` (relative; ``-inf`` where a point is infeasible).
    capable_fraction : float
        Over the points evaluated.
    infeasible : int
        Points where some requirement is not optimal.
    worst_point : int
        The point of the worst margin (index into the region's points).
    points : int
        Points evaluated (all of them unless the score is a bound).
    complete : bool
        False if the layout was evaluated on a subset only: then ``score`` is an upper bound.
    """

    score: float
    worst_margin: float
    capable_fraction: float
    infeasible: int
    worst_point: int
    points: int
    complete: bool = True


class LayoutScorer:
    """Scores layouts for one task (region poses and requirements prepared once).

    Parameters
    ----------
    task : Task
    poses : ndarray, shape (N, O, pose_dim)
        The region's points at each orientation (:func:`cablewec.analyses.check.region_poses`).
    objective : {"margin", "capable"}
    lose : int
    solver : {"engine", "highs"}
        Who answers listed directions (decided once for the whole search).
    """

    def __init__(self, task: Task, poses: np.ndarray, *, objective: str, lose: int = 0,
                 solver: str = "engine"):
        self.task, self.poses = task, poses
        self.objective, self.lose, self.solver = objective, int(lose), solver
        self.N, self.O = poses.shape[:2]

    def margins(self, robot: Robot, points=None) -> np.ndarray:
        """``mu`` ``(len(points),)`` (all points by default): the smallest relative margin over
        the requirements at each point, worst over the orientations; ``-inf`` where a
        requirement is not optimal."""
        from cablewec.analyses.check import requirement_values

        idx = np.arange(self.N) if points is None else np.asarray(points, dtype=np.int64)
        flat = self.poses[idx].reshape(idx.size * self.O, -1)
        mu = np.full(idx.size, np.inf)
        for req in self.task.requirements:
            v, st, *_ = requirement_values(robot, req, flat, lose=self.lose, solver=self.solver)
            v, st, _ = worst_of(v.reshape(idx.size, self.O).T, st.reshape(idx.size, self.O).T)
            m = req.minimum
            rel = (v - m) / abs(m) if m != 0 else v - m
            mu = np.minimum(mu, np.where(st == OPTIMAL, rel, -np.inf))
        return mu

    def _score(self, mu: np.ndarray, complete: bool) -> Score:
        bad = ~np.isfinite(mu)
        n_bad = int(np.sum(bad))
        worst = int(np.argmin(mu)) if mu.size else 0
        capable = mu >= 0
        frac_cap = float(np.mean(capable)) if mu.size else 0.0
        clipped = np.maximum(np.where(bad, -PENALTY, mu), -PENALTY)
        if self.objective == "margin":
            # (a bound too: all points have at least these infeasible, a minimum <= this one)
            score = (float(np.min(clipped)) if n_bad == 0
                     else -PENALTY * (1.0 + n_bad / self.N))
        else:
            tie = TIE_WEIGHT * 0.5 * (1.0 + np.tanh(float(np.mean(np.minimum(clipped, 1.0)))))
            if complete:
                score = frac_cap + tie
            else:  # the points not evaluated may all be capable; the tie-breaker <= TIE_WEIGHT
                score = (self.N - int(np.sum(~capable))) / self.N + TIE_WEIGHT
        return Score(score=score, worst_margin=float(np.min(mu)) if mu.size else np.inf,
                     capable_fraction=frac_cap, infeasible=n_bad, worst_point=worst,
                     points=int(mu.size), complete=complete)

    def score(self, robot: Robot) -> Score:
        """The score over every point of the region."""
        return self._score(self.margins(robot), True)

    def bound(self, robot: Robot, points) -> tuple[Score, np.ndarray]:
        """An upper bound of :meth:`score` from ``points`` only, and their margins."""
        points = np.asarray(points, dtype=np.int64)
        mu = self.margins(robot, points)
        return self._at(self._score(mu, False), points), mu

    @staticmethod
    def _at(s: Score, points: np.ndarray) -> Score:
        return Score(score=s.score, worst_margin=s.worst_margin,
                     capable_fraction=s.capable_fraction, infeasible=s.infeasible,
                     worst_point=int(points[s.worst_point]) if points.size else 0,
                     points=s.points, complete=s.complete)

    def staged(self, robot: Robot, stages, best: float) -> Score:
        """The score, or an upper bound of it as soon as one is at most ``best``.

        ``stages`` are disjoint arrays of point indices covering the region; after each the
        bound from the points evaluated so far is compared with ``best`` (the layout cannot
        beat ``best`` if it is not above it). Evaluated to the end, the result is
        :meth:`score`'s (margins put back in the region's order)."""
        idx, mus = [], []
        for pts in stages:
            pts = np.asarray(pts, dtype=np.int64)
            if pts.size == 0:
                continue
            idx.append(pts)
            mus.append(self.margins(robot, pts))
            seen = np.concatenate(idx)
            if seen.size == self.N:
                mu = np.empty(self.N)
                mu[seen] = np.concatenate(mus)
                return self._score(mu, True)
            s = self._at(self._score(np.concatenate(mus), False), seen)
            if s.score <= best:
                return s
        raise ValueError("the stages do not cover the region")
