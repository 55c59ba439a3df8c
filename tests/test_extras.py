"""Optional extras (cablewec._base.extras): a missing one is the library's one-line error naming the
extra to install (exit status 2 on the command line), never an ImportError."""

import sys

import pytest

from cablewec._base.errors import CablewecError
from cablewec._base.extras import EXTRA_OF, require
from cablewec.cli import main
from tests.conftest import EXAMPLES


@pytest.mark.parametrize("module", sorted(EXTRA_OF))
def test_a_missing_extra_names_it(monkeypatch, module):
    monkeypatch.setitem(sys.modules, module, None)  # import module -> ImportError
    with pytest.raises(CablewecError, match=rf"pip install 'cablewec\[{EXTRA_OF[module]}\]'"):
        require(module, "this feature")


def test_a_present_extra_is_imported():
    import xarray

    assert require("xarray", "a .nc output") is xarray


def test_cli_without_the_optimise_extra_is_one_line(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "cma", None)
    rc = main(["optimise", str(EXAMPLES / "suspended_3a.toml"),
               str(EXAMPLES / "tasks" / "suspended_anchors.toml"), "--out",
               str(tmp_path / "best.toml"), "--budget", "4", "--no-progress"])
    out, err = capsys.readouterr()
    assert rc == 2 and err.count("\n") == 1 and "cablewec[optimise]" in err, err
    assert not (tmp_path / "best.toml").exists()


def test_without_the_data_extra_csv_works_and_nc_is_one_line(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "xarray", None)
    monkeypatch.setitem(sys.modules, "pandas", None)
    robot = str(EXAMPLES / "planar_crossed.toml")
    grid = ["-g", "x=-0.5:0.5:3", "-g", "y=-0.5:0.5:3"]
    rc = main(["map", robot, *grid, "--out", str(tmp_path / "m.csv")])
    out, err = capsys.readouterr()
    assert rc == 0 and (tmp_path / "m.csv").exists(), err
    rc = main(["map", robot, *grid, "--out", str(tmp_path / "m.nc")])
    out, err = capsys.readouterr()
    assert rc == 2 and err.count("\n") == 1 and "cablewec[data]" in err, err
    assert not (tmp_path / "m.nc").exists()
