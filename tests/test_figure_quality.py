"""Figures a designer can publish, measured on the rendered images (headless Agg): colour bars,
legends, no text over text, arrows along their tensions with heads shorter than the arrow, a
force scale, rendered mathtext titles, the shaded areas where exactly the grid points they
stand for are, the 2-cable SFW as a line, and ``plot`` without ``-o``."""

import re

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.patches import FancyArrow  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402
from matplotlib.text import Text  # noqa: E402

from cablewec import make_query, wec  # noqa: E402
from cablewec.analyses.compare import compare, workspace_map  # noqa: E402
from cablewec.analyses.grid import parse_grid  # noqa: E402
from cablewec.analyses.indices import index_maps  # noqa: E402
from cablewec.analyses.sweep import wec_sweep  # noqa: E402
from cablewec.analyses.workspace import default_grid, workspace  # noqa: E402
from cablewec.cli import main  # noqa: E402
from cablewec.plots.figures import (  # noqa: E402
    draw_comparison,
    draw_map,
    draw_point,
    draw_polar,
    make_figure,
)
from cablewec.plots.indices import plot_index_map  # noqa: E402
from cablewec.plots.point import plot_point  # noqa: E402
from tests.cases import EXAMPLES  # noqa: E402
from tests.test_plots import _close, _load  # noqa: E402, F401  (_close: closes every figure)

EQ9 = {"direction": "+x", "bound": {"f_o": (0.0, 5.0)}}
SUS_GRID = ["x=-1:1:25", "z=-1:1:25"]


# -- helpers measuring a rendered figure ----------------------------------------------------------
def _canvas(fig):
    """An Agg canvas for ``fig`` (a figure closed in pyplot loses its own)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _in_view(axis, loc) -> bool:
    lo, hi = sorted(axis.get_view_interval())
    return lo - 1e-9 * max(1.0, abs(hi - lo)) <= loc <= hi + 1e-9 * max(1.0, abs(hi - lo))


def _drawn_texts(fig) -> list[Text]:
    """Every text a reader sees: titles, axis and tick labels (of the ticks in view), isoline
    labels, annotations, legend entries, colour bar labels and scale bar labels."""
    _canvas(fig)
    texts = []
    seen = set()
    for ax in [*fig.axes, *(c for a in fig.axes for c in a.child_axes)]:
        for axis in ([ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, "zaxis") else [])):
            for tick in axis.get_major_ticks():
                if _in_view(axis, tick.get_loc()):
                    texts += [t for t in (tick.label1, tick.label2) if t.get_visible()]
            seen.update(id(t) for tick in axis.get_major_ticks()
                        for t in (tick.label1, tick.label2))
    for t in fig.findobj(Text):
        if id(t) in seen:
            continue
        texts.append(t)
    return [t for t in texts if t.get_visible() and t.get_text().strip()
            and t.get_alpha() != 0]


def _overlaps(fig, skip_3d_ticks: bool = False) -> list[tuple[str, str]]:
    texts = _drawn_texts(fig)
    r = fig.canvas.get_renderer()
    if skip_3d_ticks:  # the ticks of different 3-D axes may cross in projection
        ticks3 = {id(t) for ax in fig.axes if ax.name == "3d"
                  for axis in (ax.xaxis, ax.yaxis, ax.zaxis) for tick in axis.get_major_ticks()
                  for t in (tick.label1, tick.label2)}
        texts = [t for t in texts if id(t) not in ticks3]
    boxes = [t.get_window_extent(r) for t in texts]
    bad = []
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            a, b = boxes[i], boxes[j]
            w = min(a.x1, b.x1) - max(a.x0, b.x0)
            h = min(a.y1, b.y1) - max(a.y0, b.y0)
            if w > 1.0 and h > 1.0:
                bad.append((texts[i].get_text(), texts[j].get_text()))
    return bad


def _colorbars(fig) -> list:
    """Axes used as colour bars: the figure's, or insets beside an axes (planar maps)."""
    axes = [*fig.axes, *(c for a in fig.axes for c in a.child_axes)]
    return [a for a in axes if a.get_label() == "<colorbar>"]


def _outside_math(s: str) -> str:
    return re.sub(r"\$[^$]*\$", "", s)


# -- figures ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def suspended_comparison():
    rs = [_load(k) for k in ("suspended_2", "suspended_3a", "suspended_3b", "suspended_4")]
    return compare(rs, query=EQ9, grid=SUS_GRID, workspace_kind="sfw")


@pytest.fixture(scope="module")
def planar_comparison():
    rs = [_load("planar_straight"), _load("planar_crossed")]
    return compare(rs, query={"direction": "+x"}, count=31)


def _figures(planar_comparison, suspended_comparison):
    """(name, figure) for one of each kind, as the CLI and ``.plot()`` make them."""
    crossed = _load("planar_crossed")
    s4 = _load("suspended_4")
    r8 = _load("spatial_8")
    sew = workspace(crossed, default_grid(crossed, count=21))
    q = make_query(crossed, direction="+x")
    out = [
        ("point planar", make_figure(lambda f: draw_point(
            f, crossed, np.array([-0.2, 0.2, 0.0]), q,
            wec(crossed, np.array([-0.2, 0.2, 0.0]), q), outlines=sew))),
        ("point suspended", make_figure(lambda f: draw_point(
            f, s4, np.array([-0.2, 0.2, 0.0]), make_query(s4, **EQ9),
            wec(s4, np.array([-0.2, 0.2, 0.0]), make_query(s4, **EQ9)),
            outlines=suspended_comparison.maps[3].workspace))),
        ("point spatial", make_figure(lambda f: draw_point(
            f, r8, np.array([0.2, 0.4, 0, 0, 0, 0]), make_query(r8, direction="rz:-90"),
            wec(r8, np.array([0.2, 0.4, 0, 0, 0, 0]), make_query(r8, direction="rz:-90"))))),
        ("polar", make_figure(lambda f: draw_polar(
            f, wec_sweep(crossed, np.array([-0.3, -0.3, 0.0]), make_query(crossed),
                         step_deg=4)))),
        ("compare planar", make_figure(lambda f: draw_comparison(f, planar_comparison),
                                       (10.0, 5.2))),
        ("map suspended 3a", make_figure(lambda f: draw_map(f, suspended_comparison.maps[1]))),
        ("map suspended 2", make_figure(lambda f: draw_map(f, suspended_comparison.maps[0]))),
    ]
    g = parse_grid(r8, ["x=-0.8:0.8:9", "y=-0.8:0.8:9", "z=-0.4:0.4:2"])
    wm = workspace_map(r8, make_query(r8, direction="+z"), workspace(r8, g))
    out.append(("map spatial 3d", make_figure(lambda f: draw_map(f, wm, "3d"))))
    out.append(("map spatial panels", make_figure(lambda f: draw_map(f, wm, "panels"))))
    im = index_maps(crossed, sew, method="sweep", step=10)
    for which in ("min", "isotropy", "tf"):
        out.append((f"index {which}", make_figure(
            lambda f, w=which: plot_index_map(im, w, robot=crossed, ax=f.add_subplot()))))
    return out


@pytest.fixture(scope="module")
def figures(planar_comparison, suspended_comparison):
    figs = _figures(planar_comparison, suspended_comparison)
    yield dict(figs)
    for _, f in figs:
        plt.close(f)


# -- tests -----------------------------------------------------------------------------------------
def test_no_text_overlaps_another(figures):
    for name, fig in figures.items():
        bad = _overlaps(fig, skip_3d_ticks=True)
        assert not bad, (name, bad[:5])


def test_3d_tick_labels_of_one_axis_do_not_run_together(figures):
    for name in ("point spatial", "map spatial 3d"):
        fig = figures[name]
        r = _canvas(fig)
        ax = next(a for a in fig.axes if a.name == "3d")
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            labels = [t.label1 for t in axis.get_major_ticks()
                      if _in_view(axis, t.get_loc()) and t.label1.get_text()]
            boxes = [t.get_window_extent(r) for t in labels]
            assert len(labels) >= 2
            for i in range(len(boxes) - 1):
                a, b = boxes[i], boxes[i + 1]
                assert not (min(a.x1, b.x1) - max(a.x0, b.x0) > 1
                            and min(a.y1, b.y1) - max(a.y0, b.y0) > 1), (name, axis)


def test_maps_and_indices_have_a_colour_bar_spanning_their_values(figures, planar_comparison):
    for name, fig in figures.items():
        if name.startswith(("map", "compare", "index")):
            assert len(_colorbars(fig)) == 1, name
    cb = _colorbars(figures["compare planar"])[0]
    lo, hi = planar_comparison.value_range()
    assert cb.get_ylim() == pytest.approx((lo, hi))
    assert "all robots" in cb.get_ylabel() and "WEC" in cb.get_ylabel()


def test_legends_name_what_is_drawn(figures):
    def labels(fig):
        return [t.get_text() for ax in fig.axes if ax.get_legend() is not None
                for t in ax.get_legend().get_texts()]

    sus = labels(figures["point suspended"])
    assert "cable" in sus and any(s.startswith("gravity (49.1 N)") for s in sus)
    assert "cable tension (optimal)" in sus and "SFW boundary" in sus
    assert any("SEW boundary" in s for s in labels(figures["compare planar"]))
    # the spatial point figure has no scale bar: its force scale is the legend's title
    fig = figures["point spatial"]
    title = next(a.get_legend().get_title().get_text() for a in fig.axes if a.get_legend())
    assert re.fullmatch(r"force scale: \d+(\.\d+)? N = [\d.]+ m", title)


def test_titles_and_labels_render_math_no_raw_markup(figures):
    for name, fig in figures.items():
        for t in _drawn_texts(fig):
            s = t.get_text()
            assert s.count("$") % 2 == 0, (name, s)
            bare = _outside_math(s)
            assert "^" not in bare and "_{" not in bare, (name, s)
            assert not re.search(r"WEC_|_[a-z]\b", bare), (name, s)
    t = figures["compare planar"].axes[0].get_title()
    # the robot, the WEC's symbol (paper notation) and the query are in a map's title
    assert t.startswith("planar 4 cables, straight: ") and r"$\mathrm{WEC}^{f}_{x}$" in t
    assert "others = 0" in t and "tension 5..100 N" in t


def test_tension_arrows_point_along_their_cables_heads_shorter_than_arrows():
    for name, pose, qspec in (("planar_crossed", [-0.2, 0.2, 0.0], {"direction": "+x"}),
                              ("planar_straight", [0.6, -0.7, 0.0], {"direction": "-y"}),
                              ("suspended_4", [-0.2, 0.2, 0.0], EQ9)):
        robot = _load(name)
        q = make_query(robot, **qspec)
        ax = plot_point(robot, np.array(pose), q)
        res = ax.cablewec_result
        s = ax.cablewec_scale
        # the geometry, independently: orientation 0, so attachment = centre + offset
        attach = np.array(pose[:2]) + np.asarray(robot.attachments, float)
        anchors = np.asarray(robot.anchors, float)
        assert [type(a) for a in ax.cablewec_arrows] == [FancyArrow] * robot.m
        assert all(a in ax.patches for a in ax.cablewec_arrows)
        for i, a in enumerate(ax.cablewec_arrows):
            u = (anchors[i] - attach[i]) / np.linalg.norm(anchors[i] - attach[i])
            v = np.asarray(a.get_xy(), float) - attach[i]
            along = v @ u
            length = res.tensions[i] * s
            tip = v[np.argmax(along)]
            assert np.linalg.norm(tip - length * u) < 1e-9 * (1 + length)  # points along u
            assert along.min() > -1e-9 * (1 + length)  # nothing behind the tail
            across = np.abs(v @ np.array([-u[1], u[0]]))
            head_base = along[np.argmax(across)]  # the widest points: the head's corners
            assert length - head_base <= 0.6 * length + 1e-12  # head at most 60 %
            assert head_base > 0.39 * length  # a shaft remains


def test_planar_point_figure_has_a_force_scale_bar():
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    robot = _load("planar_crossed")
    q = make_query(robot, direction="+x")
    ax = plot_point(robot, np.array([-0.2, 0.2, 0.0]), q)
    bars = [a for a in ax.artists if isinstance(a, AnchoredSizeBar)]
    assert len(bars) == 1
    label = bars[0].txt_label.get_text()
    value = float(label.split()[0])
    assert label.endswith(" N") and value > 0
    rect = bars[0].size_bar.get_children()[0]
    assert rect.get_width() == pytest.approx(value * ax.cablewec_scale, rel=1e-12)


def test_value_label_sits_on_a_box_above_every_line():
    robot = _load("suspended_2")
    q = make_query(robot, **EQ9)
    ws = workspace(robot, parse_grid(robot, SUS_GRID), kind="sfw")
    ax = plot_point(robot, np.array([-0.2, 0.2, 0.0]), q, outlines=ws)
    label = next(t for t in ax.texts if t.get_text().endswith(" N"))
    assert label.get_bbox_patch() is not None
    assert label.get_bbox_patch().get_facecolor()[:3] == (1.0, 1.0, 1.0)
    assert label.get_zorder() > max(ln.get_zorder() for ln in ax.lines)


def test_two_cable_sfw_is_drawn_as_a_line(suspended_comparison):
    m = suspended_comparison.maps[0]
    assert m.workspace.thin
    ax = plot_point(m.robot, np.array([-0.2, 0.2, 0.0]), m.query, outlines=m.workspace)
    lines = [ln for ln in ax.lines if ln.get_label() == "SFW boundary"]
    assert len(lines) == 1
    xy = np.asarray(lines[0].get_xydata())
    cols = np.unique(np.argwhere(m.workspace.mask)[:, 0])
    zs = m.grid.axes[1][m.workspace.mask[cols[0]]]
    assert np.ptp(xy[:, 0]) == 0 and xy[0, 0] == m.grid.axes[0][cols[0]]
    assert sorted(xy[:, 1]) == pytest.approx([zs.min(), zs.max()])


def _paths_with(ax, hatch) -> list[MplPath]:
    return [p for cs in getattr(ax, "cablewec_regions", []) if list(cs.hatches) == [hatch]
            for p in cs.get_paths()]


def _covered(paths, x, y):
    """Which grid points the shaded (filled, holes open) paths cover."""
    pts = np.array([[a, b] for a in x for b in y])
    inside = np.zeros(len(pts), bool)
    for p in paths:
        inside |= p.contains_points(pts)
    return inside.reshape(x.size, y.size)


def test_shaded_areas_cover_exactly_their_grid_points():
    """Points with no solution inside the SEW (grey, hatched 'xx') and where the WEC <= 0
    (orange, '..') are shaded; outside the SEW and feasible positive points are not."""
    from cablewec.plots.keys import INFEASIBLE_STYLE, NONPOSITIVE_STYLE
    from cablewec.plots.maps import plot_map

    r8 = _load("spatial_8")
    # WEC_z^f at z = -0.5: the no-solution area is a ring around the feasible centre (a hole)
    g = parse_grid(r8, ["x=-0.9:0.9:19", "y=-0.9:0.9:19", "z=-0.5:-0.5:1"])
    q = make_query(r8, direction="+z")
    wm = workspace_map(r8, q, workspace(r8, g))
    mask = wm.workspace.mask[:, :, 0]
    v = wm.values[:, :, 0]
    none_ = mask & ~np.isfinite(v)
    nonpos = mask & np.isfinite(v) & (np.nan_to_num(v) <= 0)
    assert none_.any() and nonpos.any() and (mask & (np.nan_to_num(v) > 0)).any()
    ax = plot_map(wm, slice_index=0)
    x, y = g.axes[0], g.axes[1]
    grey = _covered(_paths_with(ax, INFEASIBLE_STYLE["hatch"]), x, y)
    orange = _covered(_paths_with(ax, NONPOSITIVE_STYLE["hatch"]), x, y)
    assert np.array_equal(grey, none_)
    assert np.array_equal(orange, nonpos)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(s.startswith("no solution") for s in labels)
    # no isoline at 0 or below: that region is shaded instead
    cs = ax.cablewec_contours[0]
    assert len(cs.levels) and min(cs.levels) > 0


def test_index_maps_carry_the_robot_and_its_sketch():
    robot = _load("planar_crossed")
    ws = workspace(robot, parse_grid(robot, ["x=-0.9:0.9:9", "y=-0.9:0.9:9"]))
    im = index_maps(robot, ws, method="sweep", step=10)
    ax = plot_index_map(im, "tf", robot=robot)
    assert ax.get_title().startswith(robot.name + ": Tension Factor")
    # the frame is inside the view (not on its edge) and the platform is drawn
    a = np.asarray(robot.anchors, float)
    (x0, x1), (y0, _) = ax.get_xlim(), ax.get_ylim()
    assert x0 < a[:, 0].min() and x1 > a[:, 0].max() and y0 < a[:, 1].min()
    assert len(ax.lines) >= 1 + robot.m + 1  # frame, cables, platform


def test_figures_are_deterministic(tmp_path, suspended_comparison):
    from cablewec.plots import save_figure

    m = suspended_comparison.maps[1]
    a = save_figure(make_figure(lambda f: draw_map(f, m)), tmp_path / "a.png").read_bytes()
    b = save_figure(make_figure(lambda f: draw_map(f, m)), tmp_path / "b.png").read_bytes()
    assert a == b


# -- plot without -o ------------------------------------------------------------------------------
CROSSED = str(EXAMPLES / "planar_crossed.toml")


def test_plot_without_out_says_o_is_needed_when_no_window_can_open(capsys, tmp_path):
    rc = main(["plot", "map", CROSSED, "--count", "7", "--no-progress"])
    out, err = capsys.readouterr()
    assert rc == 0 and "WEC over the" in out
    assert err.splitlines() == [
        "cablewec: note: no figure window is opened here (no display); add -o FILE.png (or "
        ".svg, .pdf) to save the figure"]
    # a data file only: nothing to say (the user asked for data)
    rc = main(["plot", "map", CROSSED, "--count", "7", "--no-progress", "-o",
               str(tmp_path / "m.csv")])
    out, err = capsys.readouterr()
    assert rc == 0 and err == "" and (tmp_path / "m.csv").is_file()


def test_plot_without_out_opens_a_window_when_one_can_be_shown(capsys, monkeypatch):
    from cablewec.cli import outputs

    shown = []
    monkeypatch.setattr(outputs, "interactive_backend", lambda: "tkagg")
    monkeypatch.setattr(plt, "show", lambda *a, **k: shown.append(plt.gcf()))
    for args in (["plot", "point", CROSSED, "--pose", "-0.2,0.2"],
                 ["plot", "polar", CROSSED, "--pose", "-0.3,-0.3", "--step", "30"],
                 ["plot", "index", CROSSED, "-i", "tf", "--count", "7"]):
        shown.clear()
        rc = main([*args, "--no-progress"])
        _, err = capsys.readouterr()
        assert rc == 0 and err == ""
        assert len(shown) == 1 and shown[0].axes and shown[0].axes[0].get_title()
    # --json: a script reads stdout; no window, a note
    shown.clear()
    rc = main(["plot", "point", CROSSED, "--pose", "-0.2,0.2", "--json"])
    _, err = capsys.readouterr()
    assert rc == 0 and not shown and "with --json" in err


@pytest.mark.parametrize("name, kind, grid", [
    ("suspended_3a", "sfw", SUS_GRID),
    ("planar_straight", "sew", ["x=-1:1:21", "y=-1:1:21"]),
])
def test_refined_outline_lies_on_the_membership_boundary(name, kind, grid):
    """Each vertex of the drawn outline is where membership changes along its grid edge: HiGHS
    finds one side in the workspace and the other out, 1/100 of a grid step either way."""
    from cablewec.analyses.boundary import refined_outline
    from cablewec.analyses.workspace import membership

    robot = _load(name)
    g = parse_grid(robot, grid)
    ws = workspace(robot, g, kind=kind)
    plain = ws.outline()
    fine = refined_outline(ws)
    assert [a.shape for a in plain] == [b.shape for b in fine]
    step = np.array([g.axes[0][1] - g.axes[0][0], g.axes[1][1] - g.axes[1][0]])
    moved = 0
    for a, b in zip(plain, fine, strict=True):
        d = b - a
        for p, dv in zip(b, d, strict=True):
            if not np.any(dv):
                continue
            axis = int(np.argmax(np.abs(dv)))
            assert abs(dv[1 - axis]) == 0 and abs(dv[axis]) < 0.5 * step[axis]  # on its edge
            h = np.zeros(2)
            h[axis] = step[axis] / 100
            pts = np.array([[*(p - h), 0.0], [*(p + h), 0.0]])
            inside = membership(robot, pts, kind=kind, solver="highs").inside
            assert inside[0] != inside[1], (p, inside)
            moved += 1
    assert moved > 20


def test_refined_slice_outline_lies_on_the_membership_boundary():
    """A spatial SFW's slices too: each moved vertex of slice k's outline has, 1/100 of a grid
    step along its edge, one side in the workspace and the other out, by a HiGHS feasibility LP
    (scipy's linprog, independent of the engine) at the slice's height."""
    from scipy.optimize import linprog

    from cablewec.analyses.boundary import refined_outline
    from cablewec.model.wrench_matrix import external_wrench, structure_matrix

    robot = _load("spatial_8")
    g = parse_grid(robot, ["x=-1:1:11", "y=-1:1:11", "z=-0.5:0.5:3"])
    ws = workspace(robot, g, kind="sfw")
    t_min, t_max = (np.asarray(t, float) for t in ws.tension)
    step = np.array([g.axes[0][1] - g.axes[0][0], g.axes[1][1] - g.axes[1][0]])

    def feasible(x, y, z):  # S(pose) t + w_e = 0 (Eq. 2), t_min <= t <= t_max
        pose = np.array(g.base, float)
        pose[list(g.index)] = x, y, z
        S = structure_matrix(robot, pose[None])[0]
        rhs = -external_wrench(robot, pose[None])[0]
        res = linprog(np.zeros(S.shape[1]), A_eq=S, b_eq=rhs,
                      bounds=list(zip(t_min, t_max, strict=True)), method="highs")
        return res.status == 0

    moved = 0
    for k, z in enumerate(g.axes[2]):
        plain = ws.outline(k)
        fine = refined_outline(ws, index=k)
        assert [a.shape for a in plain] == [b.shape for b in fine]
        for a, b in zip(plain, fine, strict=True):
            for p, dv in zip(b, b - a, strict=True):
                if not np.any(dv):
                    continue
                axis = int(np.argmax(np.abs(dv)))
                assert abs(dv[1 - axis]) == 0 and abs(dv[axis]) < 0.5 * step[axis]
                h = np.zeros(2)
                h[axis] = step[axis] / 100
                sides = [feasible(*(p - h), z), feasible(*(p + h), z)]
                assert sides[0] != sides[1], (k, p, sides)
                moved += 1
    assert moved > 20


def test_spatial_comparison_has_one_shared_colour_bar():
    r8 = _load("spatial_8")
    comp = compare([r8, r8], query={"direction": "+x"},
                   grid=["x=-0.8:0.8:7", "y=-0.8:0.8:7", "z=-0.4:0.4:2"])
    fig = make_figure(lambda f: draw_comparison(f, comp), (10.0, 5.2))
    bars = _colorbars(fig)
    assert len(bars) == 1 and "all robots" in bars[0].get_ylabel()
    assert bars[0].get_ylim() == pytest.approx(comp.value_range())
