"""Workspaces (SEW, SFW): membership against hand-checked poses and independent computations."""

import json

import numpy as np
import pytest

from cablewec import CablewecError, load_robot
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.workspace import (
    default_grid,
    mask_outline,
    membership,
    workspace,
)
from cablewec.evaluation.result import BY_HIGHS
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import external_wrench, structure_matrix
from tests.cases import EXAMPLES
from tests.oracles import positive_self_stress, statically_feasible


def _load(name):
    return load_robot(EXAMPLES / f"{name}.toml")


def test_sew_hand_checked_poses():
    crossed, straight = _load("planar_crossed"), _load("planar_straight")
    # centre: symmetric, every cable pulls -> wrench closure for both
    # (0, 0.95): the platform's top edge is above y = 1 - 0.05: cables to C, D push it... outside
    # (0.79, 0): straight cables to B and C are nearly vertical on the right side; crossed stays in
    pts = [[0, 0, 0], [0, 0.95, 0], [0.79, 0.0, 0]]
    assert membership(crossed, pts).inside.tolist() == [True, False, True]
    assert membership(straight, pts[:2]).inside.tolist() == [True, False]


def test_sew_matches_positive_null_vector():
    """SEW (m = n + 1) iff the SVD null vector of S has one strict sign and S has rank n."""
    robot = _load("planar_straight")
    rng = np.random.default_rng(11)
    poses = np.column_stack([rng.uniform(-1, 1, 150), rng.uniform(-1, 1, 150), np.zeros(150)])
    got = membership(robot, poses).inside
    S = structure_matrix(robot, poses)
    want = []
    for s in S:
        sv = np.linalg.svd(s, compute_uv=False)
        k = np.linalg.svd(s)[2][-1]
        want.append(sv[-1] > 1e-9 * sv[0] and (np.all(k > 1e-9) or np.all(k < -1e-9)))
    assert got.tolist() == want
    assert 20 < sum(want) < 130


def test_sew_spatial_highs_lp_agrees_with_a_direct_lp():
    robot = _load("spatial_8")
    rng = np.random.default_rng(12)
    poses = np.column_stack([rng.uniform(-0.9, 0.9, 12), rng.uniform(-0.9, 0.9, 12),
                             rng.uniform(-0.9, 0.9, 12), np.zeros((12, 3))])
    got = membership(robot, poses).inside
    S = structure_matrix(robot, poses)
    for p in range(len(poses)):
        # independent: maximise the smallest tension of a self-stress with tau <= 1
        assert got[p] == positive_self_stress(S[p])
    assert 0 < got.sum() < 12
    assert membership(robot, [[0, 0, 0]]).inside[0]


def test_sew_is_empty_with_too_few_cables():
    for name in ("suspended_2", "suspended_3a"):
        robot = _load(name)
        assert not membership(robot, [[0, 0, 0], [0.1, -0.3, 0]]).inside.any()


def test_sfw_suspended_2_is_the_symmetry_axis():
    """Two cables, fixed horizontal platform: torque balance only at x = 0 (by symmetry); there
    tau = m g L / (2 (0.9 - z)) with L = |(-0.8, 0.9 - z)|, inside [5, 100] N for low enough z."""
    robot = _load("suspended_2")
    zs = np.array([-0.9, -0.5, 0.0, 0.5, 0.8, 0.85])
    L = np.hypot(0.8, 0.9 - zs)
    tau = 5 * 9.81 * L / (2 * (0.9 - zs))
    want = (tau >= 5) & (tau <= 100)
    poses = np.column_stack([np.zeros_like(zs), zs, np.zeros_like(zs)])
    got = membership(robot, poses, kind="sfw")
    assert got.inside.tolist() == want.tolist()
    assert want.any() and not want.all()
    assert not np.any(got.solver == BY_HIGHS)  # m < n: the tiny-LP simplex answers (Z flat)
    off = membership(robot, [[0.1, 0.0, 0.0], [-0.3, -0.5, 0.0]], kind="sfw")
    assert not off.inside.any()


def test_sfw_fully_actuated_matches_unique_tensions():
    """m = n = 3: the equilibrium tensions are unique, tau = -S^-1 w_e; SFW iff within bounds."""
    robot = _load("suspended_3a")
    rng = np.random.default_rng(13)
    poses = np.column_stack([rng.uniform(-0.8, 0.8, 60), rng.uniform(-0.9, 0.8, 60),
                             np.zeros(60)])
    got = membership(robot, poses, kind="sfw").inside
    S = structure_matrix(robot, poses)
    we = external_wrench(robot, len(poses))
    tau = np.linalg.solve(S, -we[:, :, None])[:, :, 0]
    margin = np.minimum(tau - 5, 100 - tau).min(axis=1)
    clear = np.abs(margin) > 1e-6
    assert np.array_equal(got[clear], (margin >= 0)[clear])
    assert 3 < got.sum() < 57


@pytest.mark.parametrize("name", ["planar_crossed", "suspended_4"])
def test_sfw_engine_route_equals_highs_and_a_direct_lp(name):
    robot = _load(name)
    rng = np.random.default_rng(14)
    poses = np.column_stack([rng.uniform(-1, 1, 40), rng.uniform(-1, 1, 40), np.zeros(40)])
    auto = membership(robot, poses, kind="sfw").inside
    high = membership(robot, poses, kind="sfw", solver="highs").inside
    S = structure_matrix(robot, poses)
    we = external_wrench(robot, len(poses))
    want = [statically_feasible(S[p], we[p], robot.t_min, robot.t_max)
            for p in range(len(poses))]
    assert auto.tolist() == want and high.tolist() == want
    assert 0 < sum(want) < 40


def test_sfw_tension_and_extra_wrench():
    robot = _load("suspended_3b")
    p = [[0.2, -0.2, 0.0]]
    S = structure_matrix(robot, p)[0]
    we = external_wrench(robot, 1)[0]
    tau = np.linalg.solve(S, -we)
    assert membership(robot, p, kind="sfw").inside[0] == bool(np.all((tau >= 5) & (tau <= 100)))
    # a tension ceiling just under the largest needed tension removes it
    hi = float(tau.max())
    assert membership(robot, p, kind="sfw", tension=(0.0, hi * 1.01)).inside[0]
    assert not membership(robot, p, kind="sfw", tension=(0.0, hi * 0.99)).inside[0]
    # an upward extra force equal to the weight: zero tensions balance it only if t_min = 0
    assert membership(robot, p, kind="sfw", tension=(0.0, 100.0),
                      extra_wrench=[0.0, 5 * 9.81, 0.0]).inside[0]
    assert not membership(robot, p, kind="sfw", extra_wrench=[0.0, 5 * 9.81, 0.0]).inside[0]


def test_invalid_pose_is_never_inside():
    robot = _load("planar_crossed")
    # cable 1: anchor (-1, -1), attachment (0.2, -0.1): the centre at (-1.2, -0.9)
    for kind in ("sew", "sfw"):
        m = membership(robot, [[-1.2, -0.9, 0.0], [0.0, 0.0, 0.0]], kind=kind)
        assert m.invalid.tolist() == [True, False]
        assert m.inside.tolist() == [False, True]


def test_grid_workspace_crossed_is_wider_and_sizes_add_up():
    crossed, straight = _load("planar_crossed"), _load("planar_straight")
    wc = workspace(crossed, default_grid(crossed, count=41))
    ws = workspace(straight, default_grid(straight, count=41))
    assert wc.size > 1.15 * ws.size  # paper 3.1: the crossed robot has the wider SEW
    assert wc.unit == "m^2"
    assert wc.size == pytest.approx(wc.mask.sum() * 0.05 ** 2)
    d = json.loads(json.dumps(wc.to_dict()))
    assert d["inside"] == int(wc.mask.sum()) and d["kind"] == "sew"
    lines = wc.outline()
    assert len(lines) >= 1 and all(np.allclose(ln[0], ln[-1]) for ln in lines)
    cols = wc.table()
    assert cols["inside"].sum() == wc.mask.sum() and cols["x"].size == 41 * 41


def test_outline_of_a_rectangle():
    x = np.linspace(0, 1, 11)
    y = np.linspace(0, 2, 21)
    mask = np.zeros((11, 21), bool)
    mask[3:8, 5:16] = True  # x in [0.3, 0.7], y in [0.5, 1.5]
    (line,) = mask_outline(x, y, mask)
    assert line[:, 0].min() == pytest.approx(0.25) and line[:, 0].max() == pytest.approx(0.75)
    assert line[:, 1].min() == pytest.approx(0.45) and line[:, 1].max() == pytest.approx(1.55)
    # touching the grid edge: closed along the edge itself
    full = np.ones((11, 21), bool)
    (edge,) = mask_outline(x, y, full)
    assert edge[:, 0].min() == pytest.approx(0.0, abs=1e-6)
    assert edge[:, 1].max() == pytest.approx(2.0, abs=1e-6)
    assert mask_outline(x, y, np.zeros((11, 21), bool)) == []


def test_spatial_default_grid_slices_and_volume():
    robot = _load("spatial_8")
    g = default_grid(robot, count=5, slices=3)
    assert g.names == ("x", "y", "z") and g.axes[2].tolist() == [-0.5, 0.0, 0.5]
    w = workspace(robot, g)
    assert w.mask.shape == (5, 5, 3)
    assert len(w.to_dict()["slice_sizes"]) == 3
    assert w.unit == "m^3"
    lines = w.outline(index=1)
    assert lines and all(np.allclose(ln[0], ln[-1]) for ln in lines)
    assert all(np.all(np.abs(ln) <= 1.0 + 1e-6) for ln in lines)
    with pytest.raises(CablewecError):
        w.outline()


def test_grid_with_angle_axis_and_bad_input():
    robot = _load("planar_crossed")
    g = parse_grid(robot, ["x=-0.5:0.5:3", "angle=-10:10:3"])
    w = workspace(robot, g)
    assert w.unit == "m·deg"
    with pytest.raises(CablewecError, match="workspace must be one of"):
        membership(robot, [[0, 0, 0]], kind="wcw")
    with pytest.raises(CablewecError, match="solver"):
        membership(robot, [[0, 0, 0]], solver="glpk")
    with pytest.raises(CablewecError, match="tension"):
        membership(robot, [[0, 0, 0]], kind="sfw", tension=(10, 5))


def test_two_cables_opposed_is_not_wrench_closure():
    """A positive self-stress with rank S < n (two opposed cables) is not in the SEW."""
    r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1]],
              attachments=[[0, 0]] * 3, t_min=1, t_max=10)
    # three cables on a point: rank 2 (no torque), never closure
    assert not membership(r, [[0, 0, 0], [0.2, -0.3, 0]]).inside.any()


def test_sew_closed_form_m_eq_n_plus_2_matches_highs_on_rotated_poses():
    """spatial_8 (m = n + 2): the kernel-plane half-plane test equals the HiGHS TF LP."""
    robot = _load("spatial_8")
    rng = np.random.default_rng(15)
    poses = np.column_stack([rng.uniform(-0.6, 0.6, (80, 3)), rng.uniform(-0.25, 0.25, (80, 3))])
    fast = membership(robot, poses)
    slow = membership(robot, poses, solver="highs")
    assert np.all(fast.solver != BY_HIGHS) and np.sum(slow.solver == BY_HIGHS) >= 40
    assert fast.inside.tolist() == slow.inside.tolist()
    assert 3 < fast.inside.sum() < 77


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_under_actuated_sfw_by_the_engine_equals_highs(seed):
    """m < n: the SFW membership goes to the tiny-LP simplex (Z is flat), not one HiGHS LP per
    pose; it equals the HiGHS feasibility LP pose for pose (seeded robots and poses, plus the
    paper's 2-cable robot on a grid through its SFW line x = 0)."""
    from cablewec import load_robot
    from cablewec.evaluation.result import BY_ENGINE

    rng = np.random.default_rng(seed)
    planar = seed != 1
    n, dim = (3, 2) if planar else (6, 3)
    m = int(rng.integers(2, n))
    r = Robot(model="planar" if planar else "spatial", plane="xz" if planar else None,
              anchors=rng.uniform(-1, 1, (m, dim)) + np.r_[np.zeros(dim - 1), 1.5],
              attachments=rng.uniform(-0.1, 0.1, (m, dim)), t_min=0.5, t_max=20.0, mass=0.3)
    poses = np.zeros((300, r.pose_dim))
    poses[:, :dim] = rng.uniform(-0.6, 0.6, (300, dim))
    a = membership(r, poses, kind="sfw")
    h = membership(r, poses, kind="sfw", solver="highs")
    assert np.array_equal(a.inside, h.inside) and np.array_equal(a.invalid, h.invalid)
    s2 = load_robot("examples/suspended_2.toml")
    xs, zs = np.meshgrid(np.linspace(-0.1, 0.1, 5), np.linspace(-1, 0.8, 37), indexing="ij")
    grid = np.column_stack([xs.ravel(), zs.ravel(), np.zeros(xs.size)])
    a = membership(s2, grid, kind="sfw")
    h = membership(s2, grid, kind="sfw", solver="highs")
    assert np.array_equal(a.inside, h.inside) and a.inside.sum() > 10
    assert np.mean(a.solver == BY_ENGINE) > 0.9


def test_spatial_sfw_by_the_engine_equals_highs():
    """The paper's spatial robot: the SFW by the engine (d and -d in a frame turned by 180
    degrees; this used to be refused as an invalid frame) equals HiGHS pose for pose."""
    from cablewec import load_robot

    r = load_robot("examples/spatial_8.toml")
    rng = np.random.default_rng(5)
    poses = np.zeros((200, 6))
    poses[:, :3] = rng.uniform(-0.9, 0.9, (200, 3))
    poses[:, 3:] = rng.uniform(-0.2, 0.2, (200, 3))
    a = membership(r, poses, kind="sfw")
    h = membership(r, poses, kind="sfw", solver="highs")
    assert np.array_equal(a.inside, h.inside) and 0 < a.inside.sum() < 200
