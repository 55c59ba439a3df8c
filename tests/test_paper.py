"""``cablewec paper`` on a coarse grid: every figure and its data, the index page, and the
numbers behind the paper's statements against independent computations (``tests/oracles.py``:
the WEC at P, the workspaces point for point, the maps' maxima). The checks of sections 3.1 and
3.2 must be decided (a number compared, not only reported) and hold; planted errors (a WEC off by
1 %, undecided checks) fail the same assertions."""

import contextlib
import io
import json

import numpy as np
import pytest

from cablewec import load_robot
from cablewec.cli import main
from cablewec.io.output import read_table
from cablewec.paper import CAPTIONS, FIGURE_KEYS, FIGURES
from tests.cases import EXAMPLES
from tests.oracles import eq9_wec, force_wec, independent_W, positive_self_stress, query_W

EXPECTED = ("3a", "3b", "3c", "3d", "4a", "4b", "4c", "4d", "6a", "6b", "6c", "6d", "8a", "8b",
            "8c")


#: The figures whose checks compare numbers (each decided, True or False); the others report.
DECIDED = ("3a", "3b", "3c", "3d", "4d", "6a", "6b", "6c", "6d")
#: ... and those whose statements the regenerated data must confirm.
HOLD = ("3a", "3b", "3c", "3d", "6a", "6b", "6c", "6d")
P = np.array([-0.2, 0.2, 0.0])  # the point P of sections 3.1 and 3.2


def _paper(out, *args):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["paper", "--out", str(out), "--json", "--no-progress", *args])
    assert rc == 0
    return json.loads(buf.getvalue())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return out, _paper(out, "--grid", "21", "--spatial-grid", "11")


def test_figure_list_covers_section_3():
    assert FIGURE_KEYS == EXPECTED
    assert {f.key[0] for f in FIGURES} == set(CAPTIONS)


def test_every_figure_png_and_csv_and_index(run):
    out, d = run
    assert [f["key"] for f in d["figures"]] == list(EXPECTED)
    for f in d["figures"]:
        png = out / f["png"]
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert f["data"] and all((out / c).is_file() for c in f["data"])
        assert f["caption"] and f["command"].startswith("cablewec ")
    index = (out / "index.md").read_text()
    for key in EXPECTED:
        assert f"![Fig. {key}](fig{key}.png)" in index
    for caption in CAPTIONS.values():
        assert caption in index
    assert_index_lists_the_checks(out, d)


def assert_index_lists_the_checks(out, d):
    """index.md states every check's numbers (its ``found`` text) with the verdict the JSON
    gives, and its disagreement section lists exactly the checks that fail."""
    index = (out / "index.md").read_text()
    mark = {True: "agrees", False: "**disagrees**", None: "reported"}
    for f in d["figures"]:
        for c in f["checks"]:
            assert f"- {c['claim']}: {c['found']} ({mark[c['agrees']]})" in index, f["key"]
    section = index.split("## Where the regenerated figures disagree with the paper's text")[1]
    section = section.split("\n## ")[0]
    listed = [line for line in section.splitlines() if line.startswith("- ")]
    if d["disagreements"]:
        assert listed == [f"- Fig. {x['figure']}: *{x['claim']}* -- {x['found']}"
                          for x in d["disagreements"]]
    else:
        assert listed == ["- none: every checked statement holds."]


def assert_statements_decided(d, decided=DECIDED, hold=HOLD):
    """The checks of ``decided`` compare numbers (True or False, never only reported), those of
    ``hold`` all hold, and the JSON's disagreements are exactly the checks that fail."""
    checks = {f["key"]: f["checks"] for f in d["figures"]}
    for key in decided:
        assert checks[key] and all(c["agrees"] in (True, False) for c in checks[key]), key
    for key in hold:
        assert all(c["agrees"] is True for c in checks[key]), (key, checks[key])
    listed = [(x["figure"], x["claim"]) for x in d["disagreements"]]
    assert listed == [(k, c["claim"]) for k, cs in checks.items() for c in cs
                      if c["agrees"] is False]


def test_paper_statements_hold_on_the_coarse_grid(run):
    _, d = run
    assert_statements_decided(d)
    # the one statement the data contradict: (c) and (d) rank the SEW points alike
    assert [x["figure"] for x in d["disagreements"]] == ["4d"]


def assert_fig3_against_oracles(out, d):
    """Fig. 3a's WEC at P and SEW areas, Fig. 3b's SEW point for point and its maximum, from
    the oracles: ``force_wec`` (an independent W and LP) and wrench closure of the oracle's S
    (``positive_self_stress``); and the 3a check's verdict follows from those areas."""
    nums = {f["key"]: f["numbers"] for f in d["figures"]}
    t = read_table(out / "fig3b.csv")
    areas = {}
    for i, name, short in ((1, "planar_straight", "straight"), (2, "planar_crossed", "crossed")):
        robot = load_robot(EXAMPLES / f"{name}.toml")
        assert nums["3a"][f"wec_x_at_P_{name}"] == pytest.approx(
            force_wec(robot, P, [1.0, 0.0]), rel=1e-9)
        rows = t["robot"] == i
        xs, ys = t["x"][rows], t["y"][rows]
        inside = t["in_workspace"][rows] == "true"
        want = []
        for x, y in zip(xs, ys, strict=True):
            W = query_W(robot, np.array([x, y, 0.0]))
            want.append(W is not None and positive_self_stress(W[:, :-1]))
        np.testing.assert_array_equal(inside, want, err_msg=name)
        cell = np.diff(np.unique(xs))[0] * np.diff(np.unique(ys))[0]
        areas[name] = inside.sum() * cell
        assert nums["3a"][f"sew_area_{name}"] == pytest.approx(areas[name], rel=1e-12)
        v = np.where(inside, t["wec"][rows], np.nan)
        k = int(np.nanargmax(v))
        assert nums["3b"][short]["wec_max"] == pytest.approx(v[k], rel=1e-12)
        assert v[k] == pytest.approx(force_wec(robot, np.array([xs[k], ys[k], 0.0]),
                                               [1.0, 0.0]), rel=1e-9)
    (check,) = next(f for f in d["figures"] if f["key"] == "3a")["checks"]
    assert check["agrees"] == bool(areas["planar_crossed"] > areas["planar_straight"])


def test_fig3_numbers_against_independent_lps(run):
    assert_fig3_against_oracles(*run)


def test_planted_errors_fail_the_paper_assertions(tmp_path, monkeypatch):
    """The assertions above can fail: with the WEC at P off by 1 % the oracle disagrees; with
    every check left undecided (numbers only) the statements are not decided. (The shipped run
    passes them: the tests above.)"""
    import dataclasses

    import cablewec.paper as paper

    real = paper.wec

    def off(*a, **k):
        x = real(*a, **k)
        return dataclasses.replace(x, value=x.value * 1.01) if x.value is not None else x

    monkeypatch.setattr(paper, "wec", off)
    d = _paper(tmp_path / "off", "--grid", "5", "--only", "3")
    with pytest.raises(AssertionError):
        assert_fig3_against_oracles(tmp_path / "off", d)
    monkeypatch.setattr(paper, "wec", real)
    check = paper.Check
    monkeypatch.setattr(paper, "Check", lambda claim, found, agrees: check(claim, found, None))
    d = _paper(tmp_path / "undecided", "--grid", "5", "--only", "3")
    with pytest.raises(AssertionError):
        assert_statements_decided(d, decided=("3a", "3b", "3c", "3d"), hold=())


def test_fig6_data_against_independent_eq9(run):
    out, d = run
    robot = load_robot(EXAMPLES / "suspended_2.toml")
    t = read_table(out / "fig6a.csv")
    inside = t["in_workspace"] == "true"
    assert inside.sum() > 3 and np.all(t["x"][inside] == 0.0)  # the SFW is the axis x = 0
    for x, z, v in zip(t["x"][inside], t["z"][inside], t["wec"][inside], strict=True):
        W = independent_W(robot, np.array([x, z, 0.0]))
        want = eq9_wec(W[:, :-1], W[:, -1], robot.t_min, robot.t_max)
        assert want is not None and v == pytest.approx(want, rel=1e-9, abs=1e-9)
    # Eq. 9 at P, each topology
    for key, name in zip(("6a", "6b", "6c", "6d"), ("suspended_2", "suspended_3a",
                                                    "suspended_3b", "suspended_4"), strict=True):
        nums = next(f for f in d["figures"] if f["key"] == key)["numbers"]
        want = force_wec(load_robot(EXAMPLES / f"{name}.toml"), P, [1.0, 0.0], bound_o=(0.0, 5.0))
        if want is None:
            assert nums["status_at_P"] == "infeasible", key
        else:
            assert nums["wec_at_P"] == pytest.approx(want, rel=1e-9, abs=1e-9), key
    # exactly one point with a positive WEC: the pose where both cables aim at the centre
    assert np.sum(t["wec"][inside] > 1e-6) == 1
    nums = next(f for f in d["figures"] if f["key"] == "6d")["numbers"]
    assert nums["map"]["workspace_size"] > next(
        f for f in d["figures"] if f["key"] == "6b")["numbers"]["map"]["workspace_size"]


def test_fig3d_csv_matches_the_table(run):
    out, d = run
    t = read_table(out / "fig3d.csv")
    nums = next(f for f in d["figures"] if f["key"] == "3d")["numbers"]
    for i, name in ((1, "straight"), (2, "crossed")):
        v = t["wec"][(t["robot"] == i) & np.isfinite(t["wec"])]
        assert v.max() == pytest.approx(nums[name]["wec_max"])
    assert nums["crossed"]["wec_max"] > 2 * nums["straight"]["wec_max"]


def test_bad_output_directory(capsys, tmp_path):
    rc = main(["paper", "--out", str(tmp_path / "no" / "such"), "--grid", "5"])
    err = capsys.readouterr().err
    assert rc == 2 and "does not exist" in err and err.count("\n") == 1
    rc = main(["paper", "--out", str(tmp_path / "x"), "--only", "5"])
    err = capsys.readouterr().err
    assert rc == 2 and "figure group" in err


def test_index_commands_run_as_written(run, tmp_path, monkeypatch, capsys):
    """Every command index.md lists runs from the repository's root as written (each writes the
    figure its -o names; here redirected into a temporary directory)."""
    import shlex

    out, d = run
    index = (out / "index.md").read_text()
    monkeypatch.chdir(EXAMPLES.parent)
    seen = 0
    for f in d["figures"]:
        for cmd in f["command"].split("; "):
            assert f"    {cmd}" in index
            argv = shlex.split(cmd)
            assert argv[0] == "cablewec" and "-o" in argv
            k = argv.index("-o") + 1
            target = tmp_path / argv[k]
            argv[k] = str(target)
            rc = main(argv[1:] + ["--no-progress"])
            err = capsys.readouterr().err
            assert rc == 0 and err == "", (cmd, err)
            assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", cmd
            seen += 1
    assert seen >= len(EXPECTED)
