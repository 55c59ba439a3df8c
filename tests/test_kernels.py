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
    from cablewec import evaluate, load_robot, make_query
    from cablewec.extremes import max_wec, min_wec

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
    for mod in ("geometry", "zonotope", "sections", "tiny_lp"):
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
    from conftest import ROOT

    res = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, capture_output=True,
                         text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip() == "{}", res.stdout
