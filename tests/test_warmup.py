"""The kernels' warm-up (warmup.py): after ``python -m cablewec.warmup`` the commands a user types
compile nothing (numba's on-disk cache gains no file), so the first command after ``pip install -e``
(which runs the warm-up, build_support/backend.py) loads compiled code instead of waiting.

The commands run after the warm-up in one fresh process, one after the other, with numba's cache
listed after each: a kernel a command compiles adds its file then (a kernel an earlier command
loaded was on disk already, so a process of its own would load it too). The engine is forced
(``--solver engine``) so that the small jobs below reach the kernels instead of HiGHS."""

from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

from tests.cases import EXAMPLES, ROOT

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


def cache_files(kernels: Path) -> set[str]:
    where = [kernels / "__pycache__"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        where.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    return {str(p) for d in where if d.is_dir() for p in d.rglob("*.nbc")}


#: The commands' process: each command through ``cablewec.cli.main`` (what ``python -m cablewec``
#: runs), then one JSON line: its exit status, stderr and the cache files it added.
CHILD = """
import contextlib, io, json, os, sys
from pathlib import Path
from cablewec.cli import main
""" + inspect.getsource(cache_files) + """
kernels = Path(sys.argv[1])
before = cache_files(kernels)
for args in json.loads(sys.argv[2]):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(args)
    now = cache_files(kernels)
    print(json.dumps({"rc": rc, "stderr": err.getvalue(), "new": sorted(now - before)}),
          flush=True)
    before = now
"""


def run(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=3000)


def test_commands_compile_nothing_after_the_warm_up():
    r = run("-m", "cablewec.warmup", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "compiled kernels cached" in r.stderr
    before = cache_files(KERNELS)
    assert before, "the warm-up cached no kernel"
    commands = [[cmd[0], str(EXAMPLES / cmd[1]), *cmd[2:], "--solver", "engine"]
                for cmd in COMMANDS]
    r = run("-c", CHILD, str(KERNELS), json.dumps(commands))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == len(commands), (r.stdout, r.stderr)
    for args, line in zip(commands, lines, strict=True):
        done = json.loads(line)
        assert done["rc"] == 0, (args, done["stderr"])
        assert not done["new"], (args, [Path(p).name for p in done["new"]])
    assert not cache_files(KERNELS) - before
