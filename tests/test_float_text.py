"""CSV float text: the fast (orjson) path writes exactly repr's text, and its guard can fail."""

import zipfile

import numpy as np
import pytest
import scipy.io

from cablewec.io import float_text, mat_table, output
from cablewec.io.columns import Categorical
from cablewec.io.float_text import float_cells, repr_cells

orjson = pytest.importorskip("orjson")


def _every_exponent(rng, size):
    """Doubles from random bit patterns (every exponent, subnormals, both signs), plus the
    bounds of repr's notations and map-like values."""
    bits = rng.integers(0, 2**64 - 1, size=size, dtype=np.uint64, endpoint=True)
    edges = np.array([0.0, -0.0, 1e-4, np.nextafter(1e-4, 0), 1e16, np.nextafter(1e16, 0),
                      9999999999999998.0, 5e-324, -5e-324, 2.2250738585072014e-308,
                      1.7976931348623157e308, np.inf, -np.inf, np.nan, 0.1, 0.3, 2.0**53,
                      2.0**53 + 2, 1e22, 1e23, 123.0, -1.5e-5])
    return np.concatenate([bits.view(np.float64), edges, rng.random(size) * 100,
                           rng.normal(size=size) * 1e-3, np.round(rng.random(size), 3)])


def _by_repr(a):
    return [b"" if v != v else repr(v).encode() for v in a.tolist()]


def test_worked_cells():
    assert float_cells(np.array([0.1, 1e-05, np.nan, 1e16, -2.0, np.inf, -0.0])).tolist() == [
        b"0.1", b"1e-05", b"", b"1e+16", b"-2.0", b"inf", b"-0.0"]
    assert float_cells(np.array([])).tolist() == []


def test_fast_path_is_repr_on_every_exponent():
    assert float_text.orjson_agrees()  # the installed orjson takes the fast path
    rng = np.random.default_rng(20261217)
    for _ in range(2):
        a = _every_exponent(rng, 150_000)  # 1.2e6 doubles in all
        assert float_cells(a).tolist() == _by_repr(a)


def test_repr_path_is_repr():
    a = _every_exponent(np.random.default_rng(5), 20_000)
    assert repr_cells(a).tolist() == _by_repr(a)


def test_guard_refuses_an_orjson_with_other_notation(monkeypatch):
    """An orjson that writes 1e30 where repr writes 1e+30 (versions before 3.10) is not used:
    the guard must see it, and the cells stay repr's."""
    real = orjson.dumps

    def old_style(obj, option=None):
        return real(obj, option=option).replace(b"e+", b"e")

    monkeypatch.setattr(orjson, "dumps", old_style)
    float_text.orjson_agrees.cache_clear()
    try:
        assert not float_text.orjson_agrees()
        a = np.array([7.950057324676988e30, 1.5, np.nan])
        assert float_cells(a).tolist() == [b"7.950057324676988e+30", b"1.5", b""]
    finally:
        monkeypatch.undo()
        float_text.orjson_agrees.cache_clear()


def _table(rng, rows):
    v = rng.random(rows) * 100
    v[rng.random(rows) < 0.1] = np.nan
    v[rng.random(rows) < 0.01] = rng.random() * 1e-6
    v[5] = np.inf
    grid = np.round(np.linspace(-1, 1, 101), 12)
    return {"x": np.repeat(grid, rows // 101 + 1)[:rows], "y": np.resize(grid, rows), "wec": v,
            "status": Categorical(np.isnan(v).astype(np.int8), ("optimal", "infeasible")),
            "ok": ~np.isnan(v), "n": np.arange(rows), "text": np.resize(["a", "b,c"], rows)}


def test_csv_file_same_bytes_either_path(tmp_path, monkeypatch):
    cols = _table(np.random.default_rng(7), 150_000)
    output.write_table(tmp_path / "fast.csv", cols)
    monkeypatch.setattr(float_text, "orjson_agrees", lambda: False)
    output.write_table(tmp_path / "repr.csv", cols)
    fast = (tmp_path / "fast.csv").read_bytes()
    assert fast == (tmp_path / "repr.csv").read_bytes()
    line = fast.split(b"\n")[6].decode()  # row 5: the infinity
    assert line.split(",")[2] == "inf"


def test_signed_zeros_keep_their_text_in_a_column_of_few_values(tmp_path):
    col = np.resize([0.0, -0.0, 1.5], 3000)  # few values: formatted once per value
    output.write_table(tmp_path / "z.csv", {"v": col})
    assert (tmp_path / "z.csv").read_bytes().decode().split("\n")[1:4] == ["0.0", "-0.0", "1.5"]


def test_npz_and_mat_store_what_does_not_shrink(tmp_path):
    cols = _table(np.random.default_rng(8), 200_000)
    output.write_table(tmp_path / "t.npz", cols)
    with zipfile.ZipFile(tmp_path / "t.npz") as z:
        kinds = {i.filename: i.compress_type for i in z.infolist()}
    assert kinds["wec.npy"] == zipfile.ZIP_STORED  # random doubles
    assert kinds["x.npy"] == kinds["status.npy"] == zipfile.ZIP_DEFLATED
    with np.load(tmp_path / "t.npz") as d:
        np.testing.assert_array_equal(d["wec"], cols["wec"])
        assert d["status"].dtype == np.int8
        np.testing.assert_array_equal(d["status_labels"][d["status"]], cols["status"].strings())
    output.write_table(tmp_path / "t.mat", cols)
    m = scipy.io.loadmat(tmp_path / "t.mat")
    assert m["__header__"].startswith(mat_table.MAT_HEADER)
    np.testing.assert_array_equal(m["wec"][:, 0], cols["wec"])
    np.testing.assert_array_equal(m["x"][:, 0], cols["x"])
    labels = [str(c[0]) for c in m["status_labels"][:, 0]]  # a cellstr
    assert [labels[k] for k in m["status"][:, 0]] == cols["status"].strings().tolist()
    # compressed where that shrinks it many times (x, codes), stored where not (wec)
    raw = (tmp_path / "t.mat").read_bytes()
    assert cols["wec"].tobytes() in raw and cols["x"].tobytes() not in raw
