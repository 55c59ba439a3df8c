"""The kernels' warm-up (warmup.py): after ``python -m cablewec.warmup`` the commands a user types
compile nothing (numba's on-disk cache gains no file), so the first command after ``pip install -e``
(which runs the warm-up, build_support/backend.py) loads compiled code instead of waiting.

Each command runs as its own process, with the engine forced (``--solver engine``) so that the
small jobs below reach the kernels instead of HiGHS."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import EXAMPLES, ROOT

KERNELS = ROOT / "src" / "cablewec" / "_kernels"

COMMANDS = [
    ["wec", "planar_crossed.toml", "--pose", "-0.2,0.2", "--direction", "+x"],
    ["wec", "planar_crossed.toml", "--pose", "-0.2,0.2", "--torque", "--json"],
    ["wec", "suspended_4.toml", "--pose", "-0.2,0.2", "--direction", "+x", "--bound", "f_o=0:5"],
    ["wec", "suspended_2.toml", "--pose", "-0.2,0.2", "--direction", "+x", "--bound", "f_o=0:5"],
    ["wec", "spatial_8.toml", "--pose", "0.2,0.4,0", "--direction", "rz:-90"],
    ["wec", "spatial_8.toml", "--pose", "0.2,0.4,0", "--direction", "-y", "--torque", "--json"],
    ["map", "planar_crossed.toml", "-g", "x=-1:1:41", "-g", "y=-1:1:41", "--json"],
    ["map", "suspended_4.toml", "-g", "x=-0.95:0.95:21", "-g", "z=-0.95:0.95:21", "--bound",
     "f_o=0:5", "--json"],
    ["map", "spatial_8.toml", "-g", "x=-0.5:0.5:21", "-g", "y=-0.5:0.5:21", "--pose", "0,0,0",
     "--direction", "-y", "--json"],
    ["sweep", "planar_crossed.toml", "--pose", "-0.2,0.2", "--json"],
    ["sweep", "spatial_8.toml", "--pose", "0.2,0.4,0", "--directions", "1000", "--json"],
    ["workspace", "suspended_2.toml", "--kind", "sfw", "-g", "x=-1:1:31", "-g", "z=-1:1:31"],
]


def cache_files() -> set[str]:
    where = [KERNELS / "__pycache__"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        where.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    return {str(p) for d in where if d.is_dir() for p in d.rglob("*.nbc")}


def run(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=3000)


def test_commands_compile_nothing_after_the_warm_up():
    r = run("-m", "cablewec.warmup", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "compiled kernels cached" in r.stderr
    before = cache_files()
    assert before, "the warm-up cached no kernel"
    for cmd in COMMANDS:
        args = [cmd[0], str(EXAMPLES / cmd[1]), *cmd[2:], "--solver", "engine"]
        r = run("-m", "cablewec", *args)
        assert r.returncode == 0, (args, r.stderr)
        new = cache_files() - before
        assert not new, (args, sorted(Path(p).name for p in new))
