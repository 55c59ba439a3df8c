"""Maps over a workspace and comparisons: only workspace poses evaluated, values vs an
independent LP, the comparison table vs the maps."""

import json

import numpy as np
import pytest

from cablewec import CablewecError, load_robot, make_query
from cablewec.analyses.compare import (
    OUTSIDE_CODE,
    compare,
    pick_workspace,
    whole_grid,
    workspace_map,
)
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.workspace import workspace
from cablewec.evaluation.result import OPTIMAL
from cablewec.model.wrench_matrix import external_wrench, structure_matrix
from tests.cases import EXAMPLES
from tests.oracles import eq9_wec


def _load(name):
    return load_robot(EXAMPLES / f"{name}.toml")


def test_map_over_sfw_evaluates_only_inside_and_matches_eq9():
    robot = _load("suspended_4")
    g = parse_grid(robot, ["x=-1:1:15", "z=-1:1:15"])
    q = make_query(robot, direction="+x", bound={"f_o": (0, 5)})
    ws = workspace(robot, g, kind="sfw")
    wm = workspace_map(robot, q, ws)
    out = ~ws.mask
    assert np.all(wm.status[out] == OUTSIDE_CODE) and np.all(np.isnan(wm.values[out]))
    assert np.all(wm.status[ws.mask] != OUTSIDE_CODE)
    poses = g.poses().reshape(15, 15, 3)
    idx = np.argwhere(ws.mask)
    assert len(idx) > 20
    rng = np.random.default_rng(31)
    for i, j in idx[rng.choice(len(idx), 12, replace=False)]:
        p = poses[i, j]
        S = structure_matrix(robot, p)[0]
        we = external_wrench(robot, 1)[0]
        want = eq9_wec(S, we, robot.t_min, robot.t_max)
        if want is None:
            assert wm.status[i, j] != OPTIMAL
        else:
            assert wm.values[i, j] == pytest.approx(want, rel=1e-9, abs=1e-9)
    d = json.loads(json.dumps(wm.to_dict()))
    assert d["workspace_points"] == int(ws.mask.sum())
    assert d["status_counts"]["outside"] == int(out.sum())
    inside_vals = wm.values[ws.mask]
    assert d["wec"]["max"] == pytest.approx(np.nanmax(inside_vals))
    cols = wm.columns()
    assert cols["wec"].size == 225 and set(cols["status"]) >= {"outside"}


def test_comparison_table_matches_maps_and_paper_claims():
    names = ["planar_straight", "planar_crossed"]
    comp = compare([_load(n) for n in names], query={"objective": "torque"}, count=31)
    rows = comp.rows()
    assert [r["robot"] for r in rows] == [_load(n).name for n in names]
    for r, m in zip(rows, comp.maps, strict=True):
        v = m.values[m.workspace.mask]
        v = v[np.isfinite(v)]
        assert r["wec_max"] == pytest.approx(v.max()) and r["wec_mean"] == pytest.approx(v.mean())
        assert r["workspace_size"] == pytest.approx(m.workspace.size)
    # paper 3.1: wider SEW and much higher torque for the crossed robot
    assert rows[1]["workspace_size"] > rows[0]["workspace_size"]
    assert rows[1]["wec_max"] > 2 * rows[0]["wec_max"]
    lo, hi = comp.value_range()
    assert lo == pytest.approx(min(r["wec_min"] for r in rows))
    assert hi == pytest.approx(max(r["wec_max"] for r in rows))
    cols = comp.columns()
    assert cols["robot"].tolist().count(2) == 31 * 31
    d = json.loads(json.dumps(comp.to_dict()))
    assert d["colour_range"] == [lo, hi]


def test_fourth_cable_widens_the_sfw():
    names = ["suspended_3a", "suspended_3b", "suspended_4"]
    comp = compare([_load(n) for n in names],
                   query={"direction": "+x", "bound": {"f_o": (0, 5)}},
                   grid=["x=-1:1:21", "z=-1:1:21"], workspace_kind="sfw")
    sizes = [r["workspace_size"] for r in comp.rows()]
    assert sizes[2] > sizes[0] and sizes[2] > sizes[1]
    # the two 3-cable SFWs are mirror images about x = 0
    m3a, m3b = comp.maps[0].workspace.mask, comp.maps[1].workspace.mask
    assert np.array_equal(m3a, m3b[::-1, :])


def test_whole_grid_and_bad_input():
    robot = _load("planar_crossed")
    g = parse_grid(robot, ["x=-0.5:0.5:5", "y=-0.5:0.5:5"])
    ws = whole_grid(robot, g)
    assert ws.mask.all() and ws.to_dict()["name"] == "whole grid"
    wm = workspace_map(robot, make_query(robot), ws)
    assert np.all(wm.status == OPTIMAL)
    with pytest.raises(CablewecError, match="workspace must be one of"):
        pick_workspace(robot, g, "wcw")
    with pytest.raises(CablewecError, match="cannot compare"):
        compare([robot, _load("suspended_4")])
    with pytest.raises(CablewecError, match="unknown query key"):
        compare([robot], query={"dir": "+x"})
    with pytest.raises(CablewecError, match="at least one"):
        compare([])
    other = parse_grid(_load("suspended_4"), ["x=-0.5:0.5:3", "z=-0.5:0.5:3"])
    with pytest.raises(CablewecError, match="grid"):
        workspace_map(robot, make_query(robot), whole_grid(robot, other))
