"""Agreement of the exact engine with the HiGHS reference on many seeded random cases.

Each case is one (robot, pose, direction, query): the engine (``solver="engine"``,
:func:`cablewec.solvers.engine.solve_batch`) and one HiGHS LP per case
(:func:`cablewec.solvers.highs.reference_batch`, its HiGHS calls made by
``scipy.optimize.linprog(method="highs")``: ``oracles.use_linprog``) on the same wrench matrices,
from :func:`cablewec.wrench_matrix.wrench_matrix`. Families: random planar and spatial robots with
2 to 12 cables, gravity on and off, rotated platforms, random directions, queries with every other
component fixed (zero or random values) or with bounded and free components; the paper's robots;
near-singular platforms (tiny or point platforms), duplicated and nearly parallel cables, cables
with pinned tensions.

    python scripts/agreement.py                 # 100000 cases (several minutes)
    python scripts/agreement.py --cases 5000 --seed 3

Prints the case counts (by family and status), status mismatches, the worst disagreement
(relative, and absolute near zero) with the case that produced it, and how many cases the engine
handed to HiGHS. Exit status 1 if any case disagrees beyond AGREEMENT_RTOL / AGREEMENT_ATOL.

The families are :func:`families` of ``tests/cases.py`` (shared with the test suite).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from cablewec import tolerances as tol
from cablewec.result import BY_HIGHS, STATUSES
from cablewec.solvers.engine import solve_batch
from cablewec.solvers.highs import reference_batch
from cablewec.wrench_matrix import wrench_matrix

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the shared case code
from cases import families  # noqa: E402
from oracles import use_linprog  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=100_000, help="number of cases (default 1e5)")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    use_linprog()  # HiGHS through scipy's linprog, the reference, for the engine's handovers too
    rng = np.random.default_rng(a.seed)
    done = 0
    fam_count: Counter = Counter()
    fam_handed: Counter = Counter()
    st_count: Counter = Counter()
    mismatch = []
    handed = 0
    worst_rel = (0.0, None)
    worst_abs = (0.0, None)
    bad = 0
    t0 = time.perf_counter()
    t_engine = 0.0
    gen = families(rng)
    while done < a.cases:
        fam, robot, poses, frames, q = next(gen)
        W = wrench_matrix(robot, poses, extra_wrench=q.extra_wrench, strict=False)
        t = time.perf_counter()
        v, s, w, _ = solve_batch(W, frames, q)
        t_engine += time.perf_counter() - t
        vr, sr, _ = reference_batch(W, frames, q)
        cnt = s.size
        done += cnt
        fam_count[fam] += cnt
        for code in s.ravel():
            st_count[STATUSES[int(code)].value] += 1
        handed += int(np.sum(w == BY_HIGHS))
        fam_handed[fam] += int(np.sum(w == BY_HIGHS))
        for p, d in np.argwhere(s != sr):
            mismatch.append((fam, robot.name or robot.model, poses[p].tolist(), int(s[p, d]),
                             int(sr[p, d])))
        ok = (s == 0) & (sr == 0)
        if ok.any():
            diff = np.abs(v - vr)
            big = np.abs(vr) > 1.0
            rel = np.where(ok & big, diff / np.where(big, np.abs(vr), 1.0), 0.0)
            ab = np.where(ok & ~big, diff, 0.0)
            i = np.unravel_index(np.argmax(rel), rel.shape)
            if rel[i] > worst_rel[0]:
                worst_rel = (float(rel[i]), (fam, float(v[i]), float(vr[i])))
            i = np.unravel_index(np.argmax(ab), ab.shape)
            if ab[i] > worst_abs[0]:
                worst_abs = (float(ab[i]), (fam, float(v[i]), float(vr[i])))
            allowed = np.maximum(tol.AGREEMENT_RTOL * np.abs(vr), tol.AGREEMENT_ATOL)
            bad += int(np.sum(ok & (diff > allowed)))
        if done // 10000 != (done - cnt) // 10000:
            print(f"  {done} cases, {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    print(f"cases: {done} (seed {a.seed}), {time.perf_counter() - t0:.0f} s "
          f"(engine {t_engine:.1f} s incl. its HiGHS hand-overs)")
    print("by family (cases, handed to HiGHS):")
    for k in sorted(fam_count):
        print(f"  {k:28s} {fam_count[k]:7d} {fam_handed[k]:6d}")
    print("by status: " + ", ".join(f"{k} {v}" for k, v in sorted(st_count.items())))
    print(f"status mismatches: {len(mismatch)}")
    for m in mismatch[:10]:
        print(f"  {m}")
    print(f"worst relative disagreement (|value| > 1): {worst_rel[0]:.2e} {worst_rel[1] or ''}")
    print(f"worst absolute disagreement (|value| <= 1): {worst_abs[0]:.2e} {worst_abs[1] or ''}")
    print(f"beyond tolerance (rtol {tol.AGREEMENT_RTOL:g}, atol {tol.AGREEMENT_ATOL:g}): {bad}")
    print(f"handed to HiGHS by the engine: {handed} ({100.0 * handed / max(done, 1):.3f} %)")
    return 1 if (bad or mismatch) else 0


if __name__ == "__main__":
    sys.exit(main())
