"""io.output and the format modules: every format round-trips (read back with the format's own
reader: csv, numpy, scipy.io.loadmat, xarray), text of few values is stored as int8 codes and
their labels (NPZ, .mat) or CF flags (NetCDF), writes are atomic (io.atomic), bytes are
deterministic, bad input is one clear error and writes nothing."""

import csv
import json
import os
import time
import zipfile

import numpy as np
import pytest
import xarray as xr
from scipy.io import loadmat

from cablewec._base.atomic import atomic_open, atomic_path, atomic_write_bytes
from cablewec._base.errors import CablewecError
from cablewec.io import csv_table
from cablewec.io.columns import Categorical
from cablewec.io.output import read_table, write_table

STATUS = ["optimal", "infeasible", "invalid_pose", "solver_error"]


def _table(seed=0, rows=50):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=rows) * 10.0 ** rng.integers(-300, 300, size=rows)
    x[:4] = [0.1, -0.0, 1 / 3, 2.0**-1074]
    wec = rng.uniform(0, 200, size=rows)
    wec[rng.random(rows) < 0.3] = np.nan
    status = np.array(STATUS, dtype=str)[rng.integers(0, 4, size=rows)]
    return {"x": x, "wec": wec, "count": rng.integers(-5, 5, size=rows),
            "inside": rng.random(rows) < 0.5, "status": status}


def _no_temp_files(directory):
    return [p.name for p in directory.iterdir() if ".tmp" in p.name]


def test_csv_text_is_exact_and_nan_is_empty(tmp_path):
    p = write_table(tmp_path / "t.csv", {"x": np.array([0.1, -0.0, 1e-300]),
                                         "wec": np.array([np.nan, 3.5, 1 / 3]),
                                         "status": np.array(["infeasible", "optimal", "a,b"])})
    assert p.read_text() == ('x,wec,status\n0.1,,infeasible\n-0.0,3.5,optimal\n'
                             '1e-300,0.3333333333333333,"a,b"\n')


def test_csv_round_trip_bit_exact(tmp_path):
    cols = _table()
    p = write_table(tmp_path / "t.csv", cols)
    with open(p, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(cols)
    body = rows[1:]
    assert len(body) == 50
    x = np.array([float(r[0]) for r in body])
    assert np.array_equal(x.view(np.int64), cols["x"].view(np.int64))  # -0.0 and subnormals too
    wec = np.array([np.nan if r[1] == "" else float(r[1]) for r in body])
    assert np.array_equal(wec, cols["wec"], equal_nan=True)
    assert [int(r[2]) for r in body] == cols["count"].tolist()
    assert [r[3] == "true" for r in body] == cols["inside"].tolist()
    assert [r[4] for r in body] == cols["status"].tolist()


def test_npz_round_trip_and_meta(tmp_path):
    """Text of few values: int8 codes NAME and its labels NAME_labels (the sorted values
    present, or the given categories in their order); every other column as it is."""
    cols = _table(1)
    p = write_table(tmp_path / "t.npz", cols, meta={"robot": "r", "grid": {"shape": [5, 10]}})
    with np.load(p, allow_pickle=False) as z:
        assert z.files == ["x", "wec", "count", "inside", "status", "status_labels",
                           "cablewec_meta"]
        for k, v in cols.items():
            if k == "status":
                assert z[k].dtype == np.int8 and z["status_labels"].dtype.kind == "U"
                assert z["status_labels"].tolist() == sorted(STATUS)
                assert z["status_labels"][z[k]].tolist() == v.tolist()
                continue
            assert z[k].dtype == v.dtype
            assert np.array_equal(z[k], v, equal_nan=v.dtype.kind == "f")
        assert json.loads(str(z["cablewec_meta"])) == {"robot": "r", "grid": {"shape": [5, 10]}}
    with zipfile.ZipFile(p) as zf:
        assert {i.date_time for i in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}
        assert {i.external_attr >> 16 for i in zf.infolist()} == {0o644}
    given = write_table(tmp_path / "g.npz", cols, categories={"status": STATUS[::-1]})
    with np.load(given) as z:
        assert z["status_labels"].tolist() == STATUS[::-1]
        assert z["status_labels"][z["status"]].tolist() == cols["status"].tolist()


def test_netcdf_round_trip_codes_and_attributes(tmp_path):
    cols = _table(2)
    p = write_table(tmp_path / "t.nc", cols, meta={"robot": "r", "points": 50, "d": [1, 2]},
                    categories={"status": STATUS})
    with xr.open_dataset(p) as nc:
        assert dict(nc.sizes) == {"row": 50}
        assert nc.attrs["robot"] == "r" and nc.attrs["points"] == 50
        assert json.loads(nc.attrs["d"]) == [1, 2]
        assert np.array_equal(nc["x"].values, cols["x"])
        assert np.array_equal(nc["wec"].values, cols["wec"], equal_nan=True)
        assert np.array_equal(nc["count"].values, cols["count"])
        assert np.array_equal(nc["inside"].values, cols["inside"].astype(int))
        st = nc["status"]
        assert st.dtype == np.int8
        assert st.attrs["flag_meanings"].split() == STATUS
        assert list(st.attrs["flag_values"]) == [0, 1, 2, 3]
        codes = st.values.astype(int)
    assert np.array(STATUS)[codes].tolist() == cols["status"].tolist()
    back = read_table(p)
    assert back["status"].tolist() == cols["status"].tolist()


def test_netcdf_refuses_value_outside_categories(tmp_path):
    with pytest.raises(CablewecError, match="not among its categories"):
        write_table(tmp_path / "t.nc", {"status": np.array(["weird"])},
                    categories={"status": STATUS})
    assert not (tmp_path / "t.nc").exists()
    assert _no_temp_files(tmp_path) == []


def test_mat_round_trip_and_header(tmp_path):
    cols = _table(3)
    p = write_table(tmp_path / "t.mat", cols, meta={"k": 1})
    raw = loadmat(p, squeeze_me=True)
    assert np.array_equal(raw["x"], cols["x"])
    assert np.array_equal(raw["wec"], cols["wec"], equal_nan=True)
    assert np.array_equal(raw["count"], cols["count"])
    assert raw["status"].dtype == np.int8  # codes, and their labels as a cellstr
    assert raw["status_labels"].dtype == object and raw["status_labels"].tolist() == sorted(STATUS)
    assert raw["status_labels"][raw["status"]].tolist() == cols["status"].tolist()
    assert json.loads(str(raw["cablewec_meta"])) == {"k": 1}
    head = p.read_bytes()[:116]
    assert head.startswith(b"MATLAB 5.0 MAT-file") and b"Created on" not in head


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".nc", ".mat"])
def test_read_table_round_trip(tmp_path, suffix):
    cols = {"x": np.array([0.25, -1.5, 1e10]), "wec": np.array([1.0, np.nan, 2.0]),
            "status": np.array(["optimal", "infeasible", "optimal"])}
    back = read_table(write_table(tmp_path / f"t{suffix}", cols,
                                  categories={"status": STATUS}))
    assert np.array_equal(back["x"], cols["x"])
    assert np.array_equal(back["wec"], cols["wec"], equal_nan=True)
    assert back["status"].tolist() == cols["status"].tolist()


def test_bytes_are_deterministic(tmp_path):
    cols = _table(4)
    meta = {"robot": {"name": "r"}, "n": 3}
    first = {s: write_table(tmp_path / f"a{s}", cols, meta=meta).read_bytes()
             for s in (".csv", ".npz", ".nc", ".mat")}
    time.sleep(1.1)  # any timestamp in a header would now differ
    for s, data in first.items():
        assert write_table(tmp_path / f"b{s}", cols, meta=meta).read_bytes() == data, s


def test_bad_suffix_names_file_and_formats(tmp_path):
    target = tmp_path / "t.xlsx"
    with pytest.raises(CablewecError) as e:
        write_table(target, {"x": np.zeros(2)})
    msg = str(e.value)
    assert "t.xlsx" in msg and ".csv" in msg and ".nc" in msg and "\n" not in msg
    assert not target.exists()
    with pytest.raises(CablewecError, match="no suffix"):
        write_table(tmp_path / "t", {"x": np.zeros(2)})


@pytest.mark.parametrize("cols, match", [
    ({}, "at least one column"),
    ({"x": np.zeros(2), "y": np.zeros(3)}, "has 3 rows"),
    ({"1x": np.zeros(2)}, "column name"),
    ({"a b": np.zeros(2)}, "column name"),
    ({"x": np.zeros((2, 2))}, "1-D"),
    ({"x": np.zeros(2, complex)}, "unsupported type"),
])
def test_bad_columns(tmp_path, cols, match):
    with pytest.raises(CablewecError, match=match):
        write_table(tmp_path / "t.csv", cols)
    assert list(tmp_path.iterdir()) == []


def test_missing_directory(tmp_path):
    with pytest.raises(CablewecError, match="does not exist"):
        write_table(tmp_path / "nope" / "t.csv", {"x": np.zeros(1)})


def test_interrupted_write_keeps_old_file(tmp_path, monkeypatch):
    target = tmp_path / "t.csv"
    target.write_text("old contents\n")
    calls = []

    def boom(arr):
        calls.append(1)
        if len(calls) > 3:  # after the first chunk has been written to the temporary file
            raise KeyboardInterrupt
        return real(arr)

    real = csv_table._csv_cells
    monkeypatch.setattr(csv_table, "_CSV_CHUNK", 2)
    monkeypatch.setattr(csv_table, "_csv_cells", boom)
    with pytest.raises(KeyboardInterrupt):
        write_table(target, {"x": np.arange(10.0), "y": np.arange(10.0)})
    assert target.read_text() == "old contents\n"
    assert _no_temp_files(tmp_path) == []


def test_atomic_path_replaces_only_on_success(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".png"
        tmp.write_bytes(b"half")
        raise RuntimeError("writer failed")
    assert target.read_bytes() == b"old"
    assert _no_temp_files(tmp_path) == []
    with atomic_path(target) as tmp:
        tmp.write_bytes(b"new")
        assert target.read_bytes() == b"old"
    assert target.read_bytes() == b"new"
    assert _no_temp_files(tmp_path) == []


def test_atomic_writers_and_file_mode(tmp_path):
    umask = os.umask(0o022)
    try:
        p = atomic_write_bytes(tmp_path / "a.bin", b"\x00\x01")
        assert p.read_bytes() == b"\x00\x01"
        assert os.stat(p).st_mode & 0o777 == 0o644
        os.chmod(p, 0o600)
        atomic_write_bytes(p, b"again")
        assert os.stat(p).st_mode & 0o777 == 0o600  # an existing file keeps its mode
    finally:
        os.umask(umask)
    with atomic_open(tmp_path / "b.txt", "w", encoding="utf-8") as f:
        f.write("text")
    assert (tmp_path / "b.txt").read_text() == "text"
    with pytest.raises(ValueError):
        with atomic_open(tmp_path / "c.txt", "a"):
            pass


def test_matplotlib_figure_through_atomic_path(tmp_path):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    with atomic_path(tmp_path / "f.svg") as tmp:
        fig.savefig(tmp)
    plt.close(fig)
    assert (tmp_path / "f.svg").read_text().lstrip().startswith("<?xml")


def naive_csv(cols: dict) -> bytes:
    """The CSV bytes as written cell by cell (the writer before issue 15's vectorised one)."""
    def cell(v):
        if isinstance(v, float):
            return "" if v != v else repr(v)
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int):
            return str(v)
        return '"' + v.replace('"', '""') + '"' if any(c in v for c in ',"\n\r') else v

    names = list(cols)
    lines = [",".join(names)]
    for row in zip(*(np.asarray(cols[n]).tolist() for n in names), strict=True):
        lines.append(",".join(cell(v) for v in row))
    return ("\n".join(lines) + "\n").encode("utf-8")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fast_csv_writer_writes_the_naive_bytes(tmp_path, monkeypatch, seed):
    """The vectorised CSV writer (few-valued columns formatted once per value, rows joined in
    one numpy pass) gives the bytes of a cell-by-cell writer, across chunk boundaries."""
    rng = np.random.default_rng(seed)
    n = 3000
    grid = np.repeat(np.linspace(-0.93, 0.93, 31), 100)[:n]
    wide = 10.0 ** rng.uniform(-300, 300, n) * rng.choice([-1, 1], n)
    wide[rng.random(n) < 0.1] = np.nan
    wide[:4] = [0.0, -0.0, 5e-324, 1e16]
    words = np.array(["optimal", "a,b", 'say "x"', "line\nbreak", "é ü ∑", ""])
    cols = {"x": grid, "wec": wide, "k": rng.integers(-5, 5, n), "ok": rng.random(n) < 0.5,
            "status": words[rng.integers(0, len(words), n)], "few": np.where(
                rng.random(n) < 0.5, np.nan, 0.1)}
    monkeypatch.setattr(csv_table, "_CSV_CHUNK", 257)
    p = tmp_path / "t.csv"
    write_table(p, cols)
    assert p.read_bytes() == naive_csv(cols)


def test_csv_text_with_a_nul_is_refused_and_nothing_written(tmp_path):
    """A NUL inside a text cell cannot travel through the fixed-width cells: refused, naming the
    column; no file and no temporary file is left."""
    with pytest.raises(CablewecError, match="column 's' holds a NUL character"):
        write_table(tmp_path / "x.csv", {"s": np.array(["a", "b\x00c"])})
    assert list(tmp_path.iterdir()) == []


# -- categorical text columns ---------------------------------------------------------------------

@pytest.mark.parametrize("suffix", [".csv", ".npz", ".nc", ".mat"])
@pytest.mark.parametrize("given", [None, STATUS + ["outside"]])
def test_categorical_writes_the_same_bytes_as_its_text(tmp_path, suffix, given):
    """A Categorical column is written byte for byte as the text column it stands for, in every
    format, with or without the NetCDF category list; labels never used and a label with a comma
    (quoted in CSV) included."""
    rng = np.random.default_rng(3)
    labels = ("optimal", "infeasible", "a, b", "unused")
    codes = rng.integers(0, 3, size=200 + 70001)  # more rows than one CSV chunk
    base = {"x": rng.normal(size=codes.size)}
    cats = {"status": given if given is None else [*given, "a, b", "unused"]}
    text = write_table(tmp_path / f"t{suffix}", {**base, "status": np.array(labels)[codes]},
                       meta={"k": 1}, categories=cats)
    cat = write_table(tmp_path / f"c{suffix}",
                      {**base, "status": Categorical(codes.astype(np.int8), labels)},
                      meta={"k": 1}, categories=cats)
    assert text.read_bytes() == cat.read_bytes()


def test_categorical_codes_are_checked(tmp_path):
    bad = [Categorical(np.array([0, 2]), ("a", "b")),
           Categorical(np.array([0.0, 1.0]), ("a", "b")),
           Categorical(np.array([[0]]), ("a",))]
    for i, col in enumerate(bad):
        with pytest.raises(CablewecError, match="categorical"):
            write_table(tmp_path / f"b{i}.csv", {"s": col})
    with pytest.raises(CablewecError, match="NUL"):
        write_table(tmp_path / "n.csv", {"s": Categorical(np.array([0]), ("a\x00",))})
    assert not list(tmp_path.iterdir())


def test_nc_table_with_text_beyond_ascii(tmp_path):
    """A robot named "Roboter für Übung" in a flat table (compare --table t.nc): scipy's
    NetCDF-3 writer takes only ASCII text attributes, so such text is written as UTF-8 bytes,
    which xarray reads back as the text (was a UnicodeEncodeError traceback)."""
    import xarray as xr

    labels = ("Roboter für Übung", "suspended 4")
    path = tmp_path / "t.nc"
    write_table(path, {"robot": Categorical(np.array([0, 1]), labels),
                       "v": np.array([1.0, 2.0])},
                meta={"note": "Übung", "n": 1})
    back = read_table(path)
    assert back["robot"].tolist() == ["Roboter_für_Übung", "suspended_4"]  # CF: no blanks
    with xr.open_dataset(path) as ds:
        assert ds.attrs["note"] == "Übung" and ds.attrs["n"] == 1


@pytest.mark.parametrize("suffix", [".npz", ".mat", ".csv"])
def test_categorical_with_repeated_labels_writes_its_text(suffix, tmp_path):
    """Two codes of one label (and an unused label) change nothing: the same bytes as the
    text column."""
    codes = np.repeat(np.array([0, 2, 1, 0, 2]), 4000)
    cat = Categorical(codes, ("optimal", "unused", "optimal", "x")[:3])
    write_table(tmp_path / f"c{suffix}", {"s": cat})
    write_table(tmp_path / f"t{suffix}", {"s": cat.strings()})
    assert (tmp_path / f"c{suffix}").read_bytes() == (tmp_path / f"t{suffix}").read_bytes()


@pytest.mark.parametrize("suffix", [".npz", ".mat"])
def test_map_like_tables_read_back(suffix, tmp_path):
    """A map-like table of every column kind: the arrays read back equal (NaN for NaN, bit for
    bit), text decoded from its codes by read_table; with numpy / loadmat: codes and labels."""
    rng = np.random.default_rng(8)
    R = 5000
    wec = rng.normal(size=R)
    wec[100:900] = np.nan
    status = Categorical(np.repeat(rng.integers(0, 2, 50), R // 50), ("optimal", "infeasible"))
    noisy = Categorical(rng.integers(0, 2, R), ("optimal", "infeasible"))
    cols = {"x": np.repeat(np.linspace(-1, 1, 50), R // 50),
            "y": np.tile(np.linspace(-1, 1, 50), R // 50), "wec": wec, "status": status,
            "noisy": noisy, "n": np.arange(R), "ok": rng.random(R) < 0.5}
    path = tmp_path / f"t{suffix}"
    write_table(path, cols, meta={"robot": "r"})
    back = read_table(path)
    assert list(back) == list(cols)
    for name, col in cols.items():
        want = col.strings() if isinstance(col, Categorical) else col
        got = np.asarray(back[name]).ravel()
        if want.dtype.kind == "f":
            assert np.array_equal(got.view(np.uint64), want.view(np.uint64)), name
        else:
            assert np.array_equal(got.astype(want.dtype), want), name
    raw = (dict(np.load(path)) if suffix == ".npz"
           else loadmat(path, squeeze_me=True, chars_as_strings=True))
    assert raw["x"].dtype == np.float64 and raw["status"].dtype == np.int8
    assert list(raw["status_labels"]) == ["infeasible", "optimal"]  # sorted, present
    assert np.array_equal(np.asarray(raw["status_labels"])[raw["status"]], status.strings())


@pytest.mark.parametrize("suffix", [".npz", ".mat", ".nc"])
def test_text_of_many_values_and_odd_labels(suffix, tmp_path):
    """More than 127 distinct values: text in NPZ and .mat (int32 flag codes in NetCDF); an
    empty label, a non-ASCII one, one label only, no rows at all: all read back."""
    many = np.array([f"robot {i}" for i in range(200)])
    write_table(tmp_path / f"m{suffix}", {"name": many, "v": np.arange(200.0)})
    assert read_table(tmp_path / f"m{suffix}")["name"].tolist() == [
        n.replace(" ", "_") if suffix == ".nc" else n for n in many]  # CF meanings: no blanks
    if suffix == ".npz":
        with np.load(tmp_path / "m.npz") as z:
            assert z["name"].dtype.kind == "U" and "name_labels" not in z.files
    if suffix == ".nc":
        with xr.open_dataset(tmp_path / "m.nc") as ds:
            assert ds["name"].dtype == np.int32
    odd = {"s": np.array(["", "é ü", "", "x"]), "one": np.array(["only"] * 4)}
    back = read_table(write_table(tmp_path / f"o{suffix}", odd))
    assert back["s"].tolist() == ["", "é_ü" if suffix == ".nc" else "é ü", "", "x"]
    assert back["one"].tolist() == ["only"] * 4
    if suffix != ".nc":  # NetCDF refuses a table of no rows
        back = read_table(write_table(tmp_path / f"e{suffix}",
                                      {"s": np.array([], dtype=str), "v": np.zeros(0)}))
        assert back["s"].size == 0 and back["v"].size == 0


def test_a_column_named_as_labels_is_refused(tmp_path):
    """NAME_labels beside NAME would be read as NAME's labels: refused in every format."""
    for cols in ({"status": np.array(["a"]), "status_labels": np.array([1.0])},
                 {"s": Categorical(np.array([0]), ("a",)), "s_labels": np.array(["b"])},
                 {"n": np.array([1]), "n_labels": np.array(["b"])}):
        with pytest.raises(CablewecError, match="labels of column"):
            write_table(tmp_path / "t.npz", cols)
    write_table(tmp_path / "t.npz", {"m": np.array([1]), "n_labels": np.array(["fine"])})
    assert read_table(tmp_path / "t.npz")["n_labels"].tolist() == ["fine"]
    assert list(tmp_path.iterdir()) == [tmp_path / "t.npz"]
