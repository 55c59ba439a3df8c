"""Adversarial degenerate geometry: the exact engine against the HiGHS reference, case by case.

Each *case* is one LP of Eq. 7: a robot, a pose, a query and a direction frame. Cases come in
*groups* sharing a robot and a query (one ``evaluate`` call over the group's poses x directions);
a group is rebuilt from ``(seed, group index)`` alone, so any case can be replayed::

    python scripts/adversarial.py [--cases 100000] [--seed 0] [--workers 2]
    python scripts/adversarial.py --seed 0 --replay 1234     # print group 1234 case by case

The engine side is ``cablewec.evaluate(..., solver="auto")`` (W built in compiled code; cases it
cannot certify are handed to HiGHS and marked). The reference side is independent of it: W from
:func:`cablewec.wrench_matrix.wrench_matrix` and one :func:`solve_frame_lp` (HiGHS) per case, the
LP of Eq. 7 as written::

    WEC = max  c_G(tau)   s.t.  A [tau; 1] = w~_R,  lo <= B [tau; 1] <= hi,  t_min <= tau <= t_max

with the rows of ``T.T @ W`` (Eq. 3). For every case the two must agree on the status, and on the
value where one exists (``AGREEMENT_RTOL`` relative / ``AGREEMENT_ATOL`` absolute); the engine's
tensions must also achieve its value within the bounds (checked here, independently of its own
certificate).

Families of cases (``FAMILIES``): parallel and antiparallel cables (anchors collinear with the
attachment points), duplicated cables (same anchor and attachment), shared anchors, mirror-
symmetric layouts on their symmetry plane, collinear and coplanar anchors with the platform in
their plane, point platforms and cables all through the centre of mass (rank S < n: no torque
authority), the platform on the line between two anchors, cables of (nearly) zero length, tiny
platforms, under-actuated robots (m < n) with bounded components, queries exactly on a feasibility
boundary (the zero wrench at a vertex of the available wrench set, a bound at its extreme value),
and each of those 1e-6, 1e-9 and 1e-12 (relative) away; across them, 2 to 16 cables, mm and km
scales, tension ratios up to 1e12 (t_min 1e-6, t_max 1e6) and pinned cables (t_min == t_max).

Printed: cases tried, crashes (exceptions), status disagreements, worst value difference (with
the case's seed and group so it can be replayed), cases handed to HiGHS by the engine, tension
check failures, per family. Exit status 1 when anything disagrees or crashes.

A value disagreement is checked against the exact answer of the LP on its floating-point data,
in rational arithmetic: the vertices both solvers' tensions sit on, when exactly feasible, bound
the maximum from below (:func:`exact_vertex_value`); multipliers fitted at those vertices bound
it from above (:func:`exact_dual_bound`). When HiGHS is proven off -- below an exactly feasible
vertex the engine equals, or above a proven upper bound that the vertex meets -- the case is
reported apart and not counted against the engine.

The families are in ``tests/adversarial_cases.py``, the checker in ``tests/adversarial_check.py``
and the exact checks in ``tests/oracles.py``, shared with the test suite; this script runs them
over many groups (in worker processes) and reports.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
import traceback
from pathlib import Path

import numpy as np

TESTS = Path(__file__).resolve().parents[1] / "tests"
sys.path.insert(0, str(TESTS))  # the shared case code

from adversarial_cases import (  # noqa: E402
    EXTRA_BASE,
    EXTRA_FAMILIES,
    FAMILIES,
    _finish_robot,
    _layout,
    _query,
    _random_frames,
    _random_poses,
    describe,
    group_size,
    make_group,
)
from adversarial_check import Report, check_group, reference  # noqa: E402


def _worker_init() -> None:
    import numba

    numba.set_num_threads(1)


def _check_range(args) -> Report:
    seed, indices = args
    total = Report()
    for g in indices:
        try:
            group = make_group(seed, g)
        except Exception:  # noqa: BLE001 -- a generator failure is a crash of the inputs' code
            total.crashes += 1
            total.examples.append({"seed": seed, "group": g, "crash": "generator",
                                   "error": traceback.format_exc(-3)})
            continue
        total.add(check_group(group))
    return total


def run(cases: int, seed: int, *, workers: int = 2, progress: bool = False) -> Report:
    """Check groups ``0, 1, ...`` of run ``seed`` until at least ``cases`` cases were tried."""
    indices, count = [], 0
    while count < cases:
        count += group_size(seed, len(indices))
        indices.append(len(indices))
    extra, count = [], 0  # each later family gets an earlier family's share of the cases
    while count < cases * len(EXTRA_FAMILIES) / len(FAMILIES):
        count += group_size(seed, EXTRA_BASE + len(extra))
        extra.append(EXTRA_BASE + len(extra))
    indices += extra
    batch = 40
    jobs = [(seed, indices[i:i + batch]) for i in range(0, len(indices), batch)]
    total = Report()
    t0 = time.perf_counter()
    if workers <= 1:
        results = map(_check_range, jobs)
        pool = None
    else:
        pool = mp.get_context("spawn").Pool(workers, initializer=_worker_init)
        results = pool.imap_unordered(_check_range, jobs)
    try:
        for r in results:
            total.add(r)
            if progress:
                print(f"\r{total.cases} cases, {time.perf_counter() - t0:.0f} s, "
                      f"{total.bad()} bad", end="", file=sys.stderr, flush=True)
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    if progress:
        print(file=sys.stderr)
    return total


def replay(seed: int, index: int) -> int:
    """Print group ``index`` of run ``seed`` and each case's engine and HiGHS answers."""
    from cablewec.evaluate import evaluate
    from cablewec.result import SOLVERS, STATUSES

    group = make_group(seed, index)
    print(json.dumps(describe(group), indent=1, default=float))
    _, vr, sr, _ = reference(group)
    b = evaluate(group.robot, group.poses, group.query, directions=group.frames, solver="auto")
    for p in range(vr.shape[0]):
        for d in range(vr.shape[1]):
            mark = "" if b.status[p, d] == sr[p, d] else "   <-- status differs"
            print(f"pose {p} dir {d}: engine {STATUSES[b.status[p, d]].value} "
                  f"{b.values[p, d]!r} ({SOLVERS[b.solver[p, d]]}); highs "
                  f"{STATUSES[sr[p, d]].value} {vr[p, d]!r}{mark}")
    rep = check_group(group)
    return 1 if rep.bad() else 0


def summary_text(rep: Report, seed: int, seconds: float) -> str:
    from cablewec import tolerances as tol

    lines = [
        f"adversarial check, seed {seed}: {rep.cases} cases in {rep.groups} groups, "
        f"{seconds:.1f} s",
        f"reference statuses: optimal {rep.optimal}, infeasible {rep.infeasible}, "
        f"invalid_pose {rep.invalid}, solver_error {rep.solver_error}",
        f"crashes (exceptions): {rep.crashes}",
        f"status disagreements: {rep.status_disagreements}",
        f"status disagreements by class: knife-edge (constraints met to "
        f"{tol.KNIFE_EDGE_RTOL:g} relative, or violated by less) "
        f"{rep.classes.get('status_knife_edge', 0)}, clear {rep.classes.get('status_clear', 0)}",
        f"value disagreements (> {tol.AGREEMENT_RTOL:g} rel, > max({tol.AGREEMENT_ATOL:g}, "
        f"{tol.AGREEMENT_SCALE_RTOL:g} x wrench scale) abs): {rep.value_disagreements} "
        f"(with a plain {tol.AGREEMENT_ATOL:g} abs: {rep.strict_value_disagreements})",
        "value disagreements against the exact answer (rational arithmetic on the LP's data: "
        "exactly feasible vertices bound the maximum from below, fitted multipliers from "
        f"above): engine proven off {rep.classes.get('value_engine_off', 0)}, engine above "
        f"every such vertex (unproven) {rep.classes.get('value_engine_above', 0)}, both off "
        f"{rep.classes.get('value_both_off', 0)}, unresolved "
        f"{rep.classes.get('value_unresolved', 0)}; not counted: HiGHS proven off (the engine's "
        "value is that of an exactly feasible vertex, HiGHS's below it or above a proven upper "
        f"bound) {rep.highs_off}",
        "not counted either: HiGHS gave no verdict (solver_error) and the engine's value is "
        f"proven exact the same way {rep.highs_failed}",
        f"engine tensions not achieving its value: {rep.tension_failures}",
        f"handed to HiGHS by the engine: {rep.by_highs} "
        f"({100.0 * rep.by_highs / max(rep.cases, 1):.2f} %)",
    ]
    w = rep.worst_case
    if w is not None:
        lines.append("worst value difference (HiGHS proven off left out): "
                     f"rel {rep.worst_rel:.3g}, "
                     f"abs {rep.worst_abs:.3g} "
                     f"(engine {w['engine']!r}, highs {w['highs']!r}; family {w['family']}; "
                     f"replay: --seed {w['seed']} --replay {w['group']}, pose {w['pose']} "
                     f"direction {w['direction']})")
    lines.append("per family (cases / bad / handed to HiGHS):")
    for fam in (*FAMILIES, *EXTRA_FAMILIES):
        t = rep.families.get(fam)
        if t:
            lines.append(f"  {fam:15s} {t['cases']:7d} {t['bad']:5d} {t['by_highs']:7d}")
    for ex in rep.examples[:12]:
        lines.append("  example: " + json.dumps(ex, default=float)[:400])
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# limits: sizes, times and memory (docs/limits.md)

_MEMORY_PROBE = """
import sys, time
import numpy as np
sys.path.insert(0, {tests!r})
import adversarial_cases as A
from cablewec.evaluate import evaluate
planar, m, P, kind = {planar!r}, {m!r}, {P!r}, {kind!r}
rng = np.random.default_rng(m)
robot, _ = A._finish_robot(rng, planar, *A._layout(rng, planar, m, 1.0),
                           tension=(np.ones(m), 50 * np.ones(m)), gravity=False)
q, _ = A._query(rng, robot, kind=kind)
poses = A._random_poses(rng, robot, P, 1.0)
evaluate(robot, poses[:8], q)  # compile / load the kernels

def rss(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) / 1024.0

with open("/proc/self/clear_refs", "w") as f:  # reset the peak (VmHWM) to the current RSS
    f.write("5")
before = rss("VmRSS:")
t0 = time.perf_counter()
b = evaluate(robot, poses, q)
dt = time.perf_counter() - t0
print(dt, rss("VmHWM:") - before, int(np.sum(b.solver == 1)))
"""


def limits(highs_sample: int = 60) -> str:
    """Engine time per LP against a per-LP HiGHS loop on the same inputs, for 2 .. 32 cables,
    the share handed to HiGHS, and the memory of one chunk of poses (a fresh process each)."""
    import os
    import subprocess

    from cablewec import tolerances as tol
    from cablewec.evaluate import evaluate
    from cablewec.query import rotate_rows
    from cablewec.result import BY_HIGHS, OPTIMAL
    from cablewec.solvers.highs import solve_frame_lp
    from cablewec.wrench_matrix import wrench_matrix

    lines = ["engine vs per-LP HiGHS loop on the same inputs, generic robots; 'differ' counts "
             "status or value disagreements on the HiGHS sample",
             f"{'model':8s} {'m':>3s} {'query':6s} {'dirs':>4s} {'poses':>6s} "
             f"{'engine us/LP':>13s} {'HiGHS us/LP':>12s} {'ratio':>7s} {'to HiGHS':>9s} "
             f"{'differ':>6s}"]
    runs = [(planar, m, kind, 1) for planar in (True, False)
            for m in (2, 3, 4, 6, 8, 12, 16, 20, 24, 32) for kind in ("zero", "mixed")]
    runs += [(False, m, "zero", 20) for m in (8, 16, 24, 32)]
    for planar, m, kind, D in runs:
        n = 3 if planar else 6
        if kind == "zero" and m < n:
            continue
        rng = np.random.default_rng(1000 * planar + m + D)
        robot, _ = _finish_robot(rng, planar, *_layout(rng, planar, m, 1.0),
                                 tension=(np.ones(m), 50 * np.ones(m)), gravity=False)
        q, _ = _query(rng, robot, kind=kind)
        P = (4000 if m <= 16 else 1000) // D
        poses = _random_poses(rng, robot, P, 1.0)
        frames = _random_frames(rng, robot, D)
        evaluate(robot, poses[:8], q, directions=frames)
        t0 = time.perf_counter()
        b = evaluate(robot, poses, q, directions=frames)
        te = (time.perf_counter() - t0) / (P * D)
        k = max(1, highs_sample // D)
        W = wrench_matrix(robot, poses[:k], extra_wrench=q.extra_wrench, strict=False)
        differ = 0
        t0 = time.perf_counter()
        for p in range(k):
            for d in range(D):
                st_, v, _ = solve_frame_lp(rotate_rows(frames[d], W[p]), q.kind, q.lo, q.hi,
                                           q.t_min, q.t_max)
                if st_ != b.status[p, d] or (st_ == OPTIMAL and abs(v - b.values[p, d]) > max(
                        tol.AGREEMENT_ATOL, tol.AGREEMENT_RTOL * abs(v))):
                    differ += 1
        th = (time.perf_counter() - t0) / (k * D)
        hand = float(np.mean(b.solver == BY_HIGHS))
        lines.append(f"{robot.model:8s} {m:3d} {kind:6s} {D:4d} {P:6d} {1e6 * te:13.1f} "
                     f"{1e6 * th:12.1f} {th / te:7.1f} {100 * hand:8.2f}% {differ:6d}")
    lines.append("memory of one evaluate() call (growth of the peak RSS, fresh process)")
    env = dict(os.environ)
    for planar, m, P, kind in ((False, 8, 65536, "zero"), (False, 16, 65536, "zero"),
                               (False, 16, 262144, "zero"), (False, 32, 65536, "zero"),
                               (False, 16, 65536, "mixed"), (True, 16, 65536, "zero")):
        code = _MEMORY_PROBE.format(tests=str(TESTS), planar=planar, m=m, P=P, kind=kind)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, timeout=1200)
        if out.returncode != 0:
            lines.append(f"  {'planar' if planar else 'spatial'} m={m} P={P}: failed "
                         f"{out.stderr.strip().splitlines()[-1:]}")
            continue
        dt, mb, hand = out.stdout.split()
        lines.append(f"  {'planar' if planar else 'spatial':8s} m={m:2d} {kind:5s} P={P:6d}: "
                     f"{float(dt):6.2f} s, +{float(mb):7.1f} MiB, {hand} handed to HiGHS")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, default=100_000, help="cases (LPs) to try")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ap.add_argument("--replay", type=int, default=None, metavar="GROUP",
                    help="print one group of this seed case by case")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    ap.add_argument("--limits", action="store_true",
                    help="measure engine time per LP vs HiGHS for 2..32 cables and memory")
    args = ap.parse_args(argv)
    if args.limits:
        print(limits())
        return 0
    if args.replay is not None:
        return replay(args.seed, args.replay)
    t0 = time.perf_counter()
    rep = run(args.cases, args.seed, workers=args.workers, progress=sys.stderr.isatty())
    secs = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"seed": args.seed, "seconds": secs, **rep.to_dict()}, default=float))
    else:
        print(summary_text(rep, args.seed, secs))
    return 1 if rep.bad() else 0


if __name__ == "__main__":
    sys.exit(main())
