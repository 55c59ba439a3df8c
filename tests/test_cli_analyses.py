"""``cablewec workspace``, ``plot point|map|polar|index`` and ``compare``: --json equals the
library call's to_dict(), --out writes figures and data, bad input is one line and exit 2."""

import json

import numpy as np
import pytest

from cablewec import load_robot, make_query, wec
from cablewec.analyses.compare import compare, workspace_map
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.indices import index_maps
from cablewec.analyses.sweep import wec_sweep
from cablewec.analyses.workspace import workspace
from cablewec.cli import main
from cablewec.io.output import read_table
from tests.cases import EXAMPLES

CROSSED = str(EXAMPLES / "planar_crossed.toml")
STRAIGHT = str(EXAMPLES / "planar_straight.toml")
SUSP4 = str(EXAMPLES / "suspended_4.toml")
SPATIAL = str(EXAMPLES / "spatial_8.toml")


def _run(capsys, args):
    rc = main(args)
    out, err = capsys.readouterr()
    return rc, out, err


def _json(capsys, args):
    rc, out, err = _run(capsys, args + ["--json", "--no-progress"])
    assert rc == 0, err
    return json.loads(out)


def _strip(d):
    """Drop timings (they differ between runs) and the CLI's list of written files."""
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if k not in ("seconds", "written")}
    if isinstance(d, list):
        return [_strip(v) for v in d]
    return d


def _same(a, b):
    assert json.loads(json.dumps(_strip(a))) == json.loads(json.dumps(_strip(b)))


def test_workspace_json_figure_and_data(capsys, tmp_path):
    png, csv = tmp_path / "ws.png", tmp_path / "ws.csv"
    d = _json(capsys, ["workspace", CROSSED, "-g", "x=-1:1:21", "-g", "y=-1:1:21",
                       "-o", str(png), "-o", str(csv)])
    robot = load_robot(CROSSED)
    want = workspace(robot, parse_grid(robot, ["x=-1:1:21", "y=-1:1:21"])).to_dict()
    _same(d, want)
    assert d["written"] == [str(csv), str(png)]
    assert png.read_bytes()[:4] == b"\x89PNG"
    t = read_table(csv)
    assert int(np.sum(t["inside"] == "true")) == want["inside"] > 0
    d2 = _json(capsys, ["workspace", SUSP4, "--kind", "sfw", "-g", "x=-1:1:11", "-g",
                        "z=-1:1:11", "--tension", "5:80"])
    r4 = load_robot(SUSP4)
    _same(d2, workspace(r4, parse_grid(r4, ["x=-1:1:11", "z=-1:1:11"]), kind="sfw",
                        tension=(5, 80)).to_dict())


def test_workspace_text_and_empty_note(capsys):
    rc, out, err = _run(capsys, ["workspace", SUSP4, "--count", "11", "--no-progress"])
    assert rc == 0 and "Static Equilibrium Workspace" in out and "0 of 121" in out
    assert "empty" in err and "--workspace sfw" in err


def test_plot_point_json_is_wec_to_dict_and_data(capsys, tmp_path):
    csv, svg = tmp_path / "p.csv", tmp_path / "p.svg"
    d = _json(capsys, ["plot", "point", SUSP4, "--pose", "-0.2,0.2", "--bound", "f_o=0:5",
                       "-w", "sfw", "--count", "11", "-o", str(csv), "-o", str(svg)])
    robot = load_robot(SUSP4)
    res = wec(robot, np.array([-0.2, 0.2, 0.0]), make_query(robot, bound={"f_o": (0, 5)}))
    _same(d, res.to_dict())
    t = read_table(csv)
    assert np.allclose(t["tension"], res.tensions) and np.allclose(t["wec"], res.value)
    assert b"<svg" in svg.read_bytes()


def test_plot_map_json_and_columns(capsys, tmp_path):
    csv = tmp_path / "m.csv"
    args = ["-g", "x=-0.8:0.8:9", "-g", "y=-0.8:0.8:9", "--torque"]
    d = _json(capsys, ["plot", "map", CROSSED, *args, "-o", str(csv), "-o",
                       str(tmp_path / "m.png")])
    robot = load_robot(CROSSED)
    g = parse_grid(robot, ["x=-0.8:0.8:9", "y=-0.8:0.8:9"])
    wm = workspace_map(robot, make_query(robot, objective="torque"), workspace(robot, g))
    _same(d, wm.to_dict())
    t = read_table(csv)
    assert np.allclose(t["wec"], wm.values.ravel(), equal_nan=True)
    # spatial slices, both styles
    for style in ("3d", "panels"):
        rc, out, err = _run(capsys, ["plot", "map", SPATIAL, "--count", "7", "--slices", "2",
                                     "--style", style, "-o", str(tmp_path / f"s_{style}.png"),
                                     "--no-progress"])
        assert rc == 0, err
        assert (tmp_path / f"s_{style}.png").exists()


def test_plot_polar_json_is_sweep_to_dict(capsys, tmp_path):
    d = _json(capsys, ["plot", "polar", CROSSED, "--pose", "-0.3,-0.3", "--step", "5", "-o",
                       str(tmp_path / "polar.png"), "-o", str(tmp_path / "polar.npz")])
    robot = load_robot(CROSSED)
    sw = wec_sweep(robot, np.array([-0.3, -0.3, 0.0]), make_query(robot), step_deg=5)
    _same(d, sw.to_dict())
    t = read_table(tmp_path / "polar.npz")
    assert np.allclose(t["wec"], sw.values)


def test_plot_index_json_is_index_maps_to_dict(capsys, tmp_path):
    d = _json(capsys, ["plot", "index", CROSSED, "-g", "x=-0.8:0.8:7", "-g", "y=-0.8:0.8:7",
                       "-o", str(tmp_path / "i.png"), "-o", str(tmp_path / "i.csv")])
    robot = load_robot(CROSSED)
    g = parse_grid(robot, ["x=-0.8:0.8:7", "y=-0.8:0.8:7"])
    im = index_maps(robot, workspace(robot, g))
    _same(d, im.to_dict())
    t = read_table(tmp_path / "i.csv")
    assert np.allclose(t["tension_factor"], im.tf.ravel(), equal_nan=True)
    rc, _, err = _run(capsys, ["plot", "index", CROSSED, "-i", "tf", "--count", "7", "-o",
                               str(tmp_path / "tf.png"), "--no-progress"])
    assert rc == 0 and (tmp_path / "tf.png").exists(), err


def test_compare_json_table_and_text(capsys, tmp_path):
    table = tmp_path / "rows.csv"
    args = ["compare", STRAIGHT, CROSSED, "--count", "11", "--direction", "+y"]
    d = _json(capsys, args + ["--table", str(table), "-o", str(tmp_path / "c.png")])
    comp = compare([load_robot(STRAIGHT), load_robot(CROSSED)], query={"direction": "+y"},
                   count=11)
    _same(d, comp.to_dict())
    t = read_table(table)
    assert np.allclose(t["wec_max"], [r["wec_max"] for r in comp.rows()])
    rc, out, err = _run(capsys, args + ["--no-progress"])
    assert rc == 0 and "planar 4 cables, crossed" in out and "WEC min" in out
    # --table is repeatable, as -o is: every file written, the same rows in each
    more = [tmp_path / f"rows2.{s}" for s in ("csv", "npz", "mat")]
    d = _json(capsys, args + [a for t in more for a in ("--table", str(t))])
    assert d["written"] == [str(t) for t in more]
    for t in more:
        assert np.allclose(read_table(t)["wec_max"], [r["wec_max"] for r in comp.rows()])


@pytest.mark.parametrize("args, field", [
    (["workspace", CROSSED, "-o", "ws.jpg"], "unknown output format"),
    (["workspace", CROSSED, "--kind", "wcw"], "workspace must be one of"),
    (["plot", "map", CROSSED, "-w", "all"], "workspace must be one of"),
    (["plot", "index", SPATIAL], "planar robots"),
    (["plot", "index", CROSSED, "-i", "mean"], "index must be one of"),
    (["plot", "point", CROSSED, "--pose", "1,2,3,4"], "--pose"),
    (["plot", "point", SPATIAL, "--pose", "0,0,0", "-w", "sew"], "planar point figures"),
    (["compare", CROSSED, SUSP4], "cannot compare"),
    (["compare", CROSSED, "--fix", "f_o=1", "--bound", "f_o=0:1"], "given twice"),
    (["plot", "map", CROSSED, "--style", "cubes"], "style"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(capsys, tmp_path, monkeypatch, args,
                                                         field):
    monkeypatch.chdir(tmp_path)
    extra = [] if "-o" in args else ["-o", "fig.png"]
    rc, out, err = _run(capsys, args + extra + ["--no-progress"])
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("cablewec: error:") and field in err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
