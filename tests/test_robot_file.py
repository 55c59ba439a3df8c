"""Robot files (io/robot_file.py): the shipped examples load, and every kind of bad file is refused
with ONE line that names the file, the field and what was expected."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.io.robot_file import load_robot, robot_from_dict
from tests.cases import EXAMPLES

PLANAR = """\
name = "test planar"
model = "planar"
plane = "xy"
gravity = 9.81

[platform]
mass = 0.0

[tension]
min = 5.0
max = 100.0

[[cable]]
anchor = [-1.0, -1.0]
attachment = [0.2, -0.1]

[[cable]]
anchor = [1.0, -1.0]
attachment = [-0.2, -0.1]

[[cable]]
anchor = [1.0, 1.0]
attachment = [-0.2, 0.1]
"""

SPATIAL = """\
model = "spatial"

[platform]
mass = 0.5

[tension]
min = 0.5
max = 10.0

[[cable]]
anchor = [-1.0, -1.0, -1.0]
attachment = [-0.2, -0.05, -0.1]

[[cable]]
anchor = [1.0, -1.0, -1.0]
attachment = [0.2, -0.05, -0.1]
"""


def _write(tmp_path, text: str | bytes, name: str = "robot.toml"):
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text, encoding="utf-8")
    return p


def _refused(tmp_path, text, *words):
    """Load ``text`` from a file; it must be refused with one line naming the file and ``words``."""
    p = _write(tmp_path, text)
    with pytest.raises(CablewecError) as ei:
        load_robot(p)
    msg = str(ei.value)
    assert "\n" not in msg, msg
    assert str(p) in msg, msg
    for w in words:
        assert w in msg, f"{w!r} not in {msg!r}"
    return msg


# -- good files ---------------------------------------------------------------------------------

@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.stem)
def test_every_example_loads(path):
    r = load_robot(path)
    raw = tomllib.loads(path.read_text())
    assert r.m == len(raw["cable"]) >= 2
    assert r.model == raw["model"]
    assert r.name == raw["name"]
    assert r.source == str(path)
    np.testing.assert_array_equal(r.anchors, [c["anchor"] for c in raw["cable"]])
    np.testing.assert_array_equal(r.attachments, [c["attachment"] for c in raw["cable"]])


def test_planar_file_values(tmp_path):
    r = load_robot(_write(tmp_path, PLANAR))
    assert (r.model, r.plane, r.n, r.m, r.name) == ("planar", "xy", 3, 3, "test planar")
    np.testing.assert_array_equal(r.t_min, [5.0] * 3)
    np.testing.assert_array_equal(r.t_max, [100.0] * 3)
    np.testing.assert_array_equal(r.anchors[2], [1.0, 1.0])
    np.testing.assert_array_equal(r.attachments[0], [0.2, -0.1])
    np.testing.assert_array_equal(r.external_wrench, [0.0, 0.0, 0.0])


def test_defaults_name_gravity_integers_and_per_cable_override(tmp_path):
    text = SPATIAL.replace("[[cable]]\nanchor = [1.0, -1.0, -1.0]",
                           "[[cable]]\ntension = [1, 3]\nanchor = [1, -1, -1]")
    text = text.replace("mass = 0.5", "mass = 0.5\nexternal_wrench = [1, 2, 3, 4, 5, 6]")
    r = load_robot(_write(tmp_path, text, "my_layout.toml"))
    assert r.name == "my_layout"  # default: the file's stem
    assert r.gravity == 9.81 and r.plane is None and r.mass == 0.5
    np.testing.assert_array_equal(r.t_min, [0.5, 1.0])
    np.testing.assert_array_equal(r.t_max, [10.0, 3.0])
    np.testing.assert_array_equal(r.anchors[1], [1.0, -1.0, -1.0])
    np.testing.assert_array_equal(r.external_wrench, [1, 2, 3, 4, 5, 6])


def test_per_cable_tension_without_table(tmp_path):
    text = PLANAR.replace("[tension]\nmin = 5.0\nmax = 100.0\n", "")
    text = text.replace("attachment = [0.2, -0.1]", "attachment = [0.2, -0.1]\ntension = [0, 1]")
    _refused(tmp_path, text, "cable[2].tension", "no tension bounds")
    text = text.replace("attachment = [-0.2, -0.1]", "attachment = [-0.2, -0.1]\ntension = [0, 2]")
    text = text.replace("attachment = [-0.2, 0.1]", "attachment = [-0.2, 0.1]\ntension = [0, 3]")
    r = load_robot(_write(tmp_path, text))
    np.testing.assert_array_equal(r.t_max, [1, 2, 3])


def test_robot_from_dict_matches_load(tmp_path):
    p = _write(tmp_path, PLANAR)
    a = load_robot(p)
    b = robot_from_dict(tomllib.loads(PLANAR), source=str(p))
    assert a.to_dict() == b.to_dict()


# -- bad files ----------------------------------------------------------------------------------

BAD = [
    # (id, text, words that the one-line message must contain)
    ("unknown top key", PLANAR.replace("gravity =", "gravty ="),
     ["gravty", "did you mean 'gravity'"]),
    ("unknown platform key", PLANAR.replace("mass = 0.0", "mas = 0.0"),
     ["platform.mas", "did you mean 'mass'"]),
    ("unknown cable key", PLANAR.replace("attachment = [0.2, -0.1]", "atachment = [0.2, -0.1]"),
     ["cable[1].atachment", "did you mean 'attachment'"]),
    ("unknown tension key", PLANAR.replace("min = 5.0", "minimum = 5.0"),
     ["tension.minimum", "did you mean 'min'"]),
    ("unknown key no match", PLANAR.replace("mass = 0.0", "zzzz = 0.0"),
     ["zzzz", "valid keys", "mass", "external_wrench"]),
    ("missing model", PLANAR.replace('model = "planar"\n', ""), ["'model'", "missing"]),
    ("missing anchor", PLANAR.replace("anchor = [1.0, 1.0]\n", ""), ["cable[3].anchor", "missing"]),
    ("missing tension max", PLANAR.replace("max = 100.0\n", ""), ["tension.max", "missing"]),
    ("no cables", PLANAR.split("[[cable]]")[0], ["'cable'", "[[cable]]"]),
    ("single [cable] table", PLANAR.split("[[cable]]\nanchor = [1.0, -1.0]")[0]
     .replace("[[cable]]", "[cable]"), ["'cable'", "[[cable]]"]),
    ("one cable", PLANAR.split("[[cable]]\nanchor = [1.0, -1.0]")[0],
     ["'cable'", "at least 2 cables", "got 1"]),
    ("planar 3-vector", PLANAR.replace("anchor = [1.0, 1.0]", "anchor = [1.0, 1.0, 0.0]"),
     ["cable[3].anchor", "expected 2 numbers", "planar", "got 3"]),
    ("planar 1-vector", PLANAR.replace("attachment = [-0.2, 0.1]", "attachment = [0.1]"),
     ["cable[3].attachment", "expected 2 numbers", "got 1"]),
    ("spatial 2-vector", SPATIAL.replace("attachment = [0.2, -0.05, -0.1]",
                                         "attachment = [0.2, -0.05]"),
     ["cable[2].attachment", "expected 3 numbers", "spatial", "got 2"]),
    ("external wrench length", PLANAR.replace("mass = 0.0", "mass = 0.0\nexternal_wrench = [1, 2]"),
     ["platform.external_wrench", "expected 3 numbers", "got 2"]),
    ("spatial external wrench length", SPATIAL.replace("mass = 0.5",
                                                       "mass = 0.5\nexternal_wrench = [1, 2, 3]"),
     ["platform.external_wrench", "expected 6 numbers", "got 3"]),
    ("per-cable tension length", PLANAR.replace("attachment = [0.2, -0.1]",
                                                "attachment = [0.2, -0.1]\ntension = [1]"),
     ["cable[1].tension", "expected 2 numbers"]),
    ("nan anchor", PLANAR.replace("anchor = [1.0, 1.0]", "anchor = [nan, 1.0]"),
     ["cable[3].anchor", "finite"]),
    ("inf attachment", PLANAR.replace("attachment = [0.2, -0.1]", "attachment = [inf, -0.1]"),
     ["cable[1].attachment", "finite"]),
    ("-inf external wrench", PLANAR.replace("mass = 0.0",
                                            "mass = 0.0\nexternal_wrench = [0, -inf, 0]"),
     ["platform.external_wrench", "finite"]),
    ("nan mass", PLANAR.replace("mass = 0.0", "mass = nan"), ["platform.mass", "finite"]),
    ("inf gravity", PLANAR.replace("gravity = 9.81", "gravity = inf"), ["gravity", "finite"]),
    ("inf tension max", PLANAR.replace("max = 100.0", "max = inf"), ["tension.max", "finite"]),
    ("nan tension min", PLANAR.replace("min = 5.0", "min = nan"), ["tension.min", "finite"]),
    ("inf per-cable tension", PLANAR.replace("attachment = [0.2, -0.1]",
                                             "attachment = [0.2, -0.1]\ntension = [1, inf]"),
     ["cable[1].tension", "finite"]),
    ("tension min > max", PLANAR.replace("min = 5.0", "min = 500.0"),
     ["'tension'", "min 500.0 > max 100.0"]),
    ("negative tension min", PLANAR.replace("min = 5.0", "min = -5.0"),
     ["tension.min", ">= 0", "-5.0"]),
    ("per-cable min > max", PLANAR.replace("attachment = [-0.2, 0.1]",
                                           "attachment = [-0.2, 0.1]\ntension = [10, 5]"),
     ["cable[3].tension", "min 10.0 > max 5.0"]),
    ("per-cable negative min", PLANAR.replace("attachment = [-0.2, 0.1]",
                                              "attachment = [-0.2, 0.1]\ntension = [-1, 5]"),
     ["cable[3].tension", ">= 0"]),
    ("negative mass", PLANAR.replace("mass = 0.0", "mass = -1.0"), ["platform.mass", ">= 0"]),
    ("negative gravity", PLANAR.replace("gravity = 9.81", "gravity = -9.81"), ["gravity", ">= 0"]),
    ("string number", PLANAR.replace("mass = 0.0", 'mass = "heavy"'),
     ["platform.mass", "expected a number", "heavy"]),
    ("quoted number", PLANAR.replace("max = 100.0", 'max = "100"'),
     ["tension.max", "expected a number"]),
    ("boolean number", PLANAR.replace("mass = 0.0", "mass = true"),
     ["platform.mass", "expected a number"]),
    ("boolean in vector", PLANAR.replace("anchor = [1.0, 1.0]", "anchor = [true, 1.0]"),
     ["cable[3].anchor[1]", "expected a number"]),
    ("string in vector", PLANAR.replace("anchor = [1.0, 1.0]", 'anchor = [1.0, "1"]'),
     ["cable[3].anchor[2]", "expected a number"]),
    ("date as number", PLANAR.replace("mass = 0.0", "mass = 1979-05-27"),
     ["platform.mass", "expected a number"]),
    ("scalar for vector", PLANAR.replace("anchor = [1.0, 1.0]", "anchor = 1.0"),
     ["cable[3].anchor", "expected a list of numbers"]),
    ("number for name", PLANAR.replace('name = "test planar"', "name = 3"),
     ["'name'", "expected text"]),
    ("platform not a table", PLANAR.replace("[platform]\nmass = 0.0", "platform = 3"),
     ["'platform'", "expected a table"]),
    ("bad model", PLANAR.replace('model = "planar"', 'model = "planer"'),
     ["'model'", "'planar' or 'spatial'", "planer"]),
    ("model wrong type", PLANAR.replace('model = "planar"', "model = 3"), ["'model'"]),
    ("bad plane", PLANAR.replace('plane = "xy"', 'plane = "zx"'),
     ["'plane'", "'xz' or 'yz'", "zx"]),
    ("planar without plane", PLANAR.replace('plane = "xy"\n', ""),
     ["'plane'", "planar robot needs plane"]),
    ("spatial with plane", SPATIAL.replace('model = "spatial"', 'model = "spatial"\nplane = "xy"'),
     ["'plane'", "only planar robots have a plane"]),
]


@pytest.mark.parametrize("text, words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_file_one_line(tmp_path, text, words):
    msg = _refused(tmp_path, text, *words)
    assert "field '" in msg


@pytest.mark.parametrize("data, words", [
    (b'model = "planar"\n\xff\xfe = 1\n', ["not UTF-8"]),
    ('model = "planar"\nplane = "xy\n', ["not valid TOML", "line 2"]),  # unterminated string
    ('[[cable]]\nanchor = [1.0,\n', ["not valid TOML"]),  # truncated
    ('model = "planar"\nmodel = "spatial"\n', ["not valid TOML"]),  # duplicate key
    ("", ["'model'", "missing"]),  # empty file
], ids=["non-utf8", "unterminated", "truncated", "duplicate-key", "empty"])
def test_unreadable_content(tmp_path, data, words):
    _refused(tmp_path, data, *words)


def test_long_offending_value_is_cut(tmp_path):
    msg = _refused(tmp_path, PLANAR.replace("mass = 0.0", f"mass = \"{'x' * 500}\""),
                   "platform.mass", "...")
    assert len(msg) < len(str(tmp_path)) + 150


def test_truncated_real_example(tmp_path):
    """The first half of a shipped example: invalid TOML or incomplete robot, never a traceback."""
    text = (EXAMPLES / "spatial_8.toml").read_text()
    for cut in (40, len(text) // 3, len(text) // 2, len(text) - 30):
        p = _write(tmp_path, text[:cut], f"cut{cut}.toml")
        with pytest.raises(CablewecError) as ei:
            load_robot(p)
        assert "\n" not in str(ei.value) and str(p) in str(ei.value)


def test_missing_file_and_directory(tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(CablewecError, match="no such file") as ei:
        load_robot(missing)
    assert str(missing) in str(ei.value)
    with pytest.raises(CablewecError, match="directory") as ei:
        load_robot(tmp_path)
    assert str(tmp_path) in str(ei.value)


def test_robot_from_dict_names_source():
    with pytest.raises(CablewecError, match=r"^mem: field 'model'"):
        robot_from_dict({"cable": []}, source="mem")
