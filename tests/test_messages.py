"""Each error names its own source (issue 22 C): a field of a robot, task or poses file is named
as the file and its field -- never as a command-line flag that happens to share its name
(``tension``, ``pose``, ``lose`` ...); a command-line value is named by its flag, with the file
it was looked up in."""

from __future__ import annotations

import dataclasses
import shutil

import pytest

from cablewec._base.errors import CablewecError
from cablewec.cli import main
from cablewec.io.robot_file import load_robot
from cablewec.io.robot_toml import robot_to_toml, write_robot
from tests.cases import EXAMPLES, ROOT

CROSSED = EXAMPLES / "planar_crossed.toml"
SPATIAL = EXAMPLES / "spatial_8.toml"
CASPR = ROOT / "tests" / "data" / "caspr"


def error(capsys, *args) -> str:
    rc = main([str(a) for a in args])
    cap = capsys.readouterr()
    assert rc == 2, (cap.out, cap.err)
    assert cap.err.count("\n") == 1 and "Traceback" not in cap.err, cap.err
    assert cap.err.startswith("cablewec: error: ")
    return cap.err[len("cablewec: error: "):].rstrip("\n")


def task(path, region, *, kind="spatial", extra=""):
    path.write_text(f'name = "t"\nrobot_kind = "{kind}"\n{extra}\n[region]\n{region}\n'
                    f'[[requirement]]\nname = "r"\ndirections = ["+x"]\nmin = 1.0\n')
    return path


# -- task files: euler ---------------------------------------------------------------------------
def test_a_task_files_euler_is_named_as_its_field(tmp_path, capsys):
    shutil.copy(EXAMPLES / "tasks" / "stations.csv", tmp_path)
    t = task(tmp_path / "t.toml", 'poses = "stations.csv"\neuler = "QQQ"')
    err = error(capsys, "check", SPATIAL, t)
    assert err.startswith(f"{t}: field 'region.euler': unknown Euler sequence 'QQQ'"), err
    assert "--euler" not in err


def test_a_planar_task_with_an_euler_convention_names_the_field(tmp_path, capsys):
    (tmp_path / "p.csv").write_text("x,y\n0,0\n")
    t = task(tmp_path / "t.toml", 'poses = "p.csv"\neuler = "XYZ"', kind="planar")
    err = error(capsys, "check", CROSSED, t)
    assert err.startswith(f"{t}: field 'region.euler': "), err
    assert "spatial" in err and "--euler" not in err


def test_the_command_lines_euler_is_still_the_flag(tmp_path, capsys):
    (tmp_path / "p.csv").write_text("x,y,z\n0,0,0\n")
    err = error(capsys, "map", SPATIAL, "--poses", tmp_path / "p.csv", "--euler", "QQQ")
    assert err.startswith("field '--euler': unknown Euler sequence"), err


# -- file fields that share a flag's name --------------------------------------------------------
def test_a_robot_files_tension_is_not_the_tension_flag(tmp_path, capsys):
    r = tmp_path / "r.toml"
    r.write_text(CROSSED.read_text().replace("min = 5.0", "min = 200.0"))
    err = error(capsys, "wec", r, "--pose", "0,0")
    assert err.startswith(f"{r}: field 'tension': "), err


def test_unknown_keys_are_not_named_as_flags(tmp_path, capsys):
    r = tmp_path / "r.toml"
    r.write_text("pose = 1\n" + CROSSED.read_text())
    err = error(capsys, "wec", r, "--pose", "0,0")
    assert err.startswith(f"{r}: field 'pose': unknown key 'pose'"), err
    t = task(tmp_path / "t.toml", "grid = { x = [0, 1, 2] }", kind="planar", extra="lose = 1")
    err = error(capsys, "check", CROSSED, t)
    assert err.startswith(f"{t}: field 'lose': unknown key 'lose'"), err


@pytest.mark.parametrize("column", ["pose", "tension", "grid", "direction"])
def test_a_poses_files_columns_are_not_named_as_flags(tmp_path, capsys, column):
    p = tmp_path / "p.csv"
    p.write_text(f"x,y,z,{column}\n0,0,0,1\n")
    err = error(capsys, "map", SPATIAL, "--poses", p)
    assert err.startswith(f"{p}:1: field '{column}': unknown column '{column}'"), err
    t = task(tmp_path / "t.toml", 'poses = "p.csv"')
    err = error(capsys, "check", SPATIAL, t)
    assert err.startswith(f"{p}:1: field '{column}': unknown column"), err


# -- command-line values looked up in a file ----------------------------------------------------
def test_import_name_is_named_as_the_flag(tmp_path, capsys):
    out = tmp_path / "r.toml"
    err = error(capsys, "import", "caspr", CASPR / "CAROCA_bodies.xml",
                CASPR / "CAROCA_cables.xml", "--out", out, "--name", "a\nb")
    assert err.startswith("field '--name': "), err
    assert not out.exists()


def test_cable_set_and_export_pose_name_the_flag_and_the_file(tmp_path, capsys):
    cables = CASPR / "CAROCA_cables.xml"
    err = error(capsys, "import", "caspr", CASPR / "CAROCA_bodies.xml", cables, "--out",
                tmp_path / "r.toml", "--cable-set", "nope")
    assert err.startswith("field '--cable-set': no cable set 'nope' in ") and str(cables) in err
    err = error(capsys, "export", "caspr", SPATIAL, "--out", tmp_path / "x", "--pose", "nope")
    assert err.startswith("field '--pose': no pose named 'nope' in ") and str(SPATIAL) in err
    assert not (tmp_path / "x").exists()


# -- robot names written to TOML ----------------------------------------------------------------
@pytest.mark.parametrize("name", ['q"uote', "back\\slash", "emoji \U0001F600", "ünï",
                                  "x = 1 # not a comment", "#[cable]"])
def test_printable_robot_names_round_trip(tmp_path, name):
    r = dataclasses.replace(load_robot(CROSSED), name=name)
    back = load_robot(write_robot(r, tmp_path / "r.toml"))
    assert back.name == name


@pytest.mark.parametrize("name", ["a\nb", "tab\there", "del\x7f", "esc\x1b[31m", "nul\x00",
                                  "line\u2028sep"])
def test_a_robot_name_with_a_control_character_is_refused_when_written(tmp_path, name):
    r = dataclasses.replace(load_robot(CROSSED), name=name)
    with pytest.raises(CablewecError, match=r"field 'name': .*control character U\+"):
        robot_to_toml(r)
    with pytest.raises(CablewecError, match=r"field 'name'"):
        write_robot(r, tmp_path / "r.toml")
    assert not (tmp_path / "r.toml").exists()

