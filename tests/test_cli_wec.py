"""``cablewec wec`` (cli/wec_cmd.py): output equal to the library's, JSON keys and equality with
``wec(...).to_dict()``, infeasible as an answer (exit 0), bad input as one line on stderr with
exit status 2 and no traceback, help text with legible examples that run, and the README's
quick start exactly as written."""

from __future__ import annotations

import json
import math
import re
import shlex
import shutil
import subprocess
import sys

import numpy as np
import pytest

from cablewec.cli import main
from cablewec.evaluation.evaluate import wec
from cablewec.io.robot_file import load_robot
from cablewec.model.pose import parse_pose
from cablewec.model.query import make_query
from tests.cases import EXAMPLES, ROOT


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def run_json(capsys, *args):
    rc, out, err = run(capsys, *args, "--json")
    assert rc == 0, err
    assert err == ""
    return json.loads(out)


def expected(robot_file, pose_text, **query):
    robot = load_robot(robot_file)
    res = wec(robot, parse_pose(robot, pose_text)[0], make_query(robot, **query), solver="auto")
    return json.loads(json.dumps(res.to_dict(), allow_nan=False))


def _close(a, b, rtol=1e-9, atol=1e-9):
    return abs(a - b) <= max(atol, rtol * max(abs(a), abs(b)))


# -- output equals the library ------------------------------------------------------------------

CASES = [
    ("planar_crossed.toml", "-0.2,0.2", ["--direction", "+x"], dict(direction="+x")),
    ("planar_straight.toml", "-0.2,0.2,10", ["-d", "30"], dict(direction="30")),
    ("planar_crossed.toml", "-0.2,0.2", ["--torque"], dict(objective="torque")),
    ("suspended_4.toml", "-0.2,0.2", ["--bound", "f_o=0:5"], dict(bound={"f_o": (0, 5)})),
    ("suspended_2.toml", "-0.2,0.2", ["--bound", "f_o=0:5"], dict(bound={"f_o": (0, 5)})),
    ("suspended_3a.toml", "0.1,0.3", ["--fix", "f_o=2", "--free", "t"],
     dict(fix={"f_o": 2.0}, free=["t"])),
    ("spatial_8.toml", "0.2,0.4,0", ["--direction", "rz:-90"], dict(direction="rz:-90")),
    ("spatial_8.toml", "0.2,0.4,0,5,-5,10", ["-d", "-y", "--torque"],
     dict(direction="-y", objective="torque")),
    ("spatial_8.toml", "0,0,0", ["-d", "1,1,1", "--bound", "t_d=-0.1:", "--free", "t_o2",
                                 "--tension", "1:8", "--external-wrench", "0,0,1,0,0,0"],
     dict(direction="1,1,1", bound={"t_d": (-0.1, math.inf)}, free=["t_o2"],
          tension=(1.0, 8.0), extra_wrench=[0, 0, 1, 0, 0, 0])),
]


@pytest.mark.parametrize("robot_file, pose, args, query", CASES,
                         ids=[f"{c[0]}{' '.join(c[2])}" for c in CASES])
def test_json_equals_library_to_dict(capsys, robot_file, pose, args, query):
    got = run_json(capsys, "wec", EXAMPLES / robot_file, "--pose", pose, *args)
    want = expected(EXAMPLES / robot_file, pose, **query)
    assert got == want
    for key in ("value", "status", "tensions", "wrench"):
        assert key in got
    assert got["status"] == "optimal"
    robot = load_robot(EXAMPLES / robot_file)
    assert len(got["tensions"]) == robot.m and len(got["wrench"]) == robot.n


def test_json_solver_highs_agrees(capsys):
    a = run_json(capsys, "wec", EXAMPLES / "spatial_8.toml", "--pose", "0.2,0.4,0", "-d", "+z",
                 "--solver", "highs")
    b = run_json(capsys, "wec", EXAMPLES / "spatial_8.toml", "--pose", "0.2,0.4,0", "-d", "+z")
    assert a["solver"] == "highs"
    assert _close(a["value"], b["value"])


def test_text_output_matches_library(capsys):
    rc, out, err = run(capsys, "wec", EXAMPLES / "planar_crossed.toml", "--pose", "-0.2,0.2",
                       "--direction", "+x")
    assert rc == 0 and err == ""
    want = expected(EXAMPLES / "planar_crossed.toml", "-0.2,0.2", direction="+x")
    lines = out.splitlines()
    assert lines[0].strip() == "planar 4 cables, crossed  [planar, plane xy]"
    assert "pose: x=-0.2, y=0.2, angle=0 (deg)" in lines[1]
    m = re.search(r"WEC \(force along d\): (\S+) N\s+status optimal", out)
    assert m, out
    assert _close(float(m.group(1)), want["value"])  # printed to better than 1e-9
    # the tension table: one row per cable, tension equal to the JSON's
    rows = [ln.split() for ln in lines if re.match(r"\s+\d+\s+\(", ln)]
    assert len(rows) == 4
    for row, t in zip(rows, want["tensions"], strict=True):
        assert _close(float(row[-2]), t)


@pytest.mark.parametrize("robot_file, direction, axis", [
    ("planar_crossed.toml", None, "+z"), ("planar_crossed.toml", "-z", "-z"),
    ("suspended_4.toml", "-y", "-y"), ("suspended_4.toml", "+y", "+y")])
def test_planar_torque_names_its_axis(capsys, robot_file, direction, axis):
    extra = ["-d", direction] if direction else []
    rc, out, _ = run(capsys, "wec", EXAMPLES / robot_file, "--pose", "-0.2,0.2", "--torque",
                     "--free", "f_o", *extra)
    assert rc == 0 and f"WEC (torque about {axis}, the plane's normal): " in out


def test_brackets_in_a_robot_name_are_printed(capsys, tmp_path):
    text = (EXAMPLES / "planar_crossed.toml").read_text().replace(
        'name = "planar 4 cables, crossed"', 'name = "layout [bold]B[/bold] v2"')
    f = tmp_path / "r.toml"
    f.write_text(text)
    rc, out, _ = run(capsys, "wec", f, "--pose", "-0.2,0.2")
    assert rc == 0 and out.splitlines()[0].startswith("layout [bold]B[/bold] v2")


def test_notes_for_underactuated_and_singular(capsys, tmp_path):
    rc, out, _ = run(capsys, "wec", EXAMPLES / "suspended_2.toml", "--pose", "-0.2,0.2",
                     "--bound", "f_o=0:5")
    assert rc == 0 and "underactuated robot (2 cables for 3 dofs)" in out
    point = tmp_path / "point.toml"
    point.write_text('model = "planar"\nplane = "xy"\n[tension]\nmin = 1.0\nmax = 10.0\n'
                     + "".join(f"[[cable]]\nanchor = {a}\nattachment = [0.0, 0.0]\n"
                               for a in ([1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0])))
    got = run_json(capsys, "wec", point, "--pose", "0,0")
    assert got["rank"] == 2 and got["singular"] is True and got["status"] == "optimal"
    assert _close(got["value"], 9.0)  # t_max - t_min along +x, the torque row is identically 0
    rc, out, _ = run(capsys, "wec", point, "--pose", "0,0")
    assert "singular pose: the structure matrix has rank 2 < 3" in out


# -- infeasible is an answer --------------------------------------------------------------------

def test_infeasible_is_exit_0_with_nulls(capsys):
    args = ("wec", EXAMPLES / "suspended_2.toml", "--pose", "-0.5,0.5", "--bound", "f_o=0:5")
    got = run_json(capsys, *args)
    assert got["status"] == "infeasible"
    assert got["value"] is None and got["tensions"] is None and got["wrench"] is None
    assert got == expected(EXAMPLES / "suspended_2.toml", "-0.5,0.5", bound={"f_o": (0, 5)})
    rc, out, err = run(capsys, *args)
    assert rc == 0 and err == ""
    assert "none -- status infeasible" in out


# -- bad input: one line on stderr, exit 2 ------------------------------------------------------

CROSSED = EXAMPLES / "planar_crossed.toml"
BAD = [
    ("pose letters", [CROSSED, "--pose", "a,b"], ["--pose", "comma-separated numbers"]),
    ("pose count", [CROSSED, "--pose", "1,2,3,4"], ["--pose", "2 or 3 numbers"]),
    ("pose nan", [CROSSED, "--pose", "nan,0"], ["--pose", "finite"]),
    ("pose missing", [CROSSED], ["Missing option", "--pose"]),
    ("zero-length cable", [CROSSED, "--pose", "1.2,-0.9"], ["cable 2", "zero-length"]),
    ("direction word", [CROSSED, "--pose", "0,0", "-d", "+q"], ["--direction", "+q"]),
    ("direction normal", [CROSSED, "--pose", "0,0", "-d", "+z"], ["normal to the plane"]),
    ("direction zero", [CROSSED, "--pose", "0,0", "-d", "0,0"], ["non-zero"]),
    ("direction not rotation", [EXAMPLES / "spatial_8.toml", "--pose", "0,0,0", "-d",
                                "1,0,0,0,1,0,0,0,2"], ["not a rotation matrix"]),
    ("direction bad rotation", [EXAMPLES / "spatial_8.toml", "--pose", "0,0,0", "-d",
                                "rq:30"], ["unknown elementary rotation"]),
    ("unknown component", [CROSSED, "--pose", "0,0", "--fix", "f_x=1"],
     ["unknown component 'f_x'", "did you mean 'f_o'"]),
    ("objective fixed", [CROSSED, "--pose", "0,0", "--fix", "f_d=1"], ["objective"]),
    ("fix syntax", [CROSSED, "--pose", "0,0", "--fix", "f_o"], ["NAME=VALUE"]),
    ("fix twice", [CROSSED, "--pose", "0,0", "--fix", "f_o=1", "--fix", "f_o=2"],
     ["given twice"]),
    ("bound twice", [CROSSED, "--pose", "0,0", "--bound", "f_o=0:1", "--bound", "f_o=0:2"],
     ["given twice"]),
    ("fix and bound", [CROSSED, "--pose", "0,0", "--fix", "t=0", "--bound", "t=0:1"],
     ["given twice"]),
    ("k too large", [EXAMPLES / "suspended_2.toml", "--pose", "-0.2,0.2"],
     ["min(n-1, m-1) = 1", "--bound", "--free"]),
    ("k too large fixed", [EXAMPLES / "suspended_2.toml", "--pose", "0,0", "--fix", "f_o=0"],
     ["at most min(n-1, m-1)"]),
    ("bound lo > hi", [CROSSED, "--pose", "0,0", "--bound", "f_o=5:1"],
     ["--bound", "lower bound 5.0 > upper bound 1.0"]),
    ("bound syntax", [CROSSED, "--pose", "0,0", "--bound", "f_o=5"], ["LO:HI"]),
    ("bound nan", [CROSSED, "--pose", "0,0", "--bound", "f_o=nan:1"], ["finite"]),
    ("tension syntax", [CROSSED, "--pose", "0,0", "--tension", "5"], ["--tension", "LO:HI"]),
    ("tension lo > hi", [CROSSED, "--pose", "0,0", "--tension", "50:5"], ["--tension"]),
    ("tension negative", [CROSSED, "--pose", "0,0", "--tension", "-1:5"], [">= 0"]),
    ("tension open", [CROSSED, "--pose", "0,0", "--tension", "1:"], ["finite"]),
    ("tension letters", [CROSSED, "--pose", "0,0", "--tension", "a:b"], ["number"]),
    ("wrench length", [CROSSED, "--pose", "0,0", "--external-wrench", "1,2"], ["3 components"]),
    ("wrench letters", [CROSSED, "--pose", "0,0", "--external-wrench", "1,x,3"], ["number"]),
    ("solver", [CROSSED, "--pose", "0,0", "--solver", "glpk"], ["--solver", "auto, engine, highs"]),
    ("unknown option", [CROSSED, "--pose", "0,0", "--bogus"], ["--bogus"]),
    ("missing file", [EXAMPLES / "nope.toml", "--pose", "0,0"], ["nope.toml", "no such file"]),
    ("directory", [EXAMPLES, "--pose", "0,0"], ["directory"]),
]


@pytest.mark.parametrize("args, words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_one_line_exit_2(capsys, args, words):
    rc, out, err = run(capsys, "wec", *args)
    assert rc == 2
    assert out == ""
    assert err.startswith("cablewec: error: ") and err.endswith("\n")
    assert err.count("\n") == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


@pytest.mark.parametrize("text, words", [
    (b"model = \"planar\"\n\xff = 1\n", ["not UTF-8"]),
    ("model = \"planar\"\nplane = \"xy\n", ["not valid TOML"]),
    ("model = \"planar\"\nplane = \"xy\"\n[tension]\nmin = 1.0\nmax = 2.0\n"
     "[[cable]]\nanchor = [0, 0, 0]\nattachment = [0, 0]\n"
     "[[cable]]\nanchor = [1, 0]\nattachment = [0, 0]\n", ["cable[1].anchor", "expected 2"]),
    ((EXAMPLES / "spatial_8.toml").read_text().replace('model = "spatial"',
                                                       'model = "spatial"\nplane = "xy"'),
     ["'plane'", "only planar robots"]),
    ("modle = \"planar\"\n", ["did you mean 'model'"]),
], ids=["non-utf8", "truncated", "vector-length", "spatial-plane", "misspelt"])
def test_bad_robot_file(capsys, tmp_path, text, words):
    f = tmp_path / "bad.toml"
    f.write_bytes(text if isinstance(text, bytes) else text.encode())
    rc, out, err = run(capsys, "wec", f, "--pose", "0,0")
    assert rc == 2 and out == "" and err.count("\n") == 1 and str(f) in err
    for w in words:
        assert w in err


def test_real_entry_point_no_traceback():
    """The installed console script (python -m cablewec.cli, the same main): exit codes and
    streams as a user sees them."""
    cmd = [sys.executable, "-m", "cablewec.cli", "wec", str(CROSSED), "--pose", "0,0", "--fix",
           "f_x=1"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr
    p = subprocess.run(cmd[:-2] + ["--json"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and json.loads(p.stdout)["status"] == "optimal"


# -- help ---------------------------------------------------------------------------------------

def _help(capsys, monkeypatch, *args):
    monkeypatch.setenv("COLUMNS", "80")
    rc, out, err = run(capsys, *args, "--help")
    assert rc == 0 and err == ""
    return out


def _example_commands(text):
    """The example commands in a help text, continuation lines (trailing backslash) joined."""
    cmds, cur = [], ""
    for ln in text.splitlines():
        s = ln.strip()
        if cur:
            cur += " " + s.rstrip("\\").strip()
            if not s.endswith("\\"):
                cmds.append(cur)
                cur = ""
        elif s.startswith("cablewec wec "):
            if s.endswith("\\"):
                cur = s.rstrip("\\").strip()
            else:
                cmds.append(s)
    return cmds


@pytest.mark.parametrize("args", [(), ("wec",)], ids=["cablewec", "cablewec-wec"])
def test_help_examples_are_legible_and_run(capsys, monkeypatch, args):
    out = _help(capsys, monkeypatch, *args)
    assert "Examples:" in out
    lines = out.splitlines()
    assert max(len(ln) for ln in lines) <= 80
    cmds = _example_commands(out)
    assert len(cmds) >= 2, out
    # an example line is never re-flowed: each begins with the command and its robot file
    for ln in lines:
        if "examples/" in ln and "--pose" in ln:
            assert ln.strip().startswith("cablewec wec examples/"), ln
    monkeypatch.chdir(ROOT)
    for c in cmds:
        rc, out, err = run(capsys, *shlex.split(c)[1:])
        assert rc == 0 and err == "", (c, err)
        assert "WEC" in out or '"value"' in out


def test_command_list_short_help_not_cut(capsys, monkeypatch):
    out = _help(capsys, monkeypatch)
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("wec "))
    assert line.strip().endswith("achieve it."), line


def test_no_arguments_prints_help(capsys):
    rc, out, err = run(capsys)
    assert rc == 0 and "Usage: cablewec" in out and "Commands:" in out


# -- the README's quick start, exactly as written -----------------------------------------------

def _readme_blocks(lang):
    """The ``lang`` blocks of the README, then of docs/cli.md (where its quick start moved)."""
    text = "\n".join((ROOT / page).read_text(encoding="utf-8")
                     for page in ("README.md", "docs/cli.md"))
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_readme_quick_start_commands(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    cmds = [ln.strip() for block in _readme_blocks("bash") for ln in block.splitlines()
            if ln.strip().startswith("cablewec wec ")]
    assert len(cmds) >= 10
    for c in cmds:
        argv = shlex.split(c)[1:]
        rc, out, err = run(capsys, *argv)
        assert rc == 0 and err == "", (c, err)
        if "--json" in argv:
            got = json.loads(out)
        else:
            rc, js, _ = run(capsys, *argv, "--json")
            got = json.loads(js)
            assert got["status"] == "optimal", c
            shown = float(re.search(r"WEC \([^)]*\): (\S+) ", out).group(1))
            assert _close(shown, got["value"]), (c, shown, got["value"])
            assert "[planar" in out or "[spatial" in out
        assert got["status"] == "optimal", c


def test_readme_library_snippet(monkeypatch, capsys, tmp_path):
    """The README's first Python block prints the WEC at P: the HiGHS value (the whole Python
    section runs in tests/test_api.py)."""
    shutil.copytree(EXAMPLES, tmp_path / "examples")
    monkeypatch.chdir(tmp_path)  # the block writes a figure
    blocks = [b for b in _readme_blocks("python") if "cw.wec(" in b]
    assert blocks
    exec(compile(blocks[0], "README.md", "exec"), {})  # noqa: S102
    out = capsys.readouterr().out
    assert "optimal" in out.lower()
    value = float(out.split()[0])
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    ref = wec(robot, np.array([-0.2, 0.2, 0.0]), make_query(robot, direction="+x"),
              solver="highs")
    assert _close(value, ref.value)
