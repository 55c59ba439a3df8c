"""Figures run headless (Agg), return their axes and draw what they claim."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from cablewec import CablewecError, load_robot, make_query  # noqa: E402
from cablewec.analyses.compare import compare, workspace_map  # noqa: E402
from cablewec.analyses.grid import parse_grid  # noqa: E402
from cablewec.analyses.indices import index_maps  # noqa: E402
from cablewec.analyses.sweep import wec_sweep  # noqa: E402
from cablewec.analyses.workspace import workspace  # noqa: E402
from cablewec.plots import save_figure  # noqa: E402
from cablewec.plots.indices import plot_index_map  # noqa: E402
from cablewec.plots.maps import nice_levels, plot_comparison, plot_map  # noqa: E402
from cablewec.plots.point import plot_point  # noqa: E402
from cablewec.plots.polar import plot_polar  # noqa: E402
from cablewec.plots.robot_sketch import draw_robot, hull_edges, platform_outline  # noqa: E402
from tests.cases import EXAMPLES  # noqa: E402
from tests.oracles import force_wec, independent_W  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _load(name):
    return load_robot(EXAMPLES / f"{name}.toml")


def _texts(ax):
    return [t.get_text() for t in ax.texts]


def test_platform_outline_and_hull_edges():
    ring = platform_outline(_load("suspended_2"), [0.0, 0.0, 0.0])
    # attached at the top only; the reflection restores the 0.4 x 0.2 rectangle
    assert np.allclose(ring[0], ring[-1])
    assert np.ptp(ring[:, 0]) == pytest.approx(0.4) and np.ptp(ring[:, 1]) == pytest.approx(0.2)
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    assert len(hull_edges(cube)) == 12  # no face diagonals


def test_draw_robot_planar_and_spatial():
    ax = draw_robot(_load("planar_crossed"), [-0.2, 0.2, 0.0])
    assert len(ax.lines) >= 4 + 1  # cables + platform (+ frame)
    ax3 = draw_robot(_load("spatial_8"))
    assert ax3.name == "3d" and len(ax3.lines) >= 12 + 8


def assert_point_figure_planar_force(ax, robot, pose):
    """The WEC the point figure shows and labels equals an independent one (``force_wec``: the
    oracle's W and LP), its tensions are within bounds and exert exactly that force along +x on
    the oracle's W, and the arrows are drawn to that scale."""
    shown = ax.cablewec_result
    want = force_wec(robot, pose, [1.0, 0.0])
    assert shown.value == pytest.approx(want, rel=1e-9)
    assert f"{want:.4g} N" in _texts(ax)
    W = independent_W(robot, pose)
    tau = np.asarray(shown.tensions)
    assert np.all(tau >= robot.t_min - 1e-9) and np.all(tau <= robot.t_max + 1e-9)
    np.testing.assert_allclose(W[:, :-1] @ tau + W[:, -1], [want, 0.0, 0.0], atol=1e-9)
    from matplotlib.patches import FancyArrow

    arrows = [p for p in ax.patches if isinstance(p, FancyArrow)]
    assert len(arrows) >= robot.m + 1  # one per cable, plus the WEC
    # the tension arrows are to scale: the longest is the largest tension
    assert ax.cablewec_scale * max(max(tau), want) == pytest.approx(0.35 * 2.0)


def test_point_figure_planar_force_with_value_and_tension_arrows():
    robot = _load("planar_crossed")
    pose = np.array([-0.2, 0.2, 0.0])
    q = make_query(robot, direction="+x")
    ax = plot_point(robot, pose, q, outlines=[np.array([[0, 0], [1, 0], [1, 1], [0, 0]])])
    assert_point_figure_planar_force(ax, robot, pose)


def test_point_figure_planted_wrong_wec_fails(monkeypatch):
    """The check above can fail: a WEC 1e-6 off (what ``plot_point`` computes and shows) does."""
    import dataclasses

    import cablewec.plots.point as point

    real = point.wec
    monkeypatch.setattr(point, "wec", lambda *a, **k: dataclasses.replace(
        real(*a, **k), value=real(*a, **k).value * (1 + 1e-6)))
    robot = _load("planar_crossed")
    pose = np.array([-0.2, 0.2, 0.0])
    ax = plot_point(robot, pose, make_query(robot, direction="+x"))
    with pytest.raises(AssertionError):
        assert_point_figure_planar_force(ax, robot, pose)


def test_point_figure_torque_gravity_infeasible_and_spatial():
    crossed = _load("planar_crossed")
    ax = plot_point(crossed, np.array([-0.2, 0.2, 0.0]), make_query(crossed, objective="torque"))
    assert any(t.endswith(r"N$\cdot$m") for t in _texts(ax))  # N·m as mathtext
    sus = _load("suspended_4")
    q9 = make_query(sus, direction="+x", bound={"f_o": (0, 5)})
    ax = plot_point(sus, np.array([-0.2, 0.2, 0.0]), q9)
    assert ax.cablewec_result.status.value == "optimal"
    # infeasible: just under the anchors' line the cables would need far more than 100 N
    s3 = _load("suspended_3a")
    ax = plot_point(s3, np.array([0.0, 0.85, 0.0]), make_query(s3, direction="+x",
                                                              bound={"f_o": (0, 5)}))
    assert ax.cablewec_result.value is None
    assert any("infeasible" in t for t in _texts(ax))
    r8 = _load("spatial_8")
    ax3 = plot_point(r8, np.array([0.2, 0.4, 0, 0, 0, 0]), make_query(r8, direction="rz:-90"))
    assert ax3.name == "3d" and ax3.cablewec_result.value > 0


def test_map_and_comparison_share_levels():
    rs = [_load("planar_straight"), _load("planar_crossed")]
    comp = compare(rs, query={"direction": "+y"}, count=21)
    axes = plot_comparison(comp)
    assert len(axes) == 2
    levels = [tuple(c.levels) for a in axes for c in a.collections
              if hasattr(c, "levels")]
    assert len(levels) == 2 and levels[0] == levels[1]
    lo, hi = comp.value_range()
    assert all(lo <= lv <= hi for lv in levels[0])


def test_map_spatial_slices_3d_and_panels():
    r8 = _load("spatial_8")
    g = parse_grid(r8, ["x=-0.8:0.8:9", "y=-0.8:0.8:9", "z=-0.4:0.4:2"])
    wm = workspace_map(r8, make_query(r8, direction="+z"), workspace(r8, g))
    ax = plot_map(wm)
    assert ax.name == "3d"
    axs = plot_map(wm, style="panels")
    assert len(axs) == 2 and "z = 0.4" in axs[1].get_title()
    with pytest.raises(CablewecError):
        plot_map(wm, style="cubes")


def test_polar_marks_extremes_of_the_sweep():
    robot = _load("planar_crossed")
    sw = wec_sweep(robot, np.array([-0.3, -0.3, 0.0]), make_query(robot), step_deg=5)
    ax = plot_polar(sw)
    v = sw.values
    assert ax.cablewec_extremes["max"][0] == pytest.approx(np.nanmax(v))
    assert ax.cablewec_extremes["min"][0] == pytest.approx(np.nanmin(v))
    assert any(t.startswith("min ") for t in _texts(ax))
    r8 = _load("spatial_8")
    sw3 = wec_sweep(r8, np.array([0.2, 0.4, 0, 0, 0, 0]), make_query(r8), count=60)
    ax3 = plot_polar(sw3)
    assert ax3.name == "3d" and ax3.cablewec_extremes["min"][0] == pytest.approx(
        np.nanmin(sw3.values))


def test_index_maps_figure():
    robot = _load("planar_crossed")
    g = parse_grid(robot, ["x=-0.8:0.8:9", "y=-0.8:0.8:9"])
    im = index_maps(robot, workspace(robot, g), method="sweep", step=10)
    for which in ("min", "max", "isotropy", "tf"):
        ax = plot_index_map(im, which, robot=robot)
        assert ax.get_title()
    with pytest.raises(CablewecError, match="index must be"):
        plot_index_map(im, "mean")


def test_nice_levels():
    lv = nice_levels(3.2, 181.0)
    assert np.all(np.diff(lv) > 0) and lv[0] > 3.2 and lv[-1] < 181.0 and len(lv) >= 5
    assert nice_levels(np.nan, 1.0).size == 0


def test_save_figure_formats_atomic_and_deterministic(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    png = save_figure(fig, tmp_path / "a.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg1 = save_figure(fig, tmp_path / "a.svg").read_bytes()
    svg2 = save_figure(fig, tmp_path / "b.svg").read_bytes()
    assert svg1 == svg2 and b"<svg" in svg1
    with pytest.raises(CablewecError, match="unknown figure format"):
        save_figure(fig, tmp_path / "a.jpg")
    with pytest.raises(CablewecError, match="does not exist"):
        save_figure(fig, tmp_path / "nope" / "a.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "a.svg", "b.svg"]
