"""Direction extremes (minimum guaranteed force, isotropy) against an independent LP loop."""

import json

import numpy as np
import pytest

from cablewec import CablewecError, load_robot
from cablewec.analyses.indices import (
    direction_extremes,
    isotropy,
    min_guaranteed,
)
from cablewec.evaluation.result import INFEASIBLE, OPTIMAL
from cablewec.model.wrench_matrix import external_wrench, structure_matrix
from tests.cases import EXAMPLES
from tests.oracles import primal_wec


def test_sweep_matches_independent_lps_crossed_at_p():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    pose = np.array([[-0.3, -0.3, 0.0]])
    ext = direction_extremes(robot, pose, method="sweep", step=15)
    S = structure_matrix(robot, pose)[0]
    we = external_wrench(robot, 1)[0]
    ang = np.radians(np.arange(0, 360, 15))
    vals = np.array([primal_wec(S, we, np.array([np.cos(a), np.sin(a)]), robot.t_min,
                                     robot.t_max) for a in ang])
    assert ext.status[0] == OPTIMAL and ext.method == "sweep" and ext.directions == 24
    assert ext.min_value[0] == pytest.approx(vals.min(), rel=1e-9)
    assert ext.max_value[0] == pytest.approx(vals.max(), rel=1e-9)
    i = int(np.argmin(vals))
    assert np.allclose(ext.min_direction[0], [np.cos(ang[i]), np.sin(ang[i])])
    assert ext.isotropy[0] == pytest.approx(vals.min() / vals.max(), rel=1e-9)
    d = json.loads(json.dumps(ext.to_dict()))
    assert d["min_guaranteed"]["min"] == pytest.approx(vals.min(), rel=1e-9)


def test_planar_torque_extremes_are_the_two_senses():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    pose = np.array([[0.1, 0.2, 0.0]])
    ext = direction_extremes(robot, pose, objective="torque", method="sweep")
    S = structure_matrix(robot, pose)[0]
    we = np.zeros(3)
    plus = primal_wec(S[[2, 0, 1]], we, np.array([1.0]), robot.t_min, robot.t_max)
    minus = primal_wec(-S[[2, 0, 1]], we, np.array([1.0]), robot.t_min, robot.t_max)
    assert ext.directions == 2 and ext.unit == "N·m"
    assert ext.min_value[0] == pytest.approx(min(plus, minus), rel=1e-9)
    assert ext.max_value[0] == pytest.approx(max(plus, minus), rel=1e-9)


def test_spatial_sweep_against_lps():
    robot = load_robot(EXAMPLES / "spatial_8.toml")
    pose = np.array([[0.2, 0.4, 0.0, 0, 0, 0]])
    ext = direction_extremes(robot, pose, method="sweep", count=30)
    from cablewec.analyses.directions import sphere_directions

    S = structure_matrix(robot, pose)[0]
    we = external_wrench(robot, 1)[0]
    vals = [primal_wec(S, we, d, robot.t_min, robot.t_max) for d in sphere_directions(30)]
    assert ext.min_value[0] == pytest.approx(min(vals), rel=1e-9)
    assert ext.max_value[0] == pytest.approx(max(vals), rel=1e-9)


def test_infeasible_direction_marks_the_pose():
    """Suspended 3 cables: where some direction admits no pure force, nothing is guaranteed."""
    robot = load_robot(EXAMPLES / "suspended_3a.toml")
    poses = np.array([[-0.2, 0.2, 0.0], [0.0, -0.5, 0.0]])
    ext = direction_extremes(robot, poses, method="sweep", step=30)
    S = structure_matrix(robot, poses)
    we = external_wrench(robot, 2)
    for p in range(2):
        vals = [primal_wec(S[p], we[p], np.array([np.cos(a), np.sin(a)]), robot.t_min,
                                robot.t_max) for a in np.radians(np.arange(0, 360, 30))]
        if any(v is None for v in vals):
            assert ext.status[p] == INFEASIBLE and np.isnan(ext.min_value[p])
        else:
            assert ext.min_value[p] == pytest.approx(min(vals), rel=1e-9)
    assert np.any(ext.status == INFEASIBLE)


def test_helpers_and_bad_input():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    pose = [[0.0, 0.0, 0.0]]
    lo = min_guaranteed(robot, pose, method="sweep", step=10)
    iso = isotropy(robot, pose, method="sweep", step=10)
    ext = direction_extremes(robot, pose, method="sweep", step=10)
    assert lo[0] == ext.min_value[0] and iso[0] == pytest.approx(lo[0] / ext.max_value[0])
    with pytest.raises(CablewecError, match="method"):
        direction_extremes(robot, pose, method="random")
    with pytest.raises(CablewecError, match="min\\(n-1, m-1\\)"):
        direction_extremes(load_robot(EXAMPLES / "suspended_2.toml"), pose, method="sweep")
    with pytest.raises(CablewecError, match="divide"):
        direction_extremes(robot, pose, method="sweep", step=7)


def test_exact_is_below_the_sweep_and_close_to_it():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    rng = np.random.default_rng(21)
    poses = np.column_stack([rng.uniform(-0.5, 0.5, 10), rng.uniform(-0.5, 0.5, 10),
                             np.zeros(10)])
    ex = direction_extremes(robot, poses, method="exact")
    sw = direction_extremes(robot, poses, method="sweep", step=0.5)
    ok = (ex.status == OPTIMAL) & (sw.status == OPTIMAL)
    assert ok.sum() >= 5
    assert np.all(ex.min_value[ok] <= sw.min_value[ok] + 1e-9 * np.abs(sw.min_value[ok]))
    assert np.all(ex.max_value[ok] >= sw.max_value[ok] - 1e-9 * np.abs(sw.max_value[ok]))
    assert np.allclose(ex.min_value[ok], sw.min_value[ok], rtol=2e-3)
    S = structure_matrix(robot, poses)
    for p in np.flatnonzero(ok):
        v = primal_wec(S[p], np.zeros(3), ex.min_direction[p], robot.t_min, robot.t_max)
        assert v == pytest.approx(ex.min_value[p], rel=1e-9, abs=1e-9)
