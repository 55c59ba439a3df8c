"""What a hostile run broke (issue 9), class by class, each against an independent answer.

1. singular robots: exact frames at multiples of 90 degrees, numerically-zero rows as ``0 = v``;
2. an output over an input; 3. repeated ``--out``; 4. write errors (read-only, full disk,
``/dev/full``); 5. two ``--resume`` runs at once; 6. a corrupt checkpoint chunk; 7. memory
(many cables, huge grids); 8. deeply nested TOML; 9. the smaller defects.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cablewec._base import atomic
from cablewec._base import tolerances as tol
from cablewec.cli import main
from cablewec.evaluation.evaluate import evaluate, wec
from cablewec.evaluation.runs import Checkpoint
from cablewec.io import output
from cablewec.io.output import read_table
from cablewec.model.pose import cos_sin, rot_x, rot_y, rot_z
from cablewec.model.query import make_query, rotate_rows
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import wrench_matrix
from tests.cases import EXAMPLES, ROOT
from tests.oracles import independent_W, primal_wec

CROSSED = EXAMPLES / "planar_crossed.toml"
SPATIAL = EXAMPLES / "spatial_8.toml"


def run(capsys, args):
    rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def robot_toml(path: Path, *, anchors, attachments, t=(1.0, 10.0), model="planar", name="r",
               extra=""):
    lines = [f'name = "{name}"', f'model = "{model}"']
    if model == "planar":
        lines.append('plane = "xy"')
    lines += [extra, "[platform]", "mass = 0.0", "[tension]", f"min = {t[0]!r}",
              f"max = {t[1]!r}"]
    for a, b in zip(anchors, attachments, strict=True):
        lines += ["[[cable]]", f"anchor = {list(map(float, a))}",
                  f"attachment = {list(map(float, b))}"]
    path.write_text("\n".join(lines) + "\n")
    return path


# -- 1. singular robots ---------------------------------------------------------------------------
def test_cos_sin_exact_at_multiples_of_90_degrees():
    for k in range(-12, 13):
        c, s = cos_sin(math.radians(90.0 * k))
        q = k % 4
        assert (float(c), float(s)) == [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][q]
    c, s = cos_sin(math.radians(30.0))  # elsewhere: the library's cos and sin
    assert c == math.cos(math.radians(30.0)) and s == math.sin(math.radians(30.0))
    for rot in (rot_x, rot_y, rot_z):
        R = rot(np.radians([90.0, -90.0, 180.0, 270.0]))
        assert np.all(np.isin(R, (-1.0, 0.0, 1.0)))


def test_named_axes_give_exact_frames():
    planar = Robot(model="planar", plane="xy", anchors=[[0, -1], [0, 1]],
                   attachments=[[0, 0], [0, 0]], t_min=1, t_max=10)
    spatial = Robot(model="spatial", anchors=np.eye(3), attachments=np.zeros((3, 3)), t_min=1,
                    t_max=10)
    for r, dirs in ((planar, ["+x", "-x", "+y", "-y", "90", "180", "-270", "0,1", "-1,0"]),
                    (spatial, ["+x", "-x", "+y", "-y", "+z", "-z", "rz:-90", "rz:90,rx:180"])):
        for d in dirs:
            T = make_query(r, direction=d, free=["t"] if r.planar else ["t_d", "t_o1", "t_o2"]
                           ).frame
            assert np.all(np.isin(T, (-1.0, 0.0, 1.0))), (d, T)


def collinear_pair(angle_deg):
    a = math.radians(angle_deg)
    d = np.array([math.cos(a), math.sin(a)])
    return Robot(model="planar", plane="xy", anchors=[-d, d], attachments=[[0, 0], [0, 0]],
                 t_min=1, t_max=10), d


def parallel_four(angle_deg):
    a = math.radians(angle_deg)
    d = np.array([math.cos(a), math.sin(a)])
    o = np.array([-d[1], d[0]])
    ks = (-1.0, -0.5, 0.5, 1.0)
    return Robot(model="planar", plane="xy", anchors=[5 * d + k * o for k in ks],
                 attachments=[k * o for k in ks], t_min=1, t_max=10), d


@pytest.mark.parametrize("solver", ["auto", "highs"])
def test_issue_cases_singular_robots(tmp_path, capsys, solver):
    """The issue's cases as typed: two cables on one line (9 N, not 0), four cables all pulling
    +y (40 N, not infeasible), and the same turned along x asked -x (-4 N)."""
    two = robot_toml(tmp_path / "two.toml", anchors=[[0, -1], [0, 1]],
                     attachments=[[0, 0], [0, 0]])
    four = robot_toml(tmp_path / "four.toml", anchors=[[x, 5] for x in (-1, -0.5, 0.5, 1)],
                      attachments=[[x, 0] for x in (-1, -0.5, 0.5, 1)])
    fourx = robot_toml(tmp_path / "fourx.toml", anchors=[[5, y] for y in (-1, -0.5, 0.5, 1)],
                       attachments=[[0, y] for y in (-1, -0.5, 0.5, 1)])
    for path, args, want in ((two, ["--pose", "0,0.3", "--direction", "+y", "--free", "t"], 9.0),
                             (four, ["--pose", "0,0", "--direction", "+y"], 40.0),
                             (fourx, ["--pose", "0,0", "--direction", "-x"], -4.0)):
        rc, out, err = run(capsys, ["wec", path, *args, "--solver", solver, "--json"])
        d = json.loads(out)
        assert rc == 0 and d["status"] == "optimal", (path, err)
        assert d["value"] == pytest.approx(want, rel=1e-12)


def rotation_reference(robot_fn, angle, direction_offset, free):
    """Independent value: the same robot laid along +x (every number exact), same LP by HiGHS
    on hand-built rows (``tests/oracles.py``, no cablewec code)."""
    r0, _ = robot_fn(0.0)
    S = independent_W(r0, np.zeros(3))[:, :-1]
    phi = math.radians(direction_offset)  # exact only at multiples of 90 degrees
    c, s = round(math.cos(phi), 15), round(math.sin(phi), 15)
    o = [-s, c, 0.0]
    return primal_wec(S, np.zeros(3), [c, s], r0.t_min, r0.t_max,
                      fix=[(o, 0.0)] if free else None)


@pytest.mark.parametrize("seed", [0, 1])
def test_singular_layouts_turned_by_any_angle_agree_with_the_exact_layout(seed):
    """Rotation invariance on singular robots (seeded angles): a layout turned by any angle,
    asked along the correspondingly turned direction, has the WEC of the layout along +x, whose
    data are exact. Fails on the old code at 90 / 180 / 270 degrees (6e-17 rows)."""
    rng = np.random.default_rng(seed)
    angles = [90.0, 180.0, 270.0, -90.0] + rng.uniform(-360, 360, 6).tolist()
    for fn, offsets, free in ((collinear_pair, (0.0, 180.0), True),
                              (parallel_four, (0.0, 180.0), False)):
        for ang in angles:
            robot, _ = fn(ang)
            for off in offsets:
                want = rotation_reference(fn, ang, off, free)
                q = make_query(robot, direction=f"{ang + off!r}", free=["t"] if free else ())
                for solver in ("auto", "highs"):
                    res = wec(robot, np.zeros(3), q, solver=solver)
                    assert res.status.value == "optimal", (fn.__name__, ang, off, solver)
                    assert res.value == pytest.approx(want, rel=1e-9, abs=1e-9)


def test_compiled_frame_rows_have_the_same_exact_zeros():
    """The engine's compiled frame rows (geometry.rotate_rows) zero the same entries as
    query.frame_rows, and the compiled W is exact at 90-degree poses as wrench_matrix is."""
    from cablewec._kernels import geometry
    from cablewec.model.query import frame_noise
    from cablewec.solvers.engine import _Wrenches

    rng = np.random.default_rng(3)
    robot, _ = parallel_four(30.0)
    q = make_query(robot, direction="30")
    poses = np.column_stack([rng.uniform(-0.2, 0.2, (8, 2)), np.radians([0, 90, 180, 270] * 2)])
    W = wrench_matrix(robot, poses)
    Wc = _Wrenches(robot=robot, poses=poses, query=q).full()
    assert np.array_equal(W == 0.0, Wc == 0.0)
    M = rotate_rows(q.frame, W)
    Mc = np.empty_like(W)
    geometry.frame_rows_batch(W, np.ascontiguousarray(q.frame), frame_noise(), 1, Mc)
    assert np.array_equal(M == 0.0, Mc == 0.0)
    np.testing.assert_allclose(Mc, M, rtol=1e-14, atol=1e-15)


def test_zero_row_with_nonzero_right_hand_side_is_infeasible():
    """A row that is zero for every tension is ``0 = v``: feasible iff v is 0."""
    robot, _ = collinear_pair(90.0)
    for v, want in ((0.0, "optimal"), (1e-3, "infeasible")):
        q = make_query(robot, direction="+y", free=["t"], fix={"f_o": v})
        for solver in ("auto", "highs"):
            assert wec(robot, np.zeros(3), q, solver=solver).status.value == want


# -- 2, 3. outputs over inputs, repeated outputs --------------------------------------------------
@pytest.fixture
def robot_copy(tmp_path):
    p = tmp_path / "r.csv"  # a robot file named like an output
    shutil.copy(CROSSED, p)
    return p


GRID = ["-g", "x=-0.5:0.5:4", "-g", "y=-0.5:0.5:3"]


@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_output_over_the_robot_file_is_refused(tmp_path, capsys, robot_copy, how):
    before = robot_copy.read_bytes()
    target = robot_copy
    if how == "symlink":
        target = tmp_path / "link.csv"
        target.symlink_to(robot_copy)
    elif how == "hardlink":
        target = tmp_path / "hard.csv"
        os.link(robot_copy, target)
    png = target.with_suffix(".png")
    if how == "same":
        shutil.copy(robot_copy, png)
        shutil.copy(robot_copy, tmp_path / "r2.toml")
    commands = [["map", robot_copy, *GRID, "--out", target],
                ["sweep", robot_copy, "--pose", "0,0", "--out", target],
                ["plot", "map", robot_copy, *GRID, "-o", target],
                ["workspace", robot_copy, *GRID, "-o", target],
                ["compare", robot_copy, CROSSED, *GRID, "--table", target]]
    if how == "same":
        commands.append(["plot", "point", png, "--pose", "0,0", "-o", png])
    for args in commands:
        rc, out, err = run(capsys, args)
        assert rc == 2 and "is an input of this command" in err, (args, err)
        assert len(err.strip().splitlines()) == 1
    assert robot_copy.read_bytes() == before


def test_repeated_out_writes_every_file(tmp_path, capsys):
    outs = [tmp_path / n for n in ("a.csv", "b.npz", "c.nc", "d.mat")]
    rc, out, err = run(capsys, ["map", CROSSED, *GRID, *sum((["--out", p] for p in outs), [])])
    assert rc == 0, err
    single = tmp_path / "single.csv"
    assert run(capsys, ["map", CROSSED, *GRID, "--out", single])[0] == 0
    want = read_table(single)
    for p in outs:
        got = read_table(p)
        np.testing.assert_array_equal(got["wec"], want["wec"])
        assert f"written: {p}" in out
    rc, out, err = run(capsys, ["sweep", CROSSED, "--pose", "0,0", "--step", "30",
                                "-o", tmp_path / "s.csv", "-o", tmp_path / "s.npz", "--json"])
    assert rc == 0 and json.loads(out)["written"] == [str(tmp_path / "s.csv"),
                                                       str(tmp_path / "s.npz")]
    np.testing.assert_array_equal(read_table(tmp_path / "s.csv")["wec"],
                                  read_table(tmp_path / "s.npz")["wec"])


def test_the_same_output_twice_is_refused(tmp_path, capsys):
    a = tmp_path / "a.csv"
    for args in (["map", CROSSED, *GRID, "--out", a, "--out", tmp_path / "." / "a.csv"],
                 ["sweep", CROSSED, "--pose", "0,0", "-o", a, "-o", a],
                 ["plot", "map", CROSSED, *GRID, "-o", a, "-o", a]):
        rc, _, err = run(capsys, args)
        assert rc == 2 and "given twice" in err
    assert not a.exists()


# -- 4. write errors ------------------------------------------------------------------------------
def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if ".tmp" in p.name)


def test_full_disk_on_the_second_output_replaces_none(tmp_path, capsys, monkeypatch):
    """ENOSPC while writing the second of two outputs: exit 1, one line naming the path, the
    first output's earlier file intact, no temporary file left."""
    a, b = tmp_path / "a.csv", tmp_path / "b.npz"
    a.write_text("earlier\n")
    real, calls = os.fsync, []

    def fsync(fd):  # the disk fills while the second file is flushed
        calls.append(fd)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd)

    monkeypatch.setattr(atomic.os, "fsync", fsync)
    rc, out, err = run(capsys, ["map", CROSSED, *GRID, "--out", a, "--out", b])
    assert rc == 1 and err.strip().count("\n") == 0
    assert "b.npz" in err and "No space left on device" in err and "Traceback" not in err
    assert a.read_text() == "earlier\n" and not b.exists() and leftovers(tmp_path) == []


@pytest.mark.parametrize("failing", ["mkstemp", "replace"])
def test_read_only_file_system_is_one_line(tmp_path, capsys, monkeypatch, failing):
    def erofs(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")

    target = tmp_path / "m.csv"
    target.write_text("earlier\n")
    monkeypatch.setattr(atomic.tempfile if failing == "mkstemp" else atomic.os, failing, erofs)
    for args in (["map", CROSSED, *GRID, "--out", target],
                 ["plot", "map", CROSSED, *GRID, "-o", tmp_path / "m.png"]):
        rc, _, err = run(capsys, args)
        assert rc == 1 and "Read-only file system" in err and "Traceback" not in err
    assert target.read_text() == "earlier\n"


@contextlib.contextmanager
def tmpfs(path: Path, options: str):
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                       capture_output=True)
    if r.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


@pytest.mark.skipif(sys.platform != "linux" or os.geteuid() != 0, reason="needs root mounts")
def test_real_full_and_read_only_file_systems(tmp_path):
    """On real file systems, through the installed command: a 64 KiB tmpfs (map, --resume,
    paper) and a read-only one."""
    exe = [sys.executable, "-m", "cablewec.cli"]
    with tmpfs(tmp_path / "full", "size=64k") as full:
        (full / "keep.csv").write_text("earlier\n")
        for args in (["map", CROSSED, "-g", "x=-1:1:101", "-g", "y=-1:1:101",
                      "--out", full / "keep.csv", "--out", full / "b.npz"],
                     ["map", CROSSED, "-g", "x=-1:1:101", "-g", "y=-1:1:101",
                      "--out", full / "r.csv", "--resume", "--chunk", "500"],
                     ["paper", "--out", full / "p", "--grid", "5", "--only", "3"]):
            r = subprocess.run([*exe, *map(str, args)], capture_output=True, text=True,
                               cwd=ROOT)
            assert r.returncode == 1, r.stderr
            assert r.stderr.count("\n") == 1 and "No space left on device" in r.stderr
            assert (full / "keep.csv").read_text() == "earlier\n"
            assert leftovers(full) == [] and not (full / "b.npz").exists()
    with tmpfs(tmp_path / "ro", "ro,size=64k") as ro:
        for args in (["map", CROSSED, *GRID, "--out", ro / "a.csv"],
                     ["map", CROSSED, *GRID, "--out", ro / "a.csv", "--resume"],
                     ["plot", "map", CROSSED, *GRID, "-o", ro / "a.png"],
                     ["paper", "--out", ro / "p", "--grid", "5", "--only", "3"]):
            r = subprocess.run([*exe, *map(str, args)], capture_output=True, text=True,
                               cwd=ROOT)
            assert r.returncode == 1 and "Read-only file system" in r.stderr, r.stderr
            assert r.stderr.count("\n") == 1


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_stdout_on_a_full_device():
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "cablewec.cli", "wec", str(CROSSED),
                            "--pose", "0,0", "--json"], stdout=full, stderr=subprocess.PIPE,
                           text=True)
    assert r.returncode == 1
    assert r.stderr == ("cablewec: error: cannot write to standard output: No space left on "
                        "device (errno 28)\n")


# -- 5, 6. checkpoints ----------------------------------------------------------------------------
def test_a_second_resume_of_one_output_is_refused(tmp_path, capsys):
    out = tmp_path / "c.csv"
    held = Checkpoint.open(out, inputs={"a": 1}, total=10, chunk_size=5, default_chunk=5)
    try:
        rc, _, err = run(capsys, ["map", CROSSED, *GRID, "--out", out, "--resume"])
        assert rc == 2 and "in use by another cablewec run" in err
    finally:
        held.release()
    assert run(capsys, ["map", CROSSED, *GRID, "--out", out, "--resume"])[0] == 2  # other inputs


def test_concurrent_resume_runs_never_mix(tmp_path):
    """Two real processes, different directions, one --out --resume: the one that gets the lock
    finishes with its own numbers, the other is refused (exit 2), nothing mixes."""
    out = tmp_path / "c.csv"
    cmd = [sys.executable, "-m", "cablewec.cli", "map", str(CROSSED), "-g", "x=-1:1:61",
           "-g", "y=-1:1:61", "--solver", "highs"]
    resume = ["--out", str(out), "--resume", "--chunk", "200"]
    procs = [subprocess.Popen([*cmd, *resume, "--direction", d], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for d in ("+x", "+y")]
    results = [(p.wait(timeout=600), p.stderr.read()) for p in procs]
    codes = [rc for rc, _ in results]
    assert sorted(codes) == [0, 2], results
    loser = results[codes.index(2)][1]
    assert "in use by another cablewec run" in loser or "different inputs" in loser
    ref = tmp_path / "ref.csv"
    subprocess.run([*cmd, "--out", str(ref), "--direction", ("+x", "+y")[codes.index(0)]],
                   check=True, capture_output=True)
    assert out.read_bytes() == ref.read_bytes()


def test_corrupt_and_foreign_chunks_are_recomputed(tmp_path, capsys, monkeypatch):
    """A truncated chunk (BadZipFile) and a chunk stamped for other inputs are recomputed, said
    on stderr, and the file is byte for byte that of a clean run."""
    from cablewec.evaluation import runs

    out = tmp_path / "c.csv"
    args = ["map", CROSSED, "-g", "x=-1:1:30", "-g", "y=-1:1:30", "--out", out, "--chunk",
            "200"]
    assert run(capsys, args)[0] == 0
    want = out.read_bytes()
    monkeypatch.setattr(runs.Checkpoint, "remove", lambda self: self.release())
    assert run(capsys, [*args, "--resume"])[0] == 0  # leaves its checkpoint
    monkeypatch.undo()
    part = tmp_path / "c.csv.partial"
    c0 = part / "chunk_000000.npz"
    c0.write_bytes(c0.read_bytes()[:100])
    foreign = Checkpoint(part, "0" * 64, 200, 900)
    foreign.save(2, {"values": np.zeros((200, 1)), "status": np.zeros((200, 1), np.int8),
                     "solver": np.zeros((200, 1), np.int8)})
    out.unlink()
    rc, _, err = run(capsys, [*args, "--resume"])
    assert rc == 0 and out.read_bytes() == want and not part.exists()
    assert "chunk_000000.npz cannot be read (BadZipFile): recomputing it" in err
    assert "chunk_000002.npz was computed for other inputs: recomputing it" in err


# -- 7. memory ------------------------------------------------------------------------------------
def run_limited(args, *, gib: int, timeout: float) -> subprocess.CompletedProcess:
    """``cablewec ARGS`` in a process whose address space is limited to ``gib`` GiB."""
    code = ("import resource, sys\n"
            f"resource.setrlimit(resource.RLIMIT_AS, ({gib} * 2**30, {gib} * 2**30))\n"
            "from cablewec.cli import main\n"
            f"sys.exit(main({[str(a) for a in args]!r}))\n")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=timeout)


def random_spatial(path: Path, m: int, seed: int = 0) -> Path:
    rng = np.random.default_rng(seed)
    return robot_toml(path, anchors=rng.uniform(-1, 1, (m, 3)),
                      attachments=rng.uniform(-0.1, 0.1, (m, 3)), model="spatial")


def test_many_cable_sweeps_stay_small(tmp_path):
    """200 cables, C(200, 5) = 2.5e9 facet pairs: the sweep answers by the simplex (checked
    against HiGHS) in bounded memory, and says why there is no exact minimum."""

    path = random_spatial(tmp_path / "s200.toml", 200)
    r = run_limited(["sweep", path, "--pose", "0,0,0", "--directions", "20", "--json",
                     "--out", tmp_path / "s.csv"], gib=6, timeout=600)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["exact_min"] is None and "C(200, 5) = 2535650040" in d["exact_min_note"]
    assert d["feasible"] == 20
    got = read_table(tmp_path / "s.csv")
    from cablewec import load_robot

    robot = load_robot(path)
    dirs = np.column_stack([got["dx"], got["dy"], got["dz"]])
    ref = evaluate(robot, np.zeros(6), make_query(robot), directions=dirs, solver="highs")
    np.testing.assert_allclose(got["wec"], ref.values[0], rtol=1e-9, atol=1e-9)


def test_facet_enumeration_is_refused_past_its_limit():
    from cablewec._base.errors import CablewecError
    from cablewec.solvers.engine import facet_count, facet_subsets
    from cablewec.solvers.extremes import min_wec

    m = 50  # C(50, 5) = 2118760 > MAX_FACETS
    assert facet_count(np.zeros(m), np.ones(m), 6) > tol.MAX_FACETS
    with pytest.raises(CablewecError, match="facet pairs"):
        facet_subsets(np.zeros(m), np.ones(m), 6)
    rng = np.random.default_rng(0)
    r = Robot(model="spatial", anchors=rng.uniform(-1, 1, (m, 3)),
              attachments=rng.uniform(-0.1, 0.1, (m, 3)), t_min=1, t_max=10)
    with pytest.raises(CablewecError, match="facet pairs"):
        min_wec(r, np.zeros(6))
    q = make_query(r, direction="+z")  # all-fixed: the simplex alone, then HiGHS
    poses = rng.uniform(-0.2, 0.2, (5, 6)) * [1, 1, 1, 0, 0, 0]
    a = evaluate(r, poses, q)
    h = evaluate(r, poses, q, solver="highs")
    assert np.array_equal(a.status, h.status)
    np.testing.assert_allclose(a.values, h.values, rtol=1e-9, atol=1e-9)


def test_maps_without_out_stream_and_huge_written_maps_are_refused(tmp_path, capsys,
                                                                   monkeypatch):
    from cablewec import load_robot
    from cablewec._base import resources
    from cablewec.analyses.grid import parse_grid
    from cablewec.analyses.wec_map import wec_map

    robot = load_robot(CROSSED)
    g = parse_grid(robot, ["x=-1:1:40", "y=-1:1:30"])
    q = make_query(robot)
    kept = wec_map(robot, g, q, chunk_size=100)
    streamed = wec_map(robot, g, q, chunk_size=100, keep=False)
    assert streamed.batch is None
    a, b = kept.to_dict(), streamed.to_dict()
    a.pop("seconds"), b.pop("seconds")
    assert a == b and a["mean"] == pytest.approx(np.nanmean(kept.values), rel=1e-14)
    monkeypatch.setattr(resources, "available_memory", lambda: 2**30)
    rc, _, err = run(capsys, ["map", CROSSED, "-g", "x=-1:1:3000", "-g", "y=-1:1:3000",
                              "--out", tmp_path / "m.csv"])
    assert rc == 2 and "GiB of memory" in err and not (tmp_path / "m.csv").exists()


def test_huge_map_under_an_address_space_limit_is_refused_not_crashed(tmp_path):
    r = run_limited(["map", CROSSED, "-g", "x=-1:1:31622", "-g", "y=-1:1:31622", "--out",
                     tmp_path / "m.csv"], gib=10, timeout=120)
    assert r.returncode == 2 and "GiB of memory" in r.stderr, r.stderr


# -- 8. nested TOML -------------------------------------------------------------------------------
def test_deeply_nested_toml_is_one_line(tmp_path, capsys):
    p = tmp_path / "deep.toml"
    p.write_text('name = "x"\nmodel = "planar"\nv = ' + "[" * 500 + "]" * 500 + "\n")
    rc, _, err = run(capsys, ["wec", p, "--pose", "0,0"])
    assert rc == 2 and err.count("\n") == 1 and "nested too deeply" in err and str(p) in err


# -- 9. smaller defects ---------------------------------------------------------------------------
def test_stale_temporaries_of_killed_writes_are_cleaned(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".m.csv.{dead.pid}.abcd.tmp.csv"
    live = tmp_path / f".m.csv.{os.getpid()}.efgh.tmp.csv"
    other = tmp_path / ".n.csv.1.x.tmp.csv"
    for p in (stale, live, other):
        p.write_text("half")
    output.write_table(tmp_path / "m.csv", {"x": np.array([1.0])})
    assert not stale.exists() and live.exists() and other.exists()


def test_a_kill_9_during_the_final_write_is_cleaned_by_the_next_run(tmp_path):
    code = ("import os, numpy as np\nfrom cablewec._base import atomic\n"
            "from cablewec.io import csv_table, output\n"
            "def die(target, cols):\n"
            "    with atomic.atomic_path(target) as tmp:\n"
            "        tmp.write_text('half')\n"
            "        os.kill(os.getpid(), 9)\n"
            "csv_table.write_csv = die\n"
            f"output.write_table({str(tmp_path / 'm.csv')!r}, {{'x': np.zeros(3)}})\n")
    r = subprocess.run([sys.executable, "-c", code])
    assert r.returncode == -9 and len(leftovers(tmp_path)) == 1
    output.write_table(tmp_path / "m.csv", {"x": np.zeros(3)})
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("args, field", [
    (["wec", CROSSED, "--pose", "1_0,0"], "--pose"),
    (["map", CROSSED, "-g", "x=-1:1_0:3"], "--grid"),
    (["map", CROSSED, "-g", "x=-1:1:1_0"], "--grid"),
    (["wec", CROSSED, "--pose", "0,0", "--fix", "f_o=1_0"], "--fix"),
    (["wec", CROSSED, "--pose", "0,0", "--direction", "3_0"], "--direction"),
    (["wec", SPATIAL, "--pose", "0,0,0", "--direction", "rz:1e300"], "--direction"),
    (["wec", SPATIAL, "--pose", "0,0,0", "--direction", "rz:1e13"], "--direction"),
])
def test_numbers_are_read_strictly(capsys, args, field):
    rc, _, err = run(capsys, args)
    assert rc == 2 and f"field '{field}'" in err and err.count("\n") == 1


def test_byte_order_mark_is_accepted_and_control_characters_refused(tmp_path, capsys):
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + CROSSED.read_bytes())
    rc, out, _ = run(capsys, ["wec", bom, "--pose", "-0.2,0.2", "--json"])
    rc2, out2, _ = run(capsys, ["wec", CROSSED, "--pose", "-0.2,0.2", "--json"])
    assert rc == rc2 == 0 and json.loads(out)["value"] == json.loads(out2)["value"]
    esc = tmp_path / "esc.toml"
    esc.write_text(CROSSED.read_text().replace('name = "planar 4 cables, crossed"',
                                               'name = "x\\u001b[31m\\u0007"'))
    rc, out, err = run(capsys, ["wec", esc, "--pose", "0,0"])
    assert rc == 2 and "U+001B" in err and "\x1b" not in err + out and "\x07" not in err + out


def test_paper_refused_leaves_no_directory(tmp_path, capsys):
    out = tmp_path / "figs"
    rc, _, err = run(capsys, ["paper", "--out", out, "--grid", "100000"])
    assert rc == 2 and not out.exists()


def test_pinned_tensions_give_exact_zero(tmp_path, capsys):
    """t_min = t_max = 10 on the symmetric crossed layout at the centre: every component is
    exactly 0 (a plain dot product gave 6.7e-16)."""
    p = tmp_path / "eq.toml"
    p.write_text(CROSSED.read_text().replace("min = 5.0", "min = 100.0"))
    for d in ("+x", "+y", "30"):
        for solver in ("auto", "highs"):
            rc, out, _ = run(capsys, ["wec", p, "--pose", "0,0", "--direction", d, "--solver",
                                      solver, "--json"])
            res = json.loads(out)
            assert rc == 0 and res["value"] == 0.0 and set(res["components"].values()) == {0.0}


def test_thin_workspace_has_no_area(capsys):
    """The 2-cable SFW is the line x = 0: points on it, no area (was 0.0425 m^2)."""
    rc, out, _ = run(capsys, ["workspace", EXAMPLES / "suspended_2.toml", "--kind", "sfw",
                              "-g", "x=-1:1:41", "-g", "z=-1:1:41", "--json"])
    d = json.loads(out)
    assert rc == 0 and d["inside"] > 0 and d["size"] == 0.0 and d["thin"] is True
    rc, out, _ = run(capsys, ["workspace", EXAMPLES / "suspended_4.toml", "--kind", "sfw",
                              "-g", "x=-1:1:41", "-g", "z=-1:1:41", "--json"])
    d = json.loads(out)
    assert d["thin"] is False and d["size"] > 2.0


def test_an_unwritable_output_directory_is_refused_before_the_work(tmp_path, capsys,
                                                                   monkeypatch):
    """A directory nothing can be created in is found by check_outputs (one probe file), so
    the map is never computed (it used to be, then the write failed)."""
    import cablewec.analyses.wec_map as map_mod

    def erofs(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")

    def no_work(*a, **k):
        raise AssertionError("the map was computed")

    monkeypatch.setattr(atomic.tempfile, "mkstemp", erofs)
    monkeypatch.setattr(map_mod, "wec_map", no_work)
    rc, _, err = run(capsys, ["map", CROSSED, *GRID, "--out", tmp_path / "m.npz"])
    assert rc == 1 and "Read-only file system" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
