"""Region measures of descending and degenerate grids (issue 22, item 4): a task region
``x = [0.5, -0.5, 3]`` measured "area -1 of -1 m^2". A descending grid is legitimate (as
``-g x=1:-1:5`` is on the command line); every command measures ``|stop - start|``, and certify,
whose ``LO:HI`` is an order, refuses ``HI <= LO`` with one line. Hand-computed areas; a hostile
re-run over the commands with zero-width axes, count 1 and single points: no negative or NaN
measure, no traceback."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import cablewec as cw
from cablewec.cli import main
from cablewec.model.task import Region
from tests.cases import EXAMPLES

CROSSED = EXAMPLES / "planar_crossed.toml"
STRAIGHT = EXAMPLES / "planar_straight.toml"


def _run(capsys, *args):
    rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def _task(tmp_path, grid: str, name: str = "t.toml"):
    p = tmp_path / name
    p.write_text(f'name = "t"\nrobot_kind = "planar"\n[region]\ngrid = {{ {grid} }}\n'
                 '[[requirement]]\nname = "push"\ndirections = "+x"\nmin = 1.0\n')
    return p


def _region(*axes):
    return Region(grid=tuple(axes), poses=None, euler=None, orientations=np.zeros((1, 1)))


def test_region_measure_by_hand():
    # |(-0.2) - 0.4| = 0.6 and |0.3 - (-0.1)| = 0.4: area 0.24 m^2, computed from the decimals
    # and rounded once, whatever the order of each axis' ends
    for x in ((0.4, -0.2), (-0.2, 0.4)):
        for y in ((-0.1, 0.3), (0.3, -0.1)):
            assert _region(("x", *x, 4), ("y", *y, 3)).measure() == (0.24, 2)
    assert _region(("x", 0.5, -0.5, 3)).measure() == (1.0, 1)
    assert _region(("x", 0.5, -0.5, 3), ("y", -0.5, 0.5, 3)).measure() == (1.0, 2)
    # a zero-width axis of several points: the box has no area (as a workspace over it)
    assert _region(("x", 0.2, 0.2, 3), ("y", 0.5, -0.5, 3)).measure() == (0.0, 2)
    # count 1: not an axis of the box (the region is a segment, then a point)
    assert _region(("x", 0.0, 0.0, 1), ("y", 0.5, -0.5, 3)).measure() == (1.0, 1)
    assert _region(("x", 0.0, 0.0, 1), ("y", 0.1, 0.1, 1)).measure() == (0.0, 0)
    # spatial: a descending z spans what the ascending one does
    assert _region(("x", -0.5, 0.5, 3), ("y", 0.25, -0.25, 3),
                   ("z", 0.3, 0.1, 2)).measure() == (0.1, 3)


@pytest.mark.parametrize("json_out", [False, True])
def test_check_descending_region_has_the_ascending_area(capsys, tmp_path, json_out):
    got = {}
    for name, grid in (("desc", "x = [0.5, -0.5, 3], y = [-0.5, 0.5, 3]"),
                       ("asc", "x = [-0.5, 0.5, 3], y = [-0.5, 0.5, 3]")):
        rc, out, err = _run(capsys, "check", CROSSED, _task(tmp_path, grid, f"{name}.toml"),
                            *(["--json"] if json_out else []))
        assert rc == 0, err
        got[name] = out
    if json_out:
        desc, asc = (json.loads(got[k])["capable_measure"] for k in ("desc", "asc"))
        assert desc == asc and desc["of"] == 1.0 and desc["what"] == "area"
        assert desc["value"] == 1.0 * json.loads(got["desc"])["capable_fraction"]
    else:
        line = next(ln for ln in got["desc"].splitlines() if ln.startswith("capable workspace"))
        assert "of 1 m^2" in line and "-1" not in line
        assert line == next(ln for ln in got["asc"].splitlines()
                            if ln.startswith("capable workspace"))


def test_api_check_and_optimise_measure_a_descending_region(tmp_path):
    desc = _task(tmp_path, "x = [0.4, -0.2, 4], y = [0.3, -0.1, 3]", "d.toml")
    asc = _task(tmp_path, "x = [-0.2, 0.4, 4], y = [-0.1, 0.3, 3]", "a.toml")
    d = cw.check(str(CROSSED), str(desc)).to_dict()["capable_measure"]
    a = cw.check(str(CROSSED), str(asc)).to_dict()["capable_measure"]
    assert d == a and d["of"] == 0.24
    topo = (EXAMPLES / "tasks" / "planar_topology.toml").read_text()
    assert "x = [-0.5, 0.5, 21], y = [-0.5, 0.5, 21]" in topo
    task = tmp_path / "topo.toml"
    task.write_text(topo.replace("x = [-0.5, 0.5, 21], y = [-0.5, 0.5, 21]",
                                 "x = [0.4, -0.2, 4], y = [0.3, -0.1, 3]"))
    best = cw.optimise(str(STRAIGHT), str(task)).to_dict()
    for which in ("start", "best"):
        m = best[which]["capable_measure"]
        assert m["of"] == 0.24 and 0.0 <= m["value"] <= 0.24


def test_workspace_extent_of_a_descending_axis_is_a_range(capsys):
    ws = {}
    for g in (["x=1:-1:5", "y=1:-1:5"], ["x=-1:1:5", "y=-1:1:5"]):
        rc, out, err = _run(capsys, "workspace", CROSSED, *[a for s in g for a in ("-g", s)],
                            "--json")
        assert rc == 0, err
        ws[g[0]] = json.loads(out)
    d, a = ws["x=1:-1:5"], ws["x=-1:1:5"]
    assert d["size"] == a["size"] == 15 * 0.5 * 0.5  # 15 of the 25 points, cells 0.5 x 0.5
    assert d["bounding_box"] == a["bounding_box"]
    assert all(lo <= hi for lo, hi in d["bounding_box"].values())


GRIDS = [
    ["x=1:-1:5", "y=1:-1:5"],      # descending
    ["x=0:0:1", "y=-1:1:5"],       # zero-width axis, count 1: a segment
    ["x=0:0:5", "y=1:-1:5"],       # zero-width axis of several points: no area
    ["x=0.3:0.3:1", "y=0.1:0.1:1"],  # a single point
]


def _sizes(cmd, d):
    if cmd == "workspace":
        return [d["size"]]
    if cmd == "compare":
        return [r["workspace_size"] for r in d["robots"]]
    return [d["workspace_size"]]


@pytest.mark.parametrize("grid", GRIDS, ids=lambda g: " ".join(g))
@pytest.mark.parametrize("cmd", ["workspace", "compare", "plot map", "plot index", "map"])
def test_hostile_grids_measure_nothing_negative(capsys, tmp_path, cmd, grid):
    robots = [CROSSED, STRAIGHT] if cmd == "compare" else [CROSSED]
    figure = [] if cmd == "map" else ["-o", tmp_path / "f.png"]
    rc, out, err = _run(capsys, *cmd.split(), *robots, *[a for s in grid for a in ("-g", s)],
                        "--json", *figure)
    assert rc == 0 and "Traceback" not in err, err
    d = json.loads(out)
    if cmd == "map":
        assert d["count"] == math.prod(int(s.split(":")[-1]) for s in grid)
        return
    for size in _sizes(cmd, d):
        assert size is not None and math.isfinite(size) and size >= 0.0, (cmd, grid, size)


@pytest.mark.parametrize("grid, measure", [
    ("x = [1.0, -1.0, 5], y = [1.0, -1.0, 5]", 4.0),
    ("x = [0.0, 0.0, 1], y = [-1.0, 1.0, 5]", 2.0),
    ("x = [0.0, 0.0, 5], y = [1.0, -1.0, 5]", 0.0),
    ("x = [0.3, 0.3, 1], y = [0.1, 0.1, 1]", None),
])
def test_hostile_task_regions_measure_nothing_negative(capsys, tmp_path, grid, measure):
    rc, out, err = _run(capsys, "check", CROSSED, _task(tmp_path, grid), "--json")
    assert rc == 0 and "Traceback" not in err, err
    m = json.loads(out)["capable_measure"]
    if measure is None:
        assert m is None
    else:
        assert m["of"] == measure and 0.0 <= m["value"] <= measure


@pytest.mark.parametrize("spec", ["x=1:-1", "x=0:0", "x=0.5:-0.5"])
def test_certify_refuses_hi_below_lo(capsys, spec):
    rc, out, err = _run(capsys, "certify", CROSSED, "-g", spec, "-g", "y=-0.2:0.2",
                        "--direction", "+x", "--min", "10", "--depth", "2")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and spec in err and "LO must be below HI" in err
    assert "Traceback" not in err
