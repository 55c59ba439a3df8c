"""Centre of mass and wrench point off the platform frame's origin, and planar robots in plane yz
(issue 12): checked against robots shifted by hand, hand-computed torques, the same robot in
plane xy, and the compiled wrench matrices against the reference ones."""

from __future__ import annotations

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.evaluation.evaluate import evaluate, wec
from cablewec.evaluation.result import OPTIMAL
from cablewec.io.robot_file import load_robot, robot_from_dict
from cablewec.model.pose import orientation
from cablewec.model.query import make_query
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import external_wrench, wrench_matrix
from cablewec.solvers.engine import _Wrenches
from tests.cases import EXAMPLES, planar_robot, platform_points, random_poses
from tests.oracles import close

#: HiGHS and the engine (tests/conftest.py makes "auto" use the engine for every job)
SOLVERS = ("highs", "auto")


def _paper_spatial(rng) -> Robot:
    """The paper's spatial robot (section 3.3) with a random centre of mass and wrench point."""
    r = load_robot(EXAMPLES / "spatial_8.toml")
    return _shifted(r, 0.0, **platform_points(rng, 3))


def _robots(rng):
    return [_paper_spatial(rng),
            planar_robot(rng, 4, "xz", mass=3.0, offsets=True),
            planar_robot(rng, 4, "yz", mass=3.0, offsets=True),
            planar_robot(rng, 3, "xy", mass=1.0, offsets=True)]


def _shifted(robot: Robot, point, **kw) -> Robot:
    """The robot with its attachments moved by hand to be relative to ``point`` (platform
    frame), centre of mass and wrench point at the new origin unless ``kw`` says otherwise."""
    return Robot(model=robot.model, plane=robot.plane, anchors=robot.anchors,
                 attachments=robot.attachments - point, t_min=robot.t_min, t_max=robot.t_max,
                 mass=kw.pop("mass", robot.mass),
                 external_wrench=kw.pop("external_wrench", robot.external_wrench), **kw)


def _moved(robot: Robot, poses, point) -> np.ndarray:
    """Poses of the platform frame's origin moved to ``point`` (platform frame): ``p + Q point``."""
    out = np.array(poses, float)
    Q = orientation(robot, poses)
    k = robot.dim
    if robot.planar:
        from cablewec.model.robot import PLANE_AXES

        idx = list(PLANE_AXES[robot.plane][:2])
        out[:, :k] += (Q[:, :, idx] @ point)[:, idx]
    else:
        out[:, :k] += Q @ point
    return out


def _poses(rng, robot, P):
    """Poses near the middle of the workspace: positions within 0.2 m, angles within 0.3 rad."""
    poses = random_poses(rng, robot, P, tilt=0.3)
    poses[:, :robot.dim] *= 0.4
    return poses


def _queries(robot):
    yield make_query(robot, direction="+x" if robot.plane != "yz" else "+y")
    yield make_query(robot, direction=np.ones(robot.dim), objective="torque")
    if robot.planar:
        yield make_query(robot, direction="30", bound={"f_o": (0.0, 5.0)})
    else:
        yield make_query(robot, direction="-z", bound={"t_d": (-0.2, 0.2)}, free=["f_o1"])


def _agree(a, b) -> int:
    """Assert equal statuses and values; the number of optimal ones."""
    assert np.array_equal(a.status, b.status)
    ok = a.status == OPTIMAL
    for x, y in zip(a.values[ok], b.values[ok], strict=True):
        assert close(x, y), (x, y)
    return int(ok.sum())


def test_compiled_wrench_matrix_equals_the_reference_with_offsets():
    """The engine's compiled W (geometry.pose_wrench) is wrench_matrix's, exact zeros included,
    with the wrench point, the weight's lever and plane yz."""
    rng = np.random.default_rng(12)
    for robot in _robots(rng):
        poses = random_poses(rng, robot, 40, tilt=1.0)
        poses[:4, robot.dim:] = np.radians(90.0)  # exact zeros of 90-degree poses
        q = make_query(robot)
        W = wrench_matrix(robot, poses)
        Wc = _Wrenches(robot=robot, poses=poses, query=q).full()
        assert np.array_equal(W == 0.0, Wc == 0.0)
        np.testing.assert_allclose(Wc, W, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("solver", SOLVERS)
def test_wrench_point_at_the_com_is_the_robot_with_attachments_shifted_by_hand(solver):
    """com = c (wrench point defaulting to it): the robot with attachments b_i - c posed at
    p + Q c, the paper's model, gives the same WEC."""
    rng = np.random.default_rng(5)
    for robot in _robots(rng):
        c = robot.com
        robot = Robot(model=robot.model, plane=robot.plane, anchors=robot.anchors,
                      attachments=robot.attachments, t_min=robot.t_min, t_max=robot.t_max,
                      mass=robot.mass, com=c)
        assert np.array_equal(robot.wrench_point, c)
        hand = _shifted(robot, c)
        poses = _poses(rng, robot, 12)
        np.testing.assert_allclose(wrench_matrix(robot, poses),
                                   wrench_matrix(hand, _moved(robot, poses, c)), atol=1e-13)
        n_opt = sum(_agree(evaluate(robot, poses, q, solver=solver),
                           evaluate(hand, _moved(robot, poses, c), q, solver=solver))
                    for q in _queries(robot))
        assert n_opt >= 2


@pytest.mark.parametrize("solver", SOLVERS)
def test_weightless_wrench_point_is_the_robot_with_attachments_shifted_by_hand(solver):
    """Without weight the centre of mass does not matter and a wrench point p_w is the robot
    with attachments b_i - p_w posed at p + Q p_w."""
    rng = np.random.default_rng(6)
    n_opt = 0
    for robot in _robots(rng):
        w = robot.wrench_point
        # a constant wrench about the wrench point instead of the weight (a suspended robot
        # needs a load to pull against): the same for both robots
        ext = np.zeros(robot.n)
        ext[1 if robot.planar else 2] = -20.0
        robot = _shifted(robot, 0.0, mass=0.0, com=robot.com, wrench_point=w,
                         external_wrench=ext)
        hand = _shifted(robot, w, mass=0.0)
        poses = _poses(rng, robot, 12)
        n_opt += sum(_agree(evaluate(robot, poses, q, solver=solver),
                            evaluate(hand, _moved(robot, poses, w), q, solver=solver))
                     for q in _queries(robot))
    assert n_opt >= 10


@pytest.mark.parametrize("solver", SOLVERS)
def test_force_with_zero_torque_about_the_wrench_point_passes_through_it(solver):
    """The WEC's tensions, put into the robot whose torques are about the origin: the torque
    about the origin is (Q p_w) x f, the force's moment when it acts through the wrench point."""
    rng = np.random.default_rng(7)
    robot = _shifted(_paper_spatial(rng), 0.0, mass=0.0, wrench_point=[0.05, -0.04, 0.12])
    origin = _shifted(robot, 0.0, mass=0.0)
    n_opt = 0
    for pose in _poses(rng, robot, 12):
        res = wec(robot, pose, make_query(robot, direction="1,1,0"), solver=solver)
        if res.status.value != "optimal":
            continue
        n_opt += 1
        w = wrench_matrix(origin, pose)[0] @ np.append(res.tensions, 1.0)
        lever = orientation(robot, pose[None])[0] @ robot.wrench_point
        np.testing.assert_allclose(w[3:], np.cross(lever, w[:3]), atol=1e-8)
        np.testing.assert_allclose(w[:3], res.value * np.array([1, 1, 0]) / np.sqrt(2),
                                   atol=1e-8)
    assert n_opt >= 3


def test_weight_torque_about_the_wrench_point_turns_with_the_platform():
    """Plane xz, centre of mass 0.1 m along the platform's x from the wrench point, 5 kg:
    the weight's torque about +y is 0.1 m * cos(angle) * 5 kg * 9.81 m/s^2 (by hand)."""
    robot = Robot(model="planar", plane="xz", anchors=[[-1, 1], [1, 1]],
                  attachments=[[-0.2, 0.1], [0.2, 0.1]], t_min=0, t_max=100, mass=5.0,
                  com=[0.1, 0.0], wrench_point=[0.0, 0.0])
    ang = np.radians([0.0, 30.0, 90.0, 180.0])
    poses = np.column_stack([np.zeros((4, 2)), ang])
    we = external_wrench(robot, poses)
    np.testing.assert_allclose(we[:, 1], -5 * 9.81)
    np.testing.assert_allclose(we[:, 2], 0.1 * np.cos(ang) * 5 * 9.81, atol=1e-14)
    with pytest.raises(ValueError, match="pass the poses"):
        external_wrench(robot, 4)


@pytest.mark.parametrize("solver", SOLVERS)
def test_plane_yz_is_plane_xy_with_the_weight_along_minus_q(solver):
    """Coordinates (y, z) and the torque about +x = y x z: the same numbers in plane xy (torque
    about +z = x x y) with the weight as a constant force along -q give the same WEC."""
    rng = np.random.default_rng(8)
    for m in (3, 4, 5):
        yz = planar_robot(rng, m, "yz", mass=2.0)
        xy = Robot(model="planar", plane="xy", anchors=yz.anchors, attachments=yz.attachments,
                   t_min=yz.t_min, t_max=yz.t_max, external_wrench=[0.0, -2.0 * 9.81, 0.0])
        poses = random_poses(rng, yz, 15, tilt=0.8)
        np.testing.assert_allclose(wrench_matrix(yz, poses), wrench_matrix(xy, poses),
                                   atol=1e-15)
        n_opt = 0
        for d in ("+y", "+z", "-y"):
            e = {"+y": "+x", "+z": "+y", "-y": "-x"}[d]
            n_opt += _agree(evaluate(yz, poses, make_query(yz, direction=d), solver=solver),
                            evaluate(xy, poses, make_query(xy, direction=e), solver=solver))
        n_opt += _agree(evaluate(yz, poses, make_query(yz, direction="+x", objective="torque"),
                                 solver=solver),
                        evaluate(xy, poses, make_query(xy, direction="+z", objective="torque"),
                                 solver=solver))
        assert n_opt >= 2
    assert yz.axis_names == ("y", "z") and yz.pose_names == ("y", "z", "angle")


PLANAR = {"model": "planar", "plane": "xz", "tension": {"min": 0.0, "max": 10.0},
          "platform": {"mass": 1.0, "com": [0.1, 0.0], "wrench_point": [0.0, 0.2]},
          "cable": [{"anchor": [-1.0, 1.0], "attachment": [0.0, 0.0]},
                    {"anchor": [1.0, 1.0], "attachment": [0.0, 0.0]}]}


def test_robot_file_com_and_wrench_point():
    r = robot_from_dict(PLANAR, source="r.toml")
    assert r.com.tolist() == [0.1, 0.0] and r.wrench_point.tolist() == [0.0, 0.2]
    d = dict(PLANAR, platform={"mass": 1.0, "com": [0.1, 0.0]})
    assert robot_from_dict(d).wrench_point.tolist() == [0.1, 0.0]  # default: the com
    assert robot_from_dict(dict(PLANAR, platform={})).offset is False


@pytest.mark.parametrize("platform, field, words", [
    ({"com": [0.1]}, "platform.com", "expected 2 numbers"),
    ({"com": [0.1, float("nan")]}, "platform.com", "finite"),
    ({"wrench_point": [0.1, 0.0, 0.0]}, "platform.wrench_point", "expected 2 numbers"),
    ({"wrench_point": "tip"}, "platform.wrench_point", "list of numbers"),
    ({"cog": [0.0, 0.0]}, "platform.cog", "did you mean 'com'"),
    ({"com": [1e13, 0.0]}, "platform.com", "at most"),
])
def test_robot_file_refuses_bad_points(platform, field, words):
    with pytest.raises(CablewecError) as ei:
        robot_from_dict(dict(PLANAR, platform=platform), source="r.toml")
    msg = str(ei.value)
    assert "\n" not in msg and f"'{field}'" in msg and words in msg and "r.toml" in msg
