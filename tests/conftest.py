import os
from pathlib import Path

import matplotlib
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
matplotlib.use("Agg")
# the support modules shared with scripts/ and benchmarks/: their asserts explain a failure too
pytest.register_assert_rewrite("adversarial_cases", "adversarial_check", "cases", "fuzzing",
                               "oracles")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture
def examples() -> Path:
    return EXAMPLES


@pytest.fixture(autouse=True)
def _engine_for_every_job(request):
    """The suite tests the engine: ``solver="auto"`` sends every job to it here. With the shipped
    threshold a small job goes to HiGHS whole (:mod:`cablewec.solvers.choice`), and a test
    comparing it with HiGHS could not fail. Tests of that routing are marked ``routing`` and see
    the shipped threshold; processes a test starts (subprocess) see it too. (Set and restored
    here, not by ``monkeypatch``, whose ``undo()`` in a test would undo it too.)"""
    from cablewec.solvers import choice

    shipped = choice.SMALL_JOB_LPS
    if "routing" not in request.keywords:
        choice.SMALL_JOB_LPS = 0
    yield
    choice.SMALL_JOB_LPS = shipped
