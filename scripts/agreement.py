"""Agreement of the exact engine with an independent HiGHS LP on many seeded random cases.

Each case is one (robot, pose, direction, query). The engine (``solver="engine"``,
:func:`cablewec.solvers.engine.solve_batch`) runs on W from
:func:`cablewec.model.wrench_matrix.wrench_matrix`; the arbiter is ``tests/oracles.py``'s own LP,
:func:`query_wec`: an independently written wrench matrix (:func:`independent_W`, scipy's
rotations) and Eq. 7 in frame rows passed to ``scipy.optimize.linprog(method="highs")`` -- none of
cablewec's reference code (its scaling, clipping, retries or W). Families: random planar and
spatial robots with 2 to 12 cables, gravity on and off, rotated platforms, random directions,
queries with every other component fixed (zero or random values) or with bounded and free
components; the paper's robots; near-singular platforms (tiny or point platforms), duplicated and
nearly parallel cables, cables with pinned tensions.

    python scripts/agreement.py                 # 100000 cases (several minutes)
    python scripts/agreement.py --cases 5000 --seed 3

Prints the case counts (by family and status), then the engine's agreement -- status mismatches,
the worst disagreement (relative, and absolute near zero) with the case that produced it, values
beyond tolerance -- over the cases the engine answered itself. The cases it handed to HiGHS
(solver column "highs") are left out of those counts and shown apart, with how many of them the
oracle contradicts (cablewec's HiGHS route against the oracle). Exit status 1 if a case the
engine answered disagrees with the oracle beyond AGREEMENT_RTOL / AGREEMENT_ATOL.

The families are :func:`families` of ``tests/cases.py`` (shared with the test suite).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter

import _paths  # noqa: F401  (the repository root on sys.path: scripts/_paths.py says why)
import numpy as np

from cablewec._base import tolerances as tol
from cablewec.evaluation.result import (
    BY_ENGINE,
    BY_HIGHS,
    INFEASIBLE,
    INVALID_POSE,
    OPTIMAL,
    SOLVER_ERROR,
    STATUSES,
)
from cablewec.model.wrench_matrix import wrench_matrix
from cablewec.solvers.engine import solve_batch
from tests.cases import families
from tests.oracles import query_wec

#: The oracle's statuses as cablewec's codes ("error": HiGHS gave the oracle no verdict).
ORACLE_CODES = {"optimal": OPTIMAL, "infeasible": INFEASIBLE, "invalid_pose": INVALID_POSE,
                "error": SOLVER_ERROR}


def oracle_batch(robot, poses, frames, q):
    """Values and status codes ``(P, D)`` of the oracle (:func:`query_wec`) on every pair."""
    P, D = len(poses), len(frames)
    vo = np.full((P, D), np.nan)
    so = np.empty((P, D), np.int8)
    for p in range(P):
        for d in range(D):
            st, vo[p, d], _ = query_wec(robot, poses[p], frames[d], q)
            so[p, d] = ORACLE_CODES[st]
    return vo, so


class Tally:
    """Agreement of one set of pairs (the engine's own, or its handovers) with the oracle."""

    def __init__(self):
        self.cases = 0
        self.mismatch: list = []
        self.bad = 0
        self.worst_rel = (0.0, None)
        self.worst_abs = (0.0, None)

    def add(self, fam, robot, poses, v, s, vo, so, pick) -> None:
        self.cases += int(pick.sum())
        for p, d in np.argwhere(pick & (s != so)):
            self.mismatch.append((fam, robot.name or robot.model, poses[p].tolist(),
                                  STATUSES[int(s[p, d])].value, STATUSES[int(so[p, d])].value))
        ok = pick & (s == OPTIMAL) & (so == OPTIMAL)
        if not ok.any():
            return
        diff = np.where(ok, np.abs(v - vo), 0.0)
        big = np.abs(np.nan_to_num(vo)) > 1.0
        rel = np.where(ok & big, diff / np.where(big, np.abs(vo), 1.0), 0.0)
        ab = np.where(ok & ~big, diff, 0.0)
        i = np.unravel_index(np.argmax(rel), rel.shape)
        if rel[i] > self.worst_rel[0]:
            self.worst_rel = (float(rel[i]), (fam, float(v[i]), float(vo[i])))
        i = np.unravel_index(np.argmax(ab), ab.shape)
        if ab[i] > self.worst_abs[0]:
            self.worst_abs = (float(ab[i]), (fam, float(v[i]), float(vo[i])))
        allowed = np.maximum(tol.AGREEMENT_RTOL * np.abs(np.nan_to_num(vo)), tol.AGREEMENT_ATOL)
        self.bad += int(np.sum(ok & (diff > allowed)))

    def failures(self) -> int:
        return self.bad + len(self.mismatch)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=100_000, help="number of cases (default 1e5)")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    done = 0
    fam_count: Counter = Counter()
    fam_handed: Counter = Counter()
    st_count: Counter = Counter()
    engine, handed = Tally(), Tally()
    oracle_errors = 0
    t0 = time.perf_counter()
    t_engine = 0.0
    gen = families(rng)
    while done < a.cases:
        fam, robot, poses, frames, q = next(gen)
        W = wrench_matrix(robot, poses, extra_wrench=q.extra_wrench, strict=False)
        t = time.perf_counter()
        v, s, w, _ = solve_batch(W, frames, q)
        t_engine += time.perf_counter() - t
        vo, so = oracle_batch(robot, poses, frames, q)
        cnt = s.size
        done += cnt
        fam_count[fam] += cnt
        for code in s.ravel():
            st_count[STATUSES[int(code)].value] += 1
        fam_handed[fam] += int(np.sum(w == BY_HIGHS))
        judged = so != SOLVER_ERROR  # the oracle has a verdict
        oracle_errors += int(np.sum(~judged))
        engine.add(fam, robot, poses, v, s, vo, so, judged & (w == BY_ENGINE))
        handed.add(fam, robot, poses, v, s, vo, so, judged & (w == BY_HIGHS))
        if done // 10000 != (done - cnt) // 10000:
            print(f"  {done} cases, {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    n_handed = sum(fam_handed.values())
    print(f"cases: {done} (seed {a.seed}), {time.perf_counter() - t0:.0f} s "
          f"(engine {t_engine:.1f} s incl. its HiGHS hand-overs)")
    print("by family (cases, handed to HiGHS):")
    for k in sorted(fam_count):
        print(f"  {k:28s} {fam_count[k]:7d} {fam_handed[k]:6d}")
    print("by status: " + ", ".join(f"{k} {v}" for k, v in sorted(st_count.items())))
    print(f"oracle without a verdict (HiGHS status other than optimal / infeasible, not compared): "
          f"{oracle_errors}")
    print(f"answered by the engine, against the oracle: {engine.cases} cases")
    print(f"  status mismatches: {len(engine.mismatch)}")
    for m in engine.mismatch[:10]:
        print(f"    {m}")
    print(f"  worst relative disagreement (|value| > 1): {engine.worst_rel[0]:.2e} "
          f"{engine.worst_rel[1] or ''}")
    print(f"  worst absolute disagreement (|value| <= 1): {engine.worst_abs[0]:.2e} "
          f"{engine.worst_abs[1] or ''}")
    print(f"  beyond tolerance (rtol {tol.AGREEMENT_RTOL:g}, atol {tol.AGREEMENT_ATOL:g}): "
          f"{engine.bad}")
    print(f"handed to HiGHS by the engine (not counted above): {n_handed} "
          f"({100.0 * n_handed / max(done, 1):.3f} %); against the oracle: "
          f"{len(handed.mismatch)} status mismatches, {handed.bad} beyond tolerance")
    for m in handed.mismatch[:10]:
        print(f"    {m}")
    return 1 if engine.failures() else 0


if __name__ == "__main__":
    sys.exit(main())
