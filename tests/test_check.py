"""``cablewec check`` (cablewec/analyses/check.py): hand-worked robots, seeded comparisons with an
independent HiGHS LP (oracles.py), the JSON and files of the command, bad input exit 2."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.analyses.check import check
from cablewec.cli import main
from cablewec.evaluation.result import OPTIMAL
from cablewec.io.robot_file import load_robot
from cablewec.io.task_file import task_from_dict
from cablewec.model.robot import Robot
from tests.cases import EXAMPLES
from tests.oracles import close, independent_W, primal_wec


def task(kind, grid, requirements, orientation=None, **top):
    region = {"grid": grid}
    if orientation is not None:
        region["orientation"] = orientation
    return task_from_dict({"robot_kind": kind, "region": region, "requirement": requirements,
                           **top}, source="<test>")


def point_robot(mass=0.0):
    """A point platform pulled along +-x, +-y, +-z (tensions 0..10 N)."""
    a = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    return Robot(model="spatial", anchors=a, attachments=[[0, 0, 0]] * 6, t_min=0, t_max=10,
                 mass=mass)


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


# -- hand-worked ---------------------------------------------------------------------------------
def test_point_robot_by_hand():
    # the force section is the box |f_x|, |f_y| <= 10, -10 - 9.81 <= f_z <= 10 - 9.81: every
    # horizontal direction reaches at least 10 N (along the axes), every direction 0.19 N (+z)
    r = point_robot(mass=1.0)
    t = task("spatial", {"x": [0, 0, 1], "y": [0, 0, 1], "z": [0, 0, 1]}, [
        {"name": "plane", "directions": "plane:xy", "min": 10.0},
        {"name": "all", "directions": "all", "min": 0.2},
        {"name": "up", "directions": ["+z", "-z"], "min": 0.1},
    ])
    res = check(r, t)
    d = res.to_dict()
    vals = [q["min_value"] for q in d["requirements"]]
    assert vals == pytest.approx([10.0, 10.0 - 9.81, 10.0 - 9.81], abs=1e-9)
    assert [q["fraction_met"] for q in d["requirements"]] == [1.0, 0.0, 1.0]
    assert d["verdict"] == "fail" and d["capable_fraction"] == 0.0
    assert d["requirements"][1]["direction"] == pytest.approx([0, 0, 1], abs=1e-12)
    assert d["capable_measure"] is None  # a single point has no area


def test_planar_cross_area_and_lose():
    # cables toward +-x, +-y, tensions 0..10: at the centre +x reaches 10 N; losing cable 1
    # leaves 0 (the worst set, {1})
    r = Robot(model="planar", plane="xy", anchors=[[1, 0], [-1, 0], [0, 1], [0, -1]],
              attachments=[[0, 0]] * 4, t_min=0, t_max=10)
    t = task("planar", {"x": [0, 0, 1], "y": [0, 0, 1]},
             [{"name": "push", "directions": "+x", "min": 10.0, "free": ["t"]}])
    assert check(r, t).verdict == "pass"
    res = check(r, t, lose=1)
    q = res.to_dict()["requirements"][0]
    assert q["min_value"] == pytest.approx(0.0, abs=1e-9) and q["lost"] == [1]
    assert res.verdict == "fail"
    # a line of 5 points, the middle one capable only: length 1 * 1/5
    t = task("planar", {"x": [-0.5, 0.5, 5], "y": [0, 0, 1]},
             [{"name": "push", "directions": "all", "min": 9.999}])
    res = check(r, t)
    assert res.capable.tolist() == [False, False, True, False, False]
    assert res.capable_measure() == {"value": pytest.approx(0.2), "of": 1.0, "unit": "m",
                                     "what": "length"}


# -- against an independent HiGHS LP -------------------------------------------------------------
def test_spatial_against_highs():
    rng = np.random.default_rng(1313)
    r = load_robot(EXAMPLES / "spatial_8.toml")
    d2 = [0.3, -0.5, 0.8]
    t = task("spatial", {"x": [-0.3, 0.3, 3], "y": [-0.2, 0.4, 3], "z": [0.1, 0.1, 1]}, [
        {"name": "list", "directions": ["+x", d2], "min": 5.0, "bound": {"f_o2": [-2.0, 6.0]},
         "free": ["t_d", "t_o1", "t_o2"]},
        {"name": "plane", "directions": "plane:xy", "min": 6.0},
    ], orientation=[[0, 0, 0], rng.uniform(-8, 8, 3).tolist()])
    res = check(r, t, solver="engine")
    lst, pl = res.requirements
    orients = np.radians(t.region.orientations)
    dirs = [np.array([1.0, 0, 0]), np.asarray(d2) / np.linalg.norm(d2)]
    compared = 0
    for i in range(res.region.size):
        pos = res.region.poses[i, 0, :3]
        want, plane_want = [], []
        for o in orients:
            W = independent_W(r, np.r_[pos, o])
            S, we = W[:, :-1], W[:, -1]
            for e in dirs:
                # the frame of d: o2 = +z made orthogonal to d, o1 = o2 x d
                o2 = np.array([0, 0, 1.0]) - e[2] * e
                o2 /= np.linalg.norm(o2)
                o1 = np.cross(o2, e)
                want.append(primal_wec(S, we, e, r.t_min, r.t_max, fix=[(np.r_[o1, 0, 0, 0], 0)],
                                       bound=[(np.r_[o2, 0, 0, 0], -2.0, 6.0)]))
            plane_want.append(W)
        if any(v is None for v in want):
            assert lst.status[i] != OPTIMAL
        else:
            compared += 1
            assert lst.status[i] == OPTIMAL and close(lst.values[i], min(want))
        assert lst.met[i] == (None not in want and min(want) >= 5.0)
        # the exact plane minimum: attained along its direction (independent LP), and no
        # sampled horizontal direction does worse, at the worst orientation
        if pl.status[i] == OPTIMAL:
            W = plane_want[int(pl.orientation[i])]
            e = np.r_[pl.direction[i], 0.0]
            v = primal_wec(W[:, :-1], W[:, -1], e, r.t_min, r.t_max)
            assert v is not None and close(v, pl.values[i])
            for Wo in plane_want:
                for a in np.radians(np.arange(0, 360, 3.0)):
                    v = primal_wec(Wo[:, :-1], Wo[:, -1], [np.cos(a), np.sin(a), 0], r.t_min,
                                   r.t_max)
                    assert v is None or v >= pl.values[i] - 1e-9
    assert compared > 0
    assert np.array_equal(res.capable, lst.met & pl.met)


def test_cli_json_and_files(capsys, tmp_path):
    robot = EXAMPLES / "spatial_8.toml"
    tf = EXAMPLES / "tasks" / "spatial_pick_place.toml"
    fig, data = tmp_path / "c.png", tmp_path / "c.csv"
    rc, out, err = run(capsys, "check", robot, tf, "-o", fig, "-o", data, "--json")
    assert rc == 0, err  # exit 0 although the verdict is "fail"
    d = json.loads(out)
    assert d["verdict"] == "fail" and 0 < d["capable_fraction"] < 1
    assert fig.stat().st_size > 0
    reqs = {q["name"]: q for q in d["requirements"]}
    for q in reqs.values():
        assert {"name", "min_value", "argmin_pose", "fraction_met"} <= set(q)
    # "push 3 N horizontally" is infeasible at a corner: null, with that pose
    q = reqs["push 3 N horizontally"]
    assert q["min_value"] is None and q["status"] == "infeasible" and len(q["argmin_pose"]) == 6
    # "lift 4 N" (+z) against an independent LP at every point
    r = load_robot(robot)
    rows = list(csv.DictReader(data.open()))
    assert len(rows) == d["points"] == 441
    vals = []
    for row in rows:
        W = independent_W(r, np.array([float(row["x"]), float(row["y"]), 0, 0, 0, 0]))
        vals.append(primal_wec(W[:, :-1], W[:, -1], [0, 0, 1.0], r.t_min, r.t_max))
        assert (row["r2_status"] == "optimal") == (vals[-1] is not None)
    lift = reqs["lift 4 N"]
    assert None not in vals
    assert close(lift["min_value"], min(vals))
    assert lift["fraction_met"] == pytest.approx(np.mean(np.array(vals) >= 4.0), abs=1e-15)
    k = int(np.argmin(vals))
    assert lift["argmin_pose"][:2] == [float(rows[k]["x"]), float(rows[k]["y"])]
    capable = [row["capable"] == "1" for row in rows]
    assert d["capable_points"] == sum(capable)


@pytest.mark.parametrize("robot, task_name", [
    ("planar_straight.toml", "planar_crossed.toml"),
    ("suspended_3a.toml", "suspended_push.toml"),
    ("cogiro.toml", "spatial_stations.toml"),
    ("ipanema_1.toml", "ipanema_machining.toml"),
])
def test_example_tasks_run(capsys, robot, task_name):
    rc, out, err = run(capsys, "check", EXAMPLES / robot, EXAMPLES / "tasks" / task_name,
                       "--json")
    assert rc == 0 and err == "", err
    d = json.loads(out)
    assert d["verdict"] in ("pass", "fail") and d["points"] > 0
    assert all(0.0 <= q["fraction_met"] <= 1.0 for q in d["requirements"])


def test_cli_text_and_lose(capsys):
    rc, out, err = run(capsys, "check", EXAMPLES / "spatial_8.toml",
                       EXAMPLES / "tasks" / "spatial_stations.toml", "--lose", "1")
    assert rc == 0, err
    assert "verdict:" in out and "lost" in out


@pytest.mark.parametrize("robot, req, field", [
    ("planar_crossed.toml", 'directions = "+x"', "robot_kind"),
    ("spatial_8.toml", 'directions = "all"\nbound = { f_o1 = [0, 1] }',
     "requirement[1].directions"),
    ("spatial_8.toml", 'directions = "+x"\nfix = { f_oo = 1 }', "requirement[1].fix"),
    ("spatial_8.toml", 'directions = ["+x", "+q"]', "requirement[1].directions"),
])
def test_cli_bad_task_for_robot(capsys, tmp_path, robot, req, field):
    p = tmp_path / "t.toml"
    p.write_text('robot_kind = "spatial"\n[region]\ngrid = { x = [0.0, 0.0, 1] }\n'
                 f'[[requirement]]\nname = "a"\nmin = 1\n{req}\n')
    rc, out, err = run(capsys, "check", EXAMPLES / robot, p)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and field in err and str(p) in err, err


def test_grid_axis_not_of_the_robot():
    r = load_robot(EXAMPLES / "suspended_4.toml")  # plane xz
    t = task("planar", {"x": [0, 0, 1], "y": [0, 0, 1]},
             [{"name": "a", "directions": "+x", "min": 1, "bound": {"f_o": [0, 5]}}])
    with pytest.raises(CablewecError, match="region.grid.y"):
        check(r, t)


def test_python_api():
    import cablewec as cw

    robot, tf = EXAMPLES / "planar_crossed.toml", EXAMPLES / "tasks" / "planar_crossed.toml"
    res = cw.check(robot, tf)
    same = check(load_robot(robot), cw.load_task(tf))
    assert res.to_dict()["requirements"] == same.to_dict()["requirements"]
    assert res.margins.shape == (2, res.region.size) and res.worst_margin.shape == (1681,)
    # the verdict follows required_fraction
    loose = cw.load_task(tf)
    import dataclasses

    loose = dataclasses.replace(loose, required_fraction=res.capable_fraction)
    assert check(load_robot(robot), loose).verdict == "pass" and res.verdict == "fail"
    with pytest.raises(CablewecError, match="task must be"):
        cw.check(robot, 3)
    w = cw.wec(robot, [0.1, 0.05], direction="+x", free="t", tension=(0, 100), lose=1)
    assert w.lost is not None and len(w.lost) == 1
