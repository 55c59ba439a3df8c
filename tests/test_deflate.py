"""The fast NPZ and .mat writers' parts: deflate streams built from pieces (io/deflate.py), the
zip archive written from them (io/zip_archive.py) and MAT 5 elements built by hand
(io/mat_elements.py), each against an independent reader or writer: ``zlib.decompress`` and
``zlib.crc32``, ``zipfile`` / ``numpy.load``, and ``scipy.io.savemat`` / ``loadmat``."""

from __future__ import annotations

import io
import zipfile
import zlib

import numpy as np
import pytest

from cablewec.io import deflate as dfl
from cablewec.io import zip_archive
from cablewec.io.mat_elements import column_element, compressed
from cablewec.io.output import Categorical, read_table, write_table


def _inflate(pieces) -> bytes:
    return zlib.decompress(b"".join(bytes(p) for p in pieces), -15)


def _run_pattern(rng, R):
    """Codes of R rows in runs: long, short, single, and one run past the largest block."""
    lengths = []
    while sum(lengths) < R:
        lengths.append(int(rng.choice([1, 2, 3, 17, 64, 1000, 70000])))
    codes = np.repeat(rng.integers(0, 3, len(lengths)), lengths)[:R]
    return codes


def test_by_hand():
    """Three copies of b"ab" after the prefix b"P": inflates to b"Pababab"; a stream of nothing
    inflates to b""."""
    pieces, crc, size = dfl.deflate_repeats([b"ab"], [3], prefix=b"P")
    assert _inflate(pieces) == b"Pababab" and crc == zlib.crc32(b"Pababab") and size == 7
    assert _inflate(dfl.deflate_repeats([], [])[0]) == b""
    assert dfl.runs(np.array([5, 5, 1, 5]))[0].tolist() == [0, 2, 3]
    assert dfl.runs(np.array([5, 5, 1, 5]))[1].tolist() == [2, 1, 1]


@pytest.mark.parametrize("seed", range(4))
def test_repeats_inflate_to_the_column(seed, monkeypatch):
    rng = np.random.default_rng(seed)
    if seed % 2:
        monkeypatch.setattr(dfl, "MAX_BLOCK_POWER", 3)  # many largest blocks per run
    cells = [b"optimal\0\0\0", b"infeasible", b"x"]
    codes = _run_pattern(rng, int(rng.integers(1, 200000)))
    want = b"HEAD" + b"".join(cells[k] for k in codes)
    starts, lengths = dfl.runs(codes)
    pieces, crc, size = dfl.deflate_repeats([cells[k] for k in codes[starts]], lengths,
                                            prefix=b"HEAD")
    assert _inflate(pieces) == want and crc == zlib.crc32(want) and size == len(want)


@pytest.mark.parametrize("seed", range(4))
def test_long_runs_and_whole_streams_inflate_to_the_data(seed):
    rng = np.random.default_rng(10 + seed)
    R = int(rng.integers(1, 300000))
    col = rng.normal(size=R)
    for a in rng.integers(0, R, 20):  # NaN stretches, a repeated value, -0.0 beside 0.0
        col[a:a + int(rng.integers(1, 5000))] = rng.choice([np.nan, 2.5, -0.0, 0.0])
    data = memoryview(col.view(np.uint8))
    want = b"H" + col.tobytes() + b"T"
    pieces, crc, size = dfl.deflate(data, prefix=b"H", suffix=b"T")
    assert _inflate(pieces) == want and crc == zlib.crc32(want) and size == len(want)
    starts, lengths = dfl.runs(dfl.bit_view(col))
    long = lengths >= dfl.MIN_LONG_RUN
    pieces, crc, size = dfl.deflate_long_runs(data, 8, starts[long], lengths[long],
                                              prefix=b"H")
    assert _inflate(pieces) == want[:-1] and crc == zlib.crc32(want[:-1])
    assert size == len(want) - 1


def test_bit_view_tells_nan_and_signed_zeros_apart():
    col = np.array([np.nan, np.nan, 0.0, -0.0, 1.0])
    assert dfl.runs(dfl.bit_view(col))[1].tolist() == [2, 1, 1, 1]


@pytest.mark.parametrize("zip64", [False, True])
def test_zip_archive_reads_back(zip64, monkeypatch, tmp_path):
    if zip64:
        monkeypatch.setattr(zip_archive, "ZIP64_FROM", 0)  # every size and offset as ZIP64
    rng = np.random.default_rng(5)
    datas = [rng.bytes(int(n)) for n in rng.integers(0, 100000, 5)] + [b"a" * 300000, b""]
    members = []
    for i, d in enumerate(datas):
        if i % 2:
            pieces, crc, size = dfl.deflate(d)
            members.append(zip_archive.Member(f"m{i}.npy", pieces, crc, size, True))
        else:
            members.append(zip_archive.Member(f"m{i}.npy", [d], zlib.crc32(d), len(d), False))
    path = tmp_path / "a.zip"
    with open(path, "wb") as f:
        zip_archive.write_zip(f, members)
    with zipfile.ZipFile(path) as z:
        assert z.testzip() is None
        assert z.namelist() == [m.name for m in members]
        for m, d in zip(members, datas, strict=True):
            assert z.read(m.name) == d
            assert z.getinfo(m.name).date_time == (1980, 1, 1, 0, 0, 0)


def _mat_cases(rng):
    R = 1000
    return [("wec", rng.normal(size=R), None),
            ("x", np.repeat(np.linspace(-1, 1, 10), R // 10), None),
            ("a_long_name", rng.normal(size=3), None),
            ("status", rng.integers(0, 3, R), ("optimal", "infeasible", "singular")),
            ("s", np.array([1, 1, 0]), ("", "ab")),
            ("short", np.array([0]), ("ab",)),  # 2 bytes of data: the small element format
            ("four", np.array([0, 0, 0, 0]), ("a",)),
            ("one", np.array([0]), ("abcdefghi",))]


def test_mat_elements_are_savemats():
    """Each element built by hand is the bytes savemat writes for the same variable,
    uncompressed; compressed, it inflates to them."""
    from scipy.io import savemat

    for name, col, labels in _mat_cases(np.random.default_rng(3)):
        arr = col if labels is None else np.array(labels, dtype=str)[col]
        buf = io.BytesIO()
        savemat(buf, {name: arr}, oned_as="column", do_compression=False)
        el = column_element(name, col, labels)
        assert el is not None, name
        assert b"".join(bytes(p) for p in el) == buf.getvalue()[128:], name
        packed = b"".join(bytes(p) for p in compressed(el))
        if packed[:4] == (15).to_bytes(4, "little"):  # miCOMPRESSED
            assert zlib.decompress(packed[8:]) == buf.getvalue()[128:], name


def test_mat_text_keeps_its_declared_width():
    """A unicode array wider than its longest value: savemat pads to the declared width."""
    from scipy.io import savemat

    arr = np.array(["a", "bb", "a"], dtype="U5")
    buf = io.BytesIO()
    savemat(buf, {"t": arr}, oned_as="column", do_compression=False)
    el = column_element("t", np.array([0, 1, 0]), ("a", "bb"), width=5)
    assert b"".join(bytes(p) for p in el) == buf.getvalue()[128:]


@pytest.mark.parametrize("suffix", [".npz", ".mat", ".csv"])
def test_categorical_with_repeated_labels_writes_its_text(suffix, tmp_path):
    """Two codes of one label (and an unused label) change nothing: the same bytes as the
    text column, in runs long enough for the run-by-run streams."""
    codes = np.repeat(np.array([0, 2, 1, 0, 2]), 4000)
    cat = Categorical(codes, ("optimal", "unused", "optimal", "x")[:3])
    write_table(tmp_path / f"c{suffix}", {"s": cat})
    write_table(tmp_path / f"t{suffix}", {"s": cat.strings()})
    assert (tmp_path / f"c{suffix}").read_bytes() == (tmp_path / f"t{suffix}").read_bytes()


def test_savemats_cases_are_left_to_savemat():
    assert column_element("e", np.array([0, 0]), ("",)) is None  # all-empty text
    assert column_element("u", np.array([0]), ("é",)) is None  # not ASCII
    assert column_element("i", np.arange(3)) is None  # not float64
    assert column_element("z", np.zeros(0)) is None


@pytest.mark.parametrize("suffix", [".npz", ".mat"])
def test_tables_read_back(suffix, tmp_path):
    """A map-like table of every column kind the fast paths take (and some they leave):
    the arrays read back equal, NaN for NaN, bit for bit."""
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
    for name, col in cols.items():
        want = col.strings() if isinstance(col, Categorical) else col
        got = np.asarray(back[name]).ravel()
        if want.dtype.kind == "f":
            assert np.array_equal(got.view(np.uint64), want.view(np.uint64)), name
        else:
            assert np.array_equal(got.astype(want.dtype), want), name
    if suffix == ".npz":
        with np.load(path) as z:
            assert np.array_equal(z["status"], status.strings())
            assert z["x"].dtype == np.float64
