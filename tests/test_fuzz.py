"""Input fuzzing (issue 5): hand-written robot files, CAD exports and broken command lines.

Every input either evaluates or is refused with ONE line on stderr starting ``cablewec: error:``
and exit status 2 -- never a traceback, a warning, a hang, or a half-written output. Robot files
are generated as TOML text (valid, and broken one thing at a time: non-numeric and non-finite
values, huge and tiny numbers, wrong vector lengths, unknown and missing keys, duplicate cables,
coplanar / collinear anchors, coincident attachment points, 2 to 16 cables, truncated and
non-UTF-8 files); command lines are generated for every command from pools of good and bad
values. Valid files are also checked for the number printed: it must equal an independent HiGHS
solve of Eq. 7 (``wrench_matrix`` + ``solve_frame_lp``, not the engine), and be invariant under a
change of length unit (mm, m, km).

Seeded: hypothesis runs derandomized with bounded example counts; a few real subprocesses check
what a shell sees. The generators, the contract check and the per-case checks are in
``tests/fuzzing.py`` (shared with ``scripts/fuzz.py``, which runs them at scale).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cablewec.evaluation.result import OPTIMAL, STATUSES
from tests import fuzzing
from tests.cases import EXAMPLES, ROOT
from tests.fuzzing import (
    CROSSED,
    SPATIAL,
    SUSP,
    agree,
    check_command,
    check_robot_file,
    check_scale_invariance,
    command_lines,
    fuzz,
    generic_robot,
    reference_value,
    robot_files,
    run_checked,
    toml_text,
)

# ---------------------------------------------------------------------------------------------
# generated robot files


@fuzz(400)
@given(case=robot_files(), pose_i=st.integers(0, 20), json_out=st.booleans())
def test_generated_robot_files_evaluate_or_one_line_refusal(tmp_path, case, pose_i, json_out):
    check_robot_file(tmp_path, case, pose_i, json_out)


@fuzz(40)
@given(seed=st.integers(0, 2**32 - 1), planar=st.booleans(), m=st.integers(2, 16),
       torque=st.booleans(), unit=st.sampled_from(["mm", "km"]))
def test_scale_invariance_mm_m_km(tmp_path, seed, planar, m, torque, unit):
    """A force WEC unchanged in mm / km, a torque WEC scaled by the unit, both equal HiGHS."""
    check_scale_invariance(tmp_path, seed, planar, m, torque, unit)


# ---------------------------------------------------------------------------------------------
# generated command lines, every command


@fuzz(600)
@given(args=command_lines())
def test_generated_command_lines_every_command(tmp_path, args):
    check_command(tmp_path, args)


# ---------------------------------------------------------------------------------------------
# the list, case by case


def _file(tmp_path: Path, text: str | bytes, name="r.toml") -> str:
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(p)


PLANAR_OK = toml_text({"model": "planar", "plane": "xy", "tension": {"min": 1.0, "max": 50.0},
                       "cable": [{"anchor": [-1.0, -1.0], "attachment": [0.0, 0.0]},
                                 {"anchor": [1.0, -1.0], "attachment": [0.0, 0.0]},
                                 {"anchor": [0.0, 1.0], "attachment": [0.0, 0.0]}]})

BROKEN_FILES = [
    ("nan anchor", PLANAR_OK.replace("[-1.0, -1.0]", "[nan, -1.0]"), "cable[1].anchor"),
    ("inf attachment", PLANAR_OK.replace("[0.0, 0.0]", "[inf, 0.0]", 1), "cable[1].attachment"),
    ("-inf tension", PLANAR_OK.replace("max = 50.0", "max = -inf"), "tension.max"),
    ("nan tension", PLANAR_OK.replace("min = 1.0", "min = nan"), "tension.min"),
    ("huge coordinate", PLANAR_OK.replace("[1.0, -1.0]", "[1e300, -1.0]"), "cable[2].anchor"),
    ("text number", PLANAR_OK.replace("[0.0, 1.0]", "[\"zero\", 1.0]"), "cable[3].anchor"),
    ("bool number", PLANAR_OK.replace("min = 1.0", "min = true"), "tension.min"),
    ("3-vector in planar", PLANAR_OK.replace("[0.0, 1.0]", "[0.0, 1.0, 2.0]"), "cable[3].anchor"),
    ("one cable", PLANAR_OK.split("[[cable]]")[0] + "[[cable]]" + PLANAR_OK.split("[[cable]]")[1],
     "cable"),
    ("no cables", PLANAR_OK.split("[[cable]]")[0], "cable"),
    ("truncated", PLANAR_OK[: PLANAR_OK.rindex("anchor") + 9], "not valid TOML"),
    ("truncated mid-key", PLANAR_OK[:25], "not valid TOML"),
    ("empty", "", "model"),
    ("non-UTF-8", PLANAR_OK.encode()[:10] + b"\xff\xfe" + PLANAR_OK.encode()[10:], "UTF-8"),
    ("latin-1 comment", "# r\xe9sum\xe9\n".encode("latin-1") + PLANAR_OK.encode(), "UTF-8"),
    ("misspelt key", PLANAR_OK.replace("attachment", "attachement", 1), "did you mean"),
    ("model typo", PLANAR_OK.replace('"planar"', '"planer"'), "model"),
    ("plane missing", PLANAR_OK.replace('plane = "xy"\n', ""), "plane"),
    ("min > max", PLANAR_OK.replace("min = 1.0", "min = 80.0"), "tension"),
    ("negative min", PLANAR_OK.replace("min = 1.0", "min = -1.0"), "tension.min"),
    ("negative mass", PLANAR_OK + "\n[platform]\nmass = -2.0\n", "platform"),
]


@pytest.mark.parametrize("label, text, needle", BROKEN_FILES, ids=[c[0] for c in BROKEN_FILES])
def test_broken_files_one_line_naming_file_and_field(tmp_path, label, text, needle):
    path = _file(tmp_path, text)
    for cmd in (["wec", path, "--pose", "0,0"], ["map", path, "-g", "x=0:0.1:2"],
                ["sweep", path, "--pose", "0,0", "--step", "90"]):
        rc, out, err = run_checked(cmd)
        assert rc == 2 and out == ""
        assert "r.toml" in err and needle in err, err


GEOMETRY_FILES = {
    # duplicate cables, collinear and coplanar anchors, coincident attachment points: legal
    # robots, evaluated (often infeasible or singular) -- never a crash
    "duplicate cables": PLANAR_OK + "\n[[cable]]\nanchor = [0.0, 1.0]\nattachment = [0.0, 0.0]\n",
    "collinear anchors": toml_text({
        "model": "planar", "plane": "xy", "tension": {"min": 0.0, "max": 10.0},
        "cable": [{"anchor": [x, 0.0], "attachment": [0.0, 0.0]} for x in (-2.0, -1.0, 1.5)]}),
    "coplanar anchors spatial": toml_text({
        "model": "spatial", "tension": {"min": 0.5, "max": 10.0},
        "cable": [{"anchor": [math.cos(a), math.sin(a), 1.0], "attachment": [0.0, 0.0, 0.0]}
                  for a in np.linspace(0, 2 * np.pi, 7)[:-1]]}),
    "coincident attachments": toml_text({
        "model": "spatial", "tension": {"min": 0.5, "max": 10.0},
        "cable": [{"anchor": list(v), "attachment": [0.1, 0.1, 0.1]}
                  for v in np.vstack([np.eye(3), -np.eye(3), [[1, 1, 1], [-1, -1, 1]]])]}),
    "16 cables": toml_text(generic_robot(np.random.default_rng(16), False, 16)),
    "2 cables spatial": toml_text(generic_robot(np.random.default_rng(2), False, 2)),
}


@pytest.mark.parametrize("label", sorted(GEOMETRY_FILES))
def test_degenerate_but_legal_geometry_evaluates(tmp_path, label):
    path = _file(tmp_path, GEOMETRY_FILES[label])
    planar = '"planar"' in GEOMETRY_FILES[label]
    pose = "0,0" if planar else "0,0,0"
    free = [] if "2 cables" not in label else ["--free", "f_o1", "--free", "f_o2", "--free",
                                               "t_d", "--free", "t_o1"]
    rc, out, _ = run_checked(["wec", path, "--pose", pose, "--json", *free])
    assert rc == 0
    got = json.loads(out)
    query = {"free": [f for f in free if f != "--free"]}
    st_ref, v_ref = reference_value(Path(path), pose, **query)
    assert got["status"] == STATUSES[st_ref].value
    if st_ref == OPTIMAL:
        assert agree(got["value"], v_ref, float(np.sum(got["tensions"])) + 1.0)
    # and a small map and a sweep over the same robot
    grid = ["-g", "x=-0.3:0.3:3", "-g", "y=-0.3:0.3:3"]
    run_checked(["map", path, *grid, *free])
    run_checked(["sweep", path, "--pose", pose, *(["--step", "45"] if planar else
                                                  ["--directions", "7"]), *free])


BROKEN_ARGS = [
    ("grid count 0", ["map", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid count negative", ["map", CROSSED, "--grid", "x=0:1:-4"], "COUNT"),
    ("grid count not integer", ["map", CROSSED, "--grid", "x=0:1:2.5"], "COUNT"),
    ("grid count 0 workspace", ["workspace", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid count 0 plot map", ["plot", "map", CROSSED, "--grid", "y=0:1:0"], "COUNT"),
    ("grid count 0 compare", ["compare", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid count 0 plot index", ["plot", "index", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid unknown axis", ["map", CROSSED, "--grid", "z=0:1:3"], "unknown axis"),
    ("grid too large", ["map", CROSSED, "-g", "x=0:1:100000", "-g", "y=0:1:100000"], "points"),
    ("component fix", ["wec", CROSSED, "--pose", "0,0", "--fix", "f_z=1"], "unknown component"),
    ("component bound", ["wec", SPATIAL, "--pose", "0,0,0", "--bound", "torque=0:1"],
     "unknown component"),
    ("component free", ["sweep", CROSSED, "--pose", "0,0", "--free", "f_o2"],
     "unknown component"),
    ("component map", ["map", SUSP, "-g", "x=0:1:2", "--bound", "f_z=0:5"], "unknown component"),
    ("objective fixed", ["wec", CROSSED, "--pose", "0,0", "--fix", "f_d=1"], "objective"),
    ("bound empty", ["wec", CROSSED, "--pose", "0,0", "--bound", "f_o=inf:inf"], "admit no value"),
    ("too many fixed", ["wec", str(EXAMPLES / "suspended_2.toml"), "--pose", "0,0"],
     "min(n-1, m-1)"),
    ("direction zero", ["wec", CROSSED, "--pose", "0,0", "-d", "0,0"], "non-zero"),
    ("direction nan", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "nan,0,1"], "finite"),
    ("direction normal", ["wec", CROSSED, "--pose", "0,0", "-d", "+z"], "normal to the plane"),
    ("direction word", ["wec", CROSSED, "--pose", "0,0", "-d", "north"], "direction"),
    ("direction not rotation", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "1,0,0,0,1,0,0,0,2"],
     "rotation"),
    ("direction 4 numbers", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "1,0,0,0"], "direction"),
    ("direction bad axis", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "rw:30"], "rotation"),
    ("direction map", ["map", CROSSED, "-g", "x=0:1:2", "-d", "+q"], "direction"),
    ("pose nan", ["wec", CROSSED, "--pose", "nan,0"], "finite"),
    ("pose huge", ["sweep", CROSSED, "--pose", "1e300,0"], "magnitude"),
    ("pose zero-length cable", ["wec", CROSSED, "--pose", "1.2,-0.9"], "zero-length"),
    ("tension order", ["workspace", CROSSED, "--tension", "50:5", "--count", "3"], "tension"),
    ("tension huge", ["wec", CROSSED, "--pose", "0,0", "--tension", "0:1e308"], "magnitude"),
    ("step zero", ["sweep", CROSSED, "--pose", "0,0", "--step", "0"], "step"),
    ("step not dividing", ["plot", "polar", CROSSED, "--pose", "0,0", "--step", "7"], "divide"),
    ("directions zero", ["sweep", SPATIAL, "--pose", "0,0,0", "--directions", "0"],
     "directions"),
    ("workspace kind", ["workspace", CROSSED, "--kind", "swe"], "sew"),
    ("plot index spatial", ["plot", "index", SPATIAL], "planar"),
    ("plot index name", ["plot", "index", CROSSED, "--index", "iso"], "index"),
    ("plot map style", ["plot", "map", CROSSED, "--style", "flat", "--count", "3"], "style"),
    ("plot point outline spatial", ["plot", "point", SPATIAL, "--pose", "0,0,0", "-w", "sew"],
     "planar"),
    ("plot unknown", ["plot", "pie", CROSSED], "No such command"),
    ("compare models", ["compare", CROSSED, SPATIAL], "cannot compare"),
    ("compare planes", ["compare", CROSSED, SUSP], "cannot compare"),
    ("compare missing file", ["compare", CROSSED, "/nonexistent/r.toml"], "no such file"),
    ("output suffix", ["map", CROSSED, "-g", "x=0:1:2", "--out", "x.xls"], "format"),
    ("output dir missing", ["sweep", CROSSED, "--pose", "0,0", "--out", "/no/such/dir/a.csv"],
     "does not exist"),
    ("figure suffix", ["plot", "polar", CROSSED, "--pose", "0,0", "-o", "a.gif"], "format"),
    ("solver", ["wec", CROSSED, "--pose", "0,0", "--solver", "cplex"], "solver"),
    ("missing pose", ["wec", CROSSED], "--pose"),
    ("unknown option", ["map", CROSSED, "-g", "x=0:1:2", "--colour", "red"], "No such option"),
    ("unknown command", ["wecc", CROSSED], "No such command"),
    ("robot is a directory", ["wec", str(ROOT), "--pose", "0,0"], "directory"),
    ("paper output dir missing", ["paper", "--out", "/no/such/dir/figs"], "does not exist"),
]


@pytest.mark.parametrize("label, args, needle", BROKEN_ARGS, ids=[c[0] for c in BROKEN_ARGS])
def test_broken_arguments_every_command(label, args, needle):
    rc, out, err = run_checked(args)
    assert rc == 2, err
    assert needle in err, err


def test_refusal_leaves_existing_outputs_intact(tmp_path):
    """Nothing already written is lost or half-written: an existing output survives every
    refusal byte for byte, and no temporary file is left behind."""
    precious = tmp_path / "out.csv"
    precious.write_bytes(b"precious,data\n1,2\n")
    fig = tmp_path / "fig.png"
    fig.write_bytes(b"not really a png")
    refusals = [
        ["map", CROSSED, "-g", "x=0:1:0", "--out", precious],
        ["map", CROSSED, "-g", "x=0:1:3", "--fix", "f_q=0", "--out", precious],
        ["map", _file(tmp_path, b"\xff", "bad.toml"), "-g", "x=0:1:3", "--out", precious],
        ["sweep", CROSSED, "--pose", "nan,0", "--out", precious],
        ["plot", "map", CROSSED, "--count", "3", "-o", precious, "-o", "/no/dir/f.png"],
        ["plot", "map", CROSSED, "--count", "3", "-o", fig, "-o", tmp_path / "x.bad"],
        ["workspace", CROSSED, "--kind", "xyz", "-o", fig, "-o", precious],
        ["compare", CROSSED, SPATIAL, "-o", precious],
    ]
    for args in refusals:
        rc, _, err = run_checked(args)
        assert rc == 2, err
        assert precious.read_bytes() == b"precious,data\n1,2\n"
        assert fig.read_bytes() == b"not really a png"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "fig.png", "out.csv"]


def test_out_of_memory_is_one_line(monkeypatch):
    """A grid too large for the machine: one line and exit 2, not a MemoryError traceback."""
    import cablewec.analyses.wec_map as wec_map_mod

    def no_memory(*args, **kwargs):
        raise MemoryError("simulated")

    monkeypatch.setattr(wec_map_mod, "wec_map", no_memory)
    rc, out, err = run_checked(["map", CROSSED, "-g", "x=0:1:3"])
    assert rc == 2 and "out of memory" in err


# ---------------------------------------------------------------------------------------------
# known bugs in modules this file's author may not edit (tracked, strict)


@pytest.mark.parametrize("workspace", ["sew", "sfw"])
def test_plot_index_empty_workspace(workspace):
    """``cablewec plot index examples/suspended_4.toml`` (its SEW is empty): was a traceback."""
    rc, out, err = run_checked(["plot", "index", SUSP, "-w", workspace, "--count", "3"])
    assert rc == 0


# ---------------------------------------------------------------------------------------------
# what a shell sees: real processes


SUBPROCESS_CASES = [
    (["wec", "BAD_UTF8", "--pose", "0,0"], "UTF-8"),
    (["wec", "TRUNCATED", "--pose", "0,0"], "not valid TOML"),
    (["wec", "HUGE", "--pose", "0,0"], "magnitude"),
    (["map", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    (["compare", CROSSED, SPATIAL, "--count", "3"], "cannot compare"),
]


@pytest.mark.parametrize("args, needle", SUBPROCESS_CASES, ids=[c[0][0] + ":" + c[1]
                                                                 for c in SUBPROCESS_CASES])
def test_real_process_one_line_exit_2(tmp_path, args, needle):
    files = {"BAD_UTF8": PLANAR_OK.encode().replace(b"planar", b"pl\xe4nar"),
             "TRUNCATED": PLANAR_OK.encode()[:-12],
             "HUGE": PLANAR_OK.replace("[0.0, 1.0]", "[0.0, 1e300]").encode()}
    argv = [str(_file(tmp_path, files[a], a + ".toml")) if a in files else a for a in args]
    proc = subprocess.run([sys.executable, "-m", "cablewec.cli", *argv], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("cablewec: error: "), \
        proc.stderr
    assert needle in proc.stderr and "Traceback" not in proc.stderr


def test_real_process_degenerate_robot_evaluates_quietly(tmp_path):
    """A legal but degenerate robot (collinear anchors, point platform) in a real process: exit
    0, nothing on stderr (no numpy warnings), a number or an honest status on stdout."""
    path = _file(tmp_path, GEOMETRY_FILES["collinear anchors"])
    proc = subprocess.run([sys.executable, "-m", "cablewec.cli", "map", path, "-g",
                           "x=-0.5:0.5:5", "-g", "y=-0.5:0.5:5", "--json"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    d = json.loads(proc.stdout)
    assert d["count"] == 25


# ---------------------------------------------------------------------------------------------
# scripts/fuzz.py: the same generators at scale, tallied (fuzzing.drive)


def test_fuzz_drive_tallies_and_catches_planted_failures(monkeypatch):
    tally, examples = fuzzing.drive("files", 30, 7, False)
    assert tally["cases"] == 30 and tally["crashes"] == tally["mismatches"] == 0
    assert tally["evaluated"] > 0 and tally["refused"] > 0
    assert tally["evaluated"] + tally["handed"] + tally["refused"] == 30 and not examples
    # a wrong reference number is a mismatch; an exception escaping main is a crash
    monkeypatch.setattr(fuzzing, "reference_value", lambda *a, **k: (OPTIMAL, 1e6))
    tally, examples = fuzzing.drive("files", 30, 7, False)
    assert tally["mismatches"] > 0 and examples and "mismatch" in examples[0]
    monkeypatch.undo()
    import cablewec.cli as cli_mod

    def boom(argv):
        raise RuntimeError("planted")

    monkeypatch.setattr(fuzzing, "main", boom)
    tally, examples = fuzzing.drive("commands", 10, 7, False)
    assert tally["crashes"] == 10 and "planted" in examples[0]["crash"]
    assert cli_mod.main is not boom
