"""Numbers that are not plain decimals are refused at every entry point (issue 22, item 6).

Python's ``float()`` (and ``int()``, ``Fraction()``, numpy's text conversion, pydantic's) takes
any Unicode decimal digit (``"١"``, ``"１"``), underscores (``"1_0"``) and Unicode spaces;
cablewec's one reader (:mod:`cablewec._base.numbers`) takes plain ASCII decimals only: an optional
sign, digits with an optional point (``.5`` and ``5.`` as before), an optional exponent, the
words ``inf`` / ``nan`` where a caller allows them, ASCII blanks around it. Every text that
becomes a number goes through it: the command line's options and specs, poses files, CASPR
files, task files' direction texts, texts given to the Python API.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import cablewec as cw
from cablewec._base import numbers
from cablewec._base.errors import CablewecError
from cablewec.cli import main
from tests.cases import EXAMPLES

CROSSED = EXAMPLES / "planar_crossed.toml"
STRAIGHT = EXAMPLES / "planar_straight.toml"
SPATIAL = EXAMPLES / "spatial_8.toml"

#: Texts ``float()`` reads as a number but a person did not type as a plain decimal.
NOT_PLAIN = {
    "arabic-indic": "\u0661",       # ١ (1)
    "fullwidth": "\uff11",          # １ (1)
    "superscript": "\u00b2",        # ² (float() refuses it; int() too: refused all the same)
    "underscore": "1_0",
    "bengali": "\u09e7.\u09eb",     # ১.৫ (1.5)
    "math-bold": "\U0001d7cf",      # 𝟏 (1)
    "em-space": "\u20031",          # a Unicode space around it
    "nbsp-after": "1\u00a0",
}
#: ... and plain decimals, with the value they are.
PLAIN = {"1e5": 1e5, "-0.5": -0.5, ".5": 0.5, "5.": 5.0, "+2": 2.0, " 3 ": 3.0, "1E-3": 1e-3,
         "-.25e+1": -2.5}


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def one_line_error(rc, err, *names):
    assert rc == 2, err
    assert err.count("\n") == 1 and err.startswith("cablewec: error: "), err
    assert "Traceback" not in err
    for n in names:
        assert str(n) in err, (n, err)


# -- the reader ----------------------------------------------------------------------------------
@pytest.mark.parametrize("text", NOT_PLAIN.values(), ids=NOT_PLAIN.keys())
def test_reader_refuses_what_is_not_a_plain_decimal(text):
    with pytest.raises(ValueError):
        numbers.read_float(text)
    with pytest.raises(ValueError):
        numbers.read_int(text)


@pytest.mark.parametrize("text,value", PLAIN.items())
def test_reader_takes_plain_decimals(text, value):
    assert numbers.read_float(text) == value


def test_reader_words_and_whole_numbers():
    assert math.isinf(numbers.read_float("-inf")) and math.isnan(numbers.read_float("nan"))
    assert numbers.read_int(" +41 ") == 41
    for bad in ("1.0", "1e1", "0x1", "", " ", "1 2", "--1"):
        with pytest.raises(ValueError):
            numbers.read_int(bad)
    for bad in ("0x1", "1,5", "", ".", "e5", "1e", "1.2.3", "infinit", "nan1"):
        with pytest.raises(ValueError):
            numbers.read_float(bad)


# -- the command line ----------------------------------------------------------------------------
def _cli_cases():
    x = NOT_PLAIN["arabic-indic"]
    f = NOT_PLAIN["fullwidth"]
    u = NOT_PLAIN["underscore"]
    return [
        # the issue's own: --pose ١,٢,0 computed at x=1, y=2
        (("wec", SPATIAL, "--pose", "\u0661,\u0662,0", "--direction", "+z"), "--pose"),
        (("wec", CROSSED, "--pose", f"0,{f}"), "--pose"),
        (("wec", CROSSED, "--pose", f"0,0,{NOT_PLAIN['superscript']}"), "--pose"),
        (("wec", CROSSED, "--pose", "\u20030,0"), "--pose"),
        (("wec", SPATIAL, "--pose", "0,0,0", "--quat", f"{f},0,0,0"), "--quat"),
        (("map", CROSSED, "-g", f"x=-1:{x}:3"), "--grid"),
        (("map", CROSSED, "-g", f"x=-1:1:{f}"), "--grid"),
        (("map", CROSSED, "-g", "x=-1:1:\u0663"), "--grid"),
        (("wec", CROSSED, "--pose", "0,0", "--fix", f"f_o={x}"), "--fix"),
        (("wec", CROSSED, "--pose", "0,0", "--fix", "f_o=\u20031"), "--fix"),
        (("wec", CROSSED, "--pose", "0,0", "--bound", f"f_o=0:{f}"), "--bound"),
        (("wec", CROSSED, "--pose", "0,0", "--tension", f"{x}:100"), "--tension"),
        (("wec", CROSSED, "--pose", "0,0", "--external-wrench", f"0,{f},0"),
         "--external-wrench"),
        (("wec", CROSSED, "--pose", "0,0", "--direction", f"{x},0"), "--direction"),
        (("wec", CROSSED, "--pose", "0,0", "--direction", "\u20033"), "--direction"),
        (("wec", SPATIAL, "--pose", "0,0,0", "--direction", f"rz:-{f}0"), "--direction"),
        (("wec", CROSSED, "--pose", "0,0", "--lose", x), "--lose"),
        (("wec", CROSSED, "--pose", "0,0", "--lose", u), "--lose"),
        (("sweep", CROSSED, "--pose", "0,0", "--step", f), "--step"),
        (("sweep", CROSSED, "--pose", "0,0", "--step", u), "--step"),
        (("sweep", SPATIAL, "--pose", "0,0,0", "--directions", "1_000"), "--directions"),
        (("plot", "map", CROSSED, "--count", f), "--count"),
        (("map", CROSSED, "-g", "x=0:1:2", "-g", "y=0:1:2", "--chunk", u), "--chunk"),
        (("optimise", STRAIGHT, EXAMPLES / "tasks" / "planar_topology.toml", "--seed", x),
         "--seed"),
        (("optimise", STRAIGHT, EXAMPLES / "tasks" / "planar_topology.toml", "--budget", "1.0"),
         "--budget"),
    ] + [(("certify", CROSSED, "-g", "x=-1:1", "-g", "y=-1:1", "--direction", "+x", "--min",
           *extra), flag) for extra, flag in (
              ((x,), "--min"), ((f,), "--min"),
              (("5", "--depth", x), "--depth"), (("5", "--depth", "2.0"), "--depth"),
              (("5", "--tolerance", x), "--tolerance"), (("5", "--samples", u), "--samples"),
              (("5", "--time-limit", f), "--time-limit"))]


@pytest.mark.parametrize("args,flag", _cli_cases(), ids=lambda v: str(v)[-24:])
def test_cli_refuses_numbers_that_are_not_plain_decimals(capsys, tmp_path, monkeypatch, args,
                                                        flag):
    monkeypatch.chdir(tmp_path)
    rc, out, err = run(capsys, *args)
    one_line_error(rc, err, flag)
    assert out == ""


def test_cli_plain_decimals_are_still_read(capsys):
    """``1e5``, ``-0.5``, ``.5`` and ``5.`` as before (``.5``/``5.`` were always taken: the
    reader's documented forms, as Python's own literals)."""
    rc, out, err = run(capsys, "wec", CROSSED, "--pose", "-0.5e-1,.5", "--json")
    assert rc == 0, err
    rc2, out2, _ = run(capsys, "wec", CROSSED, "--pose", "-0.05,0.5", "--json")
    assert rc2 == 0 and out == out2
    rc, out, err = run(capsys, "wec", CROSSED, "--pose", "0,0", "--fix", "f_o=1e-5", "--tension",
                       "5.:1e2", "--json")
    assert rc == 0, err
    rc, out, err = run(capsys, "sweep", CROSSED, "--pose", "0,0", "--step", "9e1")
    assert rc == 0 and "4 directions" in out, (out, err)


def test_poses_file_with_unicode_digits_names_the_file_line_and_column(capsys, tmp_path):
    for cell, col in (("\uff11", "x"), ("0_5", "y"), ("\u20030", "x")):
        f = tmp_path / "p.csv"
        values = {"x": "0", "y": "0"}
        values[col] = cell
        f.write_text(f"x,y\n0,0\n{values['x']},{values['y']}\n", encoding="utf-8")
        rc, _, err = run(capsys, "map", CROSSED, "--poses", f)
        one_line_error(rc, err, f"{f}:3", f"'{col}'")
        with pytest.raises(CablewecError, match="p.csv:3"):
            cw.map(CROSSED, poses=f)


def test_caspr_fullwidth_mass_is_refused(capsys, tmp_path):
    from tests.test_caspr import _bodies_xml, _cables_xml

    for mass in ("\uff11", "\u0661", "1_0"):
        b, c = tmp_path / "t_bodies.xml", tmp_path / "t_cables.xml"
        b.write_text(_bodies_xml(mass=mass), encoding="utf-8")
        c.write_text(_cables_xml(), encoding="utf-8")
        rc, _, err = run(capsys, "import", "caspr", b, c, "--out", tmp_path / "r.toml")
        one_line_error(rc, err, b, "mass")
        with pytest.raises(CablewecError, match="mass"):
            cw.read_caspr(b, c)
    b.write_text(_bodies_xml(mass="1e0"), encoding="utf-8")
    assert cw.read_caspr(b, c).robot.mass == 1.0
    # numbers are split at ASCII blanks and commas only: an em space is no separator
    b.write_text(_bodies_xml(mass="1\u20032"), encoding="utf-8")
    with pytest.raises(CablewecError, match="mass"):
        cw.read_caspr(b, c)


def test_task_file_direction_texts_are_read_strictly(capsys, tmp_path):
    task = (EXAMPLES / "tasks" / "planar_crossed.toml").read_text()
    assert "directions" in task
    for bad in ('"\uff11,0"', '["rz:9\u0660"]', '"1_0"'):
        lines = [ln if not ln.startswith("directions") else f"directions = {bad}"
                 for ln in task.splitlines()]
        f = tmp_path / "t.toml"
        f.write_text("\n".join(lines) + "\n", encoding="utf-8")
        with pytest.raises(CablewecError, match="direction"):
            cw.check(CROSSED, f)


# -- the Python API's texts ----------------------------------------------------------------------
@pytest.mark.parametrize("call", [
    lambda: cw.wec(CROSSED, "\u0661,\u0662"),
    lambda: cw.wec(CROSSED, ["\uff11", 0]),
    lambda: cw.wec(CROSSED, [0, 0], fix={"f_o": "\uff11"}),
    lambda: cw.wec(CROSSED, [0, 0], bound={"f_o": (0, "\u0665")}),
    lambda: cw.wec(CROSSED, [0, 0], bound={"f_o": "0:\u0665"}),
    lambda: cw.wec(CROSSED, [0, 0], tension=("\uff11", 100)),
    lambda: cw.wec(CROSSED, [0, 0], tension="1_0:100"),
    lambda: cw.wec(CROSSED, [0, 0], external_wrench=["0", "\uff11", "0"]),
    lambda: cw.wec(CROSSED, [0, 0], direction=["\uff11", 0]),
    lambda: cw.map(CROSSED, {"x": ("\uff11", 1, 3), "y": (0, 1, 2)}),
    lambda: cw.map(CROSSED, ["x=0:\uff11:3", "y=0:1:2"]),
    lambda: cw.map(CROSSED, poses=[["\uff11", 0]]),
    lambda: cw.make_query(cw.load_robot(CROSSED), fix={"f_o": "1_0"}),
    lambda: cw.evaluate(cw.load_robot(CROSSED), [["\u0661", 0, 0]],
                        cw.make_query(cw.load_robot(CROSSED))),
    lambda: cw.parse_pose(cw.load_robot(CROSSED), "\uff10,0"),
    lambda: cw.Robot(model="planar", plane="xy", anchors=[["\uff11", 0], [0, 1], [-1, 0]],
                     attachments=[[0, 0]] * 3, t_min=0, t_max=1),
    lambda: cw.Robot(model="planar", plane="xy", anchors=[[1, 0], [0, 1], [-1, 0]],
                     attachments=[[0, 0]] * 3, t_min=0, t_max=1, mass="\u0661"),
])
def test_api_texts_are_read_strictly(call):
    with pytest.raises(CablewecError) as e:
        call()
    assert "\n" not in str(e.value)


def test_api_plain_texts_are_still_read():
    a = cw.wec(CROSSED, [0, 0], fix={"f_o": "0"}, tension=("5", "1e2"))
    b = cw.wec(CROSSED, [0, 0], fix={"f_o": 0}, tension=(5, 100))
    assert a.value == b.value and a.status == b.status


# -- one reader: no other module turns text into a number ----------------------------------------
#: int()/float()/Fraction()/Decimal() of text outside cablewec._base.numbers, where the text is
#: not a person's: pid files cablewec writes itself, /proc/meminfo.
ALLOWED = {("_base/atomic.py", "int(pid_text)"),
           ("_base/resources.py", "int(line.split()[1])")}
_CONVERTERS = {"float", "int", "Fraction", "Decimal", "complex", "float64", "int64", "float32"}
_TEXT_METHODS = {"strip", "lstrip", "rstrip", "split", "rsplit", "partition", "rpartition",
                 "replace", "lower", "upper", "group", "decode", "read_text", "readline",
                 "removeprefix", "removesuffix", "splitlines", "get_text"}
_TEXT_NAMES = {"text", "texts", "cell", "cells", "token", "part", "parts", "line", "word", "raw",
               "spec", "string", "pid_text", "val_text", "txt"}


def _text_like(node: ast.AST) -> bool:
    """Does an argument look like text: a string literal other than inf/nan, a str method's
    result (``.strip()``, ``.split()`` ...), ``str(...)``, an element's ``.text``, or a name
    that holds text by this code base's conventions (``text``, ``cell``, ``part`` ...)?"""
    if isinstance(node, ast.Constant):
        return isinstance(node.value, str) and node.value.strip("+-") not in ("inf", "nan")
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ast.Subscript):  # a key (os.environ["X"], row["count"]) is no value
            stack.append(n.value)
            continue
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute) \
                and n.func.attr in _TEXT_METHODS:
            return True
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "str":
            return True
        if isinstance(n, ast.Attribute) and n.attr == "text":
            return True
        if isinstance(n, ast.Name) and n.id in _TEXT_NAMES:
            return True
        stack.extend(ast.iter_child_nodes(n))
    return False


def test_no_module_but_the_reader_turns_text_into_numbers():
    src = Path(cw.__file__).parent
    found = []
    for path in sorted(src.rglob("*.py")):
        rel = path.relative_to(src).as_posix()
        if rel == "_base/numbers.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (isinstance(node, ast.Call) and node.args):
                continue
            f = node.func
            name = f.id if isinstance(f, ast.Name) else getattr(f, "attr", None)
            if name in _CONVERTERS and _text_like(node.args[0]):
                call = ast.unparse(node)
                if (rel, call) not in ALLOWED:
                    found.append(f"{rel}:{node.lineno}: {call}")
    assert found == [], "text read as a number outside cablewec._base.numbers:\n" + "\n".join(found)


def test_the_reader_uses_ascii_classes_only():
    """``\\d`` in a Python regex is any Unicode decimal digit: the reader's patterns say 0-9."""
    for pattern in (numbers._NUMBER, numbers._INTEGER):
        assert "\\d" not in pattern.pattern
        for ch in ("\u0661", "\uff11", "\U0001d7cf"):
            assert not pattern.fullmatch(ch)


def test_array_texts_go_through_the_reader():
    """numpy's own text conversion takes ``"1_0"`` and ``"１"``; arrays of texts given to the API
    are read by the one reader."""
    assert np.array(["1_0", "\uff11"]).astype(float).tolist() == [10.0, 1.0]  # numpy's
    with pytest.raises(CablewecError):
        cw.wec(CROSSED, np.array(["1_0", "0"]))
    assert cw.wec(CROSSED, np.array(["0.1", "0"])).value == cw.wec(CROSSED, [0.1, 0]).value


def test_the_command_lines_strict_options_keep_start_up_light():
    """The options' strict parsers (cli/common.py) read with cablewec._base.numbers, which imports
    ``re`` only: ``cablewec --help`` still loads no numpy (docs/startup.md)."""
    import subprocess
    import sys

    code = ("import sys, cablewec.cli\n"
            "print(sorted(m for m in ('numpy', 'cablewec._base.arguments') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
