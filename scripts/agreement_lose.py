"""Agreement of cable failure (``--lose``) and of the exact direction minima of ``check`` with an
independent HiGHS LP, on seeded random cases.

* ``lose`` 1 and 2: :func:`cablewec.evaluation.evaluate` (``solver="engine"``, ``lose=K``) against
  ``lost_worst`` of ``tests/oracles.py`` (``scipy.optimize.linprog`` on the wrench matrix from
  the geometry with the lost columns deleted): status, value (1e-9 relative / absolute) and the
  set reported (the lowest of the sets tied with the minimum, or the first infeasible one).
  Robots: the paper's spatial 8-cable robot (a bounded f_o2, free torques) and its crossed planar
  robot (tensions 0-100 N, free torque), random poses, orientations and directions. Cases whose
  reported set the engine handed to HiGHS (solver column "highs") are counted apart, with their
  own disagreements (not in the exit status).
* ``all`` / ``plane:xy`` (:func:`cablewec.solvers.extremes.min_wec`): the LP along the reported
  direction gives the value, and no random direction (of the plane) gives less.

    python scripts/agreement_lose.py                # 640 lose cases, ~120 minima (about 1 min)
    python scripts/agreement_lose.py --poses 200 --seed 3

Exit status 1 on any disagreement of the engine's own answers.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import _paths  # noqa: F401  (the repository root on sys.path: scripts/_paths.py says why)
import numpy as np

from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import BY_HIGHS, INFEASIBLE, OPTIMAL
from cablewec.io.robot_file import load_robot
from cablewec.model.query import make_query
from cablewec.solvers.extremes import min_wec
from tests.oracles import close, independent_W, lost_worst, primal_wec

ROOT = Path(__file__).resolve().parents[1]


def compare(stats, robot, poses, q, d, lose, rows) -> None:
    b = evaluate(robot, poses, q, solver="engine", lose=lose)
    for p in range(len(poses)):
        want, found = lost_worst(robot, poses[p], d, lose, **rows)
        # a set the engine handed to HiGHS: counted apart, not as the engine's agreement
        mine = "handed" if b.solver[p, 0] == BY_HIGHS else "engine"
        stats[mine] += 1
        stats["cases"] += 1
        if want is None:
            stats["infeasible"] += 1
            ok = b.status[p, 0] == INFEASIBLE and tuple(b.lost[p, 0]) == found
        else:
            stats["optimal"] += 1
            v = b.values[p, 0]
            ok = b.status[p, 0] == OPTIMAL and close(v, want)
            if ok and mine == "engine":
                stats["worst_rel"] = max(stats["worst_rel"], abs(v - want) / max(1.0, abs(want)))
            if ok:
                ok = tuple(b.lost[p, 0]) == next(s for x, s in found if close(x, want))
        if not ok:
            stats[f"{mine}_disagree"] += 1
            print(f"disagreement ({mine}): lose {lose}, pose {poses[p].tolist()}, d {list(d)}: "
                  f"cablewec {b.status[p, 0]} {b.values[p, 0]} {b.lost[p, 0].tolist()}, "
                  f"oracle {want} {found if want is None else ''}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=40, help="poses per batch (8 batches each)")
    ap.add_argument("--seed", type=int, default=2026)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    t0 = time.perf_counter()
    stats = {"cases": 0, "optimal": 0, "infeasible": 0, "engine": 0, "handed": 0,
             "engine_disagree": 0, "handed_disagree": 0, "worst_rel": 0.0}
    spatial = load_robot(ROOT / "examples" / "spatial_8.toml")
    planar = load_robot(ROOT / "examples" / "planar_crossed.toml").with_tension(0.0, 100.0)
    for lose in (1, 2):
        for _ in range(4):
            poses = np.zeros((a.poses, 6))
            poses[:, :3] = rng.uniform(-0.5, 0.5, (a.poses, 3))
            poses[:, 3:] = rng.uniform(-0.3, 0.3, (a.poses, 3))
            d = rng.normal(size=3)
            d[2] *= 0.3
            d /= np.linalg.norm(d)
            q = make_query(spatial, direction=d, free=["t_d", "t_o1", "t_o2"],
                           bound={"f_o2": (-3.0, 8.0)})
            o1, o2 = q.frame[:3, 1], q.frame[:3, 2]
            compare(stats, spatial, poses, q, d, lose,
                    {"fix": [(np.r_[o1, 0, 0, 0], 0.0)], "bound": [(np.r_[o2, 0, 0, 0], -3, 8)]})
            poses = np.column_stack([rng.uniform(-0.6, 0.6, (a.poses, 2)),
                                     rng.uniform(-0.3, 0.3, a.poses)])
            ang = rng.uniform(0, 2 * np.pi)
            d = np.array([np.cos(ang), np.sin(ang)])
            q = make_query(planar, direction=d, free=["t"])
            compare(stats, planar, poses, q, d, lose,
                    {"fix": [(np.array([-d[1], d[0], 0.0]), 0.0)]})
    print(f"lose: {stats['cases']} cases ({stats['optimal']} optimal, {stats['infeasible']} "
          f"infeasible); answered by the engine {stats['engine']}: "
          f"{stats['engine_disagree']} disagreements, worst value difference "
          f"{stats['worst_rel']:.1e} relative; handed to HiGHS by the engine (not counted "
          f"above) {stats['handed']}: {stats['handed_disagree']} disagreements")
    checked = bad = 0
    worst = 0.0
    poses = np.zeros((a.poses + 20, 6))
    poses[:, :3] = rng.uniform(-0.4, 0.4, (poses.shape[0], 3))
    for plane in (None, "xy"):
        res = min_wec(spatial, poses, plane=plane)
        for p in np.flatnonzero(res.status == OPTIMAL):
            checked += 1
            W = independent_W(spatial, poses[p])
            S, we = W[:, :-1], W[:, -1]
            e = res.direction[p] if plane is None else np.r_[res.direction[p], 0.0]
            v = primal_wec(S, we, e, spatial.t_min, spatial.t_max)
            worst = max(worst, abs(v - res.value[p]) / max(1.0, abs(v)))
            bad += not close(v, res.value[p])
            for _ in range(60):
                u = rng.normal(size=3)
                if plane:
                    u[2] = 0.0
                u /= np.linalg.norm(u)
                w = primal_wec(S, we, u, spatial.t_min, spatial.t_max)
                bad += w is not None and w < res.value[p] - 1e-9 * max(1.0, abs(w))
    print(f"exact minima ('all' and 'plane:xy'): {checked} checked, {bad} disagreements, worst "
          f"{worst:.1e} relative at the reported direction; {time.perf_counter() - t0:.0f} s")
    return 1 if stats["engine_disagree"] or bad else 0


if __name__ == "__main__":
    sys.exit(main())
