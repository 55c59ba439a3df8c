"""analyses.grid and analyses.directions: hand-written cases, chunking, and every bad spec."""

import math

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.analyses.directions import sphere_directions, step_directions
from cablewec.analyses.grid import MAX_GRID_POINTS, parse_grid
from cablewec.model.robot import Robot


def _planar(plane="xy"):
    return Robot(model="planar", plane=plane, anchors=[[-1, -1], [1, -1], [1, 1], [-1, 1]],
                 attachments=[[0, 0]] * 4, t_min=1, t_max=10)


def _spatial():
    a = [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    return Robot(model="spatial", anchors=a, attachments=[[0, 0, 0]] * 8, t_min=1, t_max=10)


def test_planar_xz_hand_case():
    g = parse_grid(_planar("xz"), ["x=-1:1:3", "z=0:1:2"], "0.5,0.25,90")
    assert g.names == ("x", "z") and g.shape == (3, 2) and g.size == 6
    h = math.pi / 2
    expected = [[-1, 0, h], [-1, 1, h], [0, 0, h], [0, 1, h], [1, 0, h], [1, 1, h]]
    assert np.array_equal(g.poses(), np.array(expected))
    assert g.coordinates()["z"].tolist() == [0, 1, 0, 1, 0, 1]


def test_first_axis_varies_slowest_whatever_the_pose_order():
    g = parse_grid(_planar(), ["y=0:2:3", "x=5:6:2"])
    assert g.poses()[:, :2].tolist() == [[5, 0], [6, 0], [5, 1], [6, 1], [5, 2], [6, 2]]
    p = g.poses()  # entry (i, j) of a grid-shaped array belongs to y_i, x_j
    assert p[np.ravel_multi_index((2, 1), g.shape), :2].tolist() == [6, 2]


def test_angle_axes_are_degrees_and_base_fills_the_rest():
    g = parse_grid(_spatial(), ["rz=0:90:3", "x=-0.5:0.5:2"], "0.1,0.2,0.3,10,20,30")
    p = g.poses()
    assert p.shape == (6, 6)
    assert np.allclose(p[:, 5], np.radians([0, 0, 45, 45, 90, 90]))
    assert p[:, 0].tolist() == [-0.5, 0.5] * 3
    assert np.array_equal(p[:, 1:5], np.tile([0.2, 0.3, math.radians(10), math.radians(20)],
                                             (6, 1)))
    assert g.is_angle("rz") and not g.is_angle("x")
    d = g.to_dict()
    assert d["axes"]["rz"] == {"start": 0.0, "stop": 90.0, "count": 3, "unit": "deg"}
    assert d["shape"] == [3, 2] and d["points"] == 6
    assert d["base_pose"]["rx"] == pytest.approx(10)


def test_planar_angle_axis_and_array_base():
    base = np.array([0.3, -0.2, 0.1])
    g = parse_grid(_planar(), ["angle=-30:30:3"], base)
    assert np.allclose(g.poses(), [[0.3, -0.2, math.radians(a)] for a in (-30, 0, 30)])
    base[0] = 99.0  # the grid keeps its own copy
    assert g.poses()[0, 0] == 0.3


def test_ends_are_inclusive_and_exact():
    g = parse_grid(_planar(), ["x=-0.8:0.8:81"])
    ax = g.axes[0]
    assert ax[0] == -0.8 and ax[-1] == 0.8 and ax.size == 81
    assert np.allclose(np.diff(ax), 0.02)
    g1 = parse_grid(_planar(), ["x=0.5:0.5:1"])
    assert g1.poses().tolist() == [[0.5, 0.0, 0.0]]


def test_pose_chunks_equal_the_full_enumeration():
    rng = np.random.default_rng(7)
    g = parse_grid(_spatial(), ["x=-1:1:7", "z=0:1:5", "ry=-10:10:3"], "0,0.1,0")
    full = g.poses()
    assert full.shape == (105, 6)
    for _ in range(20):
        a, b = sorted(rng.integers(0, 106, size=2))
        assert np.array_equal(g.pose_chunk(a, b), full[a:b])
    with pytest.raises(IndexError):
        g.pose_chunk(0, 106)


@pytest.mark.parametrize("spec, match", [
    ("x=0:1:0", "positive integer"),
    ("x=0:1:-3", "positive integer"),
    ("x=0:1:2.5", "positive integer"),
    ("x=0:1:abc", "positive integer"),
    ("x=nan:1:3", "finite"),
    ("x=0:inf:3", "finite"),
    ("x=a:1:3", "not a number"),
    ("x=0:1", "AXIS=START:STOP:COUNT"),
    ("x0:1:3", "AXIS=START:STOP:COUNT"),
    ("=0:1:3", "AXIS=START:STOP:COUNT"),
    ("z=0:1:3", "axes: x, y, angle"),
    ("xx=0:1:3", "did you mean 'x'"),
    ("angel=0:1:3", "did you mean 'angle'"),
    ("x=0:1:1", "COUNT 1"),
    (f"x=0:1:{MAX_GRID_POINTS + 1}", "more than"),
])
def test_bad_specs_are_one_line_errors(spec, match):
    with pytest.raises(CablewecError, match=match) as e:
        parse_grid(_planar(), [spec])
    assert "\n" not in str(e.value) and "field 'grid'" in str(e.value)


def test_bad_grids():
    with pytest.raises(CablewecError, match="gridded twice"):
        parse_grid(_planar(), ["x=0:1:3", "X=0:1:4"])
    with pytest.raises(CablewecError, match="more than"):
        parse_grid(_spatial(), ["x=0:1:100000", "y=0:1:100000"])
    with pytest.raises(CablewecError, match="at least one"):
        parse_grid(_planar(), [])
    with pytest.raises(CablewecError, match="rx"):
        parse_grid(_planar(), ["rx=0:1:3"])
    with pytest.raises(CablewecError, match="field 'pose'"):
        parse_grid(_planar(), ["x=0:1:3"], "1,2,3,4")


def test_step_directions():
    assert step_directions(90).tolist() == [0.0, 90.0, 180.0, 270.0]
    assert step_directions(360).tolist() == [0.0]
    a = step_directions(0.1)
    assert a.size == 3600 and a[1] == 0.1 and a[-1] == pytest.approx(359.9, abs=1e-12)
    assert step_directions(1).tolist() == list(range(360))


@pytest.mark.parametrize("step", [0, -1, 7, 361, float("nan"), float("inf"), "x"])
def test_bad_steps(step):
    with pytest.raises(CablewecError, match="field 'step_deg'"):
        step_directions(step)


def test_sphere_directions_are_unit_even_and_deterministic():
    d = sphere_directions(500)
    assert d.shape == (500, 3)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-15)
    assert np.array_equal(d, sphere_directions(500))
    assert np.abs(d.mean(axis=0)).max() < 1e-2
    # even spread: every direction's nearest neighbour lies at a similar angle
    cos = np.clip(d @ d.T, -1, 1)
    np.fill_diagonal(cos, -1)
    nearest = np.arccos(cos.max(axis=1))
    assert nearest.max() / nearest.min() < 1.6
    # every spherical cap of half-angle 3 x the mean spacing holds a direction
    spacing = math.sqrt(4 * math.pi / 500)
    probes = np.random.default_rng(3).normal(size=(200, 3))
    probes /= np.linalg.norm(probes, axis=1, keepdims=True)
    assert np.arccos(np.clip(probes @ d.T, -1, 1)).min(axis=1).max() < 1.0 * spacing
    assert sphere_directions(1).shape == (1, 3)


@pytest.mark.parametrize("n", [0, -5, 1.5, True, "10", 10**8])
def test_bad_sphere_counts(n):
    with pytest.raises(CablewecError, match="field 'count'"):
        sphere_directions(n)
