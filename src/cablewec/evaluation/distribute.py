"""Where the work runs: in this process, in a local pool of processes, or on a Dask cluster.

A :class:`Runner` applies a function to items -- the chunks of a map, the candidates of an
optimiser -- and hands the results back **in item order**, whichever way they were computed::

    with runner(workers=4) as r:                  # a local pool of 4 processes
        values = r.map(lambda c: evaluate(c), candidates)
    with runner(scheduler="tcp://host:8786") as r:  # an existing Dask distributed cluster
        for part in r.imap(compute, chunks):      # each as soon as it and those before are done
            save(part)

* ``runner()`` (or ``workers=1``): serial, in this process (the compiled kernels still use
  every core through their own threads);
* ``runner(workers=N)``, N > 1: a :class:`loky.ProcessPoolExecutor` of N processes started
  fresh (never ``fork``: numba's threading layer is not fork-safe; loky reports a worker that
  died and kills the workers of a stopped run);
  each runs its kernels on one thread (``NUMBA_NUM_THREADS=1``), so N processes use N cores;
* ``runner(scheduler="tcp://HOST:PORT")``: the workers of a running Dask scheduler
  (``distributed.Client``); ``scheduler="local"`` starts a :class:`distributed.LocalCluster`
  of ``workers`` processes (default: the number of cores) for the runner's lifetime.

The function and the items may be closures and lambdas: they are shipped with
:mod:`cloudpickle`, once per :meth:`Runner.imap` call (not once per item). A task must depend
only on its item, so a task computed twice (a lost Dask worker's tasks are rescheduled; a local
pool whose process died is restarted and its unfinished tasks resubmitted) gives the same
result: results are the same bytes whichever way they were computed.

A :class:`~cablewec._base.errors.CablewecError` raised by a task comes back as the same error (type,
message, source and field). ``distributed`` is imported only when a scheduler is given, so the
command line starts as fast without it.
"""

from __future__ import annotations

import itertools
import os
import sys
import uuid
from collections import deque
from collections.abc import Callable, Iterable, Iterator

from cablewec._base.errors import CablewecError

#: Seconds to wait for a Dask scheduler to answer before giving up.
CONNECT_TIMEOUT = 10.0
#: Tasks in flight per worker: enough to keep each busy while the parent takes results in order,
#: few enough that a lazy stream of items is not drawn in all at once.
IN_FLIGHT_PER_WORKER = 2
#: How many times a local pool whose process died is restarted within one :meth:`Runner.imap`.
POOL_RESTARTS = 3
#: A function whose pickle is larger than this (bytes) reaches pool processes through a
#: temporary file (read once per process) instead of with every task.
INLINE_PAYLOAD = 1 << 20

KINDS = ("serial", "processes", "dask")


class Runner:
    """Applies functions to items, here or elsewhere; results come back in item order.

    A context manager: ``with runner(...) as r: ...`` closes it (pool processes, the Dask
    client) on the way out.

    Attributes
    ----------
    kind : {"serial", "processes", "dask"}
    workers : int
        How many tasks run at once (pool processes; the Dask cluster's worker threads when the
        runner was made).
    """

    kind = "serial"

    def __init__(self) -> None:
        self.workers = 1

    def map(self, fn: Callable, items: Iterable) -> list:
        """``[fn(item) for item in items]``, computed by this runner's workers, in item order."""
        return list(self.imap(fn, items))

    def imap(self, fn: Callable, items: Iterable) -> Iterator:
        """Iterator of ``fn(item)`` in item order, each yielded as soon as it and every result
        before it are done (for progress bars and checkpoints).

        Items are drawn lazily, a few per worker ahead of the one yielded; closing the iterator
        early cancels the tasks not yet started.
        """
        for item in items:
            yield fn(item)

    def close(self) -> None:
        """Release the workers (idempotent)."""

    def __enter__(self) -> Runner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} kind={self.kind!r} workers={self.workers}>"


def runner(*, scheduler: str | None = None, workers: int | None = None) -> Runner:
    """The runner for ``scheduler`` / ``workers`` (the ``--scheduler`` / ``--workers`` flags).

    Parameters
    ----------
    scheduler : str, optional
        ``"tcp://HOST:PORT"`` (or any address ``distributed.Client`` takes): the workers of that
        Dask scheduler; ``"local"``: a Dask cluster of ``workers`` processes on this machine,
        started now and stopped on :meth:`Runner.close`. None: no Dask.
    workers : int, optional
        Without a scheduler: None or 1 computes serially in this process, N > 1 in a local pool
        of N processes. With ``"local"``: its number of worker processes (default: the number
        of cores). With an address it must be None: the cluster has the workers it has.

    Raises
    ------
    CablewecError
        For a worker count that is not a positive integer, a missing ``distributed`` package,
        or a scheduler that cannot be reached within :data:`CONNECT_TIMEOUT` seconds
        (field ``scheduler``).
    """
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise CablewecError(f"the number of workers must be a positive integer, got "
                                f"{workers!r}", field="workers")
    if scheduler is None:
        return SerialRunner() if workers in (None, 1) else ProcessRunner(workers)
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise CablewecError(f"a scheduler address is tcp://HOST:PORT (or 'local'), got "
                            f"{scheduler!r}", field="scheduler")
    if scheduler.strip() != "local" and workers is not None:
        raise CablewecError("the workers are those of the Dask cluster: give --workers only "
                            "without --scheduler, or with --scheduler local", field="workers")
    return DaskRunner(scheduler.strip(), workers=workers)


class SerialRunner(Runner):
    """Everything in this process, one item after the other."""

    kind = "serial"


# -- a local pool of processes -------------------------------------------------------------------
class ProcessRunner(Runner):
    """A pool of ``workers`` local processes (``spawn``), one kernel thread each."""

    kind = "processes"

    def __init__(self, workers: int) -> None:
        self.workers = int(workers)
        self._pool = None

    def _executor(self):
        if self._pool is None:
            from loky import ProcessPoolExecutor
            from loky.backend.context import get_context

            # loky: processes started fresh (its "loky" context, never fork: numba's threading
            # layer is not fork-safe), a worker that dies is reported (TerminatedWorkerError, a
            # BrokenProcessPool), and shutdown can kill the workers still running
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers, context=get_context("loky"),
                initializer=_init_pool_process, env={"NUMBA_NUM_THREADS": "1"})
        return self._pool

    def imap(self, fn, items):
        from concurrent.futures.process import BrokenProcessPool

        import cloudpickle

        payload = cloudpickle.dumps(fn)
        token = uuid.uuid4().hex
        path = None
        if len(payload) > INLINE_PAYLOAD:
            import tempfile

            fd, path = tempfile.mkstemp(prefix="cablewec-task-", suffix=".pkl")
            with os.fdopen(fd, "wb") as f:
                f.write(payload)
            ship = (token, None, path)
        else:
            ship = (token, payload, None)
        pending: deque = deque()  # (item bytes, future), in item order
        source = iter(items)
        restarts = 0
        window = IN_FLIGHT_PER_WORKER * self.workers
        def submit(item):
            blob = cloudpickle.dumps(item)
            return [blob, self._executor().submit(_run_pool_task, ship, blob)]

        try:
            while True:
                _top_up(pending, source, window, submit)
                if not pending:
                    return
                try:
                    ok, value = pending[0][1].result()
                except BrokenProcessPool:
                    restarts += 1
                    if restarts > POOL_RESTARTS:
                        raise CablewecError(
                            f"a worker process died {restarts} times (out of memory? a crash "
                            f"in compiled code? a script starting workers must keep its own "
                            f"code under 'if __name__ == \"__main__\":'); run without "
                            f"workers to see the error", field="workers") from None
                    self._discard_pool()
                    for entry in pending:  # resubmit what was not collected, in order
                        entry[1] = self._executor().submit(_run_pool_task, ship, entry[0])
                    continue
                pending.popleft()
                yield _unwrap(ok, value)
        finally:
            for _, fut in pending:
                fut.cancel()
            if path is not None:
                try:
                    os.unlink(path)
                except OSError:
                    pass

    def _discard_pool(self) -> None:
        pool, self._pool = self._pool, None
        if pool is not None:
            _stop_pool(pool)

    def close(self) -> None:
        self._discard_pool()


def _top_up(pending: deque, source: Iterator, window: int, submit: Callable) -> None:
    """Submit items of ``source`` (``pending.append(submit(item))``, in item order) until
    ``window`` are in flight or the items run out."""
    while len(pending) < window:
        try:
            item = next(source)
        except StopIteration:
            return
        pending.append(submit(item))


def _stop_pool(pool) -> None:
    """Shut a pool down, killing the processes still running a task (an interrupted or failed
    run): loky's public ``shutdown(kill_workers=True)``."""
    pool.shutdown(wait=True, kill_workers=True)


def _init_pool_process() -> None:
    """In each pool process: kernels on one thread (N processes use N cores), Ctrl-C left to
    the parent (which stops the pool)."""
    import signal

    if "numba" in sys.modules:  # pragma: no cover - imported before the initializer ran
        sys.modules["numba"].set_num_threads(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


#: Functions unpickled in this (worker) process, by token: the last few.
_FUNCTIONS: dict = {}


def _function(token: str, payload: bytes | None, path: str | None):
    fn = _FUNCTIONS.get(token)
    if fn is None:
        import cloudpickle

        if payload is None:
            with open(path, "rb") as f:
                payload = f.read()
        fn = cloudpickle.loads(payload)
        while len(_FUNCTIONS) >= 4:
            _FUNCTIONS.pop(next(iter(_FUNCTIONS)))
        _FUNCTIONS[token] = fn
    return fn


def _run_pool_task(ship, blob: bytes):
    """A pool task: ``(True, result)`` or ``(False, error)`` (a CablewecError is sent back as its
    parts, so that it is raised again as the same error)."""
    import cloudpickle

    fn = _function(*ship)
    try:
        return True, fn(cloudpickle.loads(blob))
    except CablewecError as e:
        return False, _error_parts(e)


def _error_parts(e: CablewecError) -> tuple:
    return (type(e), e.message, e.source, e.field)


def _unwrap(ok: bool, value):
    if ok:
        return value
    cls, message, source, field = value
    raise cls(message, source=source, field=field)


# -- a Dask cluster ------------------------------------------------------------------------------
class DaskRunner(Runner):
    """The workers of a Dask distributed scheduler (``distributed.Client``)."""

    kind = "dask"

    def __init__(self, address: str, *, workers: int | None = None) -> None:
        from cablewec._base.extras import require

        distributed = require("distributed", "a Dask scheduler", field="scheduler")
        self.address = address
        self._cluster = None
        self.client = None
        if address == "local":
            self._cluster = _local_cluster(distributed, workers or os.cpu_count() or 1)
            address = self._cluster.scheduler_address
        try:
            self.client = _connect(distributed, address)
        except BaseException:
            self.close()
            raise
        self.workers = max(1, sum(self.client.nthreads().values()))

    def imap(self, fn, items):
        import cloudpickle

        client = self.client
        token = uuid.uuid4().hex
        # the function is a task's result, held by the cluster: a lost worker's copy is
        # recomputed like any other task's
        shipped = client.submit(_identity, (token, cloudpickle.dumps(fn), code_digest()),
                                pure=False, key=f"cablewec-function-{token}")
        pending: deque = deque()
        source = iter(items)
        window = IN_FLIGHT_PER_WORKER * max(1, sum(client.nthreads().values()) or self.workers)
        numbers = itertools.count()

        def submit(item):
            return client.submit(_run_dask_task, shipped, item, pure=False,
                                 key=f"cablewec-task-{token}-{next(numbers)}")

        try:
            while True:
                _top_up(pending, source, window, submit)
                if not pending:
                    return
                ok, value = pending[0].result()
                pending.popleft()
                yield _unwrap(ok, value)
        finally:
            for fut in pending:
                fut.cancel()
            shipped.cancel()

    def close(self) -> None:
        client, self.client = self.client, None
        cluster, self._cluster = self._cluster, None
        if client is None and cluster is None:
            return
        import distributed

        with _quiet_logs(distributed):  # a stopped run's workers are killed: no warnings
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()


def _identity(x):
    return x


def _run_dask_task(shipped, item):
    """A Dask task: as :func:`_run_pool_task`; kernels on one thread unless the worker's
    environment sets ``NUMBA_NUM_THREADS`` (Dask runs one task per worker thread)."""
    if "NUMBA_NUM_THREADS" not in os.environ:
        os.environ["NUMBA_NUM_THREADS"] = "1"
    if "numba" in sys.modules:
        numba = sys.modules["numba"]
        numba.set_num_threads(min(numba.config.NUMBA_NUM_THREADS,
                                  int(os.environ["NUMBA_NUM_THREADS"])))
    token, payload, digest = shipped
    if digest != code_digest():
        import socket

        raise CablewecError(f"the Dask worker on {socket.gethostname()} runs other cablewec "
                            f"code ({code_digest()[:12]}, here {digest[:12]}): its results "
                            f"could differ; install the same cablewec on every worker",
                            field="scheduler")
    fn = _function(token, payload, None)
    try:
        return True, fn(item)
    except CablewecError as e:
        return False, _error_parts(e)


_DIGEST: list = []


def code_digest() -> str:
    """SHA-256 of this cablewec's Python sources (names and bytes; computed once): a Dask
    worker running other code refuses the task rather than give other numbers."""
    if not _DIGEST:
        import hashlib
        from pathlib import Path

        root = Path(__file__).resolve().parent
        h = hashlib.sha256()
        for path in sorted(root.rglob("*.py")):
            h.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes())
        _DIGEST.append(h.hexdigest())
    return _DIGEST[0]


def _quiet_logs(distributed_module):
    """A context in which distributed's connection errors are not logged (the caller raises one
    line instead)."""
    import contextlib
    import logging

    @contextlib.contextmanager
    def quiet():
        loggers = [logging.getLogger(n) for n in ("distributed", "distributed.client",
                                                  "distributed.core", "distributed.comm")]
        levels = [lg.level for lg in loggers]
        for lg in loggers:
            lg.setLevel(logging.CRITICAL)
        try:
            yield
        finally:
            for lg, lv in zip(loggers, levels, strict=True):
                lg.setLevel(lv)

    return quiet()


def _connect(distributed, address: str):
    """``distributed.Client(address)`` within :data:`CONNECT_TIMEOUT`, or a one-line error."""
    def unreachable(why: str) -> CablewecError:
        return CablewecError(f"cannot reach a Dask scheduler at {address!r} ({why}); start "
                             f"one with 'dask scheduler' and give the address it prints, "
                             f"tcp://HOST:PORT", field="scheduler")

    try:
        from distributed.comm import parse_address, parse_host_port

        protocol, location = parse_address(address)
        if protocol == "tcp":  # refused or unknown host: say so at once, not after a timeout
            import socket

            host, port = parse_host_port(location)
            socket.create_connection((host, port), timeout=CONNECT_TIMEOUT).close()
    except (OSError, ValueError, TypeError) as e:
        raise unreachable(_first_line(e)) from None
    try:  # the public API only: a refused or unknown address was answered above, at once
        with _quiet_logs(distributed):
            return distributed.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as e:
        raise unreachable(_first_line(e)) from None


def _first_line(e: BaseException) -> str:
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__


def _local_cluster(distributed, workers: int):
    """A Dask cluster of ``workers`` single-threaded processes on this machine (quiet: errors
    reach the caller as exceptions, not as log lines)."""
    import logging

    return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                    dashboard_address=None, silence_logs=logging.CRITICAL,
                                    env={"NUMBA_NUM_THREADS": "1"})
