"""The Python API (cablewec.api): the README's Python section runs; each function agrees with the
lower-level functions it reads like and with an independent HiGHS LP (tests/oracles.py); angles
follow one rule; results convert to xarray / pandas and draw the CLI's figures headless."""

import json
import math
import re
import shutil
import subprocess
import sys
import warnings

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import cablewec as cw  # noqa: E402
from cablewec.analyses.compare import compare as compare_robots  # noqa: E402
from cablewec.analyses.grid import parse_grid  # noqa: E402
from cablewec.analyses.sweep import wec_sweep  # noqa: E402
from cablewec.analyses.wec_map import wec_map  # noqa: E402
from cablewec.analyses.workspace import workspace as workspace_of  # noqa: E402
from cablewec.cli import main  # noqa: E402
from cablewec.evaluation.evaluate import wec as wec_at  # noqa: E402
from cablewec.plots import save_figure  # noqa: E402
from cablewec.plots.maps import plot_map  # noqa: E402
from tests.cases import (  # noqa: E402
    EXAMPLES,
    ROOT,
    planar_robot,  # noqa: E402
)
from tests.oracles import close, force_wec, independent_W, primal_wec, statically_feasible  # noqa: E402

CROSSED = str(EXAMPLES / "planar_crossed.toml")
S4 = str(EXAMPLES / "suspended_4.toml")
SPATIAL = str(EXAMPLES / "spatial_8.toml")


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


#: The pages whose Python blocks are run, in this order, in one namespace.
PYTHON_PAGES = ("README.md", "docs/python.md")


def _readme_python_blocks() -> list[tuple[str, str]]:
    """Every ``python`` block of the README and of docs/python.md: (page, code)."""
    return [(page, code) for page in PYTHON_PAGES
            for code in re.findall(r"```python\n(.*?)```", (ROOT / page).read_text(), flags=re.S)]


def test_readme_python_section_runs(tmp_path, monkeypatch):
    blocks = _readme_python_blocks()
    assert {page for page, _ in blocks} == set(PYTHON_PAGES)
    assert len(blocks) >= 4  # a map, a sweep, a comparison, a search
    shutil.copytree(EXAMPLES, tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("error", cw.CablewecWarning)
        for page, code in blocks:
            exec(compile(code, page, "exec"), scope)  # noqa: S102
    assert scope["res"].status.value == "optimal"
    assert scope["ds"].wec.dims == ("x", "y")
    assert scope["c"].to_pandas(table=True).shape[0] == 4
    assert scope["best"].best_check.verdict == "pass"
    assert cw.load_robot(tmp_path / "best_planar.toml").anchors.tolist() == \
        scope["best"].best.anchors.tolist()
    for png in ("crossed_map.png", "polar.png", "fig6.png"):
        assert (tmp_path / png).stat().st_size > 1000


# -- each function against the lower-level one and an independent LP ---------------------------
def test_wec_matches_lower_level_and_independent_lp():
    rng = np.random.default_rng(11)
    robot = planar_robot(rng, 4)
    for _ in range(5):
        pose_deg = np.array([*rng.uniform(-0.2, 0.2, 2), rng.uniform(-20, 20)])
        pose_rad = np.array([*pose_deg[:2], math.radians(pose_deg[2])])
        a = rng.uniform(0, 2 * np.pi)
        d = np.array([math.cos(a), math.sin(a)])
        res = cw.wec(robot, pose_deg, direction=d)
        low = wec_at(robot, pose_rad, cw.make_query(robot, direction=d))
        assert res.status == low.status and res.to_dict() == low.to_dict()
        ref = force_wec(robot, pose_rad, d)
        assert (ref is None) == (res.value is None)
        if ref is not None:
            assert close(res.value, ref)
        # the same with the reference solver and the query as a Query
        assert cw.wec(robot, pose_deg, cw.make_query(robot, direction=d),
                      solver="highs").status == res.status


def test_wec_bound_and_text_options_match_eq9():
    """The paper's Eq. 9 by keywords (mapping or the CLI's texts) = the independent LP."""
    robot = cw.load_robot(S4)
    pose = [-0.2, 0.2]
    a = cw.wec(robot, pose, bound={"f_o": (0, 5)})
    b = cw.wec(S4, "-0.2,0.2", bound=["f_o=0:5"])
    W = independent_W(robot, np.array([-0.2, 0.2, 0.0]))
    ref = primal_wec(W[:, :-1], W[:, -1], [1.0], robot.t_min, robot.t_max,
                     fix=[([0.0, 0.0, 1.0], 0.0)], bound=[([0.0, 1.0, 0.0], 0.0, 5.0)])
    assert a.value == b.value and close(a.value, ref)
    t = cw.wec(robot, pose, bound={"f_o": "0:5"}, tension="5:80")
    assert np.all(t.tensions <= 80 + 1e-9)


def test_map_matches_wec_map_and_independent_lp():
    robot = cw.load_robot(CROSSED)
    m = cw.map(robot, {"x": (-0.8, 0.8, 9), "y": (-0.6, 0.6, 7)}, direction="+y",
               pose=[0, 0, 10])
    q = cw.make_query(robot, direction="+y")
    low = wec_map(robot, parse_grid(robot, ["x=-0.8:0.8:9", "y=-0.6:0.6:7"], "0,0,10"), q)
    np.testing.assert_array_equal(m.values, low.values)
    np.testing.assert_array_equal(m.status_labels, low.status_labels)
    assert m.values.shape == (9, 7) and m.workspace.kind == "grid"
    for i, j in [(0, 0), (4, 3), (8, 6), (2, 5)]:
        pose = np.array([m.grid.axes[0][i], m.grid.axes[1][j], math.radians(10)])
        ref = force_wec(robot, pose, [0.0, 1.0])
        assert (ref is None) == np.isnan(m.values[i, j])
        if ref is not None:
            assert close(m.values[i, j], ref)
    # a Grid, the CLI's texts and the mapping give one map
    same = cw.map(robot, low.grid, q)
    texts = cw.map(CROSSED, ["x=-0.8:0.8:9", "y=-0.6:0.6:7"], pose="0,0,10", direction="+y")
    np.testing.assert_array_equal(same.values, m.values)
    np.testing.assert_array_equal(texts.values, m.values)


def test_map_over_a_workspace_matches_the_plot_map_pieces():
    robot = cw.load_robot(S4)
    m = cw.map(S4, {"x": (-0.9, 0.9, 7), "z": (-0.9, 0.9, 7)}, workspace="sfw",
               bound={"f_o": (0, 5)})
    ws = workspace_of(robot, m.grid, kind="sfw")
    np.testing.assert_array_equal(m.workspace.mask, ws.mask)
    assert set(m.status_labels[~ws.mask].ravel()) == {"outside"}
    assert np.all(np.isnan(m.values[~ws.mask]))


def test_sweep_matches_wec_sweep_and_independent_lp():
    robot = cw.load_robot(CROSSED)
    s = cw.sweep(robot, [-0.3, -0.3], step=15)
    low = wec_sweep(robot, np.array([-0.3, -0.3, 0.0]), cw.make_query(robot), step_deg=15)
    np.testing.assert_array_equal(s.values, low.values)
    assert s.to_dict()["exact_min"] == low.to_dict()["exact_min"]
    for k in (0, 5, 17):
        a = math.radians(s.directions[k])
        ref = force_wec(robot, np.array([-0.3, -0.3, 0.0]), [math.cos(a), math.sin(a)])
        assert close(s.values[k], ref)
    # the exact minimum is no larger than any sampled direction's WEC
    assert s.exact_min["value"] <= np.nanmin(s.values) + 1e-9
    rad = cw.sweep(robot, [-0.3, -0.3], step=math.radians(15), degrees=False)
    np.testing.assert_allclose(rad.directions, s.directions)


def test_workspace_matches_lower_level_and_independent_lp():
    robot = cw.load_robot(S4)
    ws = cw.workspace(S4, {"x": (-0.9, 0.9, 9), "z": (-0.9, 0.9, 9)}, kind="sfw",
                      tension=(5, 100))
    low = workspace_of(robot, parse_grid(robot, ["x=-0.9:0.9:9", "z=-0.9:0.9:9"]), kind="sfw")
    np.testing.assert_array_equal(ws.mask, low.mask)
    assert ws.size == low.size and ws.robot.name == robot.name
    poses = ws.grid.poses()
    for p in range(0, len(poses), 7):
        W = independent_W(robot, poses[p])
        assert statically_feasible(W[:, :-1], W[:, -1], robot.t_min, robot.t_max) == \
            ws.mask.ravel()[p]


def test_compare_matches_lower_level_and_independent_lp():
    paths = sorted(str(p) for p in EXAMPLES.glob("suspended_*.toml"))
    c = cw.compare(str(EXAMPLES / "suspended_*.toml"), {"x": (-0.9, 0.9, 7), "z": (-0.9, 0.9, 7)},
                   workspace="sfw", bound={"f_o": (0, 5)})
    robots = [cw.load_robot(p) for p in paths]
    low = compare_robots(robots, query={"bound": {"f_o": (0, 5)}},
                         grid=["x=-0.9:0.9:7", "z=-0.9:0.9:7"], workspace_kind="sfw")
    assert c.rows() == low.rows()
    for a, b in zip(c.maps, low.maps, strict=True):
        np.testing.assert_array_equal(a.values, b.values)
    m = c.maps[-1]
    i, j = np.argwhere(np.isfinite(m.values))[0]
    W = independent_W(m.robot, np.array([m.grid.axes[0][i], m.grid.axes[1][j], 0.0]))
    ref = primal_wec(W[:, :-1], W[:, -1], [1.0], m.robot.t_min, m.robot.t_max,
                     fix=[([0.0, 0.0, 1.0], 0.0)], bound=[([0.0, 1.0, 0.0], 0.0, 5.0)])
    assert close(m.values[i, j], ref)


# -- angles ----------------------------------------------------------------------------------
def test_angles_in_degrees_by_default_radians_warn_when_they_look_like_degrees():
    robot = cw.load_robot(CROSSED)
    deg = cw.wec(robot, [-0.2, 0.2, 30])
    low = wec_at(robot, [-0.2, 0.2, math.radians(30)], cw.make_query(robot))
    assert deg.value == low.value and deg.pose[2] == pytest.approx(30)
    assert cw.wec(robot, "-0.2,0.2,30").value == deg.value  # text: degrees, as on the CLI
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rad = cw.wec(robot, [-0.2, 0.2, math.radians(30)], degrees=False)
    assert rad.value == deg.value
    with pytest.warns(cw.AngleWarning, match="radians") as rec:
        cw.wec(robot, [-0.2, 0.2, 30], degrees=False)
    assert rec[0].filename == __file__  # points at the caller's line
    with pytest.warns(cw.AngleWarning):
        cw.map(robot, {"x": (0, 0.1, 2), "angle": (0, 45, 2)}, degrees=False)
    with pytest.warns(cw.AngleWarning):
        cw.wec(robot, [0, 0], direction=90, degrees=False)
    # a planar direction angle, a gridded angle
    assert cw.wec(robot, [-0.2, 0.2], direction=90).value == \
        cw.wec(robot, [-0.2, 0.2], direction="+y").value
    m = cw.map(robot, {"x": (0, 0.1, 2), "angle": (0, math.pi / 4, 2)}, degrees=False)
    np.testing.assert_allclose(m.grid.axes[1], [0, 45])


# -- labelled data ------------------------------------------------------------------------------
def test_map_to_xarray_and_pandas_round_trip():
    m = cw.map(S4, {"x": (-0.9, 0.9, 5), "z": (-0.9, 0.9, 4)}, workspace="sfw",
               bound={"f_o": (0, 5)}, pose=[0, 0, 5])
    ds = m.to_xarray()
    assert ds.wec.dims == ("x", "z") and ds.wec.attrs["units"] == "N"
    np.testing.assert_array_equal(ds.x.values, m.grid.axes[0])
    np.testing.assert_array_equal(ds.z.values, m.grid.axes[1])
    assert ds.x.attrs["units"] == "m" and float(ds.angle) == pytest.approx(5)
    assert ds.angle.attrs["units"] == "degree"
    i, j = 2, 1
    assert ds.wec.sel(x=m.grid.axes[0][i], z=m.grid.axes[1][j]).item() == m.values[i, j] or \
        np.isnan(m.values[i, j])
    np.testing.assert_array_equal(ds.status.values, m.status_labels)
    cats = ds.status.attrs["categories"].split()
    assert cats == ["optimal", "infeasible", "invalid_pose", "solver_error", "outside"]
    assert set(np.unique(ds.status.values)) <= set(cats)
    assert json.loads(ds.attrs["query"]) == m.query.to_dict()
    assert ds.attrs["robot"] == m.robot.name and ds.attrs["workspace"] == "sfw"
    df = m.to_pandas()
    assert list(df.index.names) == ["x", "z"] and len(df) == 20
    assert df["status"].dtype == "category" and list(df["status"].cat.categories) == cats
    assert df.attrs["unit"] == "N"
    back = df.to_xarray()
    np.testing.assert_array_equal(back.wec.values, m.values)
    np.testing.assert_array_equal(back.status.values.astype(str), m.status_labels)


def test_other_results_to_xarray_and_pandas():
    res = cw.wec(CROSSED, [-0.2, 0.2])
    ds = res.to_xarray()
    assert ds.wec.item() == res.value and ds.status.item() == "optimal"
    assert ds.tensions.dims == ("cable",) and list(ds.cable.values) == [1, 2, 3, 4]
    assert list(ds.component.values) == ["f_d", "f_o", "t"]
    assert list(ds.wrench_axis.values) == ["f_x", "f_y", "t_z"]
    df = res.to_pandas()
    np.testing.assert_array_equal(df["tensions"].values, res.tensions)
    assert df.attrs["wec"] == res.value and df.attrs["status"] == "optimal"

    s = cw.sweep(CROSSED, [-0.3, -0.3], step=30)
    sd = s.to_xarray()
    assert sd.wec.dims == ("direction_angle",) and sd.direction_angle.attrs["units"] == "degree"
    assert json.loads(sd.attrs["exact_min"]) == s.exact_min
    assert s.to_pandas()["status"].dtype == "category"
    s3 = cw.sweep(SPATIAL, [0.2, 0.4, 0], directions=20)
    d3 = s3.to_xarray()
    assert d3.wec.dims == ("direction",) and {"dx", "dy", "dz"} <= set(d3.coords)

    ws = cw.workspace(CROSSED, {"x": (-1, 1, 5), "y": (-1, 1, 5)})
    wd = ws.to_xarray()
    assert wd.inside.dims == ("x", "y") and wd.attrs["size"] == ws.size
    np.testing.assert_array_equal(wd.inside.values, ws.mask)
    assert ws.to_pandas()["inside"].sum() == ws.mask.sum()

    c = cw.compare([CROSSED, str(EXAMPLES / "planar_straight.toml")],
                   {"x": (-1, 1, 5), "y": (-1, 1, 5)})
    cd = c.to_xarray()
    assert cd.wec.dims == ("robot", "x", "y")
    assert list(cd.robot.values) == [m.robot.name for m in c.maps]
    np.testing.assert_array_equal(cd.wec.sel(robot=c.maps[1].robot.name).values,
                                  c.maps[1].values)
    table = c.to_pandas(table=True)
    assert list(table["wec_max"]) == [r["wec_max"] for r in c.rows()]
    assert len(c.to_pandas()) == 2 * 25


# -- figures --------------------------------------------------------------------------------------
def _colorbars(fig) -> int:
    """Colour bars: axes of the figure, or insets beside an axes (planar maps)."""
    axes = [*fig.axes, *(c for a in fig.axes for c in a.child_axes)]
    return sum(1 for a in axes if a.get_label() == "<colorbar>")


def test_plot_is_the_cli_figure(tmp_path):
    """map.plot() and comparison.plot() save to the very bytes of the CLI's --out PNG."""
    grid = ["-g", "x=-0.9:0.9:9", "-g", "z=-0.9:0.9:9"]
    assert main(["plot", "map", S4, "-w", "sfw", "--bound", "f_o=0:5", *grid, "-o",
                 str(tmp_path / "cli_map.png")]) == 0
    m = cw.map(S4, ["x=-0.9:0.9:9", "z=-0.9:0.9:9"], workspace="sfw", bound={"f_o": (0, 5)})
    save_figure(m.plot(), tmp_path / "api_map.png")
    assert (tmp_path / "api_map.png").read_bytes() == (tmp_path / "cli_map.png").read_bytes()

    files = [CROSSED, str(EXAMPLES / "planar_straight.toml")]
    assert main(["compare", *files, "--count", "9", "--torque", "-o",
                 str(tmp_path / "cli_cmp.png")]) == 0
    c = cw.compare(files, count=9, torque=True)
    save_figure(c.plot(), tmp_path / "api_cmp.png")
    assert (tmp_path / "api_cmp.png").read_bytes() == (tmp_path / "cli_cmp.png").read_bytes()


def test_plot_headless_every_result_with_colour_bars_where_the_cli_has_them():
    res = cw.wec(CROSSED, [-0.2, 0.2])
    ws = cw.workspace(CROSSED, count=11)
    fig = res.plot(workspace=ws)
    assert len(fig.axes) == 1 and fig.axes[0].cablewec_result is res
    assert cw.sweep(CROSSED, [-0.3, -0.3], step=10).plot().axes
    assert len(ws.plot().axes) == 1
    planar = cw.map(CROSSED, count=11).plot()
    assert _colorbars(planar) == 1  # as `cablewec plot map` (colour bars: issue 11, figures)
    spatial = cw.map(SPATIAL, {"x": (-0.5, 0.5, 5), "y": (-0.5, 0.5, 5), "z": (-0.3, 0.3, 2)},
                     direction="+z")
    fig3 = spatial.plot()
    assert fig3.axes[0].name == "3d" and _colorbars(fig3) == 1
    panels = spatial.plot(style="panels")
    assert len(panels.axes) == 2 and _colorbars(panels) == 1  # one bar for all slices
    cmp = cw.compare([CROSSED, str(EXAMPLES / "planar_straight.toml")], count=9)
    assert len(cmp.plot().axes) == 2 and _colorbars(cmp.plot()) == 1  # one shared scale


def test_plot_map_draws_a_wec_map():
    """plots.plot_map(WecMap) drew nothing but an AttributeError ('workspace')."""
    robot = cw.load_robot(CROSSED)
    g = parse_grid(robot, ["x=-0.8:0.8:9", "y=-0.8:0.8:9"])
    m = wec_map(robot, g, cw.make_query(robot))
    ax = plot_map(m)
    assert ax.collections and m.workspace.kind == "grid" and m.unit == "N"
    assert m.to_xarray().wec.dims == ("x", "y")


# -- errors and import ----------------------------------------------------------------------------
@pytest.mark.parametrize("call, field", [
    (lambda: cw.wec(42, [0, 0]), "robot"),
    (lambda: cw.wec(CROSSED, [0, 0], cw.make_query(cw.load_robot(CROSSED)), fix={"t": 0}),
     "query"),
    (lambda: cw.wec(CROSSED, [0, 0], "+x"), "query"),
    (lambda: cw.map(CROSSED, {"x": (0, 1)}), "grid"),
    (lambda: cw.map(CROSSED, {"x": (0, 1, 2.5)}), "grid"),
    (lambda: cw.map(CROSSED, {"q": (0, 1, 3)}), "grid"),
    (lambda: cw.map(CROSSED, 3), "grid"),
    (lambda: cw.wec(CROSSED, [0, 0], fix=["t"]), "fix"),
    (lambda: cw.wec(CROSSED, [0, 0], bound={"f_o": "5"}), "bound"),
    (lambda: cw.wec(CROSSED, [0, 0], tension="5"), "tension"),
    (lambda: cw.compare("no_such_*.toml"), "robots"),
])
def test_errors_name_the_parameter(call, field):
    with pytest.raises(cw.CablewecError) as e:
        call()
    assert e.value.field == field


def test_import_stays_lazy():
    out = subprocess.run([sys.executable, "-X", "importtime", "-c",
                          "import cablewec; cablewec.CablewecError; cablewec.AngleWarning"],
                         capture_output=True, text=True, check=True)
    loaded = {line.rsplit("|", 1)[-1].strip() for line in out.stderr.splitlines()}
    for heavy in ("numpy", "numba", "scipy", "matplotlib", "xarray", "pandas", "cablewec.api"):
        assert heavy not in loaded
    from cablewec import api

    assert cw.map is api.map and cw.wec is api.wec and cw.compare is api.compare
    assert {"map", "sweep", "workspace", "compare", "wec"} <= set(dir(cw))
