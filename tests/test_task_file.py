"""Task files (cablewec/io/task_file.py): the examples load, each malformed file is one line on
stderr naming the file and the field, exit status 2, and nothing is written."""

from __future__ import annotations

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.cli import main
from cablewec.io.task_file import load_task
from tests.cases import EXAMPLES

TASKS = EXAMPLES / "tasks"

GOOD = """\
name = "t"
robot_kind = "spatial"
[region]
grid = { x = [-0.2, 0.2, 3], y = [0.0, 0.0, 1] }
orientation = [0.0, 0.0, 0.0]
[[requirement]]
name = "r"
directions = "+x"
min = 1.0
"""


@pytest.mark.parametrize("path", sorted(TASKS.glob("*.toml")))
def test_examples_load(path):
    t = load_task(path)
    assert t.requirements and t.region.orientations.ndim == 2


def test_content_read():
    t = load_task(TASKS / "spatial_pick_place.toml")
    assert [r.mode for r in t.requirements] == ["plane", "list", "all"]
    assert t.requirements[0].plane == "xy"
    assert t.region.grid[0] == ("x", -0.5, 0.5, 21)
    assert t.region.measure() == (1.0, 2)
    s = load_task(TASKS / "spatial_stations.toml")
    assert s.region.poses == TASKS / "stations.csv"
    assert s.region.orientations.tolist() == [[0, 0, 0], [10, 0, 0]]
    assert s.requirements[0].directions == ("+x", "-x", "+y", "-y")


def write(tmp_path, text, name="task.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


BAD = [
    (GOOD.replace('min = 1.0', 'mni = 1.0'), "requirement[1].mni", "did you mean 'min'"),
    (GOOD.replace('min = 1.0', ''), "requirement[1].min", "missing"),
    (GOOD.replace('robot_kind = "spatial"', 'robot_kind = "flying"'), "robot_kind", "planar"),
    (GOOD.replace('"+x"', '"plane:xw"'), "requirement[1].directions", "plane is one of"),
    (GOOD.replace('"+x"', '[]'), "requirement[1].directions", "expected"),
    (GOOD.replace('"+x"', '" "'), "requirement[1].directions", "empty"),
    (GOOD.replace('"+x"', '["+x", ""]'), "requirement[1].directions[2]", "empty"),
    (GOOD.replace('"+x"', '["+x", [0, 0, 0]]'), "requirement[1].directions[2]", "zero"),
    (GOOD.replace('"+x"', '["all"]'), "requirement[1].directions[1]", "alone"),
    (GOOD.replace('[-0.2, 0.2, 3]', '[-0.2, 0.2, 2.5]'), "region.grid.x", "whole number"),
    (GOOD.replace('x = [', 'rx = ['), "region.grid.rx", "unknown axis"),
    (GOOD.replace('[0.0, 0.0, 1]', '[0.0, 0.1, 1]'), "region.grid.y", "start == stop"),
    (GOOD.replace('orientation = [0.0, 0.0, 0.0]', 'orientation = [0.0, 0.0]'),
     "region.orientation", "3 numbers"),
    (GOOD.replace('min = 1.0', 'min = nan'), "requirement[1].min", "finite"),
    (GOOD.replace('min = 1.0', 'min = 1.0\nbound = { f_o2 = [1.0] }'),
     "requirement[1].bound.f_o2", "[lo, hi]"),
    (GOOD + GOOD[GOOD.index("[[requirement]]"):], "requirement[2].name", "twice"),
    (GOOD.replace('grid = { x = [-0.2, 0.2, 3], y = [0.0, 0.0, 1] }', ''), "region",
     "grid"),
    (GOOD.replace('[region]', 'required_fraction = 1.5\n[region]'), "required_fraction",
     "between 0 and 1"),
    (GOOD.replace('robot_kind = "spatial"', 'robot_kind = "planar"')
     .replace('"+x"', '"plane:xy"').replace('orientation = [0.0, 0.0, 0.0]', ''),
     "requirement[1].directions", "planar"),
    (GOOD.replace('min = 1.0', 'min = 1.0\nfix = { f_o1 = "zero" }'), "requirement[1].fix.f_o1",
     "number"),
    ("name = [1", None, "not valid TOML"),
]


@pytest.mark.parametrize("text, field, needle", BAD)
def test_bad_task_file(tmp_path, text, field, needle):
    p = write(tmp_path, text)
    with pytest.raises(CablewecError) as e:
        load_task(p)
    msg = str(e.value)
    assert str(p) in msg and needle in msg, msg
    if field is not None:
        assert e.value.field == field, msg


@pytest.mark.parametrize("text, field, needle", BAD[:6])
def test_bad_task_file_cli(tmp_path, capsys, text, field, needle):
    p = write(tmp_path, text)
    fig = tmp_path / "f.png"
    rc = main(["check", str(EXAMPLES / "spatial_8.toml"), str(p), "-o", str(fig)])
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and str(p) in err and field in err and "Traceback" not in err
    assert not fig.exists()


def test_missing_task_and_poses_file(tmp_path, capsys):
    rc = main(["check", str(EXAMPLES / "spatial_8.toml"), str(tmp_path / "none.toml")])
    _, err = capsys.readouterr()
    assert rc == 2 and "none.toml: no such file" in err
    p = write(tmp_path, GOOD.replace('grid = { x = [-0.2, 0.2, 3], y = [0.0, 0.0, 1] }',
                                     'poses = "missing.csv"'))
    rc = main(["check", str(EXAMPLES / "spatial_8.toml"), str(p)])
    _, err = capsys.readouterr()
    assert rc == 2 and "missing.csv: no such file" in err and err.count("\n") == 1


def test_orientation_forms(tmp_path):
    t = load_task(write(tmp_path, GOOD.replace("orientation = [0.0, 0.0, 0.0]",
                                               "orientation = [[0, 0, 0], [5, 0, 90]]")))
    assert np.array_equal(t.region.orientations, [[0, 0, 0], [5, 0, 90]])
    t = load_task(write(tmp_path, GOOD.replace("orientation = [0.0, 0.0, 0.0]", "")))
    assert t.region.orientations.tolist() == [[0, 0, 0]]


@pytest.mark.parametrize("command", ["check", "optimise"])
def test_swapped_robot_and_task_files_are_named_as_such(command, capsys, tmp_path):
    """The task file first and the robot file second: one line saying which is which."""
    task = str(EXAMPLES / "tasks" / "planar_crossed.toml")
    robot = str(EXAMPLES / "planar_crossed.toml")
    args = [command, task, robot] + (["--out", str(tmp_path / "b.toml")]
                                     if command == "optimise" else [])
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "this is a task file, not a robot file" in err
    with pytest.raises(CablewecError, match="this is a robot file, not a task file"):
        load_task(robot)
    assert not (tmp_path / "b.toml").exists()


def test_a_design_variable_named_twice_is_refused():
    from cablewec.io.robot_file import load_robot
    from cablewec.model.design import DesignSpec

    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    with pytest.raises(CablewecError, match="'topology' is named twice"):
        DesignSpec(vary=("topology", "topology")).resolve(robot)
