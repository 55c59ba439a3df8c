"""Swivel pulleys (cablewec.model.pulleys, issue 12 item 3): hand-worked planar and spatial cases,
the
leaving point found by root-finding on the wheel's circle (an independent construction), radius
-> 0 giving the point model, WEC with pulleys equal to HiGHS on an independently built W, the
extremes, degenerate poses as statuses, robots without pulleys on the compiled path, and bad
pulley input as one line with exit status 2."""

from __future__ import annotations

import functools
import json
import math

import numpy as np
import pytest

from cablewec._base.errors import CablewecError, InvalidPoseError
from cablewec.cli import main
from cablewec.evaluation.evaluate import evaluate, wec
from cablewec.evaluation.result import INVALID_POSE, OPTIMAL
from cablewec.io.robot_file import load_robot
from cablewec.model.query import make_query
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import cable_vectors, pulley_state, wrench_matrix
from cablewec.solvers.engine import _Wrenches
from cablewec.solvers.extremes import max_wec, min_wec
from tests.cases import EXAMPLES, planar_robot, spatial_robot
from tests.oracles import (
    close,
    embedding,
    independent_W,
    primal_wec,
    pulley_leaving_point,
    world_attachments,
)

PULLEYS = EXAMPLES / "spatial_8_pulleys.toml"


def _two_cable(plane, anchor, axis, radius, others=((5.0, 5.0),)):
    """A point platform with a pulley cable at ``anchor`` and plain cables at ``others``."""
    m = 1 + len(others)
    return Robot(model="planar", plane=plane, anchors=[anchor, *others],
                 attachments=[[0, 0]] * m, t_min=0, t_max=1,
                 pulley_radius=[radius] + [0.0] * (m - 1), pulley_axis=[axis] + [[0, 0]] * (m - 1))


# -- closed form, by hand -------------------------------------------------------------------------

@pytest.mark.parametrize("plane", ["xy", "xz", "yz"])
def test_planar_hand_cases(plane):
    """Anchor (0, 0), axis +q (the cable arrives running along +q), wheel radius 1, centre (1, 0).

    Platform at (2, 1): d = b - M = (1, 1), free length sqrt(2 - 1) = 1, the cable leaves the
    top of the wheel (1, 1) horizontally: u = (-1, 0), wrap 90 deg, length pi/2 + 1.
    Platform at (3, 0): d = (2, 0), free length sqrt(3); the tangent from (3, 0) touches the
    wheel 30 deg above the line of centres: u = (-cos 30, sin 30), leaving point (1.5, sqrt(3)/2),
    wrap 120 deg, length 2 pi / 3 + sqrt(3).
    """
    r = _two_cable(plane, [0.0, 0.0], [0.0, 1.0], 1.0)
    for pose, u2, c2, wrap, length in (
            ([2.0, 1.0, 0.3], [-1.0, 0.0], [1.0, 1.0], 90.0, math.pi / 2 + 1.0),
            ([3.0, 0.0, -1.0], [-math.sqrt(3) / 2, 0.5], [1.5, math.sqrt(3) / 2], 120.0,
             2 * math.pi / 3 + math.sqrt(3))):
        u, _, free = cable_vectors(r, [pose])
        g = pulley_state(r, [pose])
        i, j, _ = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0)}[plane]
        np.testing.assert_allclose(u[0, 0, [i, j]], u2, atol=1e-15)
        assert u[0, 0, 3 - i - j] == 0.0
        np.testing.assert_allclose(g.leaving[0, 0, [i, j]], c2, atol=1e-15)
        np.testing.assert_allclose(g.centre[0, 0, [i, j]], [1.0, 0.0], atol=1e-15)
        assert math.isclose(math.degrees(g.wrap[0, 0]), wrap, rel_tol=1e-14)
        assert math.isclose(g.length[0, 0], length, rel_tol=1e-14)
        assert math.isclose(free[0, 0], g.free_length[0, 0], rel_tol=1e-15)
        # the platform is a point at the origin of its frame: the torque row is 0
        W = wrench_matrix(r, [pose])[0]
        np.testing.assert_allclose(W[:2, 0], u2, atol=1e-15)
        assert W[2, 0] == 0.0


def test_planar_mirror_side_and_straight_cable():
    """The wheel turns to the attachment's side of the axis' line: (-2, 1) mirrors (2, 1)
    (u = (+1, 0)); straight ahead on the axis (0, 3) the cable is straight (u = (0, -1), no
    wrap, leaving point on the anchor), whatever the swivel angle."""
    r = _two_cable("xy", [0.0, 0.0], [0.0, 1.0], 1.0)
    u, _, _ = cable_vectors(r, [[-2.0, 1.0, 0.0], [0.0, 3.0, 0.0]])
    np.testing.assert_allclose(u[:, 0, :2], [[1.0, 0.0], [0.0, -1.0]], atol=1e-15)
    g = pulley_state(r, [[0.0, 3.0, 0.0]])
    assert g.wrap[0, 0] == 0.0 and g.length[0, 0] == 3.0
    np.testing.assert_array_equal(g.leaving[0, 0], [0.0, 0.0, 0.0])


def test_spatial_hand_case_and_swivel_angle():
    """A ceiling pulley at the origin, the cable coming down its vertical swivel axis
    (axis -z, given with length 2), radius 1; a point platform 3 m away level with the anchor,
    along e_r at 40 deg about z: in the wheel's plane (e_r, k = -z) the planar case (3, 0), so
    u = -cos 30 e_r + sin 30 k and the leaving point 1.5 e_r + (sqrt 3 / 2) k. The swivel angle is
    measured from x_ref = x (the world axis least aligned with k) toward y_ref = k x x_ref = -y:
    -40 deg."""
    phi = math.radians(40.0)
    e_r = np.array([math.cos(phi), math.sin(phi), 0.0])
    r = Robot(model="spatial", anchors=[[0, 0, 0], [9, 9, 9]], attachments=[[0, 0, 0]] * 2,
              t_min=0, t_max=1, pulley_radius=[1.0, 0.0], pulley_axis=[[0, 0, -2], [0, 0, 0]])
    pose = np.concatenate([3.0 * e_r, [0.1, -0.2, 0.3]])
    u, _, _ = cable_vectors(r, [pose])
    np.testing.assert_allclose(u[0, 0], -math.sqrt(3) / 2 * e_r + [0, 0, -0.5], atol=1e-15)
    g = pulley_state(r, [pose])
    np.testing.assert_allclose(g.leaving[0, 0], 1.5 * e_r + [0, 0, -math.sqrt(3) / 2],
                               atol=1e-15)
    # axis -z: x_ref is world x (least aligned), y_ref = k x x_ref = -y: the angle runs clockwise
    assert math.isclose(g.swivel[0, 0], -phi, rel_tol=1e-14)


# -- an independent construction: root-finding on the wheel's circle ------------------------------

def _with_pulleys(robot, rng, radius=0.05, some=True):
    """The robot with pulleys of radius ``radius`` (one cable without if ``some``), swivel axes
    random but for half of the cables roughly toward the workspace (wrap angles from near 0 to
    near 360 deg)."""
    m, k = robot.m, robot.dim
    R = np.full(m, radius)
    if some:
        R[rng.integers(m)] = 0.0
    axes = rng.normal(size=(m, k))
    inward = rng.random(m) < 0.5
    axes[inward] = -robot.anchors[inward] + 0.5 * axes[inward]
    return Robot(model=robot.model, plane=robot.plane, anchors=robot.anchors,
                 attachments=robot.attachments, t_min=robot.t_min, t_max=robot.t_max,
                 mass=robot.mass, pulley_radius=R, pulley_axis=axes)


def _suspended_with_pulleys():
    """The paper's 4-cable suspended robot (plane xz, 5 kg) with 5 cm pulleys at A and B, each
    cable arriving horizontally from a winch outside the frame (axes +x at A, -x at B)."""
    r = load_robot(EXAMPLES / "suspended_4.toml")
    return Robot(model="planar", plane="xz", anchors=r.anchors, attachments=r.attachments,
                 t_min=r.t_min, t_max=r.t_max, mass=r.mass, name="suspended 4, pulleys",
                 pulley_radius=[0.05] * 4, pulley_axis=[[1, 0], [1, 0], [-1, 0], [-1, 0]])


def _robots(rng):
    return [_suspended_with_pulleys(),
            _with_pulleys(spatial_robot(rng, 8, mass=0.5), rng, 0.08),
            _with_pulleys(spatial_robot(rng, 7), rng, 0.2),
            _with_pulleys(planar_robot(rng, 4, "xz", mass=2.0), rng, 0.1),
            _with_pulleys(planar_robot(rng, 5, "xy"), rng, 0.15, some=False),
            load_robot(PULLEYS)]


def _poses(rng, robot, P, tilt=0.4):
    if robot.planar:
        return np.column_stack([rng.uniform(-0.3, 0.3, (P, 2)), rng.uniform(-tilt, tilt, P)])
    return np.column_stack([rng.uniform(-0.3, 0.3, (P, 3)), rng.uniform(-tilt, tilt, (P, 3))])


def test_leaving_points_equal_the_root_finding_construction():
    rng = np.random.default_rng(31)
    checked = 0
    for robot in _robots(rng):
        poses = _poses(rng, robot, 6)
        u, _, _ = cable_vectors(robot, poses)
        g = pulley_state(robot, poses)
        P3 = embedding(robot)
        for p, pose in enumerate(poses):
            _, _, b = world_attachments(robot, pose)
            for i in np.flatnonzero(robot.pulley_radius > 0):
                C, wrap, length = pulley_leaving_point(P3 @ robot.anchors[i],
                                                       P3 @ robot.pulley_axis[i],
                                                       robot.pulley_radius[i], b[i])
                np.testing.assert_allclose(u[p, i], (C - b[i]) / np.linalg.norm(C - b[i]),
                                           rtol=0, atol=1e-10)
                np.testing.assert_allclose(g.leaving[p, i], C, rtol=0, atol=1e-10)
                assert abs(g.wrap[p, i] - wrap) < 1e-9 and abs(g.length[p, i] - length) < 1e-9
                checked += 1
    assert checked > 150


def test_leaving_point_invariants_over_random_wheels():
    """For 5000 random wheels and attachment points (every wrap angle): C lies on the wheel's
    circle, in the plane of the axis and b, the cable C -> b is tangent there and runs the way
    the wheel turns from the anchor, u is a unit vector, and the length is R beta + |b - C|;
    attachment points inside a wheel are flagged, never given a number."""
    from cablewec.model.pulleys import INSIDE_WHEEL, OK, pulley_geometry

    rng = np.random.default_rng(17)
    m = 5000
    a = rng.normal(size=(m, 3))
    k = rng.normal(size=(m, 3))
    k /= np.linalg.norm(k, axis=1, keepdims=True)
    R = rng.uniform(0.01, 1.0, m)
    b = a + rng.normal(size=(m, 3)) * rng.uniform(0.2, 3.0, (m, 1))
    g = pulley_geometry(a, k, R, b[None], zero_length=1e-9)
    code = g.degenerate[0]
    ok = code == OK
    assert 4000 < ok.sum() < m and np.all(code[~ok] == INSIDE_WHEEL)
    M, C = g.centre[0][ok], g.leaving[0][ok]
    np.testing.assert_allclose(np.linalg.norm(C - M, axis=1), R[ok], rtol=1e-12)
    u = (C - b[ok]) / np.linalg.norm(C - b[ok], axis=1, keepdims=True)
    assert np.max(np.abs(np.sum(u * (C - M), axis=1))) < 1e-12 * R[ok].max()
    normal = np.cross(k[ok], b[ok] - a[ok])  # of the wheel's plane
    assert np.max(np.abs(np.sum(normal * (C - a[ok]), axis=1))) < 1e-10
    # the wheel turns from the anchor along +k toward b's side, about n = k x (M - a) (at a,
    # n x (a - M) is along +k): at C the cable runs along n x (C - M), which must point at b
    n = np.cross(k[ok], M - a[ok])
    assert np.all(np.sum(np.cross(n, C - M) * -u, axis=1) > 0)
    assert np.all(np.isnan(g.leaving[0][~ok])) and np.all(np.isnan(g.wrap[0][~ok]))
    np.testing.assert_allclose(g.length[0][ok], R[ok] * g.wrap[0][ok]
                               + np.linalg.norm(b[ok] - C, axis=1), rtol=1e-13)
    assert g.wrap[0][ok].min() < 0.2 and g.wrap[0][ok].max() > 5.5  # every wrap angle


# -- radius -> 0 ----------------------------------------------------------------------------------

def test_radius_to_zero_gives_the_point_model():
    """|W(R) - W_point| shrinks with R (like R), and R = 0 cables are the point model's columns to
    the last bit, in a robot whose other cables have pulleys."""
    rng = np.random.default_rng(7)
    for base in (spatial_robot(rng, 8, mass=1.0), planar_robot(rng, 4, "xz", mass=1.0)):
        axes = rng.normal(size=(base.m, base.dim))
        poses = _poses(rng, base, 20)
        W0 = wrench_matrix(base, poses)
        errs = []
        for R in (1e-2, 1e-4, 1e-6, 1e-8):
            r = Robot(model=base.model, plane=base.plane, anchors=base.anchors,
                      attachments=base.attachments, t_min=base.t_min, t_max=base.t_max,
                      mass=base.mass, pulley_radius=np.full(base.m, R), pulley_axis=axes)
            errs.append(np.max(np.abs(wrench_matrix(r, poses) - W0)))
        assert errs[0] > 1e-4 and errs[-1] < 1e-7
        assert all(e1 < 1.5e-2 * e0 for e0, e1 in zip(errs[:-1], errs[1:], strict=True))  # ~ R
        R = np.where(np.arange(base.m) % 2 == 0, 0.05, 0.0)
        mixed = Robot(model=base.model, plane=base.plane, anchors=base.anchors,
                      attachments=base.attachments, t_min=base.t_min, t_max=base.t_max,
                      mass=base.mass, pulley_radius=R, pulley_axis=axes)
        Wm = wrench_matrix(mixed, poses)
        np.testing.assert_array_equal(Wm[:, :, 1::2], W0[:, :, 1::2])
        assert np.all(np.abs(Wm[:, :, 0:-1:2] - W0[:, :, 0:-1:2]).max(axis=(0, 1)) > 1e-4)


def test_robot_without_pulleys_keeps_the_compiled_path():
    """All radii 0 is no pulley: the engine builds W in compiled code as before, and the
    results are the same bits as the robot never given pulleys."""
    base = load_robot(EXAMPLES / "spatial_8.toml")
    zero = Robot(model="spatial", anchors=base.anchors, attachments=base.attachments,
                 t_min=base.t_min, t_max=base.t_max, mass=base.mass,
                 pulley_radius=np.zeros(8), pulley_axis=np.zeros((8, 3)))
    assert not zero.has_pulleys and not base.has_pulleys
    poses = _poses(np.random.default_rng(2), base, 50)
    q = make_query(base, direction="+z")
    src = _Wrenches(robot=zero, poses=poses, query=q)
    assert src._W is None and src.poses is not None  # the compiled geometry
    a, b = evaluate(base, poses, q), evaluate(zero, poses, q)
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.status, b.status)
    pulleyed = load_robot(PULLEYS)
    src = _Wrenches(robot=pulleyed, poses=poses, query=make_query(pulleyed))
    assert src.poses is None  # the numpy W


# -- WEC with pulleys against HiGHS ---------------------------------------------------------------

def _queries(robot):
    if robot.planar:
        yield make_query(robot, direction="+x"), None
        yield make_query(robot, direction="30", bound={"f_o": (0.0, 5.0)}), "bound"
        if robot.plane == "xz":  # the paper's Eq. 9
            yield make_query(robot, direction="+x", bound={"f_o": (0.0, 5.0)}), "bound"
    else:
        yield make_query(robot, direction="+z"), None
        yield make_query(robot, direction="-y", bound={"t_d": (-0.2, 0.2)}, free=["f_o1"]), "mix"


def _oracle(robot, W, q, which):
    """The LP of Eq. 7 written out by hand on ``W`` (scipy linprog, HiGHS)."""
    S, we = W[:, :-1], W[:, -1]
    T = q.frame
    e = T[:, 0]
    if which is None:
        return primal_wec(S, we, e, robot.t_min, robot.t_max)
    if robot.planar:  # f_o in [0, 5], t fixed 0
        return primal_wec(S, we, e, robot.t_min, robot.t_max, fix=[(T[:, 2], 0.0)],
                          bound=[(T[:, 1], 0.0, 5.0)])
    # spatial: f_o1 free, t_d bounded, the rest fixed at 0
    fix = [(T[:, j], 0.0) for j in (2, 4, 5)]
    return primal_wec(S, we, e, robot.t_min, robot.t_max, fix=fix, bound=[(T[:, 3], -0.2, 0.2)])


@functools.cache
def _independent_cases():
    """Seeded robots with pulleys, poses, queries and the hand-written LP's answers on the W of
    the tangent construction (computed once: the root finding is the slow part)."""
    rng = np.random.default_rng(99)
    cases = []
    for robot in _robots(rng):
        poses = _poses(rng, robot, 25, tilt=0.1)
        Ws = [independent_W(robot, p) for p in poses]
        for q, which in _queries(robot):
            cases.append((robot, poses, q, [_oracle(robot, W, q, which) for W in Ws]))
    return cases


@pytest.mark.parametrize("solver", ["auto", "engine", "highs"])
def test_wec_with_pulleys_equals_highs_on_anindependent_W(solver):
    """The engine (``auto`` is the engine in tests, conftest.py) and the reference against
    scipy's HiGHS on the W of the tangent construction, seeded random poses."""
    optimal = 0
    infeasible = 0
    for robot, poses, q, wants in _independent_cases():
        batch = evaluate(robot, poses, q, solver=solver)
        for p, want in enumerate(wants):
            if want is None:
                assert batch.status[p, 0] != OPTIMAL, (robot.name, p)
                infeasible += 1
                continue
            assert batch.status[p, 0] == OPTIMAL, (robot.name, p)
            assert close(batch.values[p, 0], want), (batch.values[p, 0], want)
            optimal += 1
    assert optimal > 150 and infeasible > 50


def test_wec_one_pose_and_cli_match_the_library():
    robot = load_robot(PULLEYS)
    pose = np.array([0.2, 0.4, 0.0, 0, 0, 0])
    q = make_query(robot, direction="+z")
    W = independent_W(robot, pose)
    want = primal_wec(W[:, :-1], W[:, -1], [0, 0, 1], robot.t_min, robot.t_max)
    res = wec(robot, pose, q)
    assert close(res.value, want)
    assert abs(res.value - wec(load_robot(EXAMPLES / "spatial_8.toml"), pose, q).value) > 0.1


def test_extremes_with_pulleys_are_the_point_robot_at_the_leaving_points():
    """At one pose a pulley robot is the point robot anchored at its leaving points: the exact
    minimum and the maximum over all directions agree."""
    rng = np.random.default_rng(4)
    for robot in (load_robot(PULLEYS), _with_pulleys(planar_robot(rng, 4, "xz", mass=1.0),
                                                     rng, 0.1)):
        poses = _poses(rng, robot, 5)
        lo, hi = min_wec(robot, poses), max_wec(robot, poses)
        C = pulley_state(robot, poses).leaving
        for p in range(len(poses)):
            k = [0, 1, 2] if not robot.planar else list(
                {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}[robot.plane])
            point = Robot(model=robot.model, plane=robot.plane, anchors=C[p][:, k],
                          attachments=robot.attachments, t_min=robot.t_min, t_max=robot.t_max,
                          mass=robot.mass)
            lo1, hi1 = min_wec(point, poses[p:p + 1]), max_wec(point, poses[p:p + 1])
            assert lo.status[p] == lo1.status[0] and hi.status[p] == hi1.status[0]
            if lo.status[p] == OPTIMAL:
                assert close(lo.value[p], lo1.value[0])
            if hi.status[p] == OPTIMAL:
                assert close(hi.value[p], hi1.value[0])


# -- degenerate poses ---------------------------------------------------------------------------

def test_degenerate_pulleys_are_invalid_poses_never_numbers():
    """Attachment inside the wheel's circle, on its circle, and on the swivel axis behind the
    anchor: status invalid_pose in a batch, InvalidPoseError (naming the cable and why) at one
    pose. On the axis ahead of the anchor the cable is straight, a number."""
    r = _two_cable("xy", [0.0, 0.0], [0.0, 1.0], 1.0, others=((0, 9), (9, -9), (-9, -9)))
    poses = [[1.2, 0.3, 0.0],   # inside the wheel (centre (1, 0), radius 1)
             [1.0, 1.0, 0.0],   # on its circle: no free length
             [0.0, -2.0, 0.0],  # on the axis, behind the anchor
             [0.0, 2.0, 0.0]]   # on the axis ahead: straight
    g = pulley_state(r, poses)
    assert g.degenerate[:, 0].tolist() == [1, 1, 2, 0]
    q = make_query(r, direction="+y", bound={"f_o": (-1, 1), "t": (-1, 1)})
    for solver in ("engine", "highs"):
        b = evaluate(r, poses, q, solver=solver)
        assert b.status[:3, 0].tolist() == [INVALID_POSE] * 3
        assert np.all(np.isnan(b.values[:3]))
        assert b.status[3, 0] == OPTIMAL
    with pytest.raises(InvalidPoseError, match="cable 1 lies on or inside the circle"):
        wrench_matrix(r, poses[0])
    with pytest.raises(InvalidPoseError, match="swivel axis behind the anchor"):
        wec(r, poses[2], q)
    assert min_wec(r, poses).status[:3].tolist() == [INVALID_POSE] * 3


# -- robot files and the command line -------------------------------------------------------------

def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def _spatial_text(pulley: str) -> str:
    """examples/spatial_8.toml with a pulley line added to its first cable."""
    text = (EXAMPLES / "spatial_8.toml").read_text()
    first = "attachment = [-0.20, -0.05, -0.10]\n"
    assert first in text
    return text.replace(first, first + pulley + "\n", 1)


BAD = [
    ("zero axis", "pulley = { radius = 0.05, axis = [0.0, 0.0, 0.0] }",
     ["cable[1].pulley.axis", "zero length"]),
    ("zero axis, zero radius", "pulley = { radius = 0.0, axis = [0, 0, 0] }",
     ["cable[1].pulley.axis", "zero length"]),
    ("axis length", "pulley = { radius = 0.05, axis = [0, 1] }",
     ["cable[1].pulley.axis", "expected 3 numbers"]),
    ("axis nan", "pulley = { radius = 0.05, axis = [0, nan, 1] }",
     ["cable[1].pulley.axis", "finite"]),
    ("radius nan", "pulley = { radius = nan, axis = [0, 0, 1] }",
     ["cable[1].pulley.radius", "finite"]),
    ("radius negative", "pulley = { radius = -0.05, axis = [0, 0, 1] }",
     ["cable[1].pulley.radius", ">= 0"]),
    ("radius text", "pulley = { radius = \"big\", axis = [0, 0, 1] }",
     ["cable[1].pulley.radius", "number"]),
    ("misspelt", "pulley = { radius = 0.05, axes = [0, 0, 1] }",
     ["cable[1].pulley.axes", "did you mean 'axis'"]),
    ("no axis", "pulley = { radius = 0.05 }", ["cable[1].pulley.axis", "missing"]),
    ("not a table", "pulley = 0.05", ["cable[1].pulley", "table"]),
]


@pytest.mark.parametrize("line, words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_pulley_one_line_exit_2(capsys, tmp_path, line, words):
    f = tmp_path / "bad.toml"
    f.write_text(_spatial_text(line))
    rc, out, err = run(capsys, "wec", f, "--pose", "0,0,0")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err and str(f) in err, err
    for w in words:
        assert w in err, (w, err)


def test_degenerate_pose_on_the_command_line(capsys, tmp_path):
    """A pose putting an attachment point inside its wheel: one line, exit 2, naming the cable;
    in a map the pose is invalid_pose."""
    f = tmp_path / "big.toml"
    f.write_text(_spatial_text("pulley = { radius = 0.5, axis = [0, 0, 1] }"))
    # cable 1's attachment at (-0.65, -0.5, -0.9): 0.15 m from its wheel's centre
    rc, out, err = run(capsys, "wec", f, "--pose", "-0.45,-0.45,-0.8")
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "cable 1" in err and "inside the circle" in err
    rc, out, err = run(capsys, "map", f, "-g", "x=-0.45:0.6:2", "-g", "y=-0.45:-0.45:1",
                       "--pose", "0,0,-0.8", "--json")
    assert rc == 0, err
    assert json.loads(out)["status_counts"] == {"optimal": 1, "infeasible": 0,
                                                "invalid_pose": 1, "solver_error": 0}


def test_example_file_and_json(capsys):
    robot = load_robot(PULLEYS)
    assert robot.has_pulleys and np.all(robot.pulley_radius == 0.05)
    d = robot.to_dict()
    assert d["cables"][0]["pulley"] == {"radius": 0.05, "axis": [0.0, 0.0, 1.0]}
    rc, out, err = run(capsys, "wec", PULLEYS, "--pose", "0.2,0.4,0", "--direction", "+z",
                       "--json")
    assert rc == 0 and err == ""
    with pytest.raises(CablewecError, match="pulley"):
        Robot(model="spatial", anchors=robot.anchors, attachments=robot.attachments, t_min=0,
              t_max=1, pulley_radius=robot.pulley_radius)


# -- pulleys through the other features: lost cables, the TOML writer, CASPR export ----------------

def test_lost_cables_keep_their_pulleys_in_step(tmp_path):
    """``--lose`` on a robot with pulleys: the worst set's WEC equals an independent HiGHS LP
    on the W of the cables left (tangent construction), and the robot without cable i is the
    robot file with cable i's table cut out."""
    from cablewec.model.cable_loss import without_cables

    robot = load_robot(PULLEYS)
    q = make_query(robot, direction="+z", free=["t_d", "t_o1", "t_o2"])
    pose = np.array([0.2, 0.4, 0.0, 0.0, 0.0, 0.0])
    got = wec(robot, pose, q, lose=1)
    worst, worst_set = math.inf, None
    for i in range(robot.m):
        left = without_cables(robot, [i])
        assert np.array_equal(left.pulley_radius, np.delete(robot.pulley_radius, i))
        assert np.array_equal(left.pulley_axis, np.delete(robot.pulley_axis, i, axis=0))
        W = independent_W(left, pose)
        T = q.frame  # f_d along +z; f_o1, f_o2 fixed at 0, the torques free
        want = primal_wec(W[:, :-1], W[:, -1], T[:, 0], left.t_min, left.t_max,
                          fix=[(T[:, 1], 0.0), (T[:, 2], 0.0)])
        assert want is not None
        if worst_set is None or want < worst - 1e-9 * max(1.0, abs(worst)):
            worst, worst_set = want, i
    assert close(got.value, worst)
    assert list(got.to_dict()["lost"]) == [worst_set + 1]


def test_toml_writer_keeps_pulleys_and_caspr_export_refuses_them(tmp_path, capsys):
    from cablewec.io.robot_toml import write_robot

    robot = load_robot(PULLEYS)
    back = load_robot(write_robot(robot, tmp_path / "p.toml"))
    assert np.array_equal(back.pulley_radius, robot.pulley_radius)
    assert np.array_equal(back.pulley_axis, robot.pulley_axis)
    W = wrench_matrix(robot, [[0.2, 0.4, 0.0, 0.0, 0.0, 0.0]])
    assert np.array_equal(W, wrench_matrix(back, [[0.2, 0.4, 0.0, 0.0, 0.0, 0.0]]))
    assert main(["export", "caspr", str(PULLEYS), "--out", str(tmp_path / "caspr")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pulley" in err[0]
    assert not (tmp_path / "caspr").exists()


def test_sketch_draws_cables_to_the_leaving_points():
    """Figures draw a cable over a pulley from its attachment point to where it leaves the
    wheel (the tangent construction), not to the anchor."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cablewec.plots.robot_sketch import draw_robot

    robot = load_robot(PULLEYS)
    pose = np.array([0.2, 0.4, 0.0, 0.0, 0.0, 0.1])
    _, _, B = world_attachments(robot, pose)
    ax = draw_robot(robot, pose)
    lines = [np.array(ln.get_data_3d()).T for ln in ax.lines if len(ln.get_data_3d()[0]) == 2]
    for i in range(robot.m):
        C, _, _ = pulley_leaving_point(robot.anchors[i], robot.pulley_axis[i],
                                       robot.pulley_radius[i], B[i])
        assert any(np.allclose(seg[0], B[i], atol=1e-12) and np.allclose(seg[1], C, atol=1e-9)
                   for seg in lines), i
        assert np.linalg.norm(C - robot.anchors[i]) > 1e-3  # the test can tell the two apart
    plt.close("all")
