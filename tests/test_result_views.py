"""``to_xarray()`` / ``to_pandas()`` / ``plot()`` of a check and of a search (issue 22 D), each
compared with what the command line writes for the same inputs (its CSV read by pandas, its PNG)
and with the result's own arrays."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import cablewec as cw
from cablewec.analyses.check import STATUS_NAMES
from cablewec.cli import main
from cablewec.plots import save_figure
from tests.cases import EXAMPLES

CROSSED = str(EXAMPLES / "planar_crossed.toml")
STRAIGHT = str(EXAMPLES / "planar_straight.toml")
SPATIAL = str(EXAMPLES / "spatial_8.toml")
TASKS = EXAMPLES / "tasks"


def same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        return a.shape == b.shape and np.array_equal(a.astype(float), b.astype(float),
                                                     equal_nan=True)
    return a.shape == b.shape and np.array_equal(a, b)


@pytest.fixture(scope="module")
def grid_check(tmp_path_factory):
    d = tmp_path_factory.mktemp("check")
    task = str(TASKS / "planar_crossed.toml")
    assert main(["check", CROSSED, task, "-o", str(d / "c.csv"), "-o", str(d / "c.png")]) == 0
    return cw.check(CROSSED, task), pd.read_csv(d / "c.csv"), d


def test_check_to_xarray_is_over_the_grid_axes(grid_check):
    chk, csv, _ = grid_check
    ds = chk.to_xarray()
    g = chk.region.grid
    assert ds.worst_margin.dims == ("x", "y") and ds.margin.dims == ("requirement", "x", "y")
    assert ds.sizes == {"requirement": 2, "x": 41, "y": 41}
    assert list(ds.requirement.values) == [r.requirement.name for r in chk.requirements]
    assert list(ds.unit.values) == ["N", "N·m"] and list(ds.minimum.values) == [40.0, 2.0]
    assert ds.x.attrs["units"] == "m" and same(ds.x, g.axes[0]) and same(ds.y, g.axes[1])
    # the CLI's rows are the points in C order over x, y: the same numbers, the same places
    X, Y = np.meshgrid(ds.x.values, ds.y.values, indexing="ij")
    assert same(csv["x"], X.ravel()) and same(csv["y"], Y.ravel())
    for j, r in enumerate(chk.requirements):
        sel = {"requirement": r.requirement.name}
        assert same(ds.value.sel(sel).values.ravel(), csv[f"r{j + 1}_value"])
        assert same(ds.margin.sel(sel).values.ravel(), csv[f"r{j + 1}_margin"])
        assert list(ds.status.sel(sel).values.ravel()) == list(csv[f"r{j + 1}_status"])
        assert same(ds.margin.sel(sel).values.ravel(), chk.margins[j])
        assert same(ds.met.sel(sel).values.ravel(), r.met)
    assert same(ds.worst_margin.values.ravel(), csv["worst_margin"])
    assert same(ds.capable.values.ravel().astype(int), csv["capable"])
    assert ds.attrs["verdict"] == chk.verdict and ds.attrs["analysis"] == "check"
    assert ds.attrs["capable_fraction"] == chk.capable_fraction
    assert float(ds.capable.mean()) == chk.capable_fraction


def test_check_to_pandas_has_one_row_per_point(grid_check):
    chk, csv, _ = grid_check
    df = chk.to_pandas()
    assert len(df) == chk.region.size == len(csv)
    assert df.index.names == ["x", "y"]
    assert same(df.index.get_level_values("x"), csv["x"])
    assert same(df.index.get_level_values("y"), csv["y"])
    for col in csv.columns:
        if col in ("x", "y"):
            continue
        got = df[col]
        if isinstance(got.dtype, pd.CategoricalDtype):
            assert list(got.astype(str)) == list(csv[col]), col
        else:
            assert same(got.to_numpy().astype(float), csv[col]), col
    assert tuple(df["r1_status"].cat.categories) == STATUS_NAMES


def test_check_plot_is_the_cli_figure(grid_check):
    chk, _, d = grid_check
    save_figure(chk.plot(), d / "api.png")
    assert (d / "api.png").read_bytes() == (d / "c.png").read_bytes()


def test_a_check_over_a_poses_file_is_over_points(tmp_path):
    task = str(TASKS / "spatial_stations.toml")
    assert main(["check", SPATIAL, task, "--lose", "1", "-o", str(tmp_path / "s.csv")]) == 0
    csv = pd.read_csv(tmp_path / "s.csv")
    chk = cw.check(SPATIAL, task, lose=1)
    ds = chk.to_xarray()
    assert ds.worst_margin.dims == ("point",) and ds.value.dims == ("requirement", "point")
    assert same(ds.point, csv["point"])
    for n in ("x", "y", "z"):
        assert ds[n].dims == ("point",) and same(ds[n], csv[n])
    assert same(ds.value.isel(requirement=0), csv["r1_value"])
    assert list(ds.lost.isel(requirement=0).values) == list(csv["r1_lost"].astype(str))
    df = chk.to_pandas()
    assert df.index.name == "point" and same(df["x"], csv["x"])
    assert same(df["r1_margin"], csv["r1_margin"]) and same(df["capable"].astype(int),
                                                           csv["capable"])
    assert ds.attrs["lose"] == 1


@pytest.fixture(scope="module")
def search(tmp_path_factory):
    d = tmp_path_factory.mktemp("optimise")
    task = str(TASKS / "planar_topology.toml")
    assert main(["optimise", STRAIGHT, task, "--out", str(d / "best.toml"),
                 "--no-progress"]) == 0
    return cw.optimise(STRAIGHT, task), pd.read_csv(d / "best.history.csv"), d


def test_optimise_to_pandas_is_the_history(search):
    res, csv, _ = search
    df = res.to_pandas()
    assert df.index.name == "evaluation" and len(df) == res.evaluations == len(csv)
    assert same(df.index, csv["eval"])
    for col in csv.columns:
        if col == "eval":
            continue
        got = df[col]
        if got.dtype.kind in "OUS" or isinstance(got.dtype, pd.CategoricalDtype):
            assert list(got.astype(str)) == list(csv[col].astype(str)), col
        else:
            assert same(got.to_numpy().astype(float), csv[col]), col
    assert list(df["stage"].cat.categories)[:2] == ["start", "topology"]


def test_optimise_to_xarray_is_over_evaluations(search):
    res, csv, _ = search
    ds = res.to_xarray()
    assert ds.score.dims == ("evaluation",) and ds.sizes["evaluation"] == res.evaluations
    assert same(ds.evaluation, res.history["eval"])
    for k, v in res.history.items():
        if k != "eval":
            assert same(ds[k].values, v) or list(ds[k].values) == list(v), k
    assert ds.attrs["analysis"] == "optimise" and ds.attrs["status"] == res.status.value
    assert ds.attrs["objective"] == res.space.objective
    assert same(ds.best_score, csv["best_score"])


def test_optimise_plot_is_the_cli_figure(search):
    res, _, d = search
    save_figure(res.plot(), d / "api_conv.png")
    assert (d / "api_conv.png").read_bytes() == (d / "best.convergence.png").read_bytes()
    save_figure(res.plot("compare"), d / "api_cmp.png")
    assert (d / "api_cmp.png").read_bytes() == (d / "best.compare.png").read_bytes()
    with pytest.raises(cw.CablewecError, match="convergence.*compare"):
        res.plot("nope")
