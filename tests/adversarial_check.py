"""The checker of ``scripts/adversarial.py``: the engine against an independent HiGHS LP on every
case of a group (:mod:`tests.adversarial_cases`), tallied in a :class:`Report`.

The engine side is ``cablewec.evaluate(..., solver="engine")`` (W built in compiled code; cases it
cannot certify are handed to HiGHS and marked). The arbiter (:func:`reference`) is
``tests/oracles.py``'s own: its wrench matrix (:func:`tests.oracles.query_W`, written apart from
cablewec's) and one :func:`tests.oracles.frame_wec` (``scipy.optimize.linprog``) per case, the LP
of Eq. 7 as written -- none of cablewec's code. For every case the two must agree on the status,
and on the value where one exists (``AGREEMENT_RTOL`` relative / ``AGREEMENT_ATOL`` absolute); the
engine's tensions must also achieve its value within the bounds (checked here, independently of
its own certificate). Cases the engine handed to HiGHS (cablewec's own reference) are checked the
same way and tallied apart (``handed_*``), never as the engine's agreement (nor in :meth:`bad`).
:func:`library_reference` is cablewec's reference on the same cases, for tests of that reference.

A value disagreement is checked against the exact answer of the LP on its floating-point data, in
rational arithmetic (:mod:`oracles`): the vertices both solvers' tensions sit on, when exactly
feasible, bound the maximum from below; multipliers fitted at those vertices bound it from above.
When HiGHS is proven off the case is reported apart (:func:`classify`) and not counted against
the engine.
"""

from __future__ import annotations

import traceback
from dataclasses import dataclass, field

import numpy as np

from cablewec.model.query import rotate_rows
from tests.adversarial_cases import Group
from tests.oracles import (
    exact_dual_bound,
    exact_vertex_value,
    frame_wec,
    infeasibility,
    proven_exact,
    query_W,
    wrench_scale,
)

#: Disagreements kept as examples in a report (the first ones found).
MAX_EXAMPLES = 200


@dataclass
class Report:
    """Tallies of a set of groups (summed with ``+=``)."""

    cases: int = 0
    groups: int = 0
    crashes: int = 0
    status_disagreements: int = 0
    value_disagreements: int = 0
    strict_value_disagreements: int = 0
    highs_off: int = 0
    highs_failed: int = 0
    tension_failures: int = 0
    by_highs: int = 0
    handed_status_disagreements: int = 0
    handed_value_disagreements: int = 0
    optimal: int = 0
    infeasible: int = 0
    invalid: int = 0
    solver_error: int = 0
    worst_rel: float = 0.0
    worst_abs: float = 0.0
    worst_excess: float = 0.0
    worst_case: dict | None = None
    examples: list = field(default_factory=list)
    families: dict = field(default_factory=dict)
    classes: dict = field(default_factory=dict)

    def add(self, other: Report) -> None:
        for k in ("cases", "groups", "crashes", "status_disagreements", "value_disagreements",
                  "strict_value_disagreements", "highs_off", "highs_failed", "tension_failures",
                  "by_highs", "handed_status_disagreements", "handed_value_disagreements",
                  "optimal", "infeasible", "invalid", "solver_error"):
            setattr(self, k, getattr(self, k) + getattr(other, k))
        if other.worst_excess > self.worst_excess or self.worst_case is None:
            if other.worst_case is not None:
                self.worst_excess = other.worst_excess
                self.worst_rel, self.worst_abs = other.worst_rel, other.worst_abs
                self.worst_case = other.worst_case
        self.examples.extend(other.examples[: max(0, MAX_EXAMPLES - len(self.examples))])
        for k, v in other.classes.items():
            self.classes[k] = self.classes.get(k, 0) + v
        for fam, tally in other.families.items():
            mine = self.families.setdefault(fam, {k: 0 for k in tally})
            for k, v in tally.items():
                mine[k] = mine.get(k, 0) + v

    def bad(self) -> int:
        """What fails a run: crashes, the engine's own disagreements, tensions that do not
        achieve the value. The handovers' disagreements (cablewec's HiGHS route against the
        arbiter, on the borderline and ill-conditioned cases the engine would not certify) are
        reported apart and not counted."""
        return (self.crashes + self.status_disagreements + self.value_disagreements
                + self.tension_failures)

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in (
            "cases", "groups", "crashes", "status_disagreements", "value_disagreements",
            "strict_value_disagreements", "highs_off", "highs_failed", "tension_failures",
            "by_highs", "handed_status_disagreements", "handed_value_disagreements", "optimal",
            "infeasible", "invalid", "solver_error", "worst_rel",
            "worst_abs", "worst_case", "classes", "examples", "families")}


def _ideal(A: np.ndarray) -> np.ndarray:
    """The ideal data of an ``axis_aligned`` group, computed without cablewec's own rules: its
    numbers are 0, +-1 or of the layout's size (quarter-scale steps), so an entry below 1e-13 of
    the largest of its matrix is a rounding residue of a 90-degree turn: 0."""
    A = np.asarray(A, float)
    big = np.max(np.abs(A), axis=(-2, -1), keepdims=True)
    return np.where(np.abs(A) <= 1e-13 * big, 0.0, A)


def _ideal_rows(T, Wp):
    """``T.T @ Wp`` on the ideal data: named-axis frames are signed permutations (entries
    rounded to integers), then residues set to 0 (:func:`_ideal`)."""
    return _ideal(np.rint(T).T @ Wp)


def _frame_rows(T, Wp):
    """``T^T Wp``: the frame rows of Eq. 3."""
    return np.asarray(T).T @ Wp


def _codes() -> dict:
    """:func:`tests.oracles.frame_wec`'s statuses as cablewec's codes."""
    from cablewec.evaluation.result import INFEASIBLE, OPTIMAL, SOLVER_ERROR

    return {"optimal": OPTIMAL, "infeasible": INFEASIBLE, "error": SOLVER_ERROR}


def reference(group: Group):
    """The arbiter on every case, none of cablewec's code: W from :func:`tests.oracles.query_W`
    (NaN at a pose it finds invalid) and one :func:`tests.oracles.frame_wec` per case. ``W``,
    values and status ``(P, D)``, tensions ``(P, D, m)``. The ``axis_aligned`` family is solved
    on its ideal data (:func:`_ideal_rows`)."""
    from cablewec.evaluation.result import INVALID_POSE

    q = group.query
    P, D, m = group.poses.shape[0], group.frames.shape[0], group.robot.m
    W = np.full((P, group.robot.n, m + 1), np.nan)
    for p in range(P):
        Wp = query_W(group.robot, group.poses[p], q.extra_wrench)
        if Wp is not None:
            W[p] = Wp
    rows = _frame_rows
    if group.family == "axis_aligned":
        W, rows = _ideal(W), _ideal_rows
    codes = _codes()
    values = np.full((P, D), np.nan)
    status = np.full((P, D), INVALID_POSE, dtype=np.int8)
    taus = np.full((P, D, m), np.nan)
    for p in range(P):
        if not np.all(np.isfinite(W[p])):
            continue
        for d in range(D):
            st, v, tau = frame_wec(rows(group.frames[d], W[p]), q.kind, q.lo, q.hi, q.t_min,
                                   q.t_max)
            status[p, d], values[p, d] = codes[st], v
            if tau is not None:
                taus[p, d] = tau
    return W, values, status, taus


def library_reference(group: Group):
    """cablewec's HiGHS reference on every case, from the public ``wrench_matrix`` (for tests of
    that reference; the checker's arbiter is :func:`reference`): ``W``, values and status
    ``(P, D)``, tensions ``(P, D, m)``. The ``axis_aligned`` family is solved on its ideal data
    (:func:`_ideal_rows`), independently of the library's exact-zero rules."""
    from cablewec.evaluation.result import INVALID_POSE
    from cablewec.model.wrench_matrix import wrench_matrix
    from cablewec.solvers.highs import solve_frame_lp

    q = group.query
    W = wrench_matrix(group.robot, group.poses, extra_wrench=q.extra_wrench, strict=False)
    rows = rotate_rows
    if group.family == "axis_aligned":
        W, rows = _ideal(W), _ideal_rows
    P, D = group.poses.shape[0], group.frames.shape[0]
    values = np.full((P, D), np.nan)
    status = np.full((P, D), INVALID_POSE, dtype=np.int8)
    taus = np.full((P, D, group.robot.m), np.nan)
    for p in range(P):
        if not np.all(np.isfinite(W[p])):
            continue
        for d in range(D):
            st, v, tau = solve_frame_lp(rows(group.frames[d], W[p]), q.kind, q.lo,
                                        q.hi, q.t_min, q.t_max)
            status[p, d], values[p, d] = st, v
            if tau is not None:
                taus[p, d] = tau
    return W, values, status, taus


def _tension_ok(W, T, q, tau, value) -> bool:
    """The tensions are within bounds and give the value and the fixed / bounded components,
    to 1e-9 of the pose's wrench scale."""
    from cablewec.model.query import Kind

    if tau is None or not np.all(np.isfinite(tau)):
        return False
    ts = float(np.max(q.t_max))
    if np.any(tau < q.t_min - 1e-9 * ts) or np.any(tau > q.t_max + 1e-9 * ts):
        return False
    comps = T.T @ (W @ np.append(tau, 1.0))
    tol_ = 1e-9 * (wrench_scale(W, q) + 1e-300)
    if abs(comps[q.objective_index] - value) > tol_:
        return False
    for j in range(len(comps)):
        if q.kind[j] == Kind.FIXED and abs(comps[j] - q.lo[j]) > tol_:
            return False
        if q.kind[j] == Kind.BOUNDED and not (q.lo[j] - tol_ <= comps[j] <= q.hi[j] + tol_):
            return False
    return True


def classify(v_engine: float, v_highs: float, exact: list, allowed: float,
             upper: list = ()) -> str:
    """Class of a value disagreement, given the exact values of the exactly feasible vertices
    found (each a proven lower bound of the maximum) and proven upper bounds (``upper``):
    ``engine_off`` / ``highs_off`` when that solver is proven wrong -- below such a vertex, or
    above an upper bound that such a vertex meets (the optimum is then known) -- and the other
    equals it; ``engine_above`` when the engine claims more than every such vertex (unproven: its
    own vertex was not exactly feasible); ``both_off`` when neither equals it; ``unresolved``
    without any."""
    if not exact:
        return "unresolved"
    best = max(exact)
    pinned = any(u - best <= allowed for u in upper)

    def where(v):
        return "exact" if abs(v - best) <= allowed else ("below" if v < best else "above")

    e, h = where(v_engine), where(v_highs)
    if e == "exact":
        return "highs_off" if h == "below" or (h == "above" and pinned) else "unresolved"
    if e == "above":
        return "engine_off" if pinned and h == "exact" else "engine_above"
    return "engine_off" if h == "exact" else "both_off"


def check_group(group: Group, arbiter=None) -> Report:
    """Engine vs ``arbiter`` (default :func:`reference`, the oracle) on every case of a group;
    the cases the engine handed to HiGHS are tallied apart (``handed_*``)."""
    from cablewec._base import tolerances as tol
    from cablewec.evaluation.evaluate import evaluate
    from cablewec.evaluation.result import BY_HIGHS, INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR

    rep = Report(cases=group.size, groups=1)
    fam = {"cases": group.size, "bad": 0, "by_highs": 0, "handed_bad": 0}
    tag = {"seed": group.seed, "group": group.index, "family": group.family}
    try:
        W, vr, sr, tr = (arbiter or reference)(group)
    except Exception:  # noqa: BLE001 -- a crash is a finding, reported with its traceback
        rep.crashes = group.size
        rep.examples.append({**tag, "crash": "reference", "error": traceback.format_exc(-3)})
        fam["bad"] = group.size
        rep.families[group.family] = fam
        return rep
    try:
        b = evaluate(group.robot, group.poses, group.query, directions=group.frames,
                     solver="engine", tensions=True)
    except Exception:  # noqa: BLE001
        rep.crashes = group.size
        rep.examples.append({**tag, "crash": "engine", "error": traceback.format_exc(-3)})
        fam["bad"] = group.size
        rep.families[group.family] = fam
        return rep
    se, ve = b.status, b.values
    rep.by_highs = int(np.sum(b.solver == BY_HIGHS))
    fam["by_highs"] = rep.by_highs
    rep.optimal = int(np.sum(sr == OPTIMAL))
    rep.infeasible = int(np.sum(sr == INFEASIBLE))
    rep.invalid = int(np.sum(sr == INVALID_POSE))
    rep.solver_error = int(np.sum(sr == SOLVER_ERROR))
    handed = b.solver == BY_HIGHS  # cablewec's reference answered: tallied apart
    for p, d in np.argwhere(se != sr):
        M = _frame_rows(group.frames[d], W[p])
        if sr[p, d] == SOLVER_ERROR and se[p, d] == OPTIMAL and proven_exact(
                M, group.query, b.tensions[p, d], ve[p, d], W[p]):
            # HiGHS gave no verdict; the engine's value is the exact optimum (pinned between
            # an exactly feasible vertex and a proven upper bound): reported apart
            rep.highs_failed += 1
            rep.classes["status_highs_failed"] = rep.classes.get("status_highs_failed", 0) + 1
            continue
        if handed[p, d]:
            rep.handed_status_disagreements += 1
        else:
            rep.status_disagreements += 1
        delta = (infeasibility(M, group.query, b.tensions[p, d], tr[p, d])
                 if np.all(np.isfinite(M)) else float("nan"))
        cls = "knife_edge" if delta <= tol.KNIFE_EDGE_RTOL else "clear"
        key = f"{'handed_' if handed[p, d] else ''}status_{cls}"
        rep.classes[key] = rep.classes.get(key, 0) + 1
        if len(rep.examples) < MAX_EXAMPLES:
            rep.examples.append({**tag, "pose": int(p), "direction": int(d),
                                 "engine": int(se[p, d]), "highs": int(sr[p, d]),
                                 "engine_value": float(ve[p, d]), "highs_value": float(vr[p, d]),
                                 "solver": int(b.solver[p, d]), "infeasibility": delta,
                                 "class": cls})
    both = (se == OPTIMAL) & (sr == OPTIMAL)
    for p, d in np.argwhere(both):
        err = abs(ve[p, d] - vr[p, d])
        big = max(abs(ve[p, d]), abs(vr[p, d]))
        floor = max(tol.AGREEMENT_ATOL, tol.AGREEMENT_SCALE_RTOL * wrench_scale(W[p], group.query))
        allowed = max(floor, tol.AGREEMENT_RTOL * big)
        strict = max(tol.AGREEMENT_ATOL, tol.AGREEMENT_RTOL * big)
        if err > strict and not handed[p, d]:
            rep.strict_value_disagreements += 1
        rel = err / big if big > 0 else 0.0
        excess = err / allowed
        cls = None
        if err > allowed:
            M = _frame_rows(group.frames[d], W[p])
            ex = [x for x in (exact_vertex_value(M, group.query, b.tensions[p, d]),
                              exact_vertex_value(M, group.query, tr[p, d])) if x is not None]
            up = [x for x in (exact_dual_bound(M, group.query, b.tensions[p, d]),
                              exact_dual_bound(M, group.query, tr[p, d])) if x is not None]
            cls = classify(ve[p, d], vr[p, d], ex, allowed, up)
            if cls == "highs_off":  # the arbiter's error, not the engine's
                rep.highs_off += 1
            elif handed[p, d]:
                rep.handed_value_disagreements += 1
            else:
                rep.value_disagreements += 1
            key = f"{'handed_' if handed[p, d] and cls != 'highs_off' else ''}value_{cls}"
            rep.classes[key] = rep.classes.get(key, 0) + 1
            if len(rep.examples) < MAX_EXAMPLES:
                rep.examples.append({**tag, "pose": int(p), "direction": int(d),
                                     "engine_value": float(ve[p, d]),
                                     "highs_value": float(vr[p, d]),
                                     "exact": max(ex) if ex else None,
                                     "upper": min(up) if up else None, "rel": rel, "abs": err,
                                     "solver": int(b.solver[p, d]), "class": cls})
        # the worst difference counted against the engine (HiGHS proven off, and the cases
        # handed to HiGHS: reported apart)
        if cls != "highs_off" and not handed[p, d] and (excess > rep.worst_excess
                                                         or rep.worst_case is None):
            rep.worst_excess, rep.worst_rel, rep.worst_abs = excess, rel, err
            rep.worst_case = {**tag, "pose": int(p), "direction": int(d),
                              "engine": float(ve[p, d]), "highs": float(vr[p, d])}
        if not _tension_ok(W[p], group.frames[d], group.query, b.tensions[p, d], ve[p, d]):
            rep.tension_failures += 1
            if len(rep.examples) < MAX_EXAMPLES:
                rep.examples.append({**tag, "pose": int(p), "direction": int(d),
                                     "tension_check": "failed",
                                     "tensions": b.tensions[p, d].tolist()})
    fam["bad"] = rep.status_disagreements + rep.value_disagreements + rep.tension_failures
    fam["handed_bad"] = rep.handed_status_disagreements + rep.handed_value_disagreements
    rep.families[group.family] = fam
    return rep
