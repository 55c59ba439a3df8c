"""Loading the kernels' cached code (``_kernels._load_without_registries``): numba's own
``load_overload`` first imports and installs every lowering registry (0.4-0.6 s that only a
compilation needs); the kernels load their machine code without it. These tests check that the
installed numba has what that relies on, that it saves the imports, that it loads the same code
(the same bytes out as numba's ordinary load), and that a compilation after it still works."""

from __future__ import annotations

import importlib
import json
import pkgutil
import subprocess
import sys

import cablewec._kernels as kernels
from tests.cases import EXAMPLES


def _entries():
    """Every kernel called from Python (wrapped by ``_kernels.entry``)."""
    found = {}
    for mod in pkgutil.iter_modules(kernels.__path__):
        m = importlib.import_module(f"cablewec._kernels.{mod.name}")
        for name, obj in vars(m).items():
            if callable(obj) and hasattr(obj, "fast_load") and hasattr(obj, "kernel"):
                found[f"{mod.name}.{name}"] = obj
    return found


def test_every_entry_kernel_loads_without_the_registries():
    """A numba whose internals changed would turn the fast load off silently (slower, never
    different): this is where it shows."""
    entries = _entries()
    assert len(entries) >= 6, sorted(entries)
    assert all(e.fast_load for e in entries.values()), [k for k, e in entries.items()
                                                         if not e.fast_load]


#: A child process: a planar map (fused kernel), a spatial map and an Eq. 9 map through the
#: engine, written as NPZ; with ``plain`` numba's ordinary load is put back first. Prints which
#: of numba's lowering modules got imported, then (``compile``) compiles a new function.
CHILD = """
import json, sys
import cablewec._kernels as kernels, importlib, pkgutil
plain, out, compile_after = sys.argv[1] == "plain", sys.argv[2], sys.argv[3] == "compile"
if plain:
    for mod in pkgutil.iter_modules(kernels.__path__):
        m = importlib.import_module("cablewec._kernels." + mod.name)
        for obj in vars(m).values():
            if hasattr(obj, "fast_load") and hasattr(obj, "kernel"):
                vars(obj.kernel._cache).pop("load_overload", None)
from cablewec.cli import main
ex = sys.argv[4]
rcs = [main(["map", ex + "/planar_crossed.toml", "-g", "x=-1:1:41", "-g", "y=-1:1:41",
             "--solver", "engine", "--no-progress", "--out", out + "/p.npz"]),
       main(["map", ex + "/spatial_8.toml", "-g", "x=-.5:.5:11", "-g", "y=-.5:.5:11",
             "--pose", "0,0,0", "--direction", "-y", "--solver", "engine", "--no-progress",
             "--out", out + "/s.npz"]),
       main(["map", ex + "/suspended_4.toml", "-g", "x=-0.9:0.9:11", "-g", "z=-0.9:0.9:11",
             "--bound", "f_o=0:5", "--solver", "engine", "--no-progress",
             "--out", out + "/b.npz"])]
lowering = sorted(m for m in ("numba.np.arraymath", "numba.np.linalg", "numba.typed.dictimpl")
                  if m in sys.modules)
value = None
if compile_after:
    import numba, numpy as np

    @numba.njit
    def f(a):
        return np.sort(a)[::-1][0] + len(str(12))

    value = float(f(np.array([3.0, 1.0, 2.0])))
print(json.dumps({"rcs": rcs, "lowering": lowering, "value": value}))
"""


def _child(tmp_path, mode, compile_after=False):
    out = tmp_path / mode
    out.mkdir()
    r = subprocess.run([sys.executable, "-c", CHILD, mode, str(out),
                        "compile" if compile_after else "-", str(EXAMPLES)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1]), out


def test_fast_load_gives_the_same_bytes_without_the_lowering_imports(tmp_path):
    fast, fast_dir = _child(tmp_path, "fast", compile_after=True)
    plain, plain_dir = _child(tmp_path, "plain")
    assert fast["rcs"] == plain["rcs"] == [0, 0, 0]
    for name in ("p.npz", "s.npz", "b.npz"):
        assert (fast_dir / name).read_bytes() == (plain_dir / name).read_bytes(), name
    assert fast["lowering"] == []  # the registries were not loaded for the kernels
    assert plain["lowering"]  # numba's ordinary load imports them (the check can fail)
    assert fast["value"] == 3.0 + 2.0  # and a compilation afterwards refreshes them itself
