"""The build backend: setuptools', plus the kernels' warm-up after an editable install (issue 15).

``pip install -e .`` builds the editable wheel with setuptools, then runs
``python -m cablewec.warmup`` on the source tree, in the build environment (which has numpy,
scipy, numba and pydantic: ``[build-system] requires``). The kernels are compiled into numba's
on-disk cache beside the sources (``src/cablewec/_kernels/__pycache__``), which is where the
installed package finds them, so the first command after the install loads compiled code instead
of compiling (a cold command: 10-40 s; warm: about 1.5 s).

The warm-up can never fail the install: if it cannot run (another numba than the one installed,
no writable cache directory, an error) pip says so in its log and the kernels compile on first
use, as without it. ``CABLEWEC_NO_WARMUP=1`` skips it (packagers building for other machines:
numba's cache is specific to the machine that wrote it). Wheels (``pip install .``) are not warmed
up: their files are copied with other time stamps, which invalidates numba's cache; run
``python -m cablewec.warmup`` after installing one.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from setuptools import build_meta as _setuptools
from setuptools.build_meta import *  # noqa: F403  (every other hook is setuptools')

ROOT = Path(__file__).resolve().parents[1]


def _warm_up() -> None:
    if os.environ.get("CABLEWEC_NO_WARMUP"):
        return
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"),
                                                      env.get("PYTHONPATH")]))
    try:
        r = subprocess.run([sys.executable, "-m", "cablewec.warmup", "--quiet"], cwd=ROOT,
                           env=env, capture_output=True, text=True, timeout=1800)
        ok, why = r.returncode == 0, (r.stderr.strip().splitlines() or ["?"])[-1]
    except (OSError, subprocess.SubprocessError) as e:
        ok, why = False, str(e)
    print(f"cablewec: {'kernels compiled and cached' if ok else 'warm-up skipped'}: {why}",
          file=sys.stderr)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    name = _setuptools.build_editable(wheel_directory, config_settings, metadata_directory)
    _warm_up()
    return name
