import os
from pathlib import Path

import matplotlib
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
matplotlib.use("Agg")
# the support modules shared with scripts/ and benchmarks/: their asserts explain a failure too
pytest.register_assert_rewrite("tests.adversarial_cases", "tests.adversarial_check", "tests.cases",
                               "tests.fuzzing", "tests.oracles")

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



class BackgroundJob:
    """Real processes a test needs and waits for (no in-process state), run in a thread started
    when collection ends, so that their wall time overlaps the tests collected before it; the test
    then asserts on what they returned (:meth:`result`). ``work(job)`` registers each process
    in ``job.procs`` (killed at the session's end should the test not run) and uses ``job.dir``,
    a temporary directory removed at the session's end."""

    def __init__(self, work):
        import tempfile
        import threading

        self.dir = Path(tempfile.mkdtemp(prefix="cablewec-job-"))
        self.procs: list = []
        self._value = self._error = None
        self._thread = threading.Thread(target=self._run, args=(work,), daemon=True)
        self._thread.start()

    def _run(self, work):
        try:
            self._value = work(self)
        except BaseException as e:  # noqa: BLE001 -- re-raised in the test by result()
            self._error = e

    def result(self, timeout: float):
        self._thread.join(timeout)
        assert not self._thread.is_alive(), f"background job still running after {timeout} s"
        if self._error is not None:
            raise self._error
        return self._value

    def close(self):
        import shutil

        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        self._thread.join(60)
        shutil.rmtree(self.dir, ignore_errors=True)


_BACKGROUND: dict[str, BackgroundJob] = {}


def pytest_collection_finish(session):
    """Start the background work (``background_work`` on a test function) of every test that
    will run."""
    if session.config.option.collectonly:
        return
    for item in session.items:
        work = getattr(getattr(item, "function", None), "background_work", None)
        if work is not None and item.nodeid not in _BACKGROUND:
            _BACKGROUND[item.nodeid] = BackgroundJob(work)


def pytest_sessionfinish(session):
    while _BACKGROUND:
        _BACKGROUND.popitem()[1].close()


@pytest.fixture
def background(request) -> BackgroundJob:
    """This test's :class:`BackgroundJob` (started now if collection did not start it)."""
    nodeid = request.node.nodeid
    if nodeid not in _BACKGROUND:
        _BACKGROUND[nodeid] = BackgroundJob(request.function.background_work)
    return _BACKGROUND[nodeid]
