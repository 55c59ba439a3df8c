"""Seeded case generators shared by the tests, ``scripts/`` and ``benchmarks/``: random robots,
poses, direction frames, queries and frame-row LP instances, and the case families of
``scripts/agreement.py``.

Every generator draws from the ``numpy.random.Generator`` it is given, in a fixed order, so a seed
names the same cases wherever it is used. Everything imports this file as ``tests.cases`` (pytest
puts the repository root on ``sys.path`` for the ``tests`` package; scripts and benchmarks do it
in their ``_paths.py``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cablewec import load_robot, make_query
from cablewec.model.direction import component_names, frames_from_directions
from cablewec.model.query import Kind
from cablewec.model.robot import Robot

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: The paper's robots (examples/*.toml).
PAPER = ("planar_crossed", "planar_straight", "spatial_8", "suspended_2", "suspended_3a",
         "suspended_3b", "suspended_4")


# ---------------------------------------------------------------------------------------------
# robots


def random_robot(rng, planar: bool, m: int, *, gravity: bool | None = None, scale=1.0,
                 pinned: int = 0, twins: int = 0, near_twin: float = 0.0) -> Robot:
    """Anchors spread around the workspace, attachments on a small platform (``scale``), random
    tensions (the first ``pinned`` cables with t_min = t_max); cables ``m-1-t`` for
    ``t < twins`` duplicate cable t (anchors ``near_twin`` apart); gravity (xz plane) on, off or
    (``None``) drawn."""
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


def platform_points(rng, k: int) -> dict:
    """Random ``com`` and ``wrench_point`` (platform frame, within 0.15 m of the origin) for a
    robot of point dimension ``k``: the keyword arguments of :class:`Robot`."""
    return {"com": rng.uniform(-0.15, 0.15, k), "wrench_point": rng.uniform(-0.15, 0.15, k)}


def spatial_robot(rng, m, mass=0.0, offsets=False) -> Robot:
    """Anchors near the corners of the cube [-1, 1]^3, attachments near the matching corners of a
    0.3 m platform (an ordinary, well-conditioned spatial robot); with ``offsets`` a random centre
    of mass and wrench point (:func:`platform_points`)."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    idx = rng.permutation(8)[:m] if m <= 8 else rng.integers(0, 8, m)
    anchors = signs[idx] + rng.uniform(-0.2, 0.2, (m, 3))
    attach = 0.15 * signs[idx] * rng.uniform(0.3, 1.0, (m, 3)) + rng.uniform(-0.03, 0.03, (m, 3))
    t_min = rng.uniform(0.0, 1.0, m)
    return Robot(model="spatial", anchors=anchors, attachments=attach, t_min=t_min,
                 t_max=t_min + rng.uniform(2, 10, m), mass=mass,
                 **(platform_points(rng, 3) if offsets else {}))


def planar_robot(rng, m, plane="xy", mass=0.0, offsets=False) -> Robot:
    """Anchors on a circle about the origin (plane xy) or on its upper arc (xz, yz: suspended);
    with ``offsets`` a random centre of mass and wrench point (:func:`platform_points`)."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, m)) if plane == "xy" else rng.uniform(0.2, 2.9, m)
    anchors = np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(0.8, 1.2, (m, 1))
    attach = rng.uniform(-0.2, 0.2, (m, 2))
    t_min = rng.uniform(0.0, 5.0, m)
    return Robot(model="planar", plane=plane, anchors=anchors, attachments=attach, t_min=t_min,
                 t_max=t_min + rng.uniform(20, 100, m), mass=mass,
                 **(platform_points(rng, 2) if offsets else {}))


def cross_robot(b=0.1, lo=5.0, hi=60.0) -> Robot:
    """Planar 'cross' platform: S = [[1,-1,0,0],[0,0,1,-1],[-b,-b,b,b]] at the origin."""
    return Robot(model="planar", plane="xy",
                 anchors=[[2, b], [-2, -b], [b, 2], [-b, -2]],
                 attachments=[[0, b], [0, -b], [b, 0], [-b, 0]], t_min=lo, t_max=hi)


# ---------------------------------------------------------------------------------------------
# poses and direction frames


def random_poses(rng, robot, P: int, tilt: float = 0.5) -> np.ndarray:
    """Poses ``(P, pose_dim)``: positions in [-0.5, 0.5], angles in [-tilt, tilt] rad."""
    if robot.planar:
        return np.column_stack([rng.uniform(-0.5, 0.5, (P, 2)), rng.uniform(-tilt, tilt, P)])
    return np.column_stack([rng.uniform(-0.5, 0.5, (P, 3)), rng.uniform(-tilt, tilt, (P, 3))])


def random_pose(rng, robot, spread=0.3) -> np.ndarray:
    """One pose: position in [-spread, spread], angles in [-0.5, 0.5] rad."""
    if robot.planar:
        return np.array([*rng.uniform(-spread, spread, 2), rng.uniform(-0.5, 0.5)])
    return np.concatenate([rng.uniform(-spread, spread, 3), rng.uniform(-0.5, 0.5, 3)])


def random_frames(rng, robot: Robot, D: int) -> np.ndarray:
    """D frames along random directions (planar: half of them with the torque about the negative
    normal)."""
    fr = frames_from_directions(robot, rng.normal(size=(D, robot.dim)))
    if robot.planar:
        fr[rng.random(D) < 0.5, 2, 2] = -1.0  # torque about the negative normal
    return fr


# ---------------------------------------------------------------------------------------------
# queries


def query_roles(rng, names, others, kmax: int, fix_sd, bound_sd):
    """Random roles for the components ``others`` (indices into ``names``), taken in a random
    order: fixed (40 %, at most ``kmax`` of them; at 0 or drawn from normal(0, fix_sd[j])),
    bounded (40 %: an interval about normal(0, bound_sd[j]), 30 % of them half-infinite) or free.
    Never all fixed (one of them is then freed). Returns ``(fix, bound, free)`` for
    :func:`make_query`."""
    fix, bound, free = {}, {}, []
    for j in rng.permutation(others):
        r = rng.random()
        if r < 0.4 and len(fix) < kmax:
            fix[names[j]] = 0.0 if rng.random() < 0.5 else float(rng.normal(0, fix_sd[j]))
        elif r < 0.8:
            s = bound_sd[j]
            lo = float(rng.normal(0, s)) - abs(float(rng.normal(0, s)))
            hi = lo + float(rng.uniform(0.1, 3) * s)
            side = rng.random()
            if side < 0.15:
                lo = -math.inf
            elif side < 0.3:
                hi = math.inf
            bound[names[j]] = (lo, hi)
        else:
            free.append(names[j])
    if len(fix) == len(others):  # keep it a non-all-fixed query
        nm = next(iter(fix))
        del fix[nm]
        free.append(nm)
    return fix, bound, free


def _objective(rng, robot) -> tuple[str, int]:
    """Force (70 %) or torque, and the objective's component index."""
    objective = "torque" if rng.random() < 0.3 else "force"
    return objective, 0 if objective == "force" else (2 if robot.planar else 3)


def fixed_query(rng, robot: Robot, *, zero: bool | None = None):
    """An all-else-fixed query (Eq. 4-5) with zero or random fixed values."""
    objective, _ = _objective(rng, robot)
    q = make_query(robot, objective=objective)
    if zero is None:
        zero = bool(rng.random() < 0.5)
    if zero:
        return q
    names = [nm for j, nm in enumerate(q.names) if q.kind[j] == Kind.FIXED]
    scale = 0.05 * float(np.mean(robot.t_max))
    return make_query(robot, objective=objective,
                      fix={nm: float(rng.normal(0, scale)) for nm in names})


def mixed_query(rng, robot: Robot, *, fix_scale: float = 0.1):
    """A query with bounded and free components (Eq. 6-7), k <= min(n-1, m-1) fixed: bounds
    spread over 0.1 x the mean t_max, fixed values over ``fix_scale`` x the mean t_max."""
    objective, g = _objective(rng, robot)
    names = component_names(robot)
    others = [j for j in range(len(names)) if j != g]
    kmax = min(robot.n - 1, robot.m - 1)
    mean = float(np.mean(robot.t_max))
    fix, bound, free = query_roles(rng, names, others, kmax, np.full(robot.n, fix_scale * mean),
                                   np.full(robot.n, 0.1 * mean))
    return make_query(robot, objective=objective, fix=fix, bound=bound, free=free)


def random_query(rng, robot, mixed: bool):
    """The query of ``scripts/agreement.py``: all else fixed (:func:`fixed_query`) unless ``mixed``
    or the robot has too few cables, else :func:`mixed_query` with fixed values half as spread."""
    if not mixed and min(robot.n - 1, robot.m - 1) == robot.n - 1:
        return fixed_query(rng, robot)
    return mixed_query(rng, robot, fix_scale=0.05)


def query_around(rng, robot, W0, *, around=True, objective=None, direction=None):
    """A random query for ``robot``: random roles (k <= min(n-1, m-1)), values and bounds taken
    around the wrench of a random admissible tension vector at W0 (``around``) or at random."""
    n, m = robot.n, robot.m
    names = ("f_d", "f_o", "t") if robot.planar else ("f_d", "f_o1", "f_o2", "t_d", "t_o1",
                                                      "t_o2")
    objective = objective or ("torque" if rng.random() < 0.3 else "force")
    if direction is None:
        direction = rng.normal(size=robot.dim)
    q0 = make_query(robot, objective=objective, direction=direction,
                    free=[x for x in names if x != names[0 if objective == "force" else
                                                           (2 if robot.planar else 3)]])
    obj = q0.objective_index
    comps = q0.frame.T @ (W0 @ np.append(rng.uniform(robot.t_min, robot.t_max), 1.0))
    others = [j for j in rng.permutation(n) if j != obj]
    nfix = int(rng.integers(0, min(n - 1, m - 1) + 1))
    fix, bound, free = {}, {}, []
    for i, j in enumerate(others):
        centre = comps[j] if around else rng.normal() * 5
        if i < nfix:
            fix[names[j]] = centre
        elif rng.random() < 0.75:
            a, b = centre - rng.uniform(0, 3), centre + rng.uniform(0, 3)
            bound[names[j]] = (a if rng.random() > 0.1 else -math.inf,
                               b if rng.random() > 0.1 else math.inf)
        else:
            free.append(names[j])
    return make_query(robot, objective=objective, direction=q0.frame, fix=fix, bound=bound,
                      free=free)


# ---------------------------------------------------------------------------------------------
# LP instances in frame rows (Eq. 7), without a robot


def random_instance(rng, n, m, *, feasible_bias=0.7):
    """Random frame rows M (n, m+1), roles with k <= min(n-1, m-1), values and bounds, tension
    bounds. With probability ``feasible_bias`` the fixed values and bounds are taken around the
    wrench of a random admissible tension vector (so the query is feasible)."""
    M = rng.normal(size=(n, m + 1))
    kind = np.full(n, Kind.FIXED, dtype=np.int8)
    obj = rng.integers(n)
    kind[obj] = Kind.OBJECTIVE
    others = [j for j in rng.permutation(n) if j != obj]
    nfix = rng.integers(0, min(n - 1, m - 1) + 1)
    for j in others[nfix:]:
        kind[j] = Kind.BOUNDED if rng.random() < 0.7 else Kind.FREE
    t_min = rng.uniform(0, 2, m)
    t_max = t_min + rng.uniform(0.5, 5, m)
    w0 = M @ np.append(rng.uniform(t_min, t_max), 1.0)
    around = rng.random() < feasible_bias
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    for j in range(n):
        if kind[j] == Kind.FIXED:
            lo[j] = hi[j] = w0[j] if around else 3 * rng.normal()
        elif kind[j] == Kind.BOUNDED:
            centre = w0[j] if around else 3 * rng.normal()
            a, b = centre - rng.uniform(0, 2), centre + rng.uniform(0, 2)
            side = rng.random()
            lo[j] = -math.inf if side < 0.15 else a
            hi[j] = math.inf if 0.15 <= side < 0.3 else b
    return M, kind, lo, hi, t_min, t_max


# ---------------------------------------------------------------------------------------------
# the case families of scripts/agreement.py


def families(rng):
    """Yield (family, robot, poses, frames, query) batches forever: random planar and spatial
    robots with 2 to 12 cables, the paper's robots, tiny or point platforms, duplicated and nearly
    parallel cables, pinned tensions; all-fixed or mixed queries."""
    while True:
        planar = bool(rng.random() < 0.5)
        n = 3 if planar else 6
        fam = rng.choice(["random", "random", "random", "paper", "tiny", "twins", "pinned"])
        gravity = bool(rng.random() < 0.5)
        tilt = 0.5
        if fam == "paper":
            robot = load_robot(EXAMPLES / f"{rng.choice(PAPER)}.toml")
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
        frames = random_frames(rng, robot, D)
        poses = random_poses(rng, robot, P, tilt)
        yield (f"{fam}/{'mixed' if not q.all_fixed else 'fixed'}/{robot.model}", robot, poses,
               frames, q)
