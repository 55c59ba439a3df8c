"""Gridded CF NetCDF and Zarr outputs (issue 11, data out): dimensions per grid axis, units, flag
codes, xarray round trips, same bytes for the same input, atomic writes, refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from cablewec import load_robot, make_query
from cablewec._base.atomic import output_transaction
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.wec_map import STATUS_NAMES, wec_map
from cablewec.cli import main
from cablewec.io.gridded import decode_flags, read_dataset, write_dataset
from cablewec.io.output import read_table
from tests.cases import EXAMPLES

CROSSED = str(EXAMPLES / "planar_crossed.toml")
SPATIAL = str(EXAMPLES / "spatial_8.toml")
GRID = ["-g", "x=-1:1:9", "-g", "y=-1:1:5"]


def _run(capsys, args):
    rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def _tree(path):
    return {str(f.relative_to(path)): f.read_bytes() for f in sorted(path.rglob("*"))
            if f.is_file()}


def _map(specs=("x=-1:1:9", "y=-1:1:5"), path=CROSSED, **q):
    robot = load_robot(path)
    return wec_map(robot, parse_grid(robot, list(specs)), make_query(robot, **q))


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_map_file_is_the_gridded_data_set(tmp_path, capsys, suffix):
    out = tmp_path / f"m{suffix}"
    rc, _, err = _run(capsys, ["map", CROSSED, *GRID, "--out", out])
    assert rc == 0, err
    ds = xr.open_zarr(out) if suffix == ".zarr" else xr.open_dataset(out)
    with ds:
        ds = ds.load()
    m = _map()
    xr.testing.assert_identical(ds, m.to_xarray(labels=False))
    xr.testing.assert_identical(decode_flags(ds), m.to_xarray())
    assert ds.wec.dims == ("x", "y") and ds.wec.attrs["units"] == "N"
    assert ds.x.attrs == {"units": "m", "long_name": "platform position x", "axis": "X"}
    assert ds.angle.attrs["units"] == "degree" and ds.angle.ndim == 0
    assert ds.x.values.tolist() == [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0]
    assert ds.status.dtype == np.int8
    assert ds.status.attrs["flag_meanings"].split() == list(STATUS_NAMES)
    assert np.asarray(ds.status.attrs["flag_values"]).tolist() == list(range(len(STATUS_NAMES)))
    assert ds.solver.attrs["flag_meanings"] == "engine highs"
    assert ds.attrs["Conventions"] == "CF-1.8"
    assert json.loads(ds.attrs["query"])["objective"] == "force"
    assert json.loads(ds.attrs["grid"])["shape"] == [9, 5]
    assert json.loads(ds.attrs["robot_definition"])["name"] == ds.attrs["robot"]
    notopt = ds.status.values != 0
    assert notopt.any() and np.isnan(ds.wec.values[notopt]).all()
    # the CSV of the same map, row by row in C order
    csv = tmp_path / "m.csv"
    assert _run(capsys, ["map", CROSSED, *GRID, "--out", csv])[0] == 0
    want, got = read_table(csv), read_table(out)
    for k in want:
        assert np.array_equal(got[k], want[k], equal_nan=True) if want[k].dtype.kind == "f" \
            else got[k].tolist() == want[k].tolist(), k


def test_netcdf_layout_for_other_readers(tmp_path, capsys):
    """What ncdump / MATLAB's ncread / Panoply see: dimensions x, y; coordinate variables without
    _FillValue; wec with _FillValue NaN; int8 flags (scipy reads the raw file)."""
    from scipy.io import netcdf_file

    out = tmp_path / "m.nc"
    assert _run(capsys, ["map", CROSSED, *GRID, "--out", out])[0] == 0
    with netcdf_file(out, "r", mmap=False) as nc:
        assert nc.version_byte == 2  # NetCDF 3, 64-bit offsets
        assert nc.dimensions == {"x": 9, "y": 5}
        assert nc.variables["wec"].dimensions == ("x", "y")
        assert np.isnan(nc.variables["wec"]._FillValue)
        assert not hasattr(nc.variables["x"], "_FillValue")
        assert nc.variables["x"].units == b"m"
        assert nc.variables["status"].data.dtype == np.int8
        assert nc.Conventions == b"CF-1.8"


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_same_input_same_bytes(tmp_path, capsys, suffix):
    files = []
    for chunk in ("3", "1000"):
        out = tmp_path / f"m{chunk}{suffix}"
        assert _run(capsys, ["map", CROSSED, *GRID, "--chunk", chunk, "--out", out])[0] == 0
        files.append(_tree(out) if suffix == ".zarr" else out.read_bytes())
    assert files[0] == files[1]


def test_pose_list_map_keeps_a_pose_dimension(tmp_path, capsys):
    poses = tmp_path / "p.csv"
    poses.write_text("x,y,angle\n0,0,0\n0.1,-0.2,5\n-0.3,0.25,-10\n")
    out = tmp_path / "p.nc"
    rc, _, err = _run(capsys, ["map", CROSSED, "--poses", poses, "--out", out])
    assert rc == 0, err
    with xr.open_dataset(out) as ds:
        assert ds.wec.dims == ("pose",) and ds.pose.values.tolist() == [0, 1, 2]
        assert ds.x.dims == ("pose",) and ds.x.values.tolist() == [0.0, 0.1, -0.3]
        assert ds.angle.values.tolist() == [0.0, 5.0, -10.0]
        assert ds.angle.attrs["units"] == "degree"
    csv = tmp_path / "p.csv.out.csv"
    assert _run(capsys, ["map", CROSSED, "--poses", poses, "--out", csv])[0] == 0
    assert np.array_equal(read_table(out)["wec"], read_table(csv)["wec"], equal_nan=True)


def test_spatial_workspace_compare_sweep_files(tmp_path, capsys):
    ws = tmp_path / "w.nc"
    assert _run(capsys, ["workspace", CROSSED, *GRID, "--out", ws])[0] == 0
    with xr.open_dataset(ws) as d:
        assert d.inside.dims == ("x", "y") and d.inside.dtype == bool
    cmp_ = tmp_path / "c.zarr"
    assert _run(capsys, ["compare", CROSSED, CROSSED, *GRID, "--out", cmp_])[0] == 0
    with xr.open_zarr(cmp_) as d:
        assert d.wec.dims == ("robot", "x", "y") and d.wec_min.dims == ("robot",)
    sw = tmp_path / "s.nc"
    assert _run(capsys, ["sweep", CROSSED, "--pose", "0,0", "--step", "30", "--out", sw])[0] == 0
    with xr.open_dataset(sw) as d:
        assert d.wec.dims == ("direction_angle",) and d.direction_angle.size == 12
    sp = tmp_path / "sp.nc"
    assert _run(capsys, ["map", SPATIAL, "-g", "x=-0.3:0.3:3", "-g", "rz=0:30:2", "--pose",
                         "0,0.1,0.05", "--direction", "+z", "--out", sp])[0] == 0
    with xr.open_dataset(sp) as d:
        assert d.wec.dims == ("x", "rz") and d.rz.attrs["units"] == "degree"
        assert float(d.y) == 0.1 and float(d.z) == 0.05


def test_flat_tables_go_to_zarr_over_rows(tmp_path, capsys):
    t = tmp_path / "t.zarr"
    assert _run(capsys, ["compare", CROSSED, *GRID, "--table", t])[0] == 0
    got = read_table(t)
    assert got["feasible"].shape == (1,)


def test_zarr_over_an_existing_store_is_replaced_other_paths_refused(tmp_path, capsys):
    out = tmp_path / "m.zarr"
    assert _run(capsys, ["map", CROSSED, *GRID, "--out", out])[0] == 0
    first = _tree(out)
    assert _run(capsys, ["map", CROSSED, *GRID, "--direction", "+y", "--out", out])[0] == 0
    assert _tree(out) != first and list(read_dataset(out).attrs["direction"]) == [0, 1]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.zarr"]  # no temporaries left
    for name, make in (("f.zarr", lambda p: p.write_text("mine")),
                       ("d.zarr", lambda p: (p.mkdir(), (p / "notes.txt").write_text("x")))):
        p = tmp_path / name
        make(p)
        before = _tree(p) if p.is_dir() else p.read_bytes()
        rc, _, err = _run(capsys, ["map", CROSSED, *GRID, "--out", p])
        assert rc == 2 and "not a Zarr store" in err and len(err.strip().splitlines()) == 1
        assert (_tree(p) if p.is_dir() else p.read_bytes()) == before


def test_interrupted_zarr_leaves_nothing(tmp_path):
    m = _map()
    out = tmp_path / "m.zarr"
    with pytest.raises(KeyboardInterrupt), output_transaction():
        write_dataset(out, m.to_xarray(labels=False))
        assert not out.exists()  # staged: replaced when the transaction ends
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []
    with output_transaction():
        write_dataset(out, m.to_xarray(labels=False))
    assert read_dataset(out, labels=True).status.dtype.kind == "U"
