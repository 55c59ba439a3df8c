"""Properties the WEC must have, through the public API (``evaluate``, ``wec``) with both solvers,
and a seeded comparison of the whole pipeline against an independent computation: wrench
matrices built from the geometry (``oracles.independent_W``: scipy's rotations, not cablewec's) and
the LP dual of Eq. 7 (``oracles.dual_wec``), on random robots and queries (``tests/cases.py``),
underactuated ones included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from cablewec.evaluation.evaluate import evaluate, wec
from cablewec.evaluation.result import INFEASIBLE, OPTIMAL
from cablewec.model.direction import spatial_frames
from cablewec.model.query import Kind, make_query, rotate_rows
from cablewec.model.robot import Robot
from tests.cases import planar_robot, query_around, random_pose, spatial_robot
from tests.oracles import close, dual_wec, independent_W

SOLVERS = ("highs", "auto")
HYP = settings(derandomize=True, max_examples=25, deadline=None, database=None)


# -- the pipeline against an independent computation --------------------------------------------

CASES = [("spatial", 8), ("spatial", 6), ("spatial", 3), ("spatial", 2), ("xy", 4), ("xy", 3),
         ("xy", 2), ("xz", 2), ("xz", 3), ("xz", 4), ("yz", 3), ("yz", 4),
         # a centre of mass and a wrench point off the platform frame's origin (issue 12)
         ("spatial+off", 8), ("spatial+off", 6), ("xy+off", 4), ("xz+off", 3), ("xz+off", 4),
         ("yz+off", 4)]


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("model, m", CASES, ids=[f"{a}-{b}" for a, b in CASES])
def test_evaluate_matches_independent_dual(model, m, solver):
    base, _, off = model.partition("+")
    rng = np.random.default_rng(1000 * m + {"spatial": 1, "xy": 2, "xz": 3, "yz": 4}[base]
                                + (10 if off else 0))
    outcomes = {OPTIMAL: 0, INFEASIBLE: 0}
    for trial in range(6):
        robot = (spatial_robot(rng, m, mass=rng.uniform(0, 1), offsets=bool(off))
                 if base == "spatial"
                 else planar_robot(rng, m, base, mass=rng.uniform(0, 5), offsets=bool(off)))
        pose0 = random_pose(rng, robot)
        poses = pose0 + np.vstack([np.zeros(robot.pose_dim),
                                   rng.uniform(-0.05, 0.05, (3, robot.pose_dim))])
        W = [independent_W(robot, p) for p in poses]
        q = query_around(rng, robot, W[0], around=trial % 3 != 2)
        # the query's own frame (its values were drawn around a wrench in it) and two more
        b = evaluate(robot, poses, q, solver=solver)
        dirs = rng.normal(size=(2, robot.dim))
        b2 = evaluate(robot, poses, q, directions=dirs, solver=solver)
        for k in range(2):
            np.testing.assert_allclose(b2.frames[k, : robot.dim, 0],
                                       dirs[k] / np.linalg.norm(dirs[k]), atol=1e-14)
        frames = np.concatenate([b.frames, b2.frames])
        status = np.concatenate([b.status, b2.status], axis=1)
        values = np.concatenate([b.values, b2.values], axis=1)
        assert values.shape == status.shape == (4, 3)
        for d in range(3):
            T = frames[d]
            for p in range(4):
                ok, val = dual_wec(rotate_rows(T, W[p]), q.kind, q.lo, q.hi, q.t_min, q.t_max)
                st = int(status[p, d])
                assert st == (OPTIMAL if ok else INFEASIBLE), (trial, p, d, val)
                outcomes[st] += 1
                if ok:
                    assert close(values[p, d], val), (values[p, d], val)
                else:
                    assert math.isnan(values[p, d])
    assert outcomes[OPTIMAL] >= 10, outcomes


@pytest.mark.parametrize("solver", SOLVERS)
def test_eq9_query_on_suspended_robots_matches_independent_dual(solver, examples):
    """The paper's Eq. 9 on the four suspended robots over a grid of poses."""
    from cablewec.io.robot_file import load_robot

    xs = np.linspace(-0.8, 0.8, 7)
    poses = np.array([[x, z, 0.0] for x in xs for z in np.linspace(-0.8, 0.6, 6)])
    for name in ("suspended_2", "suspended_3a", "suspended_3b", "suspended_4"):
        robot = load_robot(examples / f"{name}.toml")
        q = make_query(robot, direction="+x", bound={"f_o": (0, 5)})
        b = evaluate(robot, poses, q, solver=solver)
        n_opt = 0
        for p, pose in enumerate(poses):
            ok, val = dual_wec(independent_W(robot, pose), q.kind, q.lo, q.hi, q.t_min, q.t_max)
            assert int(b.status[p, 0]) == (OPTIMAL if ok else INFEASIBLE), (name, pose)
            if ok:
                n_opt += 1
                assert close(b.values[p, 0], val), (name, pose, b.values[p, 0], val)
        assert n_opt >= 1, name


def test_batch_equals_single_pose_and_solvers_agree():
    rng = np.random.default_rng(31)
    robot = spatial_robot(rng, 8, mass=0.5)
    poses = np.array([random_pose(rng, robot) for _ in range(6)])
    q = make_query(robot, direction="-y")
    bh = evaluate(robot, poses, q, solver="highs", tensions=True)
    ba = evaluate(robot, poses, q, solver="auto")
    np.testing.assert_array_equal(bh.status, ba.status)
    for p in range(6):
        res = wec(robot, poses[p], q, solver="highs")
        assert res.status.value == ("optimal" if bh.status[p, 0] == OPTIMAL else "infeasible")
        if res.value is not None:
            assert close(res.value, bh.values[p, 0]) and close(res.value, ba.values[p, 0])


# -- properties ---------------------------------------------------------------------------------

@HYP
@given(seed=st.integers(0, 2**31), theta=st.floats(-math.pi, math.pi),
       torque=st.booleans(), m=st.integers(6, 8))
def test_all_fixed_wec_does_not_depend_on_the_completion(seed, theta, torque, m):
    """All else fixed at 0: f (or t) must be parallel to d, whatever o1, o2 are. Turning o1, o2
    about d by theta (R' = R Rx(theta)) must not change the WEC."""
    rng = np.random.default_rng(seed)
    robot = spatial_robot(rng, m, mass=rng.uniform(0, 0.5))
    pose = random_pose(rng, robot, spread=0.2)
    objective = "torque" if torque else "force"
    q = make_query(robot, objective=objective, direction=rng.normal(size=3))
    R = q.frame[:3, :3] @ Rotation.from_rotvec([theta, 0, 0]).as_matrix()
    q2 = make_query(robot, objective=objective, direction=spatial_frames(R)[0])
    for solver in SOLVERS:
        a = wec(robot, pose, q, solver=solver)
        b = wec(robot, pose, q2, solver=solver)
        assert a.status == b.status
        if a.value is not None:
            assert close(a.value, b.value), (a.value, b.value)


@HYP
@given(seed=st.integers(0, 2**31), s=st.floats(0.05, 20), planar=st.booleans())
def test_scaling_tension_bounds_scales_the_wec(seed, s, planar):
    """No external wrench, fixed values 0, bounds 0..inf or free: the feasible set scales with the
    tension bounds, so the WEC scales by s (and infeasible stays infeasible)."""
    rng = np.random.default_rng(seed)
    robot = planar_robot(rng, 4) if planar else spatial_robot(rng, 7)
    pose = random_pose(rng, robot, spread=0.25)
    names = ("f_o", "t") if planar else ("f_o1", "f_o2", "t_d", "t_o1", "t_o2")
    pick = rng.permutation(len(names))
    q = make_query(robot, direction=rng.normal(size=robot.dim),
                   bound={names[pick[0]]: (0.0, math.inf)}, free=[names[pick[1]]])
    qs = make_query(robot, direction=q.frame, bound={names[pick[0]]: (0.0, math.inf)},
                    free=[names[pick[1]]], tension=(s * robot.t_min, s * robot.t_max))
    for solver in SOLVERS:
        a = wec(robot, pose, q, solver=solver)
        b = wec(robot, pose, qs, solver=solver)
        assert a.status == b.status
        if a.value is not None:
            assert close(b.value, s * a.value, rtol=1e-8), (b.value, s * a.value)


def test_tightening_bounds_keeps_infeasible_and_never_raises_the_wec():
    rng = np.random.default_rng(41)
    seen = {OPTIMAL: 0, INFEASIBLE: 0}
    for trial in range(60):
        planar = trial % 2 == 0
        robot = planar_robot(rng, 4, "xz", mass=2.0) if planar else spatial_robot(rng, 7, 0.3)
        pose = random_pose(rng, robot, spread=0.3)
        q = query_around(rng, robot, independent_W(robot, pose), around=(trial // 2) % 2 == 0)
        # tighter: tension range shrunk from both sides, every bounded interval shrunk
        f = rng.uniform(0.05, 0.45, robot.m)
        span = q.t_max - q.t_min
        t2 = (q.t_min + f * span, q.t_max - rng.uniform(0.05, 0.45, robot.m) * span)
        bound = {}
        for j in np.flatnonzero(q.kind == Kind.BOUNDED):
            lo, hi = q.lo[j], q.hi[j]
            width = (hi - lo) if math.isfinite(hi - lo) else 2.0
            bound[q.names[j]] = (lo + 0.2 * width if math.isfinite(lo) else hi - width,
                                 hi - 0.2 * width if math.isfinite(hi) else lo + width)
        fix = {q.names[j]: q.lo[j] for j in np.flatnonzero(q.kind == Kind.FIXED)}
        free = [q.names[j] for j in np.flatnonzero(q.kind == Kind.FREE)]
        qt = make_query(robot, objective=q.objective, direction=q.frame, fix=fix, bound=bound,
                        free=free, tension=t2)
        for solver in SOLVERS:
            a = wec(robot, pose, q, solver=solver)
            b = wec(robot, pose, qt, solver=solver)
            if a.value is None:
                assert b.value is None and b.status.value == "infeasible"
            elif b.value is not None:
                assert b.value <= a.value + max(1e-9, 1e-9 * abs(a.value))
        seen[OPTIMAL if a.value is not None else INFEASIBLE] += 1
    assert seen[OPTIMAL] >= 15 and seen[INFEASIBLE] >= 15, seen


@HYP
@given(seed=st.integers(0, 2**31), mass=st.floats(0.01, 1.0), up=st.booleans())
def test_gravity_shifts_the_vertical_wec_by_mg(seed, mass, up):
    """d = +-z, everything else fixed at 0: gravity only enters the objective component, so the
    WEC with mass M is the massless WEC -+ M g, with the same status."""
    rng = np.random.default_rng(seed)
    r0 = spatial_robot(rng, 8)
    rm = Robot(model="spatial", anchors=r0.anchors, attachments=r0.attachments, t_min=r0.t_min,
               t_max=r0.t_max, mass=mass)
    pose = random_pose(rng, r0, spread=0.2)
    q = make_query(r0, direction="+z" if up else "-z")
    sign = -1.0 if up else 1.0
    for solver in SOLVERS:
        a = wec(r0, pose, q, solver=solver)
        b = wec(rm, pose, q, solver=solver)
        assert a.status == b.status
        if a.value is not None:
            assert close(b.value, a.value + sign * mass * 9.81, rtol=1e-8)


@pytest.mark.parametrize("solver", SOLVERS)
def test_planar_gravity_shift_and_horizontal_plane(solver):
    rng = np.random.default_rng(51)
    checked = 0
    for _ in range(10):
        r0 = planar_robot(rng, 4, "xz")
        rm = Robot(model="planar", plane="xz", anchors=r0.anchors, attachments=r0.attachments,
                   t_min=r0.t_min, t_max=r0.t_max, mass=3.0)
        rxy = Robot(model="planar", plane="xy", anchors=r0.anchors, attachments=r0.attachments,
                    t_min=r0.t_min, t_max=r0.t_max, mass=3.0)
        rxy0 = Robot(model="planar", plane="xy", anchors=r0.anchors, attachments=r0.attachments,
                     t_min=r0.t_min, t_max=r0.t_max)
        pose = random_pose(rng, r0, spread=0.2)
        a = wec(r0, pose, make_query(r0, direction="+z"), solver=solver)
        b = wec(rm, pose, make_query(rm, direction="+z"), solver=solver)
        assert a.status == b.status
        if a.value is not None:
            assert close(b.value, a.value - 3.0 * 9.81, rtol=1e-8)
            checked += 1
        c = wec(rxy, pose, make_query(rxy, direction="+y"), solver=solver)
        c0 = wec(rxy0, pose, make_query(rxy0, direction="+y"), solver=solver)
        assert c.status == c0.status and (c.value is None or close(c.value, c0.value))
    assert checked >= 3


@HYP
@given(seed=st.integers(0, 2**31), torque=st.booleans())
def test_rigid_motion_of_the_whole_robot_changes_nothing(seed, torque):
    """Rotate and translate frame anchors, platform pose and direction frame together (no
    gravity): the WEC is unchanged. The rotated pose's angles come from scipy (extrinsic x-y-z),
    which also checks the orientation convention Q = Rz Ry Rx."""
    rng = np.random.default_rng(seed)
    robot = spatial_robot(rng, 8)
    pose = random_pose(rng, robot, spread=0.2)
    G = Rotation.random(random_state=seed % 2**32).as_matrix()
    shift = rng.uniform(-2, 2, 3)
    moved = Robot(model="spatial", anchors=robot.anchors @ G.T + shift,
                  attachments=robot.attachments, t_min=robot.t_min, t_max=robot.t_max)
    Q = Rotation.from_euler("xyz", pose[3:]).as_matrix()
    pose2 = np.concatenate([G @ pose[:3] + shift,
                            Rotation.from_matrix(G @ Q).as_euler("xyz")])
    objective = "torque" if torque else "force"
    q = make_query(robot, objective=objective, direction=rng.normal(size=3))
    q2 = make_query(moved, objective=objective, direction=spatial_frames(G @ q.frame[:3, :3])[0])
    for solver in SOLVERS:
        a = wec(robot, pose, q, solver=solver)
        b = wec(moved, pose2, q2, solver=solver)
        assert a.status == b.status
        if a.value is not None:
            assert close(a.value, b.value, rtol=1e-8, atol=1e-8), (a.value, b.value)


@pytest.mark.parametrize("plane", ["xy", "xz"])
def test_planar_rigid_rotation_changes_nothing(plane):
    """Turn anchors, pose and direction by phi about the plane's normal (the pose angle grows by
    phi; in plane xz a positive angle turns x toward -z, i.e. the (p, q) rotation is by -phi)."""
    rng = np.random.default_rng(61)
    for _ in range(8):
        robot = planar_robot(rng, 4, plane)
        pose = random_pose(rng, robot, spread=0.2)
        phi = rng.uniform(-np.pi, np.pi)
        a2 = phi if plane == "xy" else -phi  # rotation angle in (p, q)
        R2 = np.array([[math.cos(a2), -math.sin(a2)], [math.sin(a2), math.cos(a2)]])
        moved = Robot(model="planar", plane=plane, anchors=robot.anchors @ R2.T,
                      attachments=robot.attachments, t_min=robot.t_min, t_max=robot.t_max)
        d = rng.normal(size=2)
        pose2 = np.array([*(R2 @ pose[:2]), pose[2] + phi])
        for objective in ("force", "torque"):
            a = wec(robot, pose, make_query(robot, objective=objective, direction=d,
                                            free=["f_o"]), solver="highs")
            b = wec(moved, pose2, make_query(moved, objective=objective, direction=R2 @ d,
                                             free=["f_o"]), solver="highs")
            assert a.status == b.status
            if a.value is not None:
                assert close(a.value, b.value, rtol=1e-8, atol=1e-8)
