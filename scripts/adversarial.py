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
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import sys
import time
import traceback
from dataclasses import dataclass, field

import numpy as np

from cablewec.query import rotate_rows

#: Poses x directions of a group, drawn per group (both engine paths: few poses / many, one
#: direction / several / more than the basis-path limit of 16).
SIZES = ((1, 1), (1, 4), (3, 5), (8, 1), (12, 3), (4, 20), (24, 2))
#: Relative offsets of the "epsilon away" cases.
EPSILONS = (0.0, 1e-12, 1e-9, 1e-6)
#: Length scales: millimetres, metres, kilometres.
SCALES = (1e-3, 1.0, 1e3)
#: Disagreements kept as examples in a report (the first ones found).
MAX_EXAMPLES = 200


# ---------------------------------------------------------------------------------------------
# building blocks


@dataclass
class Group:
    """One group of cases: a robot, poses ``(P, pose_dim)`` (radians), a query, frames
    ``(D, n, n)``."""

    family: str
    seed: int
    index: int
    robot: object
    poses: np.ndarray
    query: object
    frames: np.ndarray
    notes: dict = field(default_factory=dict)

    @property
    def size(self) -> int:
        return int(self.poses.shape[0] * self.frames.shape[0])


def _robot(model, anchors, attach, t_min, t_max, *, plane=None, mass=0.0):
    from cablewec.robot import Robot

    return Robot(model=model, plane=plane, anchors=np.asarray(anchors, float),
                 attachments=np.asarray(attach, float), t_min=t_min, t_max=t_max, mass=mass)


def _tensions(rng, m: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Tension bounds: ordinary, zero minimum, huge ratios (1e-6 .. 1e6), or partly pinned."""
    mode = rng.choice(["normal", "zero_min", "ratio", "pinned", "mixed_scale"],
                      p=[0.35, 0.15, 0.2, 0.15, 0.15])
    if mode == "ratio":
        t_min = np.full(m, 1e-6)
        t_max = np.full(m, 1e6)
    elif mode == "mixed_scale":
        t_min = 10.0 ** rng.uniform(-6, 0, m)
        t_max = 10.0 ** rng.uniform(1, 6, m)
    else:
        t_min = rng.uniform(0.5, 5, m) * (mode != "zero_min")
        t_max = t_min + rng.uniform(5, 100, m)
        if mode == "pinned":
            k = int(rng.integers(1, max(2, m // 3) + 1))
            t_max[:k] = t_min[:k]
    return t_min, t_max, str(mode)


def _spread(rng, m: int, k: int, radius: float) -> np.ndarray:
    """m anchors spread around the origin (a circle, k = 2; a sphere, k = 3)."""
    if k == 2:
        phi = np.sort(rng.uniform(0, 2 * np.pi, m))
        return radius * np.column_stack([np.cos(phi), np.sin(phi)])
    v = rng.normal(size=(m, 3))
    return radius * v / np.linalg.norm(v, axis=1, keepdims=True)


def _layout(rng, planar: bool, m: int, scale: float):
    k = 2 if planar else 3
    anchors = _spread(rng, m, k, 1.5 * scale)
    attach = scale * rng.uniform(-0.3, 0.3, (m, k))
    return anchors, attach


def _world_attach(robot, pose) -> np.ndarray:
    """Attachment points in world coordinates of the robot's own ``dim`` at ``pose``."""
    from cablewec.pose import embed, orientation, position

    Q = orientation(robot, pose[None])[0]
    pts = position(robot, pose[None])[0] + embed(robot, robot.attachments) @ Q.T
    if robot.planar:
        return pts[:, [0, 1 if robot.plane == "xy" else 2]]
    return pts


def _finish_robot(rng, planar, anchors, attach, tension=None, *, gravity=None):
    m = anchors.shape[0]
    t_min, t_max, tmode = _tensions(rng, m) if tension is None else (*tension, "given")
    if gravity is None:
        gravity = bool(rng.random() < 0.5)
    mass = 0.0
    if gravity:  # a weight comparable to the cables' reach
        mass = float(rng.uniform(0.05, 0.5) * np.mean(t_max) / 9.81)
    plane = None
    if planar:
        plane = "xz" if gravity else str(rng.choice(["xy", "xz"]))
    model = "planar" if planar else "spatial"
    return _robot(model, anchors, attach, t_min, t_max, plane=plane, mass=mass), tmode


def _random_pose(rng, robot, scale, tilt=0.4) -> np.ndarray:
    if robot.planar:
        return np.array([*rng.uniform(-0.4, 0.4, 2) * scale, rng.uniform(-tilt, tilt)])
    return np.array([*rng.uniform(-0.4, 0.4, 3) * scale, *rng.uniform(-tilt, tilt, 3)])


def _random_poses(rng, robot, P: int, scale: float) -> np.ndarray:
    """``P`` poses of :func:`_random_pose`, ``(P, pose_dim)``."""
    return np.array([_random_pose(rng, robot, scale) for _ in range(P)])


def _poses_near(rng, robot, p0: np.ndarray, P: int, scale: float) -> np.ndarray:
    """P poses: p0 itself, then p0 moved by 1e-12, 1e-9, 1e-6 (relative) in random directions."""
    out = [p0]
    while len(out) < P:
        eps = EPSILONS[len(out) % len(EPSILONS)] or EPSILONS[1 + len(out) % 3]
        step = rng.normal(size=p0.size)
        step /= np.linalg.norm(step)
        d = step * eps
        d[: robot.dim] *= scale
        out.append(p0 + d)
    return np.array(out)


def _random_frames(rng, robot, D: int) -> np.ndarray:
    from cablewec.direction import frames_from_directions

    if rng.random() < 0.3:  # world axes: exact ties between facets
        axes = np.vstack([np.eye(robot.dim), -np.eye(robot.dim)])
        fr = frames_from_directions(robot, axes[rng.integers(0, len(axes), D)])
    else:
        fr = frames_from_directions(robot, rng.normal(size=(D, robot.dim)))
    if robot.planar:
        fr[rng.random(D) < 0.5, 2, 2] = -1.0
    return fr


def _torque_scale(robot) -> float:
    return float(max(np.abs(robot.attachments).max(), 1e-3 * robot.length_scale))


def _query(rng, robot, *, kind=None):
    """An all-fixed query (zero or random fixed values) or a mixed one (bounded / free)."""
    from cablewec.direction import component_names
    from cablewec.query import make_query

    objective = "torque" if rng.random() < 0.3 else "force"
    n, m = robot.n, robot.m
    kmax = min(n - 1, m - 1)
    if kind is None:
        kind = "mixed" if kmax < n - 1 else str(rng.choice(["zero", "fixed", "mixed"],
                                                             p=[0.4, 0.25, 0.35]))
    names = component_names(robot)
    g = 0 if objective == "force" else (2 if robot.planar else 3)
    fscale = 0.05 * float(np.mean(robot.t_max))
    tscale = fscale * _torque_scale(robot)

    def sc(j):
        torque_comp = j >= (2 if robot.planar else 3)
        return tscale if torque_comp else fscale

    if kind == "zero":
        return make_query(robot, objective=objective), kind
    others = [j for j in range(n) if j != g]
    if kind == "fixed":
        fix = {names[j]: float(rng.normal(0, sc(j))) for j in others}
        return make_query(robot, objective=objective, fix=fix), kind
    fix, bound, free = {}, {}, []
    for j in rng.permutation(others):
        r = rng.random()
        s = sc(int(j))
        if r < 0.4 and len(fix) < kmax:
            fix[names[j]] = 0.0 if rng.random() < 0.5 else float(rng.normal(0, s))
        elif r < 0.8:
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
    if len(fix) == len(others):
        nm = next(iter(fix))
        del fix[nm]
        free.append(nm)
    return make_query(robot, objective=objective, fix=fix, bound=bound, free=free), kind


# ---------------------------------------------------------------------------------------------
# families: each returns (robot, poses, query, frames, notes)


def fam_random(rng, P, D, scale):
    planar = bool(rng.random() < 0.5)
    n = 3 if planar else 6
    m = int(rng.integers(2, 17))
    robot, tmode = _finish_robot(rng, planar, *_layout(rng, planar, m, scale))
    q, qk = _query(rng, robot, kind=None if m > n - 1 else "mixed")
    poses = _random_poses(rng, robot, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk}


def fam_duplicate(rng, P, D, scale):
    """Cables sharing anchor AND attachment (exact duplicates), or nearly (eps apart)."""
    planar = bool(rng.random() < 0.5)
    n = 3 if planar else 6
    m = int(rng.integers(n + 1, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    k = int(rng.integers(1, max(2, m // 2)))
    src = rng.integers(0, m - k, k)
    eps = float(rng.choice(EPSILONS))
    for j, s in enumerate(src):
        i = m - k + j
        anchors[i] = anchors[s] + eps * scale * rng.normal(size=anchors.shape[1])
        attach[i] = attach[s] + eps * scale * rng.normal(size=attach.shape[1])
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot)
    poses = _random_poses(rng, robot, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk,
                                                           "duplicates": k, "eps": eps}


def fam_shared_anchor(rng, P, D, scale):
    """Several cables from one anchor (to distinct attachments), or to one attachment."""
    planar = bool(rng.random() < 0.5)
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    k = int(rng.integers(2, m + 1))
    if rng.random() < 0.5:
        anchors[:k] = anchors[0]
        what = "anchor"
    else:
        attach[:k] = attach[0]
        what = "attachment"
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot)
    poses = _random_poses(rng, robot, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk,
                                                           "shared": what, "k": k}


def fam_parallel(rng, P, D, scale):
    """At a pose p0 some cables are exactly parallel (or antiparallel): each anchor on the line
    through its attachment point along a common direction; poses p0 and p0 + eps."""
    planar = bool(rng.random() < 0.5)
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    robot0, _ = _finish_robot(rng, planar, anchors, attach, tension=(np.ones(m), 2 * np.ones(m)),
                              gravity=False)
    p0 = _random_pose(rng, robot0, scale)
    world = _world_attach(robot0, p0)
    u = rng.normal(size=anchors.shape[1])
    u /= np.linalg.norm(u)
    k = int(rng.integers(2, m + 1))
    for i in range(k):
        sign = -1.0 if (rng.random() < 0.3) else 1.0
        anchors[i] = world[i] + sign * rng.uniform(0.5, 2.0) * scale * u
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot)
    poses = _poses_near(rng, robot, p0, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk,
                                                           "parallel": k}


def fam_mirror(rng, P, D, scale):
    """A layout symmetric about a plane (pairs of mirrored cables), the platform on it."""
    planar = bool(rng.random() < 0.5)
    k = 2 if planar else 3
    half = int(rng.integers(1, 9))
    a, b = _layout(rng, planar, half, scale)
    a[:, 1] = np.abs(a[:, 1]) + 0.1 * scale
    b[:, 1] = np.abs(b[:, 1])
    flip = np.ones(k)
    flip[1] = -1.0
    anchors = np.vstack([a, a * flip])
    attach = np.vstack([b, b * flip])
    t_min, t_max, tmode = _tensions(rng, half)
    robot, _ = _finish_robot(rng, planar, anchors, attach,
                             tension=(np.tile(t_min, 2), np.tile(t_max, 2)))
    q, qk = _query(rng, robot)
    if planar:
        p0 = np.array([rng.uniform(-0.4, 0.4) * scale, 0.0, 0.0])
    else:
        p0 = np.array([rng.uniform(-0.4, 0.4) * scale, 0.0, rng.uniform(-0.4, 0.4) * scale,
                       0.0, 0.0, 0.0])
    poses = _poses_near(rng, robot, p0, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk}


def fam_collinear(rng, P, D, scale):
    """All anchors on one line (planar, spatial) or one plane (spatial), the platform on it."""
    planar = bool(rng.random() < 0.5)
    k = 2 if planar else 3
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    coplanar = (not planar) and rng.random() < 0.5
    if coplanar:
        anchors[:, 2] = 0.0
    else:
        line = rng.normal(size=k)
        line /= np.linalg.norm(line)
        anchors = np.outer(rng.uniform(-1.5, 1.5, m) * scale, line)
    if rng.random() < 0.5:
        attach[:] = 0.0  # point platform: every cable in the line / plane
    elif coplanar:
        attach[:, 2] = 0.0
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot)
    if coplanar:
        p0 = np.array([*rng.uniform(-0.4, 0.4, 2) * scale, 0.0, 0.0, 0.0, 0.0])
    elif planar:
        p0 = np.array([*(rng.uniform(-1, 1) * scale * anchors[0] / max(
            np.linalg.norm(anchors[0]), 1e-300)), 0.0])
    else:
        p0 = np.array([*(rng.uniform(-1, 1) * scale * line), 0.0, 0.0, 0.0])
    poses = _poses_near(rng, robot, p0, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk,
                                                           "coplanar": bool(coplanar)}


def fam_through_com(rng, P, D, scale):
    """Every cable through the centre of mass: a point platform, or anchors on the rays from the
    centre of mass through the attachment points at p0 (r x u = 0: no torque authority)."""
    planar = bool(rng.random() < 0.5)
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    point = rng.random() < 0.5
    if point:
        attach[:] = 0.0
        robot, tmode = _finish_robot(rng, planar, anchors, attach)
        p0 = _random_pose(rng, robot, scale)
    else:
        robot0, _ = _finish_robot(rng, planar, anchors, attach,
                                  tension=(np.ones(m), 2 * np.ones(m)), gravity=False)
        p0 = _random_pose(rng, robot0, scale)
        world = _world_attach(robot0, p0)
        com = p0[: robot0.dim]
        for i in range(m):
            r = world[i] - com
            nr = np.linalg.norm(r)
            if nr > 0:
                anchors[i] = world[i] + rng.uniform(0.5, 2) * scale * r / nr
        robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot)
    poses = _poses_near(rng, robot, p0, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk,
                                                           "point": bool(point)}


def fam_on_line(rng, P, D, scale):
    """A point platform on the line between two anchors (two antiparallel cables)."""
    planar = bool(rng.random() < 0.5)
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    attach[:] = 0.0
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    t = rng.uniform(0.1, 0.9)
    pos = (1 - t) * anchors[0] + t * anchors[1]
    p0 = np.concatenate([pos, np.zeros(robot.pose_dim - robot.dim)])
    q, qk = _query(rng, robot)
    poses = _poses_near(rng, robot, p0, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk}


def fam_zero_length(rng, P, D, scale):
    """An attachment point on (or a tiny distance from) its anchor: invalid or nearly so."""
    from cablewec import tolerances as tol

    planar = bool(rng.random() < 0.5)
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    robot0, _ = _finish_robot(rng, planar, anchors, attach, tension=(np.ones(m), 2 * np.ones(m)),
                              gravity=False)
    p0 = _random_pose(rng, robot0, scale)
    i = int(rng.integers(m))
    anchors[i] = _world_attach(robot0, p0)[i]
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot)
    L = robot.length_scale
    z = tol.ZERO_CABLE_LENGTH_RTOL
    dists = (0.0, 1e-12, 1e-9, 0.5 * z, 1.01 * z, 2 * z, 10 * z, 1000 * z)
    poses = [p0]
    while len(poses) < P:
        d = dists[len(poses) % len(dists)]
        step = rng.normal(size=robot.dim)
        p = p0.copy()
        p[: robot.dim] += d * L * step / np.linalg.norm(step)
        poses.append(p)
    return robot, np.array(poses), q, _random_frames(rng, robot, D), {"tension": tmode,
                                                                      "query": qk}


def fam_tiny_platform(rng, P, D, scale):
    """A platform 1e-4 .. 1e-12 of the frame's size: S nearly rank-deficient."""
    planar = bool(rng.random() < 0.5)
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    s = float(rng.choice([1e-4, 1e-6, 1e-9, 1e-12]))
    robot, tmode = _finish_robot(rng, planar, anchors, attach * s)
    q, qk = _query(rng, robot)
    poses = _random_poses(rng, robot, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk,
                                                           "platform": s}


def fam_underactuated(rng, P, D, scale):
    """m < n cables (planar 2; spatial 2..5) with bounded / free components (k <= m - 1)."""
    planar = bool(rng.random() < 0.4)
    n = 3 if planar else 6
    m = int(rng.integers(2, n))
    anchors, attach = _layout(rng, planar, m, scale)
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot, kind="mixed")
    poses = _random_poses(rng, robot, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk}


def _frames_orthogonal(rng, robot, c: np.ndarray, objective: str, D: int) -> np.ndarray:
    """D frames whose objective axis e satisfies c . e = 0."""
    from cablewec.direction import complete_frame, planar_frames, spatial_frames

    if robot.planar:
        if objective == "torque":  # c has no torque part: any frame, either normal's sign
            fr = planar_frames(rng.uniform(0, 2 * np.pi, D))
            fr[rng.random(D) < 0.5, 2, 2] = -1.0
            return fr
        th = math.atan2(-c[0], c[1]) + np.pi * (rng.random(D) < 0.5)
        return planar_frames(th)
    part = c[:3] if objective == "force" else c[3:]
    out = []
    for _ in range(D):
        d = rng.normal(size=3)
        if np.linalg.norm(part) > 0:
            p = part / np.linalg.norm(part)
            d -= (d @ p) * p
        out.append(complete_frame(d / np.linalg.norm(d)))
    return spatial_frames(np.array(out))


def fam_boundary(rng, P, D, scale):
    """The zero wrench exactly at a vertex of the available wrench set Z (an extra external
    wrench -V moves the vertex V to the origin) and directions in the vertex's supporting plane:
    the all-zero query is just feasible, the WEC exactly 0. Variants: the vertex moved by 1e-12,
    1e-9, 1e-6 (relative) along the normal, outward (infeasible) or inward (feasible)."""
    from cablewec.query import make_query
    from cablewec.wrench_matrix import wrench_matrix

    planar = bool(rng.random() < 0.5)
    n = 3 if planar else 6
    m = int(rng.integers(n, 17))
    robot, tmode = _finish_robot(rng, planar, *_layout(rng, planar, m, scale))
    objective = "torque" if rng.random() < 0.3 else "force"
    p0 = _random_pose(rng, robot, scale)
    W = wrench_matrix(robot, p0[None], strict=False)[0]
    S = W[:, :-1]
    c = rng.normal(size=n)
    if planar and objective == "torque":
        c[2] = 0.0
    c /= np.linalg.norm(c)
    tau = np.where(c @ S > 0, robot.t_max, robot.t_min)
    V = W @ np.append(tau, 1.0)
    wscale = float(np.sum(np.linalg.norm(S, axis=0) * robot.t_max) + np.linalg.norm(W[:, -1]))
    eps = float(rng.choice(EPSILONS))
    side = float(rng.choice([-1.0, 1.0]))
    extra = -V + side * eps * wscale * c
    q = make_query(robot, objective=objective, extra_wrench=extra)
    frames = _frames_orthogonal(rng, robot, c, objective, D)
    poses = _poses_near(rng, robot, p0, P, scale)
    return robot, poses, q, frames, {"tension": tmode, "query": "zero", "eps": eps,
                                     "side": "out" if side > 0 else "in"}


def fam_boundary_bound(rng, P, D, scale):
    """A bounded component whose upper bound is exactly its smallest achievable value (HiGHS),
    so the query is just feasible on a face; variants 1e-12, 1e-9, 1e-6 (relative) either side."""
    from scipy.optimize import linprog

    from cablewec import tolerances as tol
    from cablewec.query import Kind, make_query
    from cablewec.wrench_matrix import wrench_matrix

    planar = bool(rng.random() < 0.5)
    n = 3 if planar else 6
    m = int(rng.integers(2, 17))
    robot, tmode = _finish_robot(rng, planar, *_layout(rng, planar, m, scale))
    for _ in range(20):
        q, _ = _query(rng, robot, kind="mixed")
        if np.any(q.kind == Kind.BOUNDED):
            break
    else:
        return fam_underactuated(rng, P, D, scale)
    j = int(rng.choice(np.flatnonzero(q.kind == Kind.BOUNDED)))
    p0 = _random_pose(rng, robot, scale)
    W = wrench_matrix(robot, p0[None], extra_wrench=q.extra_wrench, strict=False)[0]
    if not np.all(np.isfinite(W)):
        return fam_underactuated(rng, P, D, scale)
    M = rotate_rows(q.frame, W)
    A, b = M[:, :-1], M[:, -1]
    fixed = np.flatnonzero(q.kind == Kind.FIXED)
    a_ub, b_ub = [], []
    for i in np.flatnonzero(q.kind == Kind.BOUNDED):
        if i == j:
            continue
        if np.isfinite(q.hi[i]):
            a_ub.append(A[i])
            b_ub.append(q.hi[i] - b[i])
        if np.isfinite(q.lo[i]):
            a_ub.append(-A[i])
            b_ub.append(b[i] - q.lo[i])
    res = linprog(A[j], A_ub=np.array(a_ub) if a_ub else None,
                  b_ub=np.array(b_ub) if b_ub else None,
                  A_eq=A[fixed] if fixed.size else None,
                  b_eq=(q.lo[fixed] - b[fixed]) if fixed.size else None,
                  bounds=np.column_stack([q.t_min, q.t_max]), method="highs",
                  options=dict(tol.HIGHS_OPTIONS))
    if res.status != 0:
        return fam_underactuated(rng, P, D, scale)
    mu = float(A[j] @ res.x + b[j])
    wscale = float(np.sum(np.abs(A) @ q.t_max) + np.linalg.norm(b)) / n
    eps = float(rng.choice(EPSILONS))
    side = float(rng.choice([-1.0, 1.0]))
    hi = mu + side * eps * max(wscale, abs(mu))
    span = max(1.0, abs(mu)) * float(rng.uniform(0.1, 2))
    lo = -math.inf if rng.random() < 0.5 else hi - span
    names = q.names
    fix = {names[i]: float(q.lo[i]) for i in fixed}
    bound = {names[i]: (float(q.lo[i]), float(q.hi[i]))
             for i in np.flatnonzero(q.kind == Kind.BOUNDED) if i != j}
    bound[names[j]] = (lo, hi)
    free = [names[i] for i in np.flatnonzero(q.kind == Kind.FREE)]
    q2 = make_query(robot, objective=q.objective, direction=q.frame, fix=fix, bound=bound,
                    free=free, extra_wrench=q.extra_wrench)
    poses = _poses_near(rng, robot, p0, P, scale)
    frames = np.concatenate([q.frame[None], _random_frames(rng, robot, D - 1)])
    return robot, poses, q2, frames, {"tension": tmode, "query": "mixed", "eps": eps,
                                      "side": "out" if side < 0 else "in", "bounded": names[j]}


def fam_axis_aligned(rng, P, D, scale):
    """Singular layouts laid on exact axes (issue 9): cables collinear through the centre of
    mass, or parallel with attachments on a perpendicular axis, along a named world axis; poses
    moved along that axis and turned by multiples of 90 degrees; directions along named axes. The
    rows that are zero for every tension must be read as ``0 = v`` (a row of 6e-17 scaled up into
    a binding constraint gave 0 N for 9 N, and infeasible for 40 N)."""
    from cablewec.direction import planar_frames, spatial_frames
    from cablewec.pose import rot_x, rot_y, rot_z

    planar = bool(rng.random() < 0.5)
    dim = 2 if planar else 3
    m = int(rng.integers(2, 9))
    ax = int(rng.integers(dim))
    axis = np.zeros(dim)
    axis[ax] = 1.0
    perp = np.zeros(dim)
    perp[(ax + 1 + int(rng.integers(dim - 1))) % dim] = 1.0
    length = 2.0 * scale
    signs = rng.choice([-1.0, 1.0], m)
    if rng.random() < 0.5:  # collinear through the centre of mass
        attach = np.zeros((m, dim))
        layout = "collinear"
    else:  # parallel, attachments on the perpendicular axis (quarter-scale steps: exact)
        attach = np.outer(0.25 * scale * rng.integers(-2, 3, m), perp)
        layout = "parallel"
    anchors = attach + np.outer(signs * length, axis)
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot)
    k = robot.pose_dim - robot.dim
    poses = np.zeros((P, robot.pose_dim))
    poses[:, :dim] = np.outer(0.125 * scale * rng.integers(-3, 4, P), axis)
    if layout == "collinear" or rng.random() < 0.5:
        poses[:, dim:] = np.radians(90.0 * rng.integers(-4, 5, (P, k)))
    quarter = np.radians(90.0 * rng.integers(-4, 5, (D, 3)))  # as "90" or "rz:90,rx:-180"
    if robot.planar:
        frames = planar_frames(quarter[:, 0])
        frames[rng.random(D) < 0.5, 2, 2] = -1.0
    else:
        frames = spatial_frames(rot_z(quarter[:, 0]) @ rot_y(quarter[:, 1]) @ rot_x(quarter[:, 2]))
    return robot, poses, q, frames, {"tension": tmode, "query": qk, "layout": layout}


FAMILIES = {
    "random": fam_random,
    "duplicate": fam_duplicate,
    "shared_anchor": fam_shared_anchor,
    "parallel": fam_parallel,
    "mirror": fam_mirror,
    "collinear": fam_collinear,
    "through_com": fam_through_com,
    "on_line": fam_on_line,
    "zero_length": fam_zero_length,
    "tiny_platform": fam_tiny_platform,
    "underactuated": fam_underactuated,
    "boundary": fam_boundary,
    "boundary_bound": fam_boundary_bound,
}
_NAMES = tuple(FAMILIES)
#: Families added after replay references were published: groups ``EXTRA_BASE + k`` (so that
#: every earlier ``--seed S --replay G`` still names the same case).
EXTRA_FAMILIES = {"axis_aligned": fam_axis_aligned}
EXTRA_BASE = 10**6
_EXTRA_NAMES = tuple(EXTRA_FAMILIES)


def _group_rng(seed: int, index: int) -> np.random.Generator:
    return np.random.default_rng([seed, index])


def group_size(seed: int, index: int) -> int:
    """Cases in group ``index`` (P x D), without building it."""
    rng = _group_rng(seed, index)
    P, D = SIZES[int(rng.integers(len(SIZES)))]
    return P * D


def make_group(seed: int, index: int) -> Group:
    """Group ``index`` of run ``seed``: family ``index mod len(FAMILIES)``."""
    rng = _group_rng(seed, index)
    P, D = SIZES[int(rng.integers(len(SIZES)))]
    if index >= EXTRA_BASE:
        family = _EXTRA_NAMES[(index - EXTRA_BASE) % len(_EXTRA_NAMES)]
        make = EXTRA_FAMILIES[family]
    else:
        family = _NAMES[index % len(_NAMES)]
        make = FAMILIES[family]
    scale = float(rng.choice(SCALES, p=[0.25, 0.5, 0.25]))
    robot, poses, q, frames, notes = make(rng, P, D, scale)
    notes = {"scale": scale, **notes}
    return Group(family, seed, index, robot, np.asarray(poses, float), q,
                 np.asarray(frames, float), notes)


# ---------------------------------------------------------------------------------------------
# checking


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
                  "by_highs", "optimal", "infeasible", "invalid", "solver_error"):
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
        return (self.crashes + self.status_disagreements + self.value_disagreements
                + self.tension_failures)

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in (
            "cases", "groups", "crashes", "status_disagreements", "value_disagreements",
            "strict_value_disagreements", "highs_off", "highs_failed", "tension_failures",
            "by_highs", "optimal", "infeasible", "invalid", "solver_error", "worst_rel",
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


def reference(group: Group):
    """HiGHS on every case, from the public ``wrench_matrix``: ``W``, values and status
    ``(P, D)``, tensions ``(P, D, m)``. The ``axis_aligned`` family is solved on its ideal data
    (:func:`_ideal_rows`), independently of the library's exact-zero rules."""
    from cablewec.result import INVALID_POSE
    from cablewec.solvers.highs import solve_frame_lp
    from cablewec.wrench_matrix import wrench_matrix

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
    from cablewec.query import Kind

    if tau is None or not np.all(np.isfinite(tau)):
        return False
    ts = float(np.max(q.t_max))
    if np.any(tau < q.t_min - 1e-9 * ts) or np.any(tau > q.t_max + 1e-9 * ts):
        return False
    comps = T.T @ (W @ np.append(tau, 1.0))
    wscale = float(np.sum(np.linalg.norm(W[:, :-1], axis=0) * np.abs(q.t_max))
                   + np.linalg.norm(W[:, -1]) + np.nansum(np.abs(np.where(
                       np.isfinite(q.lo), q.lo, 0))) + 1e-300)
    tol_ = 1e-9 * wscale
    if abs(comps[q.objective_index] - value) > tol_:
        return False
    for j in range(len(comps)):
        if q.kind[j] == Kind.FIXED and abs(comps[j] - q.lo[j]) > tol_:
            return False
        if q.kind[j] == Kind.BOUNDED and not (q.lo[j] - tol_ <= comps[j] <= q.hi[j] + tol_):
            return False
    return True


def wrench_scale(W: np.ndarray, q) -> float:
    """The scale of the wrenches at a pose (N, N·m): ``max_i |s_i| max|tau_i| + |w_e| + |v|``.

    Values are compared to ``max(AGREEMENT_ATOL, AGREEMENT_SCALE_RTOL * scale)`` in absolute
    terms: below that they are at the rounding resolution of the LP's own data.
    """
    cols = np.linalg.norm(W[:, :-1], axis=0) * np.maximum(np.abs(q.t_min), np.abs(q.t_max))
    fixed = np.where(np.isfinite(q.lo), np.abs(q.lo), 0.0)
    return float(np.max(cols, initial=0.0) + np.linalg.norm(W[:, -1]) + np.sum(fixed))


def _row_scale(A: np.ndarray, b: np.ndarray, j: int, ts: float) -> float:
    return float(np.max(np.abs(A[j]))) * ts + abs(b[j]) + 1e-300


def violation(M: np.ndarray, q, tau) -> float:
    """Largest relative violation of the query's constraints by the tensions ``tau`` (clipped to
    their bounds), each row relative to its scale (largest |coefficient| x largest tension +
    |external part|); inf without tensions."""
    from cablewec.query import Kind

    if tau is None or not np.all(np.isfinite(tau)):
        return float("inf")
    A, b = M[:, :-1], M[:, -1]
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    c = M @ np.append(np.clip(tau, q.t_min, q.t_max), 1.0)
    worst = 0.0
    for j in range(len(q.kind)):
        if q.kind[j] in (Kind.FIXED, Kind.BOUNDED):
            over = max(c[j] - q.hi[j] if np.isfinite(q.hi[j]) else 0.0,
                       q.lo[j] - c[j] if np.isfinite(q.lo[j]) else 0.0, 0.0)
            worst = max(worst, over / _row_scale(A, b, j, ts))
    return worst


def infeasibility(M: np.ndarray, q, *witnesses) -> float:
    """Smallest relative violation of the query's constraints over tensions within bounds (an LP
    with one slack s: ``|row_j(tau) - v_j| <= s * scale_j``, row scales as :func:`violation`),
    or less if one of the ``witnesses`` (tension vectors) does better -- HiGHS's own LP can stop
    short on a knife-edge. 0 if feasible, tiny on a knife-edge."""
    from scipy.optimize import linprog

    from cablewec import tolerances as tol
    from cablewec.query import Kind

    best = min([violation(M, q, w) for w in witnesses] + [float("inf")])
    A, b = M[:, :-1], M[:, -1]
    m = A.shape[1]
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    rows, rhs = [], []
    for j in range(len(q.kind)):
        sc = _row_scale(A, b, j, ts)
        if q.kind[j] in (Kind.FIXED, Kind.BOUNDED):
            if np.isfinite(q.hi[j]):
                rows.append(np.append(A[j] / sc, -1.0))
                rhs.append((q.hi[j] - b[j]) / sc)
            if np.isfinite(q.lo[j]):
                rows.append(np.append(-A[j] / sc, -1.0))
                rhs.append((b[j] - q.lo[j]) / sc)
    if not rows:
        return 0.0
    c = np.zeros(m + 1)
    c[-1] = 1.0
    bounds = [*zip(q.t_min, q.t_max, strict=True), (0, None)]
    res = linprog(c, A_ub=np.array(rows), b_ub=np.array(rhs), bounds=bounds, method="highs",
                  options=dict(tol.HIGHS_OPTIONS))
    if res.status == 0:
        best = min(best, float(res.x[-1]), violation(M, q, res.x[:-1]))
    return best


def exact_vertex_value(M: np.ndarray, q, tau: np.ndarray):
    """The objective at the vertex the tensions ``tau`` sit on, in exact rational arithmetic on
    the floating-point data ``M`` (tensions at a bound within 1e-9 of the tension scale are on
    it; the others solve the active rows exactly), if that vertex meets every constraint exactly;
    None if the vertex cannot be identified (not a vertex) or is not exactly feasible. A value
    returned is therefore a proven lower bound of the true maximum."""
    from fractions import Fraction

    from cablewec.query import Kind

    if tau is None or not np.all(np.isfinite(tau)):
        return None
    A, b = M[:, :-1], M[:, -1]
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    at = {}
    for i, t in enumerate(tau):
        if abs(t - q.t_min[i]) <= 1e-9 * ts:
            at[i] = Fraction(float(q.t_min[i]))
        elif abs(t - q.t_max[i]) <= 1e-9 * ts:
            at[i] = Fraction(float(q.t_max[i]))
    free = [i for i in range(len(tau)) if i not in at]
    comps = M @ np.append(tau, 1.0)
    active = []
    for j in range(len(q.kind)):
        sc = float(np.max(np.abs(A[j]))) * ts + abs(b[j])
        if q.kind[j] == Kind.FIXED:
            active.append((j, q.lo[j]))
        elif q.kind[j] == Kind.BOUNDED:
            for v in (q.lo[j], q.hi[j]):
                if np.isfinite(v) and abs(comps[j] - v) <= 1e-9 * sc:
                    active.append((j, v))
                    break
    if len(active) < len(free):
        return None
    k = len(free)
    rows = []
    for j, v in active:
        r = [Fraction(float(A[j, i])) for i in free]
        rhs = Fraction(float(v)) - Fraction(float(b[j])) - sum(
            Fraction(float(A[j, i])) * t for i, t in at.items())
        rows.append(r + [rhs])
    for c in range(k):  # Gaussian elimination, exact; extra rows (a degenerate vertex) left over
        piv = next((r for r in range(c, len(rows)) if rows[r][c] != 0), None)
        if piv is None:
            return None
        rows[c], rows[piv] = rows[piv], rows[c]
        for r in range(len(rows)):
            if r != c and rows[r][c] != 0:
                f = rows[r][c] / rows[c][c]
                rows[r] = [x - f * y for x, y in zip(rows[r], rows[c], strict=True)]
    x = {i: rows[c][k] / rows[c][c] for c, i in enumerate(free)}
    if any(not (Fraction(float(q.t_min[i])) <= x[i] <= Fraction(float(q.t_max[i])))
           for i in free):
        return None
    full = {**at, **x}

    def row(j):
        return Fraction(float(b[j])) + sum(Fraction(float(A[j, i])) * t for i, t in full.items())

    for j in range(len(q.kind)):  # every constraint met exactly, not only the active ones
        if q.kind[j] == Kind.FIXED and row(j) != Fraction(float(q.lo[j])):
            return None
        if q.kind[j] == Kind.BOUNDED:
            v = row(j)
            if (np.isfinite(q.lo[j]) and v < Fraction(float(q.lo[j]))) or (
                    np.isfinite(q.hi[j]) and v > Fraction(float(q.hi[j]))):
                return None
    return float(row(q.objective_index))


def exact_dual_bound(M: np.ndarray, q, tau: np.ndarray):
    """A proven upper bound of the maximum, in exact rational arithmetic on the floating-point
    data ``M``, from multipliers fitted to the vertex the tensions ``tau`` sit on; None without
    tensions or multipliers.

    For multipliers ``y`` of the constrained rows (any sign for a fixed row, ``y >= 0`` paired with
    a bounded row's upper bound, ``y <= 0`` with its lower bound) every feasible tau has
    ``c.tau = y.(A tau) + d.tau <= y.(v - b) + sum_i max(d_i t_min_i, d_i t_max_i)``, where
    ``d = c - A^T y``. ``y`` is the least-squares solution of ``A_F^T y = c_F`` over the tensions
    strictly inside their bounds (floating point, then taken as exact): its rounding only
    loosens the bound. With :func:`exact_vertex_value` (a lower bound) it pins the optimum.
    """
    from fractions import Fraction

    from cablewec.query import Kind

    if tau is None or not np.all(np.isfinite(tau)):
        return None
    A, b = M[:, :-1], M[:, -1]
    g = q.objective_index
    ts = float(np.max(np.abs(q.t_max))) or 1.0
    comps = M @ np.append(tau, 1.0)
    rows, side = [], []  # (row, value paired with it, sign allowed: 0 any, +1, -1)
    for j in range(len(q.kind)):
        sc = float(np.max(np.abs(A[j]))) * ts + abs(b[j])
        if q.kind[j] == Kind.FIXED:
            rows.append(j)
            side.append((float(q.lo[j]), 0))
        elif q.kind[j] == Kind.BOUNDED:
            if np.isfinite(q.hi[j]) and abs(comps[j] - q.hi[j]) <= 1e-9 * sc:
                rows.append(j)
                side.append((float(q.hi[j]), 1))
            elif np.isfinite(q.lo[j]) and abs(comps[j] - q.lo[j]) <= 1e-9 * sc:
                rows.append(j)
                side.append((float(q.lo[j]), -1))
    inside = [i for i in range(len(tau)) if q.t_min[i] + 1e-9 * ts < tau[i] < q.t_max[i]
              - 1e-9 * ts]
    if rows and inside:
        y = np.linalg.lstsq(A[np.ix_(rows, inside)].T, A[g, inside], rcond=None)[0]
    else:
        y = np.zeros(len(rows))
    y = [0.0 if (sg > 0 and yj < 0) or (sg < 0 and yj > 0) or not np.isfinite(yj) else float(yj)
         for yj, (_, sg) in zip(y, side, strict=True)]
    bound = Fraction(float(b[g]))
    d = [Fraction(float(A[g, i])) for i in range(len(tau))]
    for yj, j, (v, _) in zip(y, rows, side, strict=True):
        if yj == 0.0:
            continue
        fy = Fraction(yj)
        bound += fy * (Fraction(v) - Fraction(float(b[j])))
        for i in range(len(tau)):
            d[i] -= fy * Fraction(float(A[j, i]))
    for i, di in enumerate(d):
        bound += max(di * Fraction(float(q.t_min[i])), di * Fraction(float(q.t_max[i])))
    return float(bound)


def proven_exact(M: np.ndarray, q, tau, value: float, Wp: np.ndarray) -> bool:
    """Is ``value`` the exact optimum of the LP, within the agreement tolerance? True when the
    vertex ``tau`` sits on is exactly feasible (a lower bound), the multipliers fitted there give
    an upper bound within the tolerance of it, and ``value`` lies within the tolerance too."""
    from cablewec import tolerances as tol

    lower = exact_vertex_value(M, q, tau)
    upper = exact_dual_bound(M, q, tau)
    if lower is None or upper is None or not np.isfinite(value):
        return False
    allowed = max(tol.AGREEMENT_ATOL, tol.AGREEMENT_SCALE_RTOL * wrench_scale(Wp, q),
                  tol.AGREEMENT_RTOL * abs(value))
    return upper - lower <= allowed and abs(value - lower) <= allowed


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


def describe(group: Group) -> dict:
    """Everything needed to rebuild a group without this script."""
    return {"family": group.family, "seed": group.seed, "group": group.index,
            "notes": group.notes, "robot": group.robot.to_dict(),
            "poses_rad": group.poses.tolist(), "query": group.query.to_dict(),
            "frames": group.frames.tolist()}


def check_group(group: Group) -> Report:
    """Engine vs reference on every case of a group."""
    from cablewec import tolerances as tol
    from cablewec.evaluate import evaluate
    from cablewec.result import BY_HIGHS, INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR

    rep = Report(cases=group.size, groups=1)
    fam = {"cases": group.size, "bad": 0, "by_highs": 0}
    tag = {"seed": group.seed, "group": group.index, "family": group.family}
    try:
        W, vr, sr, tr = reference(group)
    except Exception:  # noqa: BLE001 -- a crash is a finding, reported with its traceback
        rep.crashes = group.size
        rep.examples.append({**tag, "crash": "reference", "error": traceback.format_exc(-3)})
        fam["bad"] = group.size
        rep.families[group.family] = fam
        return rep
    try:
        b = evaluate(group.robot, group.poses, group.query, directions=group.frames,
                     solver="auto", tensions=True)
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
    for p, d in np.argwhere(se != sr):
        M = rotate_rows(group.frames[d], W[p])
        if sr[p, d] == SOLVER_ERROR and se[p, d] == OPTIMAL and proven_exact(
                M, group.query, b.tensions[p, d], ve[p, d], W[p]):
            # HiGHS gave no verdict; the engine's value is the exact optimum (pinned between
            # an exactly feasible vertex and a proven upper bound): reported apart
            rep.highs_failed += 1
            rep.classes["status_highs_failed"] = rep.classes.get("status_highs_failed", 0) + 1
            continue
        rep.status_disagreements += 1
        delta = (infeasibility(M, group.query, b.tensions[p, d], tr[p, d])
                 if np.all(np.isfinite(M)) else float("nan"))
        cls = "knife_edge" if delta <= tol.KNIFE_EDGE_RTOL else "clear"
        rep.classes[f"status_{cls}"] = rep.classes.get(f"status_{cls}", 0) + 1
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
        if err > strict:
            rep.strict_value_disagreements += 1
        rel = err / big if big > 0 else 0.0
        excess = err / allowed
        cls = None
        if err > allowed:
            M = rotate_rows(group.frames[d], W[p])
            ex = [x for x in (exact_vertex_value(M, group.query, b.tensions[p, d]),
                              exact_vertex_value(M, group.query, tr[p, d])) if x is not None]
            up = [x for x in (exact_dual_bound(M, group.query, b.tensions[p, d]),
                              exact_dual_bound(M, group.query, tr[p, d])) if x is not None]
            cls = classify(ve[p, d], vr[p, d], ex, allowed, up)
            if cls == "highs_off":  # the reference's error, not the engine's
                rep.highs_off += 1
            else:
                rep.value_disagreements += 1
            rep.classes[f"value_{cls}"] = rep.classes.get(f"value_{cls}", 0) + 1
            if len(rep.examples) < MAX_EXAMPLES:
                rep.examples.append({**tag, "pose": int(p), "direction": int(d),
                                     "engine_value": float(ve[p, d]),
                                     "highs_value": float(vr[p, d]),
                                     "exact": max(ex) if ex else None,
                                     "upper": min(up) if up else None, "rel": rel, "abs": err,
                                     "solver": int(b.solver[p, d]), "class": cls})
        # the worst difference counted against the engine (HiGHS proven off: reported apart)
        if cls != "highs_off" and (excess > rep.worst_excess or rep.worst_case is None):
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
    rep.families[group.family] = fam
    return rep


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
    for fam in _NAMES + _EXTRA_NAMES:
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
sys.path.insert(0, {here!r})
import adversarial as A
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
    from pathlib import Path

    from cablewec import tolerances as tol
    from cablewec.evaluate import evaluate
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
    here = str(Path(__file__).resolve().parent)
    env = dict(os.environ)
    for planar, m, P, kind in ((False, 8, 65536, "zero"), (False, 16, 65536, "zero"),
                               (False, 16, 262144, "zero"), (False, 32, 65536, "zero"),
                               (False, 16, 65536, "mixed"), (True, 16, 65536, "zero")):
        code = _MEMORY_PROBE.format(here=here, planar=planar, m=m, P=P, kind=kind)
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
