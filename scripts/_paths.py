"""The repository root on ``sys.path``, so that a script imports the test suite's support code as
``tests.cases``, ``tests.oracles``, ... (``tests/`` is a package), the names the tests use.

Why a line here at all: ``python scripts/agreement.py`` (the README's command) puts the script's
own directory on ``sys.path``, not the repository root, and the support modules are not
installed (they are test code: the wheel holds ``src/cablewec`` only, and the editable install
maps ``src/`` alone). So something must add the root; this module is that one place for
``scripts/``, imported first by each script (``import _paths``) for its effect.
``benchmarks/_paths.py`` is its twin for ``benchmarks/``. pytest needs neither: it puts the root
on ``sys.path`` itself for the ``tests`` package.
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
