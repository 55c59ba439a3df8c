"""Library errors name parameters, the command line names flags (cli/flags.py)."""

import pytest

from cablewec import load_robot, make_query
from cablewec._base.errors import CablewecError
from cablewec.cli import main
from cablewec.cli.flags import FLAGS, flag_for
from tests.cases import EXAMPLES

CROSSED = str(EXAMPLES / "planar_crossed.toml")


@pytest.mark.parametrize("kwargs, field, args", [
    (dict(fix={"f_o": float("nan")}), "fix", ["--fix", "f_o=nan"]),
    (dict(bound={"f_o": (2, 1)}), "bound", ["--bound", "f_o=2:1"]),
    (dict(free=["fo"]), "free", ["--free", "fo"]),
    (dict(tension=(6, 5)), "tension", ["--tension", "6:5"]),
    (dict(extra_wrench=[1, 2]), "extra_wrench", ["--external-wrench", "1,2"]),
])
def test_library_names_the_parameter_and_the_cli_the_flag(capsys, kwargs, field, args):
    robot = load_robot(CROSSED)
    with pytest.raises(CablewecError) as ei:
        make_query(robot, **kwargs)
    assert ei.value.field == field and f"field '{field}'" in str(ei.value)
    rc = main(["wec", CROSSED, "--pose", "0,0", *args])
    err = capsys.readouterr().err
    assert rc == 2 and f"field '{FLAGS[field]}'" in err and f"field '{field}'" not in err


def test_per_command_flags():
    assert flag_for("kind", "workspace") == "--kind"
    assert flag_for("kind", "compare") == "--workspace"
    assert flag_for("--pose", "wec") == "--pose" and flag_for(None, "wec") is None
    assert flag_for("count", "sweep") == "--directions"
