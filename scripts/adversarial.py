"""Adversarial degenerate geometry: the exact engine against an independent HiGHS LP, case by case.

Each *case* is one LP of Eq. 7: a robot, a pose, a query and a direction frame. Cases come in
*groups* sharing a robot and a query (one ``evaluate`` call over the group's poses x directions);
a group is rebuilt from ``(seed, group index)`` alone, so any case can be replayed::

    python scripts/adversarial.py [--cases 100000] [--seed 0] [--workers 2]
    python scripts/adversarial.py --seed 0 --replay 1234     # print group 1234 case by case

The engine side is ``cablewec.evaluate(..., solver="engine")`` (W built in compiled code; cases it
cannot certify are handed to HiGHS and marked). The arbiter is independent of cablewec: W from
``tests/oracles.py`` (:func:`query_W`, written apart from cablewec's wrench matrix) and one
``scipy.optimize.linprog(method="highs")`` per case (:func:`frame_wec`), the LP of Eq. 7 as
written::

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
the case's seed and group so it can be replayed), tension check failures, per family -- over the
cases the engine answered itself; the cases it handed to HiGHS (solver column "highs", cablewec's
own reference) are left out of those counts and of the exit status, and shown apart with their
own disagreements with the arbiter (borderline and ill-conditioned cases, which the two LPs on
differently rounded data may answer differently). Exit status 1 when the engine disagrees, its
tensions fail, or anything crashes.

A value disagreement is checked against the exact answer of the LP on its floating-point data, in
rational arithmetic: the vertices both solvers' tensions sit on, when exactly feasible, bound the
maximum from below (:func:`exact_vertex_value`); multipliers fitted at those vertices bound it from
above (:func:`exact_dual_bound`). When the arbiter is proven off -- below an exactly feasible
vertex the engine equals, or above a proven upper bound that the vertex meets -- the case is
reported apart and not counted against the engine (nor is the arbiter failing to answer where the
engine's value is proven exact the same way).

The families are in ``tests/adversarial_cases.py``, the checker in ``tests/adversarial_check.py``
and the exact checks in ``tests/oracles.py``, shared with the test suite; this script runs them
over many groups (in worker processes) and reports. The speed and memory table of
``docs/limits.md`` is ``benchmarks/bench_limits.py``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
import traceback

import _paths  # noqa: F401  (the repository root on sys.path: scripts/_paths.py says why)

from tests.adversarial_cases import (
    EXTRA_BASE,
    EXTRA_FAMILIES,
    FAMILIES,
    describe,
    group_size,
    make_group,
)
from tests.adversarial_check import Report, check_group, reference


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
    """Print group ``index`` of run ``seed`` and each case's engine and arbiter answers."""
    from cablewec.evaluation.evaluate import evaluate
    from cablewec.evaluation.result import SOLVERS, STATUSES

    group = make_group(seed, index)
    print(json.dumps(describe(group), indent=1, default=float))
    _, vr, sr, _ = reference(group)
    b = evaluate(group.robot, group.poses, group.query, directions=group.frames, solver="engine")
    for p in range(vr.shape[0]):
        for d in range(vr.shape[1]):
            mark = "" if b.status[p, d] == sr[p, d] else "   <-- status differs"
            print(f"pose {p} dir {d}: engine {STATUSES[b.status[p, d]].value} "
                  f"{b.values[p, d]!r} ({SOLVERS[b.solver[p, d]]}); oracle "
                  f"{STATUSES[sr[p, d]].value} {vr[p, d]!r}{mark}")
    rep = check_group(group)
    return 1 if rep.bad() else 0


def summary_text(rep: Report, seed: int, seconds: float) -> str:
    from cablewec._base import tolerances as tol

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
        f"{rep.classes.get('value_unresolved', 0)}; not counted: the arbiter proven off (the "
        "engine's value is that of an exactly feasible vertex, the arbiter's below it or above a "
        f"proven upper bound) {rep.highs_off}",
        "not counted either: the arbiter gave no verdict (solver_error) and the engine's value is "
        f"proven exact the same way {rep.highs_failed}",
        f"engine tensions not achieving its value: {rep.tension_failures}",
        f"handed to HiGHS by the engine (not counted above): {rep.by_highs} "
        f"({100.0 * rep.by_highs / max(rep.cases, 1):.2f} %); against the arbiter: "
        f"{rep.handed_status_disagreements} status (knife-edge "
        f"{rep.classes.get('handed_status_knife_edge', 0)}, clear "
        f"{rep.classes.get('handed_status_clear', 0)}), {rep.handed_value_disagreements} value "
        "disagreements (" + ", ".join(
            f"{k[len('handed_value_'):]} {v}" for k, v in sorted(rep.classes.items())
            if k.startswith("handed_value_")) + ")",
    ]
    w = rep.worst_case
    if w is not None:
        lines.append("worst value difference (arbiter proven off left out): "
                     f"rel {rep.worst_rel:.3g}, "
                     f"abs {rep.worst_abs:.3g} "
                     f"(engine {w['engine']!r}, highs {w['highs']!r}; family {w['family']}; "
                     f"replay: --seed {w['seed']} --replay {w['group']}, pose {w['pose']} "
                     f"direction {w['direction']})")
    lines.append("per family (cases / bad / handed to HiGHS / of those, bad):")
    for fam in (*FAMILIES, *EXTRA_FAMILIES):
        t = rep.families.get(fam)
        if t:
            lines.append(f"  {fam:15s} {t['cases']:7d} {t['bad']:5d} {t['by_highs']:7d} "
                         f"{t.get('handed_bad', 0):5d}")
    for ex in rep.examples[:12]:
        lines.append("  example: " + json.dumps(ex, default=float)[:400])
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
    args = ap.parse_args(argv)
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
