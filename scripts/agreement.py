"""Agreement of the exact engine with the HiGHS reference on many seeded random cases.

Each case is one (robot, pose, direction, query): the engine (``solver="auto"``,
:func:`cablewec.solvers.engine.solve_batch`) and one HiGHS LP per case
(:func:`cablewec.solvers.highs.reference_batch`) on the same wrench matrices, from
:func:`cablewec.wrench_matrix.wrench_matrix`. Families: random planar and spatial robots with 2 to
12 cables, gravity on and off, rotated platforms, random directions, queries with every other
component fixed (zero or random values) or with bounded and free components; the paper's robots;
near-singular platforms (tiny or point platforms), duplicated and nearly parallel cables, cables
with pinned tensions.

    python scripts/agreement.py                 # 100000 cases (several minutes)
    python scripts/agreement.py --cases 5000 --seed 3

Prints the case counts (by family and status), status mismatches, the worst disagreement
(relative, and absolute near zero) with the case that produced it, and how many cases the engine
handed to HiGHS. Exit status 1 if any case disagrees beyond AGREEMENT_RTOL / AGREEMENT_ATOL.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from cablewec import load_robot, make_query
from cablewec import tolerances as tol
from cablewec.direction import component_names, frames_from_directions
from cablewec.result import BY_HIGHS, STATUSES
from cablewec.robot import Robot
from cablewec.solvers.engine import solve_batch
from cablewec.solvers.highs import reference_batch
from cablewec.wrench_matrix import wrench_matrix

EX = Path(__file__).resolve().parents[1] / "examples"
PAPER = ("planar_crossed", "planar_straight", "spatial_8", "suspended_2", "suspended_3a",
         "suspended_3b", "suspended_4")


def random_robot(rng, planar: bool, m: int, *, gravity: bool | None = None, scale=1.0,
                 pinned: int = 0, twins: int = 0, near_twin: float = 0.0) -> Robot:
    """Anchors spread around the workspace, attachments on a small platform (``scale``), random
    tensions (the first ``pinned`` cables with t_min = t_max); cables ``m-1-t`` for
    ``t < twins`` duplicate cable t (anchors ``near_twin`` apart); gravity (xz plane) on, off or
    (``None``) drawn. Also the generator of ``tests/test_engine.py``."""
    k = 2 if planar else 3
    if planar:
        phi = np.sort(rng.uniform(0, 2 * np.pi, m)) + rng.uniform(0, 0.3, m)
        anchors = 1.5 * np.column_stack([np.cos(phi), np.sin(phi)])
    else:
        v = rng.normal(size=(m, 3))
        anchors = 1.5 * v / np.linalg.norm(v, axis=1, keepdims=True)
    attach = scale * rng.uniform(-0.3, 0.3, (m, k))
    for t in range(min(twins, m - 1)):  # cable m-1-t duplicates (or nearly) cable t
        anchors[m - 1 - t] = anchors[t] + near_twin * rng.normal(size=k)
        attach[m - 1 - t] = attach[t]
    t_min = rng.uniform(0, 5, m) * (rng.random(m) < 0.8)
    t_max = t_min + rng.uniform(5, 100, m)
    t_max[:pinned] = t_min[:pinned]
    if gravity is None:
        gravity = bool(rng.random() < 0.5)
    mass = float(rng.uniform(0.5, 5)) if gravity else 0.0
    plane = ("xz" if gravity else str(rng.choice(["xy", "xz"]))) if planar else None
    return Robot(model="planar" if planar else "spatial", plane=plane, anchors=anchors,
                 attachments=attach, t_min=t_min, t_max=t_max, mass=mass)


def random_poses(rng, robot, P: int, tilt: float = 0.5) -> np.ndarray:
    """Poses ``(P, pose_dim)``: positions in [-0.5, 0.5], angles in [-tilt, tilt] rad."""
    if robot.planar:
        return np.column_stack([rng.uniform(-0.5, 0.5, (P, 2)), rng.uniform(-tilt, tilt, P)])
    return np.column_stack([rng.uniform(-0.5, 0.5, (P, 3)), rng.uniform(-tilt, tilt, (P, 3))])


def random_query(rng, robot, mixed):
    objective = "torque" if rng.random() < 0.3 else "force"
    names = component_names(robot)
    g = 0 if objective == "force" else (2 if robot.planar else 3)
    others = [nm for j, nm in enumerate(names) if j != g]
    scale = 0.05 * float(np.mean(robot.t_max))
    kmax = min(robot.n - 1, robot.m - 1)
    if not mixed and kmax == len(others):
        if rng.random() < 0.5:
            return make_query(robot, objective=objective)
        return make_query(robot, objective=objective,
                          fix={nm: float(rng.normal(0, scale)) for nm in others})
    fix, bound, free = {}, {}, []
    for nm in rng.permutation(others):
        r = rng.random()
        if r < 0.4 and len(fix) < kmax:
            fix[nm] = 0.0 if rng.random() < 0.5 else float(rng.normal(0, scale))
        elif r < 0.8:
            lo = float(rng.normal(0, 2 * scale)) - abs(float(rng.normal(0, 2 * scale)))
            hi = lo + float(rng.uniform(0.1, 3) * 2 * scale)
            side = rng.random()
            lo = -math.inf if side < 0.15 else lo
            hi = math.inf if 0.15 <= side < 0.3 else hi
            bound[nm] = (lo, hi)
        else:
            free.append(str(nm))
    if len(fix) == len(others):
        nm = next(iter(fix))
        del fix[nm]
        free.append(str(nm))
    return make_query(robot, objective=objective, fix=fix, bound=bound, free=free)


def families(rng):
    """Yield (family, robot, poses, frames, query) batches forever."""
    while True:
        planar = bool(rng.random() < 0.5)
        n = 3 if planar else 6
        fam = rng.choice(["random", "random", "random", "paper", "tiny", "twins", "pinned"])
        gravity = bool(rng.random() < 0.5)
        tilt = 0.5
        if fam == "paper":
            robot = load_robot(EX / f"{rng.choice(PAPER)}.toml")
            tilt = 0.2
        elif fam == "tiny":
            scale = float(rng.choice([1e-4, 1e-7, 1e-10, 0.0]))
            robot = random_robot(rng, planar, int(rng.integers(n, 13)), gravity=False,
                                 scale=scale)
        elif fam == "twins":
            robot = random_robot(rng, planar, int(rng.integers(n + 1, 13)), gravity=gravity,
                                 twins=int(rng.integers(1, 3)),
                                 near_twin=float(rng.choice([0.0, 1e-9, 1e-6, 1e-3])))
        elif fam == "pinned":
            robot = random_robot(rng, planar, int(rng.integers(n + 1, 13)), gravity=gravity,
                                 pinned=int(rng.integers(1, 3)))
        else:
            robot = random_robot(rng, planar, int(rng.integers(2, 13)), gravity=gravity)
        mixed = bool(rng.random() < 0.4) or robot.m < robot.n
        q = random_query(rng, robot, mixed)
        P = int(rng.integers(4, 16))
        D = int(rng.integers(1, 8))
        frames = frames_from_directions(robot, rng.normal(size=(D, robot.dim)))
        if robot.planar:
            frames[rng.random(D) < 0.5, 2, 2] = -1.0
        poses = random_poses(rng, robot, P, tilt)
        yield (f"{fam}/{'mixed' if not q.all_fixed else 'fixed'}/{robot.model}", robot, poses,
               frames, q)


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
