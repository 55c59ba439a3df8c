"""Extremes over all directions (extremes.py) against hand values and HiGHS along directions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cablewec import evaluate, load_robot, make_query
from cablewec._base.errors import CablewecError
from cablewec.evaluation.result import INFEASIBLE, INVALID_POSE, OPTIMAL
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import wrench_matrix
from cablewec.solvers.extremes import ExtremeWec, max_wec, min_wec, sphere_samples
from cablewec.solvers.highs import reference_batch
from tests.cases import EXAMPLES, cross_robot, random_poses
from tests.oracles import statically_feasible


def highs_along(robot, poses, directions, objective="force"):
    """HiGHS WEC at pose p along directions[p] (one direction per pose), every other component 0."""
    q = make_query(robot, objective=objective)
    W = wrench_matrix(robot, poses, strict=False)
    out = np.full(len(poses), np.nan)
    for p in range(len(poses)):
        fr = _frame(robot, directions[p], objective)
        v, s, _ = reference_batch(W[p:p + 1], fr[None], q)
        out[p] = v[0, 0]
    return out


def _frame(robot, d, objective):
    from cablewec.model.direction import complete_frame, planar_frames, spatial_frames
    if robot.planar:
        if objective == "torque":
            return planar_frames([0.0], sign=float(d[0]))[0]
        return planar_frames([math.atan2(d[1], d[0])])[0]
    return spatial_frames(complete_frame(np.asarray(d, float)))[0]


# ---------------------------------------------------------------------------------------------
# hand cases


def test_cross_platform_by_hand():
    """Torque-free section: the square |f_x|, |f_y| <= hi - lo; force-free: |t| <= 2 b (hi - lo)."""
    b, lo, hi = 0.1, 5.0, 60.0
    robot = cross_robot(b, lo, hi)
    pose = np.zeros((1, 3))
    mn, mx = min_wec(robot, pose), max_wec(robot, pose)
    assert mn.exact and mx.exact
    assert abs(mn.value[0] - (hi - lo)) <= 1e-12 * hi
    assert abs(mx.value[0] - math.sqrt(2) * (hi - lo)) <= 1e-12 * hi
    assert np.isclose(np.max(np.abs(mn.direction[0])), 1.0)  # along an axis
    assert np.allclose(np.abs(mx.direction[0]), math.sqrt(0.5))  # along a diagonal
    for res in (min_wec(robot, pose, objective="torque"),
                max_wec(robot, pose, objective="torque")):
        assert abs(res.value[0] - 2 * b * (hi - lo)) <= 1e-12 * hi
        assert res.direction.shape == (1, 1) and abs(res.direction[0, 0]) == 1.0


def test_point_platform_planar_by_hand():
    """Flat Z (rank 2): the reduced path. Square section; torque section {0}."""
    lo, hi = 1.0, 11.0
    robot = Robot(model="planar", plane="xy", anchors=[[1, 0], [-1, 0], [0, 1], [0, -1]],
                  attachments=[[0, 0]] * 4, t_min=lo, t_max=hi)
    pose = np.array([[0.0, 0.0, 0.3]])
    assert abs(min_wec(robot, pose).value[0] - (hi - lo)) <= 1e-12 * hi
    assert abs(max_wec(robot, pose).value[0] - math.sqrt(2) * (hi - lo)) <= 1e-12 * hi
    for f in (min_wec, max_wec):
        res = f(robot, pose, objective="torque")
        assert res.status[0] == OPTIMAL and res.value[0] == 0.0


def test_point_platform_spatial_by_hand():
    """Six cables along +-x, +-y, +-z on a point: the force section is a cube of half side
    hi - lo: minimum hi - lo, maximum sqrt(3) (hi - lo) at a corner."""
    lo, hi = 0.5, 4.5
    anchors = np.vstack([np.eye(3), -np.eye(3)])
    robot = Robot(model="spatial", anchors=anchors, attachments=np.zeros((6, 3)), t_min=lo,
                  t_max=hi)
    pose = np.zeros((1, 6))
    assert abs(min_wec(robot, pose).value[0] - (hi - lo)) <= 1e-12 * hi
    mx = max_wec(robot, pose)
    assert not mx.exact and mx.samples > 0
    assert abs(mx.value[0] - math.sqrt(3) * (hi - lo)) <= 1e-12 * hi


# ---------------------------------------------------------------------------------------------
# random robots against HiGHS


def jittered(rng, planar: bool) -> Robot:
    """The paper's crossed planar / spatial 8-cable robot with anchors, attachments and tension
    bounds perturbed at random (wrench-closure near the centre), sometimes extra cables."""
    base = load_robot(EXAMPLES / ("planar_crossed.toml" if planar else "spatial_8.toml"))
    anchors = base.anchors + rng.normal(0, 0.1, base.anchors.shape)
    attach = base.attachments * rng.uniform(0.7, 1.3, base.attachments.shape)
    extra = int(rng.integers(0, 3))
    if extra:
        anchors = np.vstack([anchors, rng.uniform(-1, 1, (extra, base.dim))])
        attach = np.vstack([attach, rng.uniform(-0.1, 0.1, (extra, base.dim))])
    m = anchors.shape[0]
    t_min = rng.uniform(0, 2, m)
    t_max = t_min + rng.uniform(5, 50, m)
    return Robot(model=base.model, plane=base.plane, anchors=anchors, attachments=attach,
                 t_min=t_min, t_max=t_max, mass=float(rng.uniform(0, 0.5)) if not planar else 0)


@pytest.mark.parametrize("planar", [True, False])
@pytest.mark.parametrize("objective", ["force", "torque"])
def test_min_is_attained_and_not_undercut(planar, objective):
    """The minimum is attained along its direction (HiGHS), and no direction does better."""
    rng = np.random.default_rng(11 + planar + 2 * (objective == "torque"))
    checked = 0
    for _ in range(3):
        robot = jittered(rng, planar)
        poses = random_poses(rng, robot, 8, tilt=0.2) * 0.6
        mn = min_wec(robot, poses, objective=objective)
        ok = np.flatnonzero(mn.status == OPTIMAL)
        if not ok.size:
            continue
        checked += ok.size
        att = highs_along(robot, poses[ok], mn.direction[ok], objective)
        np.testing.assert_allclose(att, mn.value[ok], rtol=1e-9, atol=1e-9)
        # many directions at once (the engine, itself checked against HiGHS in test_engine)
        q = make_query(robot, objective=objective)
        if robot.planar and objective == "torque":
            dirs = None
        elif robot.planar:
            dirs = np.radians(np.arange(0.0, 360.0, 0.5))
        else:
            dirs = sphere_samples(800)
        b = evaluate(robot, poses[ok], q, directions=dirs) if dirs is not None else None
        if b is not None:
            assert np.all(b.status == OPTIMAL)
            assert np.all(b.values.min(axis=1) >= mn.value[ok] - 1e-9 * (1 + mn.value[ok]))
    assert checked > 0


@pytest.mark.parametrize("planar", [True, False])
def test_max_is_attained_and_not_exceeded(planar):
    rng = np.random.default_rng(21 + planar)
    for objective in ("force", "torque"):
        robot = jittered(rng, planar)
        poses = random_poses(rng, robot, 8, tilt=0.2) * 0.6
        mx = max_wec(robot, poses, objective=objective)
        assert mx.exact == planar
        ok = np.flatnonzero(mx.status == OPTIMAL)
        if not ok.size:
            continue
        att = highs_along(robot, poses[ok], mx.direction[ok], objective)
        np.testing.assert_allclose(att, mx.value[ok], rtol=1e-9, atol=1e-9)
        q = make_query(robot, objective=objective)
        if robot.planar and objective == "torque":
            continue
        dirs = np.radians(np.arange(0.0, 360.0, 0.5)) if planar else sphere_samples(3000)
        b = evaluate(robot, poses[ok], q, directions=dirs)
        assert np.all(b.values.max(axis=1) <= mx.value[ok] + 1e-9 * (1 + mx.value[ok]))


def test_infeasible_exactly_where_zero_wrench_is_out_of_reach():
    """Suspended 4 cables over a grid: the status is infeasible exactly where no tensions in
    bounds give a zero total wrench (0 not in Z: an independent HiGHS feasibility LP); where
    optimal, every direction of a 3-degree fan is feasible (HiGHS)."""
    robot = load_robot(EXAMPLES / "suspended_4.toml")
    g = np.linspace(-0.95, 0.95, 7)
    poses = np.array([[x, z, 0.0] for x in g for z in g])
    mn = min_wec(robot, poses)
    W = wrench_matrix(robot, poses)
    reach = np.array([statically_feasible(W[p, :, :-1], W[p, :, -1], robot.t_min, robot.t_max)
                      for p in range(len(poses))])
    assert reach.any() and not reach.all()
    np.testing.assert_array_equal(mn.status == OPTIMAL, reach)
    assert np.all(mn.status[~reach] == INFEASIBLE)
    q = make_query(robot)
    b = evaluate(robot, poses[reach], q, directions=np.radians(np.arange(0.0, 360.0, 3.0)),
                 solver="highs")
    assert np.all(b.status == OPTIMAL)


def test_paper_crossed_robot_fig4():
    """Paper Fig. 4a, point P(-0.3, -0.3): min and max over directions, checked by HiGHS."""
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    pose = np.array([[-0.3, -0.3, 0.0]])
    mn, mx = min_wec(robot, pose), max_wec(robot, pose)
    assert 0 < mn.value[0] < mx.value[0]
    for res in (mn, mx):
        att = highs_along(robot, pose, res.direction, "force")
        assert abs(att[0] - res.value[0]) <= 1e-9 * res.value[0]
    a = np.radians(np.arange(0.0, 360.0, 1.0))
    b = evaluate(robot, pose, make_query(robot), directions=a, solver="highs")
    assert b.values.min() >= mn.value[0] - 1e-9 and b.values.max() <= mx.value[0] + 1e-9


def test_invalid_pose_and_validation():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    res = min_wec(robot, np.array([[-1.2, -0.9, 0.0], [0.0, 0.0, 0.0]]))
    assert isinstance(res, ExtremeWec)
    assert res.status[0] == INVALID_POSE and np.isnan(res.value[0])
    assert res.status[1] == OPTIMAL
    d = res.to_dict()
    assert d["status"][0] == "invalid_pose" and d["values"][0] is None
    with pytest.raises(CablewecError):
        min_wec(robot, [0, 0, 0], objective="speed")
    with pytest.raises(CablewecError):
        min_wec(robot, [0, 0, 0], tension=(10, 5))
    spatial = load_robot(EXAMPLES / "spatial_8.toml")
    with pytest.raises(CablewecError):
        max_wec(spatial, [0, 0, 0], samples=0)


def test_tension_and_extra_wrench_options():
    """Halving the tension range at zero minimum tension scales the section by 1/2 (no gravity);
    an extra wrench equals the same robot with that external wrench."""
    robot = cross_robot(0.1, 0.0, 50.0)
    pose = np.zeros((1, 3))
    a = min_wec(robot, pose).value[0]
    h = min_wec(robot, pose, tension=(0.0, 25.0)).value[0]
    assert abs(h - a / 2) <= 1e-12 * a
    ext = np.array([3.0, -2.0, 0.1])
    r2 = Robot(model="planar", plane="xy", anchors=robot.anchors,
               attachments=robot.attachments, t_min=robot.t_min, t_max=robot.t_max,
               external_wrench=ext)
    assert abs(min_wec(robot, pose, extra_wrench=ext).value[0] - min_wec(r2, pose).value[0]) \
        <= 1e-12 * a
