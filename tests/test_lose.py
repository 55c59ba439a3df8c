"""Cable failure (``--lose K``, cablewec/cable_loss.py): hand-worked cases, the worst case over
the lost sets against an independent HiGHS LP on the reduced wrench matrix (oracles.py), and
the command line (wec, map, sweep; bad input exit 2)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from cablewec.cli import main
from cablewec.evaluation.evaluate import evaluate, wec
from cablewec.evaluation.result import INFEASIBLE, OPTIMAL
from cablewec.io.robot_file import load_robot
from cablewec.model.cable_loss import lost_sets, query_without, without_cables
from cablewec.model.query import make_query
from cablewec.model.robot import Robot
from tests.cases import EXAMPLES
from tests.oracles import close, independent_W, lost_worst, primal_wec


def cross(t_min=1.0, t_max=10.0):
    """A point platform pulled by cables toward +x, -x, +y, -y (cables 1..4)."""
    return Robot(model="planar", plane="xy", anchors=[[1, 0], [-1, 0], [0, 1], [0, -1]],
                 attachments=[[0, 0]] * 4, t_min=t_min, t_max=t_max)


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


# -- hand-worked -------------------------------------------------------------------------------
def test_cross_by_hand_lose_one():
    # intact: f_x = t1 - t2 <= 10 - 1 = 9. Losing cable 1: f_x = -t2 <= -1. Losing cable 2:
    # f_x = t1 <= 10. Losing cable 3 (or 4): f_y = -t4 <= -1 cannot be held at 0: infeasible.
    r = cross()
    q = make_query(r, direction="+x")
    pose = [0.0, 0.0, 0.0]
    assert wec(r, pose, q, solver="highs").value == pytest.approx(9.0, abs=1e-9)
    res = wec(r, pose, q, solver="engine", lose=1)
    assert res.status.value == "infeasible" and res.value is None
    assert res.lost == (3,)  # the first infeasible set in lexicographic order
    assert res.to_dict()["lost"] == [3]
    # with cables 3 and 4 able to slacken (t_min 0 on them), the worst is losing cable 1
    r0 = Robot(model="planar", plane="xy", anchors=r.anchors, attachments=r.attachments,
               t_min=[1, 1, 0, 0], t_max=10)
    q0 = make_query(r0, direction="+x")
    res = wec(r0, pose, q0, solver="engine", lose=1)
    assert res.status.value == "optimal" and res.lost == (1,)
    assert res.value == pytest.approx(-1.0, abs=1e-9)
    assert res.tensions[0] == 0.0  # the lost cable carries nothing
    assert res.tensions[1] == pytest.approx(1.0, abs=1e-9)


def test_cross_by_hand_lose_two():
    # sets (1,2): f_x = 0 and t3 = t4: value 0; (1,3): f_y = -t4 < 0: infeasible -> worst
    r = cross()
    b = evaluate(r, [[0.0, 0.0, 0.0]], make_query(r, direction="+x"), solver="engine", lose=2)
    assert b.status[0, 0] == INFEASIBLE and b.lost[0, 0].tolist() == [1, 3]
    r0 = Robot(model="planar", plane="xy", anchors=r.anchors, attachments=r.attachments,
               t_min=[1, 1, 0, 0], t_max=10)
    b = evaluate(r0, [[0.0, 0.0, 0.0]], make_query(r0, direction="+x"), solver="engine",
                 lose=2)
    # (1,2): 0; (1,3): t4 = 0 -> f_x = -t2 <= -1 ... (1,4) the same: -1; (2,x): 10 or 10
    assert b.status[0, 0] == OPTIMAL and b.lost[0, 0].tolist() == [1, 3]
    assert b.values[0, 0] == pytest.approx(-1.0, abs=1e-9)


def test_lost_sets_order_and_limits():
    assert lost_sets(3, 1).tolist() == [[0], [1], [2]]
    assert lost_sets(5, 2).shape == (10, 2)
    with pytest.raises(Exception, match="at least 2"):
        lost_sets(3, 2)
    with pytest.raises(Exception, match="0 to 2"):
        lost_sets(8, 3)


def test_ties_go_to_the_lowest_set():
    # the cross with t_min 0 and f_y free: along +x losing cable 1 leaves 0, losing 2, 3 or 4
    # leaves 10 -> worst {1}; along +y losing 3 leaves 0 -> {3}
    r = cross(t_min=0.0)
    pose = [[0.0, 0.0, 0.0]]
    b = evaluate(r, pose, make_query(r, direction="+x", free=["f_o"]), solver="engine", lose=1)
    assert b.lost[0, 0].tolist() == [1] and b.values[0, 0] == pytest.approx(0.0, abs=1e-9)
    b = evaluate(r, pose, make_query(r, direction="+y", free=["f_o"]), solver="engine", lose=1)
    assert b.lost[0, 0].tolist() == [3]
    # a tie between every set: the minimum over sets of two cables along +x, f_y free, where
    # (1, 2), (1, 3), (1, 4) all leave 0 -> the lowest, (1, 2)
    b = evaluate(r, pose, make_query(r, direction="+x", free=["f_o"]), solver="engine", lose=2)
    assert b.lost[0, 0].tolist() == [1, 2] and b.values[0, 0] == pytest.approx(0.0, abs=1e-9)


# -- against an independent HiGHS LP on the reduced W ------------------------------------------
@pytest.mark.parametrize("lose", [1, 2])
def test_spatial_against_highs(lose):
    rng = np.random.default_rng(1300 + lose)
    r = load_robot(EXAMPLES / "spatial_8.toml")
    poses = np.zeros((12, 6))
    poses[:, :3] = rng.uniform(-0.4, 0.4, (12, 3))
    poses[:, 3:] = rng.uniform(-0.2, 0.2, (12, 3))
    d = np.array([1.0, 2.0, 0.0]) / np.sqrt(5.0)
    for bound_z in (None, (-3.0, 8.0)):
        kw = ({} if bound_z is None
              else {"bound": {"f_o2": bound_z}, "free": ["t_d", "t_o1", "t_o2"]})
        q = make_query(r, direction=d, **kw)
        # d horizontal: f_o1 (o1 = z x d) fixed at 0, f_o2 = f_z bounded, torques free
        rows = {} if bound_z is None else {
            "fix": [(np.r_[np.cross([0, 0, 1.0], d), 0, 0, 0], 0.0)],
            "bound": [(np.eye(6)[2], *bound_z)]}
        b = evaluate(r, poses, q, solver="engine", lose=lose)
        optimal = 0
        for p in range(len(poses)):
            want, found = lost_worst(r, poses[p], d, lose, **rows)
            if want is None:
                assert b.status[p, 0] == INFEASIBLE
                assert tuple(b.lost[p, 0]) == found
                continue
            optimal += 1
            assert b.status[p, 0] == OPTIMAL
            assert close(b.values[p, 0], want)
            # the set reported: the lowest whose value ties with the minimum
            ties = [s for v, s in found if close(v, want)]
            assert tuple(b.lost[p, 0]) == ties[0]
        if bound_z is not None:
            assert optimal > 0  # the comparison compared numbers


def test_reduced_robot_and_query():
    r = load_robot(EXAMPLES / "spatial_8.toml")
    rr = without_cables(r, [1, 6])
    assert rr.m == 6 and np.array_equal(rr.anchors, r.anchors[[0, 2, 3, 4, 5, 7]])
    q = query_without(make_query(r, direction="+z"), [1, 6])
    assert q.t_min.shape == (6,) and q.k == 5


# -- command line ------------------------------------------------------------------------------
def test_cli_wec_lose_json(capsys):
    f = EXAMPLES / "spatial_8.toml"
    r = load_robot(f)
    pose = [0.1, -0.2, 0.1, 0, 0, 0]
    rc, out, err = run(capsys, "wec", f, "--pose", "0.1,-0.2,0.1", "--direction", "-y",
                       "--free", "t_o1", "--lose", "1", "--json")
    assert rc == 0, err
    d = json.loads(out)
    # independent: every set by primal_wec with t about o1 free
    # d = -y: o1 = +x, o2 = +z; fixed f_x, f_z, t_d = t about y, t_o2 = t_z; t_x free
    fix = [(np.eye(6)[j], 0.0) for j in (0, 2, 4, 5)]
    want, found = lost_worst(r, pose, [0.0, -1.0, 0.0], 1, fix=fix)
    if want is None:
        assert d["status"] == "infeasible" and d["value"] is None
        assert d["lost"] == list(found)
    else:
        assert d["status"] == "optimal"
        assert close(d["value"], want)
        assert d["lost"] == list(next(s for v, s in found if close(v, want)))
        assert d["tensions"][d["lost"][0] - 1] == 0.0


def test_cli_map_lose_column(capsys, tmp_path):
    f = EXAMPLES / "planar_crossed.toml"
    out = tmp_path / "m.csv"
    rc, _, err = run(capsys, "map", f, "-g", "x=-0.3:0.3:3", "-g", "y=-0.2:0.2:3", "--free", "t",
                     "--lose", "1", "--out", out)
    assert rc == 0, err
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 9 and "lost" in rows[0]
    r = load_robot(f)
    compared = 0
    for row in rows:
        pose = [float(row["x"]), float(row["y"]), 0.0]
        want, found = lost_worst(r, pose, [1.0, 0.0], 1, fix=[(np.array([0, 1.0, 0]), 0.0)])
        if want is None:
            assert row["status"] == "infeasible" and row["wec"] == ""
            assert row["lost"] == " ".join(map(str, found))
        else:
            compared += 1
            assert close(float(row["wec"]), want)
            assert row["lost"] == " ".join(map(str, next(s for v, s in found if close(v, want))))
    assert compared > 0


def test_cli_map_lose_gridded(capsys, tmp_path):
    import xarray as xr

    f = EXAMPLES / "planar_crossed.toml"
    nc, table = tmp_path / "m.nc", tmp_path / "m.csv"
    rc, out, err = run(capsys, "map", f, "-g", "x=-0.3:0.3:4", "-g", "y=-0.2:0.2:3", "--free",
                       "t", "--lose", "1", "--out", nc, "--out", table, "--json")
    assert rc == 0, err
    rows = list(csv.DictReader(table.open()))
    ds = xr.open_dataset(nc)
    assert ds.lost.dims == ("x", "y", "lost_cable")
    assert [str(v) for v in ds.lost.values.reshape(-1)] == [r["lost"] for r in rows]
    counts = json.loads(out)["worst_sets"]
    assert sum(c["count"] for c in counts) == 12
    for c in counts:
        assert c["count"] == sum(r["lost"] == " ".join(map(str, c["lost"])) for r in rows)


def test_cli_sweep_lose_exact_min(capsys):
    f = EXAMPLES / "planar_crossed.toml"
    rc, out, err = run(capsys, "sweep", f, "--pose", "0.1,0.05", "--step", "30", "--tension",
                       "0:100", "--lose", "1", "--json")
    assert rc == 0, err
    d = json.loads(out)
    ex = d["exact_min"]
    r = load_robot(f).with_tension(0.0, 100.0)
    lost = ex["lost"][0] - 1
    keep = [j for j in range(4) if j != lost]
    W = independent_W(r, np.array([0.1, 0.05, 0.0]))
    # the exact minimum is attained along its direction, by an independent LP ...
    v = primal_wec(W[:, keep], W[:, -1], ex["direction"], r.t_min[keep], r.t_max[keep])
    assert v is not None and close(v, ex["value"])
    # ... and no set does worse along 720 directions
    for i in range(4):
        keep = [j for j in range(4) if j != i]
        for a in np.radians(np.arange(0, 360, 0.5)):
            v = primal_wec(W[:, keep], W[:, -1], [np.cos(a), np.sin(a)], r.t_min[keep],
                           r.t_max[keep])
            assert v is None or v >= ex["value"] - 1e-9


@pytest.mark.parametrize("args, needle", [
    (["--lose", "3"], "--lose"),
    (["--lose", "-1"], "--lose"),
])
def test_cli_bad_lose(capsys, args, needle):
    rc, out, err = run(capsys, "wec", EXAMPLES / "planar_crossed.toml", "--pose", "0,0", *args)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err


def test_cli_lose_leaves_too_few(capsys):
    rc, out, err = run(capsys, "wec", EXAMPLES / "suspended_3a.toml", "--pose", "0,0",
                       "--bound", "f_o=0:5", "--lose", "2")
    assert rc == 2 and err.count("\n") == 1 and "leaves 1" in err
