"""Where the work runs (cablewec/distribute.py): serial, a local pool of processes and a Dask
cluster give the same results in item order; a map or a check computed on a 2-worker
LocalCluster through ``--scheduler`` writes the same bytes as one computed here; a worker killed
mid-run changes nothing; an unreachable scheduler is one line and exit 2; a task's
CablewecError comes back as itself."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.cli import main
from cablewec.evaluation.distribute import runner
from tests.cases import EXAMPLES, ROOT

distributed = pytest.importorskip("distributed")
cloudpickle = pytest.importorskip("cloudpickle")
# this module's functions travel by value: a worker need not import the test suite
cloudpickle.register_pickle_by_value(sys.modules[__name__])

CROSSED = str(EXAMPLES / "planar_crossed.toml")
SUSP4 = str(EXAMPLES / "suspended_4.toml")
MAP = ["-g", "x=-0.8:0.8:23", "-g", "z=-0.8:0.6:19", "--chunk", "37"]


@pytest.fixture(scope="module")
def cluster():
    """One 2-process Dask cluster on this machine for the module (closed after it)."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None,
                                  env={"NUMBA_NUM_THREADS": "1"}) as c, \
            distributed.Client(c, set_as_default=False) as client:
        client.wait_for_workers(2, timeout=60)
        yield c


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def _scrambled(k):
    """A closure whose later items finish first (results must still come back in order)."""
    def f(x):
        time.sleep(0.02 * (4 - x % 5))
        return (x, x * k, np.arange(3.0) * x / 7)
    return f


def _fails(x):
    if x == 2:
        raise CablewecError("no such thing", source="task.toml", field="grid")
    return x


def _same(a, b):
    assert len(a) == len(b)
    for (i, v, arr), (j, w, brr) in zip(a, b, strict=True):
        assert (i, v) == (j, w) and arr.tobytes() == brr.tobytes()


def test_serial_processes_and_dask_agree_in_order(cluster):
    items = list(range(9))
    with runner() as r:
        assert r.kind == "serial" and r.workers == 1
        ref = r.map(_scrambled(3), items)
    assert [x for x, *_ in ref] == items
    with runner(workers=2) as r:
        assert r.kind == "processes" and r.workers == 2
        _same(r.map(_scrambled(3), items), ref)
        _same(list(r.imap(lambda x: _scrambled(3)(x), iter(items))), ref)  # lazy items
        with pytest.raises(CablewecError) as e:
            r.map(_fails, range(4))
        assert (e.value.message, e.value.source, e.value.field) == (
            "no such thing", "task.toml", "grid")
    with runner(scheduler=cluster.scheduler_address) as r:
        assert r.kind == "dask" and r.workers == 2
        _same(r.map(_scrambled(3), items), ref)
        with pytest.raises(CablewecError) as e:
            r.map(_fails, range(4))
        assert (e.value.message, e.value.source, e.value.field) == (
            "no such thing", "task.toml", "grid")
        assert r.map(_fails, [0, 1]) == [0, 1]  # the runner still works after an error


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_map_on_a_cluster_writes_the_same_bytes(cluster, tmp_path, capsys, suffix):
    here, there = tmp_path / f"here{suffix}", tmp_path / f"there{suffix}"
    rc, _, err = run(capsys, "map", SUSP4, "--bound", "f_o=0:5", *MAP, "-o", here)
    assert rc == 0, err
    rc, _, err = run(capsys, "map", SUSP4, "--bound", "f_o=0:5", *MAP, "-o", there,
                     "--scheduler", cluster.scheduler_address)
    assert rc == 0, err
    assert here.read_bytes() == there.read_bytes()
    if suffix == ".csv":  # and in a local pool
        pool = tmp_path / f"pool{suffix}"
        rc, _, err = run(capsys, "map", SUSP4, "--bound", "f_o=0:5", *MAP, "-o", pool,
                         "--workers", "2")
        assert rc == 0, err
        assert here.read_bytes() == pool.read_bytes()


def test_check_on_a_cluster_writes_the_same_bytes(cluster, tmp_path, capsys):
    task = EXAMPLES / "tasks" / "planar_crossed.toml"
    here, there = tmp_path / "here.csv", tmp_path / "there.csv"
    rc, _, err = run(capsys, "check", CROSSED, task, "-o", here)
    assert rc == 0, err
    rc, _, err = run(capsys, "check", CROSSED, task, "-o", there, "--scheduler",
                     cluster.scheduler_address)
    assert rc == 0, err
    assert here.read_bytes() == there.read_bytes()


def test_a_worker_killed_mid_run_changes_nothing(cluster, tmp_path, caplog):
    import logging

    from cablewec import load_robot, make_query
    from cablewec.analyses.grid import parse_grid
    from cablewec.evaluation.runs import run_chunks

    robot = load_robot(SUSP4)
    query = make_query(robot, direction="+x", bound={"f_o": (0, 5)})
    grid = parse_grid(robot, ["x=-0.8:0.8:31", "z=-0.8:0.6:29"])
    marker = tmp_path / "killed"

    def compute(start, stop):
        from cablewec.evaluation.evaluate import evaluate

        if not marker.exists():  # the first chunk anywhere kills its worker, once
            marker.touch()
            os._exit(1)
        b = evaluate(robot, grid.pose_chunk(start, stop), query, solver="engine")
        return {"values": b.values, "status": b.status}

    def serial(start, stop):
        marker.touch()
        return compute(start, stop)

    ref = run_chunks(grid.size, serial, chunk_size=50).arrays
    marker.unlink()
    with caplog.at_level(logging.INFO, logger="distributed.scheduler"), \
            runner(scheduler=cluster.scheduler_address) as r:
        got = run_chunks(grid.size, compute, chunk_size=50, runner=r).arrays
    assert marker.exists()
    assert any("Remove worker" in m for m in caplog.messages)  # it died, its task moved
    for k in ref:
        assert got[k].tobytes() == ref[k].tobytes()


def test_a_dead_pool_process_is_replaced(tmp_path):
    marker = tmp_path / "killed"

    def f(x):
        if not marker.exists():
            marker.touch()
            os._exit(1)
        return x * x

    with runner(workers=2) as r:
        assert r.map(f, range(6)) == [x * x for x in range(6)]
    assert marker.exists()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:1", "nowhere", "tcp://localhost"])
def test_unreachable_scheduler_is_one_line_and_exit_2(tmp_path, capsys, address):
    out = tmp_path / "m.csv"
    rc, stdout, err = run(capsys, "map", CROSSED, "-g", "x=0:0.5:3", "-o", out,
                          "--scheduler", address)
    assert rc == 2 and stdout == "" and not out.exists()
    assert err.count("\n") == 1 and "--scheduler" in err and "Traceback" not in err


def test_bad_worker_counts(capsys):
    with pytest.raises(CablewecError, match="positive integer"):
        runner(workers=0)
    with pytest.raises(CablewecError, match="workers are those of the Dask cluster"):
        runner(scheduler="tcp://127.0.0.1:1", workers=2)
    rc, _, err = run(capsys, "check", CROSSED, EXAMPLES / "tasks" / "planar_crossed.toml",
                     "--workers", "0")
    assert rc == 2 and "--workers" in err


def test_without_distributed_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(CablewecError, match=r"pip install 'cablewec\[distributed\]'") as e:
        runner(scheduler="tcp://127.0.0.1:8786")
    assert e.value.field == "scheduler"


def test_the_cli_does_not_import_dask_at_start():
    code = ("import sys, cablewec.cli; from cablewec.cli import map_cmd, check_cmd; "
            "import cablewec.evaluation.distribute; "
            "print(sorted(m for m in ('distributed', 'dask', 'cloudpickle') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_resume_on_a_cluster_computes_only_the_missing_chunks(cluster, tmp_path):
    from cablewec.evaluation.runs import Checkpoint, run_chunks

    def compute(start, stop):
        return {"v": np.sqrt(np.arange(start, stop, dtype=float)), "i": np.arange(start, stop)}

    def interrupted(start, stop):
        if start >= 20:
            raise KeyboardInterrupt
        return compute(start, stop)

    out = tmp_path / "run.npz"
    open_ = lambda: Checkpoint.open(out, inputs={"a": 1}, total=95, chunk_size=10,  # noqa: E731
                                    default_chunk=10)
    ck = open_()
    with pytest.raises(KeyboardInterrupt):
        run_chunks(95, interrupted, chunk_size=10, checkpoint=ck)
    ck.release()
    (ck.directory / "chunk_000001.npz").write_bytes(b"torn")  # recomputed here, with a note
    ck = open_()
    assert ck.resumed == {0, 1}
    with runner(scheduler=cluster.scheduler_address) as r:
        got = run_chunks(95, lambda a, b: interrupted(a, b) if a < 20 else compute(a, b),
                         chunk_size=10, checkpoint=ck, runner=r)
    ck.remove()
    ref = compute(0, 95)
    assert got.resumed_chunks == 1 and got.chunks == 10
    assert all(got.arrays[k].tobytes() == ref[k].tobytes() for k in ref)


def test_a_worker_running_other_code_refuses(cluster, monkeypatch):
    import cablewec.evaluation.distribute as d

    monkeypatch.setattr(d, "_DIGEST", ["0" * 64])  # as if this process ran other sources
    with runner(scheduler=cluster.scheduler_address) as r, \
            pytest.raises(CablewecError, match="runs other cablewec code") as e:
        r.map(abs, [-1])
    assert e.value.field == "scheduler"


def test_optimise_on_a_cluster_with_a_worker_killed_is_the_same_search(cluster, tmp_path):
    """Candidate evaluations as Dask tasks: the first batch task anywhere kills its worker;
    the search's history and best layout equal the in-process run's, bit for bit."""
    from cablewec import load_robot
    from cablewec.analyses import optimise as opt
    from cablewec.io.task_file import task_from_dict

    robot = load_robot(EXAMPLES / "suspended_3a.toml")
    task = task_from_dict({
        "robot_kind": "planar", "region": {"grid": {"x": [-0.4, 0.4, 3], "z": [-0.6, -0.2, 2]}},
        "requirement": [{"name": "push", "directions": "+x", "min": 10.0,
                         "bound": {"f_o": [0.0, 5.0]}}],
        "design": {"vary": ["anchors"], "anchor_offset": {"x": [-0.4, 0.4]}, "budget": 24}},
        source="t.toml")
    space = task.design.resolve(robot)
    here = opt.optimise(robot, task, space)
    marker = tmp_path / "killed"
    real = opt._evaluate

    def evaluate_or_die(args):
        if not marker.exists():
            marker.touch()
            os._exit(1)
        return real(args)

    class Killing:
        """A runner whose tasks run ``evaluate_or_die`` on the cluster."""

        def __init__(self, r):
            self.r, self.kind, self.workers = r, r.kind, r.workers

        def map(self, fn, items):
            return self.r.map(evaluate_or_die, items)

    with runner(scheduler=cluster.scheduler_address) as r:
        there = opt.optimise(robot, task, space, runner=Killing(r))
    assert marker.exists()
    for k, v in here.history.items():
        assert np.array_equal(v, there.history[k], equal_nan=v.dtype.kind == "f"), k
    assert here.best.anchors.tobytes() == there.best.anchors.tobytes()
    assert there.ran_on["kind"] == "dask"
