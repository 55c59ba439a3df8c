"""``--poses FILE.csv`` for the analyses that take a grid besides ``map`` (issue 12 item 4):
``workspace`` (membership along the poses), ``compare`` (every robot along the same poses) and
``plot index`` (the indices at each pose), checked against independent LPs (scipy's HiGHS on
the oracles' wrench matrices) and against the same analyses over a grid through the same
points; the file order is kept; figures, --grid with --poses and --euler without it are refused
with one line and exit status 2."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import cablewec as cw
from cablewec.cli import main
from cablewec.io.robot_file import load_robot
from tests.cases import EXAMPLES
from tests.oracles import close, independent_W, primal_wec, statically_feasible

SPATIAL = EXAMPLES / "spatial_8.toml"
PULLEYS = EXAMPLES / "spatial_8_pulleys.toml"
SUSPENDED = EXAMPLES / "suspended_4.toml"
CROSSED = EXAMPLES / "planar_crossed.toml"


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def _write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "".join(
        ",".join(repr(float(v)) for v in r) + "\n" for r in rows))
    return path


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _spatial_poses(rng, P):
    """Positions in the cube's middle (some outside the SFW), small tilts (degrees)."""
    return np.column_stack([rng.uniform(-0.6, 0.6, (P, 3)), rng.uniform(-10, 10, (P, 3))])


def test_workspace_poses_is_membership_by_an_independent_lp(capsys, tmp_path):
    """SFW membership of each pose of the file, in file order, equals static feasibility by
    scipy's HiGHS on the oracles' W (poses near the boundary skipped: none are borderline)."""
    rng = np.random.default_rng(12)
    robot = load_robot(SPATIAL)
    poses = _spatial_poses(rng, 30)
    f = _write(tmp_path / "traj.csv", ["x", "y", "z", "rx", "ry", "rz"], poses)
    out = tmp_path / "inside.csv"
    rc, stdout, err = run(capsys, "workspace", SPATIAL, "--kind", "sfw", "--poses", f,
                          "-o", out, "--json")
    assert rc == 0, err
    d = json.loads(stdout)
    rows = _read(out)
    assert [int(r["pose"]) for r in rows] == list(range(30))
    want = []
    for p in poses:
        rad = np.concatenate([p[:3], np.radians(p[3:])])
        W = independent_W(robot, rad)
        want.append(statically_feasible(W[:, :-1], W[:, -1], robot.t_min, robot.t_max))
    got = [r["inside"] == "true" for r in rows]
    assert got == want
    assert 0 < sum(want) < 30  # both kinds of pose
    assert d["inside"] == sum(want) and d["points"] == 30
    assert d["size"] is None and d["grid"]["poses_file"] == str(f)
    for r, p in zip(rows, poses, strict=True):
        assert float(r["x"]) == p[0] and float(r["rz"]) == pytest.approx(p[5], abs=1e-12)


def test_workspace_poses_equal_the_grid_at_the_same_points(tmp_path):
    """SEW along a shuffled list of the points of a grid: each pose's membership is the grid's."""
    rng = np.random.default_rng(3)
    grid = cw.workspace(CROSSED, {"x": (-0.9, 0.9, 7), "y": (-0.9, 0.9, 7)})
    X, Y = np.meshgrid(grid.grid.axes[0], grid.grid.axes[1], indexing="ij")
    order = rng.permutation(X.size)
    f = _write(tmp_path / "cloud.csv", ["y", "x"],
               np.column_stack([Y.ravel()[order], X.ravel()[order]]))
    ws = cw.workspace(CROSSED, poses=f)
    assert ws.size is None and ws.thin is None and ws.unit is None
    np.testing.assert_array_equal(ws.mask, grid.mask.ravel()[order])
    assert 0 < ws.mask.sum() < ws.mask.size
    box = ws.bounding_box()
    assert box["x"] == [float(X.ravel()[order][ws.mask].min()),
                        float(X.ravel()[order][ws.mask].max())]
    with pytest.raises(cw.CablewecError, match="no outline"):
        ws.outline()


def test_compare_poses_against_independent_lps(capsys, tmp_path):
    """Two robots (with and without pulleys) along one list of poses, SFW: each robot's WEC at
    each inside pose equals scipy's HiGHS on its W (oracles.independent_W; pulleys by
    root-finding on the wheel), and the table's min / mean / max are their statistics."""
    rng = np.random.default_rng(8)
    poses = _spatial_poses(rng, 16)
    f = _write(tmp_path / "traj.csv", ["x", "y", "z", "rx", "ry", "rz"], poses)
    maps, table = tmp_path / "maps.csv", tmp_path / "table.csv"
    rc, stdout, err = run(capsys, "compare", SPATIAL, PULLEYS, "-w", "sfw", "--poses", f,
                          "--direction", "+z", "-o", maps, "--table", table, "--json")
    assert rc == 0, err
    rows = _read(maps)
    tab = _read(table)
    assert [r["robot"] for r in rows] == ["1"] * 16 + ["2"] * 16
    for k, path in enumerate((SPATIAL, PULLEYS)):
        robot = load_robot(path)
        mine = rows[16 * k:16 * (k + 1)]
        assert [int(r["pose"]) for r in mine] == list(range(16))
        vals = []
        for r, p in zip(mine, poses, strict=True):
            rad = np.concatenate([p[:3], np.radians(p[3:])])
            W = independent_W(robot, rad)
            inside = statically_feasible(W[:, :-1], W[:, -1], robot.t_min, robot.t_max)
            assert (r["in_workspace"] == "true") == inside
            if not inside:
                assert r["status"] == "outside" and r["wec"] == ""
                continue
            want = primal_wec(W[:, :-1], W[:, -1], [0, 0, 1], robot.t_min, robot.t_max)
            assert r["status"] == "optimal" and close(float(r["wec"]), want), (r, want)
            vals.append(want)
        assert len(vals) >= 4
        t = tab[k]
        assert int(t["workspace_points"]) == len(vals) and t["workspace_size"] == ""
        assert close(float(t["wec_min"]), min(vals)) and close(float(t["wec_max"]), max(vals))
        assert close(float(t["wec_mean"]), float(np.mean(vals)))
    d = json.loads(stdout)
    assert d["robots"][0]["workspace_size"] is None


def test_index_poses_equal_the_grid_at_the_same_points(capsys, tmp_path):
    """plot index along a list of the points of a grid (reversed): the indices are the grid's at
    the same points, in file order."""
    grid_csv, list_csv = tmp_path / "grid.csv", tmp_path / "list.csv"
    rc, _, err = run(capsys, "plot", "index", CROSSED, "-g", "x=-0.6:0.6:4", "-g",
                     "y=-0.6:0.6:3", "-o", grid_csv)
    assert rc == 0, err
    g = _read(grid_csv)
    pts = [[float(r["x"]), float(r["y"])] for r in g][::-1]
    f = _write(tmp_path / "pts.csv", ["x", "y"], pts)
    rc, _, err = run(capsys, "plot", "index", CROSSED, "--poses", f, "-o", list_csv)
    assert rc == 0, err
    lst = _read(list_csv)
    assert [int(r["pose"]) for r in lst] == list(range(len(pts)))
    for a, b in zip(lst, g[::-1], strict=True):
        assert (a["x"], a["y"], a["in_workspace"]) == (b["x"], b["y"], b["in_workspace"])
        for k in ("min_wec", "max_wec", "isotropy", "tension_factor"):
            assert (a[k] == "") == (b[k] == "")
            if a[k]:
                assert close(float(a[k]), float(b[k])), (k, a[k], b[k])
    assert any(r["min_wec"] for r in lst)


def test_map_api_poses(tmp_path):
    """cw.map(poses=...) is the map of the CLI's --poses, over a pose dimension."""
    f = _write(tmp_path / "p.csv", ["x", "z"], [[-0.2, 0.2], [0.1, -0.3], [0.0, 0.0]])
    m = cw.map(SUSPENDED, poses=f, bound={"f_o": (0, 5)})
    ds = m.to_xarray()
    assert ds.wec.dims == ("pose",) and ds.sizes["pose"] == 3
    ref = cw.map(SUSPENDED, {"x": (-0.2, -0.2, 1), "z": (0.2, 0.2, 1)}, bound={"f_o": (0, 5)})
    assert close(float(m.values[0]), float(ref.values.ravel()[0]))


@pytest.mark.parametrize("args, words", [
    (["workspace", CROSSED, "--poses", "P", "-o", "fig.png"], ["fig.png", "figure", "--poses"]),
    (["compare", CROSSED, CROSSED, "--poses", "P", "-o", "fig.svg"], ["fig.svg", "figure"]),
    (["plot", "index", CROSSED, "--poses", "P", "-o", "fig.png"], ["figure"]),
    (["workspace", CROSSED, "--poses", "P", "-g", "x=-1:1:3"], ["--grid", "either"]),
    (["compare", CROSSED, "--poses", "P", "-g", "x=-1:1:3"], ["--grid", "either"]),
    (["workspace", SPATIAL, "--euler", "XYZ"], ["--euler", "poses file"]),
    (["compare", SPATIAL, "--euler", "XYZ"], ["--euler", "poses file"]),
    (["workspace", CROSSED, "--poses", "BAD"], ["bad.csv:2", "'y'", "number"]),
    (["workspace", CROSSED, "--poses", "NOPE"], ["nope.csv", "no such file"]),
], ids=["ws-figure", "compare-figure", "index-figure", "ws-both", "compare-both",
        "ws-euler", "compare-euler", "bad-file", "missing-file"])
def test_bad_input_one_line_exit_2(capsys, tmp_path, args, words):
    good = _write(tmp_path / "p.csv", ["x", "y"], [[0.0, 0.0]])
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n0.1,abc\n")
    sub = {"P": good, "BAD": bad, "NOPE": tmp_path / "nope.csv",
           "fig.png": tmp_path / "fig.png", "fig.svg": tmp_path / "fig.svg"}
    rc, out, err = run(capsys, *[sub.get(a, a) if isinstance(a, str) else a for a in args])
    assert rc == 2 and out == "", err
    assert err.count("\n") == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "fig.png").exists()


def test_results_over_pose_lists_have_no_figure(tmp_path):
    """.plot() of a map, workspace or comparison over a poses file: one clear error, no
    AttributeError from a figure that draws grid axes."""
    f = _write(tmp_path / "p.csv", ["x", "y", "z"], [[0.0, 0.0, 0.0], [0.2, 0.4, 0.0]])
    for result in (cw.map(SPATIAL, poses=f), cw.workspace(SPATIAL, poses=f, kind="sfw"),
                   cw.compare([SPATIAL, PULLEYS], poses=f, workspace="sfw")):
        with pytest.raises(cw.CablewecError, match="list of poses has no figure"):
            result.plot()
