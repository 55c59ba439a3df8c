"""One table per result (issue 22, item 2): a sweep, a map and a workspace write the same
columns with the same values in every format (.csv, .npz, .mat, .nc, .zarr) and in
``to_xarray()`` / ``to_pandas()``; each file is read back here with its own reader (csv,
numpy, scipy.io.loadmat, xarray), not with cablewec's. A sweep's lost sets (``--lose``) are
checked against an independent worst case over the reduced wrench matrices (oracles.py) and
against ``cablewec wec --lose 1 --json`` along the same direction."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
import xarray as xr
from scipy.io import loadmat

import cablewec as cw
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.wec_map import wec_map
from cablewec.cli import main
from cablewec.io.robot_file import load_robot
from cablewec.model.query import make_query
from tests.cases import EXAMPLES
from tests.oracles import close, independent_W, lost_worst, orthogonal_rows, primal_wec

CROSSED = EXAMPLES / "planar_crossed.toml"
SPATIAL = EXAMPLES / "spatial_8.toml"
FORMATS = (".csv", ".npz", ".mat", ".nc", ".zarr")
TEXT = {"status", "solver", "lost"}


def _run(capsys, *args):
    rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def _cell(name, v):
    """One value as every format's reader should agree on it: a lost set as a tuple of cable
    numbers, a status / solver as text, anything else as a float (NaN for none)."""
    if name == "lost":
        if isinstance(v, str | np.str_):
            return tuple(int(c) for c in str(v).split())
        return tuple(int(c) for c in np.atleast_1d(v))
    if name in TEXT:
        return str(v).strip()
    if isinstance(v, str | np.str_):
        v = str(v)
        if v in ("", "True", "False", "true", "false"):
            return {"": math.nan, "True": 1.0, "true": 1.0}.get(v, 0.0)
    return float(v)


def _norm(cols: dict) -> dict:
    return {k: [_cell(k, v) for v in vals] for k, vals in cols.items()}


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [r[k] for r in rows] for k in rows[0]}


def _decode(raw: dict) -> dict:
    """Columns of NPZ / .mat variables: a text column is its int8 codes NAME and its labels
    NAME_labels (labels[code] the row's text)."""
    out = {}
    for k, v in raw.items():
        if k.endswith("_labels") or k == "cablewec_meta":
            continue
        if f"{k}_labels" in raw:
            assert np.asarray(v).dtype == np.int8, k
            labels = [str(s) for s in np.atleast_1d(raw[f"{k}_labels"])]
            v = [labels[c] for c in np.atleast_1d(v)]
        out[k] = list(np.atleast_1d(v))
    return out


def _read_npz(path):
    with np.load(path, allow_pickle=False) as z:
        return _decode({k: z[k] for k in z.files})


def _read_mat(path):
    raw = loadmat(path, squeeze_me=True, chars_as_strings=True)
    return _decode({k: v for k, v in raw.items() if not k.startswith("__")})


def _flat_dataset(ds, *, keep_scalars=()):
    """A data set's points as rows in C order over the dimensions of its widest data
    variable: every coordinate over them and every data variable (CF flags decoded, a lost
    set a row of cable numbers); scalar coordinates only if named in ``keep_scalars``."""
    names = list(ds.data_vars)
    widest = max(names, key=lambda n: len([d for d in ds[n].dims if d != "lost_cable"]))
    dims = [d for d in ds[widest].dims if d != "lost_cable"]
    shape = tuple(ds.sizes[d] for d in dims)
    out = {}
    for name in [*ds.coords, *names]:
        var = ds[name]
        if var.ndim == 0:
            if name in keep_scalars:
                out[name] = [var.values.item()] * math.prod(shape)
            continue
        if "lost_cable" in var.dims:
            vals = var.transpose(*dims, "lost_cable").values
            out[name] = [tuple(r) for r in vals.reshape(-1, vals.shape[-1])]
            continue
        vals = var.broadcast_like(ds[widest].isel({d: 0 for d in ds[widest].dims
                                                   if d == "lost_cable"}))
        vals = np.asarray(vals.transpose(*dims).values).reshape(-1)
        meanings = var.attrs.get("flag_meanings")
        if meanings is not None:
            labels = meanings.split(" ")
            vals = [labels[int(c)] for c in vals]
        out[name] = list(vals)
    return out


def _read_nc(path, **kw):
    with xr.open_dataset(path) as ds:
        return _flat_dataset(ds.load(), **kw)


def _read_zarr(path, **kw):
    with xr.open_zarr(path) as ds:
        return _flat_dataset(ds.load(), **kw)


def _read(path, **kw):
    return _norm({".csv": _read_csv, ".npz": _read_npz, ".mat": _read_mat,
                  ".nc": lambda p: _read_nc(p, **kw),
                  ".zarr": lambda p: _read_zarr(p, **kw)}[path.suffix](path))


def _frame_columns(df):
    flat = df.reset_index()
    return _norm({k: list(flat[k]) for k in flat.columns})


def _same(a: dict, b: dict, what: str) -> None:
    assert set(a) == set(b), (what, sorted(a), sorted(b))
    for k in a:
        assert len(a[k]) == len(b[k]), (what, k)
        for x, y in zip(a[k], b[k], strict=True):
            same = (x == y) or (isinstance(x, float) and isinstance(y, float)
                                and math.isnan(x) and math.isnan(y))
            assert same, (what, k, a[k], b[k])


def _write_all(capsys, tmp_path, *args):
    outs = [tmp_path / f"t{s}" for s in FORMATS]
    rc, out, err = _run(capsys, *args, *[a for p in outs for a in ("--out", p)], "--json")
    assert rc == 0, err
    return outs, json.loads(out)


# -- sweep -------------------------------------------------------------------------------------
SWEEPS = [
    # the hostile run's command: every direction infeasible with one cable lost
    (["--pose", "0.3,-0.2,5", "--step", "30", "--lose", "1"], [], 1),
    # torque free: optimal and infeasible directions, several worst sets
    (["--pose", "0.3,-0.2,5", "--step", "30", "--free", "t", "--lose", "1"], ["t"], 1),
    (["--pose", "0.3,-0.2,5", "--step", "30", "--free", "t"], ["t"], 0),
    (["--pose", "0.3,-0.2,5", "--step", "30"], [], 0),
]


@pytest.mark.parametrize("args, free, lose", SWEEPS)
def test_sweep_every_format_holds_the_one_table(capsys, tmp_path, args, free, lose):
    outs, summary = _write_all(capsys, tmp_path, "sweep", CROSSED, *args)
    want = {"direction_angle", "wec", "status", "solver"} | ({"lost"} if lose else set())
    tables = {p.suffix: _read(p) for p in outs}
    ref = tables[".csv"]
    assert set(ref) == want
    assert list(_read_csv(outs[0])) == ["direction_angle", "wec", *(["lost"] if lose else []),
                                        "status", "solver"]
    for suffix, t in tables.items():
        _same(t, ref, suffix)
    # the Python API's labelled views: the same table
    s = cw.sweep(str(CROSSED), [0.3, -0.2, 5], step=30, free=free, lose=lose)
    _same(_norm(_flat_dataset(s.to_xarray())), ref, "to_xarray")
    _same(_norm(_flat_dataset(s.to_xarray(labels=False))), ref, "to_xarray(labels=False)")
    _same(_frame_columns(s.to_pandas()), ref, "to_pandas")
    _same(_norm(s.columns()), ref, "columns")
    assert len(s.to_pandas()) == 12  # one row per direction, whatever the lost sets' size

    # the values and lost sets against an independent worst case over the reduced robots
    robot = load_robot(CROSSED)
    pose = [0.3, -0.2, math.radians(5)]
    assert ref["direction_angle"] == [float(a) for a in range(0, 360, 30)]
    optimal = 0
    for j, a_deg in enumerate(ref["direction_angle"]):
        a = math.radians(a_deg)
        d = [math.cos(a), math.sin(a)]
        fix = [(np.array([-math.sin(a), math.cos(a), 0.0]), 0.0)] if free else None
        if not lose:
            W = independent_W(robot, np.array(pose))
            v = primal_wec(W[:, :-1], W[:, -1], d, robot.t_min, robot.t_max, fix=fix)
            if v is None:
                assert ref["status"][j] == "infeasible" and math.isnan(ref["wec"][j])
            else:
                optimal += 1
                assert ref["status"][j] == "optimal" and close(ref["wec"][j], v)
            continue
        value, found = lost_worst(robot, pose, d, 1, fix=fix)
        if value is None:
            assert ref["status"][j] == "infeasible" and math.isnan(ref["wec"][j])
            assert ref["lost"][j] == found  # the first set that leaves it infeasible
        else:
            optimal += 1
            assert ref["status"][j] == "optimal" and close(ref["wec"][j], value)
            assert ref["lost"][j] == next(s for v, s in found if close(v, value))
        # ... and what `cablewec wec --lose 1 --json` reports along that direction
        rc, out, err = _run(capsys, "wec", CROSSED, "--pose", "0.3,-0.2,5", "--direction",
                            f"{a_deg:g}", *(["--free", "t"] if free else []), "--lose", "1",
                            "--json")
        assert rc == 0, err
        w = json.loads(out)
        assert tuple(w["lost"]) == ref["lost"][j] and w["status"] == ref["status"][j]
    if free:
        assert optimal > 0  # the case exercises optimal directions too
    if lose:
        assert summary["lose"] == 1


def test_spatial_sweep_every_format_holds_the_one_table(capsys, tmp_path):
    outs, _ = _write_all(capsys, tmp_path, "sweep", SPATIAL, "--pose", "0.2,0.4,0", "-n", "8",
                         "--free", "t_d", "--free", "t_o1", "--free", "t_o2", "--lose", "2")
    tables = {p.suffix: _read(p) for p in outs}
    ref = tables[".csv"]
    assert set(ref) == {"dx", "dy", "dz", "wec", "lost", "status", "solver"}
    assert all(len(s) == 2 for s in ref["lost"])  # two cables per set, in every format
    for suffix, t in tables.items():
        _same(t, ref, suffix)
    s = cw.sweep(str(SPATIAL), [0.2, 0.4, 0], directions=8, free=["t_d", "t_o1", "t_o2"],
                 lose=2)
    _same(_norm(_flat_dataset(s.to_xarray())), ref, "to_xarray")
    df = s.to_pandas()  # indexed by the direction's number (no coordinate: not a column)
    assert df.index.name == "direction" and df.index.tolist() == list(range(8))
    _same(_norm({k: list(df[k]) for k in df.columns}), ref, "to_pandas")
    robot = load_robot(SPATIAL)
    for j in range(8):
        d = np.array([ref["dx"][j], ref["dy"][j], ref["dz"][j]])
        # the forces orthogonal to d held at 0, the torques free
        e = np.zeros(6)
        e[:3] = d
        fix = [(r, 0.0) for r in orthogonal_rows(e) if not np.any(r[3:])]
        value, found = lost_worst(robot, [0.2, 0.4, 0, 0, 0, 0], d, 2, fix=fix)
        if value is None:
            assert ref["status"][j] == "infeasible" and ref["lost"][j] == found
        else:
            assert ref["status"][j] == "optimal" and close(ref["wec"][j], value)
            assert ref["lost"][j] == next(s for v, s in found if close(v, value))


# -- map, workspace ----------------------------------------------------------------------------
def test_map_with_lost_sets_every_format_holds_the_one_table(capsys, tmp_path):
    outs, _ = _write_all(capsys, tmp_path, "map", CROSSED, "-g", "x=-0.3:0.3:3", "-g",
                         "y=-0.2:0.2:2", "--free", "t", "--lose", "2")
    # the flat formats write the positions (x, y); the data sets hold the angle not gridded as
    # a scalar coordinate besides (the base pose), which is not a column
    tables = {p.suffix: _read(p) for p in outs}
    ref = tables[".csv"]
    assert set(ref) == {"x", "y", "wec", "lost", "status", "solver"}
    assert all(len(s) == 2 for s in ref["lost"])
    for suffix, t in tables.items():
        _same(t, ref, suffix)
    m = cw.map(str(CROSSED), {"x": (-0.3, 0.3, 3), "y": (-0.2, 0.2, 2)}, free="t", lose=2)
    _same(_norm(_flat_dataset(m.to_xarray())), ref, "to_xarray")
    df = m.to_pandas()
    assert len(df) == 6 and list(df.index.names) == ["x", "y"]  # no lost_cable level
    _same(_frame_columns(df), ref, "to_pandas")


def test_spatial_map_repeats_the_position_not_gridded_everywhere(capsys, tmp_path):
    outs, _ = _write_all(capsys, tmp_path, "map", SPATIAL, "-g", "x=-0.3:0.3:3", "-g",
                         "y=-0.2:0.2:2", "--pose", "0,0,0.05", "--direction", "+z")
    tables = {p.suffix: _read(p, keep_scalars=("z",)) for p in outs}
    ref = tables[".csv"]
    assert set(ref) == {"x", "y", "z", "wec", "status", "solver"} and ref["z"] == [0.05] * 6
    for suffix, t in tables.items():
        _same(t, ref, suffix)
    robot = load_robot(SPATIAL)
    g = parse_grid(robot, ["x=-0.3:0.3:3", "y=-0.2:0.2:2"], "0,0,0.05")
    m = wec_map(robot, g, make_query(robot, direction="+z"))  # what `cablewec map` computes
    _same(_frame_columns(m.to_pandas()), ref, "to_pandas")
    _same(_norm(m.columns()), ref, "columns")


def test_workspace_every_format_holds_the_one_table(capsys, tmp_path):
    outs, _ = _write_all(capsys, tmp_path, "workspace", CROSSED, "-g", "x=-1:1:5", "-g",
                         "y=-1:1:4")
    tables = {p.suffix: _read(p) for p in outs}
    ref = tables[".csv"]
    assert set(ref) == {"x", "y", "inside", "solver"}  # solver: it was in .nc only
    for suffix, t in tables.items():
        _same(t, ref, suffix)
    ws = cw.workspace(str(CROSSED), {"x": (-1, 1, 5), "y": (-1, 1, 4)})
    _same(_frame_columns(ws.to_pandas()), ref, "to_pandas")


# -- one pose ----------------------------------------------------------------------------------
def test_wec_result_views_keep_the_lost_set(capsys):
    rc, out, err = _run(capsys, "wec", CROSSED, "--pose", "0.3,-0.2,5", "--direction", "60",
                        "--free", "t", "--lose", "1", "--json")
    assert rc == 0, err
    want = json.loads(out)["lost"]
    r = cw.wec(str(CROSSED), [0.3, -0.2, 5], direction=60, free="t", lose=1)
    assert r.to_dict()["lost"] == want
    ds = r.to_xarray()
    assert ds.lost.dims == ("lost_cable",) and ds.lost.values.tolist() == want
    assert r.to_pandas().attrs["lost"] == want
    value, found = lost_worst(load_robot(CROSSED), [0.3, -0.2, math.radians(5)],
                              [0.5, math.sqrt(3) / 2], 1,
                              fix=[(np.array([-math.sqrt(3) / 2, 0.5, 0.0]), 0.0)])
    assert value is not None and close(r.value, value)  # optimal along 60 degrees
    assert tuple(want) == next(s for v, s in found if close(v, value))
    intact = cw.wec(str(CROSSED), [0.3, -0.2, 5], direction=60, free="t")
    assert "lost" not in intact.to_xarray() and "lost" not in intact.to_pandas().attrs
