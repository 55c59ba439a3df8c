"""The compiled-kernel package (_kernels/__init__.py): every kernel called from Python gets
canonical arguments, so it compiles exactly one signature -- concurrent first runs then write the
same on-disk cache entry instead of two overloads under one number."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from numba import njit

from cablewec._kernels import entry


def test_entry_gives_one_signature_for_read_only_and_strided_inputs():
    @entry(1)
    @njit
    def kernel(x, out, scale):
        for i in range(out.shape[0]):
            out[i] = scale * x.sum()

    out = np.zeros(2)
    ro = np.arange(4.0)
    ro.flags.writeable = False
    kernel(ro, out, 1.0)
    assert np.all(out == 6.0) and ro.flags.writeable is False
    kernel(np.arange(8.0)[::2], out, 1.0)  # 0 + 2 + 4 + 6
    assert np.all(out == 12.0)
    kernel(np.arange(3.0), out, 2.0)
    assert np.all(out == 6.0)  # the output is written in place
    assert len(kernel.kernel.signatures) == 1
    with pytest.raises(ValueError, match="output argument 1"):
        kernel(ro, np.zeros(4)[::2], 1.0)
    frozen = np.zeros(2)
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="output argument 1"):
        kernel(ro, frozen, 1.0)


SCRIPT = textwrap.dedent("""
    import importlib, json
    import numpy as np
    from numba.core.registry import CPUDispatcher
    from cablewec import load_robot, make_query
    from cablewec import evaluate
    from cablewec.solvers.extremes import max_wec, min_wec

    def frozen(a):
        a = np.array(a, dtype=float)
        a.flags.writeable = False
        return a

    rng = np.random.default_rng(0)
    for name, dim in (("planar_crossed", 3), ("spatial_8", 6)):
        r = load_robot(f"examples/{name}.toml")
        lo = -0.1 if dim == 3 else -0.05
        poses = rng.uniform(lo, -lo, (40, dim))
        for P in (poses, frozen(poses), np.asfortranarray(poses), poses[:2], frozen(poses[:3])):
            for q in (make_query(r, direction="+x"),
                      make_query(r, direction="+x", bound={"f_o1" if dim == 6 else "f_o":
                                                           (-1, 1)})):
                for D in (None, frozen(rng.normal(size=(20, 3 if dim == 6 else 2)))):
                    for want in (False, True):
                        evaluate(r, P, q, directions=D, tensions=want)
            min_wec(r, P)
            max_wec(r, P, samples=50)
    many = {}
    for mod in ("geometry", "facets", "zonotope", "planar", "sections", "tiny_lp"):
        m = importlib.import_module(f"cablewec._kernels.{mod}")
        for k, v in vars(m).items():
            v = getattr(v, "kernel", None)  # the kernels called from Python
            if isinstance(v, CPUDispatcher) and len(v.signatures) > 1:
                many[f"{mod}.{k}"] = [str(s) for s in v.signatures]
    print(json.dumps(many))
""")


def test_each_kernel_compiles_one_signature(tmp_path):
    """Read-only, Fortran-ordered and sliced poses and directions, both engine paths, tensions
    on and off, min and max: no kernel called from Python has a second signature."""
    from tests.cases import ROOT

    res = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, capture_output=True,
                         text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip() == "{}", res.stdout


def test_first_call_of_a_signature_compiles_under_the_lock(monkeypatch):
    import cablewec._kernels as kernels

    held = []

    class Recording:
        def __enter__(self):
            held.append(True)

        def __exit__(self, *exc):
            held.append(False)

    monkeypatch.setattr(kernels, "_compile_lock", Recording)

    @entry(1)
    @njit
    def kernel(x, out):
        out[0] = x.ravel()[0]

    out = np.zeros(1)
    kernel(np.ones(2), out)
    kernel(np.ones(3), out)  # same signature: no second compile
    assert held == [True, False]
    kernel(np.ones((2, 2)), out)  # another signature: compiled under the lock too
    assert held == [True, False, True, False] and out[0] == 1.0


def test_compile_lock_excludes_other_processes():
    """While a child holds the lock, this process cannot take it (non-blocking flock)."""
    fcntl = pytest.importorskip("fcntl")
    from cablewec._kernels import _lock_path

    path = _lock_path()
    child = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom cablewec._kernels import _compile_lock\n"
         "with _compile_lock():\n    print('held', flush=True)\n    sys.stdin.readline()\n"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "held"
        with open(path, "a") as f:
            with pytest.raises(BlockingIOError):
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    finally:
        child.communicate("\n", timeout=60)
    with open(path, "a") as f:  # released with the child
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fcntl.flock(f, fcntl.LOCK_UN)


def test_compile_lock_is_per_install(monkeypatch, tmp_path):
    """Two installs (two cache locations) take different locks: one's compile never stalls the
    other's commands (issue 9); one cache location has one lock."""
    from cablewec._kernels import _lock_path

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "a"))
    a = _lock_path()
    assert _lock_path() == a
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "b"))
    assert _lock_path() != a
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    assert _lock_path() not in (a,)


CONCURRENT = textwrap.dedent("""
    import sys
    import numpy as np
    from cablewec import load_robot, make_query
    from cablewec import evaluate
    name = sys.argv[1]
    r = load_robot(f"examples/{name}.toml")
    dim = r.pose_dim
    poses = np.random.default_rng(1).uniform(-0.05, 0.05, (6, dim))
    other = make_query(r, direction="+x").names[1]
    for q in (make_query(r, direction="+x"),
              make_query(r, direction="+x", bound={other: (-1, 1)})):
        a = evaluate(r, poses, q, solver="engine")
        b = evaluate(r, poses, q, solver="highs")
        assert np.array_equal(a.status, b.status)
        ok = a.status == 0
        assert np.allclose(a.values[ok], b.values[ok], rtol=1e-9, atol=1e-9)
    print("ok")
""")


def _cold_then_warm(job):
    """Two processes into the empty cache at once, then (if both succeeded) two more from it:
    each process's (returncode, stdout, stderr), in that order."""
    import os

    from tests.cases import ROOT

    env = dict(os.environ, NUMBA_CACHE_DIR=str(job.dir / "cache"))
    done = []
    for _ in range(2):  # cold, then warm
        procs = [subprocess.Popen([sys.executable, "-c", CONCURRENT, name], cwd=ROOT, env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for name in ("planar_crossed", "spatial_8")]
        job.procs += procs
        for p in procs:
            out, err = p.communicate(timeout=900)
            done.append((p.returncode, out, err))
        if any(rc != 0 for rc, _, _ in done):
            break
    return done


def test_concurrent_cold_compiles_share_one_cache(background):
    """Two processes compile the kernels at once into an empty cache (planar and spatial: other
    overloads of shared inner functions), then two more run from that cache: all agree with
    HiGHS. (Real processes with nothing in this one: they run in the background from the end of
    collection, conftest.BackgroundJob.)"""
    done = background.result(timeout=1800)
    for rc, out, err in done:
        assert rc == 0 and out.strip() == "ok", err[-3000:]
    assert len(done) == 4
    assert any((background.dir / "cache").rglob("*.nbi"))


test_concurrent_cold_compiles_share_one_cache.background_work = _cold_then_warm


def test_compile_lock_without_a_writable_temporary_directory(monkeypatch, tmp_path):
    """No usable lock file: the kernels still compile and run (unlocked) instead of failing."""
    import tempfile

    import cablewec._kernels as kernels

    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path / "missing" / "dir"))
    with kernels._compile_lock():
        pass

    @entry(1)
    @njit
    def kernel(x, out):
        out[0] = 2.0 * x[0]

    out = np.zeros(1)
    kernel(np.ones(1), out)
    assert out[0] == 2.0


def test_one_mapping_of_outcome_codes_to_statuses():
    """Every kernel's outcome codes come from _kernels/codes.py and map to result statuses in one
    place: answered codes to their status, the others to UNANSWERED (or the caller's choice)."""
    from cablewec._kernels import codes
    from cablewec.evaluation import result

    answered = {codes.OPTIMAL: result.OPTIMAL, codes.INFEASIBLE: result.INFEASIBLE,
                codes.INVALID_POSE: result.INVALID_POSE, codes.ERROR: result.SOLVER_ERROR}
    every = np.arange(8, dtype=np.int8)
    status = codes.status_of(every)
    assert status.dtype == np.int8
    for c in every:
        assert status[c] == answered.get(int(c), codes.UNANSWERED)
    assert np.array_equal(codes.status_of(every, unanswered=result.SOLVER_ERROR),
                          np.where(status < 0, result.SOLVER_ERROR, status))
    assert int(codes.status_of(codes.REDUCED, unanswered=result.SOLVER_ERROR)) == (
        result.SOLVER_ERROR)


def _fake_cache(where):
    where.mkdir(parents=True, exist_ok=True)
    for name in ("zonotope.all_fixed-1.py311.nbi", "zonotope.all_fixed-1.py311.1.nbc",
                 "facets.py311.pyc"):
        (where / name).write_bytes(b"x")
    return where


def test_a_changed_source_digest_removes_the_cached_kernels(tmp_path):
    """numba keys a cached kernel on its own file only: when any source of the package changed
    (another digest), every cached kernel is deleted and the new digest recorded; with the
    recorded digest they are kept."""
    from cablewec._kernels import DIGEST_FILE, refresh_cache

    where = _fake_cache(tmp_path / "cache")
    assert refresh_cache(str(where), "one")  # no digest recorded yet: stale
    assert sorted(p.name for p in where.iterdir()) == [DIGEST_FILE, "facets.py311.pyc"]
    assert (where / DIGEST_FILE).read_text().strip() == "one"
    _fake_cache(where)
    assert not refresh_cache(str(where), "one")  # unchanged: kept
    assert len(list(where.glob("*.nb?"))) == 2
    assert refresh_cache(str(where), "two")  # changed: removed
    assert not list(where.glob("*.nb?")) and (where / DIGEST_FILE).read_text().strip() == "two"


def test_refresh_cache_does_nothing_where_it_cannot_write(monkeypatch, tmp_path):
    import cablewec._kernels as kernels

    where = _fake_cache(tmp_path / "cache")
    monkeypatch.setattr(kernels.os, "access", lambda path, mode: False)  # read-only
    assert not kernels.refresh_cache(str(where), "one")
    assert len(list(where.glob("*.nb?"))) == 2 and not (where / kernels.DIGEST_FILE).exists()
    monkeypatch.undo()
    (tmp_path / "file").write_text("")  # a directory that cannot be made
    assert not kernels.refresh_cache(str(tmp_path / "file" / "cache"), "one")


def test_cache_dir_is_numbas(monkeypatch, tmp_path):
    """The guard looks where numba caches the kernels: beside the sources, or under
    NUMBA_CACHE_DIR in numba's own subdirectory; the source digest follows every source file."""
    import os

    import numba
    from numba.core.caching import _CacheLocator

    import cablewec._kernels as kernels

    here = os.path.dirname(os.path.abspath(kernels.__file__))
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    assert kernels.cache_dir() == os.path.join(here, "__pycache__")
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert kernels.cache_dir() == os.path.join(
        str(tmp_path), _CacheLocator.get_suitable_cache_subpath(kernels.__file__))
    assert kernels.source_digest() == kernels.source_digest()


def test_import_with_stale_sources_clears_the_cache(tmp_path):
    """Importing the kernel package with a digest of other sources recorded removes the cached
    kernels before any loads, and records the digest of the sources it has."""
    import os
    from pathlib import Path

    from cablewec._kernels import DIGEST_FILE
    from tests.cases import ROOT

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    code = "import cablewec._kernels as k\nprint(k.cache_dir())\nprint(k.source_digest())"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    where, digest = Path(out[0]), out[1]
    assert (where / DIGEST_FILE).read_text().strip() == digest
    _fake_cache(where)
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True)
    assert len(list(where.glob("*.nb?"))) == 2  # same sources: kept
    (where / DIGEST_FILE).write_text("other sources\n")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True)
    assert not list(where.glob("*.nb?")) and (where / DIGEST_FILE).read_text().strip() == digest
