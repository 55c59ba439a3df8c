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
