"""The case families of ``scripts/adversarial.py``: degenerate geometry, replayable.

Each *case* is one LP of Eq. 7: a robot, a pose, a query and a direction frame. Cases come in
*groups* sharing a robot and a query; a group is rebuilt from ``(seed, group index)`` alone
(:func:`make_group`), so any case can be replayed. Group ``k`` is of family
``FAMILIES[k mod len(FAMILIES)]``; families added later (``EXTRA_FAMILIES``) are groups
``EXTRA_BASE + k``, so that every published ``--seed S --replay G`` still names the same case.

Families (``FAMILIES``): parallel and antiparallel cables (anchors collinear with the attachment
points), duplicated cables (same anchor and attachment), shared anchors, mirror-symmetric layouts
on their symmetry plane, collinear and coplanar anchors with the platform in their plane, point
platforms and cables all through the centre of mass (rank S < n: no torque authority), the
platform on the line between two anchors, cables of (nearly) zero length, tiny platforms,
under-actuated robots (m < n) with bounded components, queries exactly on a feasibility boundary
(the zero wrench at a vertex of the available wrench set, a bound at its extreme value), and each
of those 1e-6, 1e-9 and 1e-12 (relative) away; across them, 2 to 16 cables, mm and km scales,
tension ratios up to 1e12 (t_min 1e-6, t_max 1e6) and pinned cables (t_min == t_max); and
singular layouts laid on exact axes (``axis_aligned``, an extra family).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cablewec.model.query import rotate_rows
from tests.cases import query_roles, random_frames

#: Poses x directions of a group, drawn per group (both engine paths: few poses / many, one
#: direction / several / more than the basis-path limit of 16).
SIZES = ((1, 1), (1, 4), (3, 5), (8, 1), (12, 3), (4, 20), (24, 2))
#: Relative offsets of the "epsilon away" cases.
EPSILONS = (0.0, 1e-12, 1e-9, 1e-6)
#: Length scales: millimetres, metres, kilometres.
SCALES = (1e-3, 1.0, 1e3)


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
    from cablewec.model.robot import Robot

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
    from cablewec.model.pose import embed, orientation, position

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
    """D frames: along random directions (:func:`cases.random_frames`) or, 30 % of the time,
    along world axes (exact ties between facets)."""
    from cablewec.model.direction import frames_from_directions

    if rng.random() >= 0.3:
        return random_frames(rng, robot, D)
    axes = np.vstack([np.eye(robot.dim), -np.eye(robot.dim)])
    fr = frames_from_directions(robot, axes[rng.integers(0, len(axes), D)])
    if robot.planar:
        fr[rng.random(D) < 0.5, 2, 2] = -1.0
    return fr


def _torque_scale(robot) -> float:
    return float(max(np.abs(robot.attachments).max(), 1e-3 * robot.length_scale))


def _query(rng, robot, *, kind=None):
    """An all-fixed query (zero or random fixed values) or a mixed one (bounded / free)."""
    from cablewec.model.direction import component_names
    from cablewec.model.query import make_query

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
    sd = [sc(j) for j in range(n)]
    fix, bound, free = query_roles(rng, names, others, kmax, sd, sd)
    return make_query(robot, objective=objective, fix=fix, bound=bound, free=free), kind


# ---------------------------------------------------------------------------------------------
# families: each returns (robot, poses, query, frames, notes)


def _at_random_poses(rng, planar, anchors, attach, P, D, scale, *, kind=None, **notes):
    """The end of a family whose degeneracy is in the layout alone: the robot (tensions and
    gravity drawn), a query, P random poses, D frames, and the notes."""
    robot, tmode = _finish_robot(rng, planar, anchors, attach)
    q, qk = _query(rng, robot, kind=kind)
    poses = _random_poses(rng, robot, P, scale)
    return robot, poses, q, _random_frames(rng, robot, D), {"tension": tmode, "query": qk,
                                                           **notes}


def _posed_layout(rng, scale):
    """The start of a family whose degeneracy is in the geometry at a pose p0: a layout of 2 to
    16 cables, a provisional robot on it (tensions 1..2, no gravity) and p0."""
    planar = bool(rng.random() < 0.5)
    m = int(rng.integers(2, 17))
    anchors, attach = _layout(rng, planar, m, scale)
    robot0, _ = _finish_robot(rng, planar, anchors, attach, tension=(np.ones(m), 2 * np.ones(m)),
                              gravity=False)
    return planar, m, anchors, attach, robot0, _random_pose(rng, robot0, scale)


def fam_random(rng, P, D, scale):
    planar = bool(rng.random() < 0.5)
    n = 3 if planar else 6
    m = int(rng.integers(2, 17))
    return _at_random_poses(rng, planar, *_layout(rng, planar, m, scale), P, D, scale,
                            kind=None if m > n - 1 else "mixed")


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
    return _at_random_poses(rng, planar, anchors, attach, P, D, scale, duplicates=k, eps=eps)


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
    return _at_random_poses(rng, planar, anchors, attach, P, D, scale, shared=what, k=k)


def fam_parallel(rng, P, D, scale):
    """At a pose p0 some cables are exactly parallel (or antiparallel): each anchor on the line
    through its attachment point along a common direction; poses p0 and p0 + eps."""
    planar, m, anchors, attach, robot0, p0 = _posed_layout(rng, scale)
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
    from cablewec._base import tolerances as tol

    planar, m, anchors, attach, robot0, p0 = _posed_layout(rng, scale)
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
    return _at_random_poses(rng, planar, anchors, attach * s, P, D, scale, platform=s)


def fam_underactuated(rng, P, D, scale):
    """m < n cables (planar 2; spatial 2..5) with bounded / free components (k <= m - 1)."""
    planar = bool(rng.random() < 0.4)
    n = 3 if planar else 6
    m = int(rng.integers(2, n))
    return _at_random_poses(rng, planar, *_layout(rng, planar, m, scale), P, D, scale,
                            kind="mixed")


def _frames_orthogonal(rng, robot, c: np.ndarray, objective: str, D: int) -> np.ndarray:
    """D frames whose objective axis e satisfies c . e = 0."""
    from cablewec.model.direction import complete_frame, planar_frames, spatial_frames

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
    from cablewec.model.query import make_query
    from cablewec.model.wrench_matrix import wrench_matrix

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

    from cablewec._base import tolerances as tol
    from cablewec.model.query import Kind, make_query
    from cablewec.model.wrench_matrix import wrench_matrix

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
    from cablewec.model.direction import planar_frames, spatial_frames
    from cablewec.model.pose import rot_x, rot_y, rot_z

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


def describe(group: Group) -> dict:
    """Everything needed to rebuild a group without this module."""
    return {"family": group.family, "seed": group.seed, "group": group.index,
            "notes": group.notes, "robot": group.robot.to_dict(),
            "poses_rad": group.poses.tolist(), "query": group.query.to_dict(),
            "frames": group.frames.tolist()}
