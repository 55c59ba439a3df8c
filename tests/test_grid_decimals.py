"""Grid coordinates are the spec's exact decimals, rounded once: written texts read back to the
values computed with (issue 11: ``-0.93``, not ``-0.9299999999999999``)."""

from __future__ import annotations

import csv
from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cablewec.analyses.grid import axis_values, parse_grid
from cablewec.cli import main
from cablewec.model.robot import Robot

ROBOT = Robot(model="planar", plane="xy", anchors=[[-1, -1], [1, -1], [1, 1], [-1, 1]],
              attachments=[[0, 0]] * 4, t_min=0, t_max=1)
CROSSED = "examples/planar_crossed.toml"


def test_spec_gives_short_decimal_texts():
    g = parse_grid(ROBOT, ["x=-1:1:201", "y=0:0.3:4"])
    x, y = g.axes
    assert repr(float(x[7])) == "-0.93" and repr(float(x[100])) == "0.0"
    assert [repr(float(v)) for v in y] == ["0.0", "0.1", "0.2", "0.3"]
    assert all(len(repr(float(v))) <= 5 for v in x)  # every value: at most "-0.93"
    poses = g.pose_chunk(0, g.size)
    assert np.array_equal(np.unique(poses[:, 0]), x)  # computed with the same values


def _decimal(draw, digits: int) -> str:
    v = draw(st.integers(-10**6, 10**6))
    return str(Fraction(v, 10**digits)) if digits == 0 else f"{v / 10**digits:.{digits}f}"


@st.composite
def specs(draw):
    digits = draw(st.integers(0, 4))
    start, stop = _decimal(draw, digits), _decimal(draw, digits)
    count = draw(st.integers(2, 400))
    return start, stop, count


@settings(max_examples=200, deadline=None)
@given(specs())
def test_values_are_the_correctly_rounded_exact_ones(spec):
    start, stop, count = spec
    got = axis_values(start, stop, count)
    a, b = Fraction(start), Fraction(stop)
    i = np.random.default_rng(count).integers(0, count, 20).tolist() + [0, count - 1]
    for k in i:
        assert got[k] == float(a + (b - a) * Fraction(k, count - 1))
    assert got[0] == float(start) and got[-1] == float(stop)


def test_huge_and_tiny_ends_fall_back_to_fractions():
    v = axis_values("1e-30", "3e-30", 3)
    assert v.tolist() == [1e-30, 2e-30, 3e-30]
    v = axis_values("1e300", "-1e300", 5)
    assert v[2] == 0.0 and v[1] == 5e299
    assert axis_values(0.1, 0.3, 3)[1] == float((Fraction(0.1) + Fraction(0.3)) / 2)


def test_written_coordinates_read_back_to_the_computed_values(tmp_path, capsys):
    rng = np.random.default_rng(11)
    for trial in range(3):
        digits = int(rng.integers(1, 4))
        lo = round(float(rng.uniform(-0.9, 0)), digits)
        hi = round(float(rng.uniform(0.05, 0.9)), digits)
        n = int(rng.integers(3, 12))
        specs_ = [f"x={lo}:{hi}:{n}", f"y={-hi}:{-lo}:3"]
        out = tmp_path / f"m{trial}.csv"
        assert main(["map", CROSSED, *sum((["-g", s] for s in specs_), []),
                     "--out", str(out)]) == 0
        capsys.readouterr()
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
        from cablewec import load_robot

        g = parse_grid(load_robot(CROSSED), specs_)
        poses = g.poses()
        step = (Fraction(str(hi)) - Fraction(str(lo))) / (n - 1)
        for k, r in enumerate(rows):
            assert float(r["x"]) == poses[k, 0] and float(r["y"]) == poses[k, 1]
            exact = Fraction(str(lo)) + (k // 3) * step  # the spec's value, rounded once
            assert float(r["x"]) == float(exact)
            if exact.denominator in (1, 10, 100, 1000, 10000):  # a short decimal: its text
                assert r["x"] == repr(float(exact)) and len(r["x"]) <= digits + 6
