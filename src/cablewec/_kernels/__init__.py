"""Compiled kernels (numba ``@njit``) behind the validated public wrappers.

Nothing here validates its input: the callers in :mod:`cablewec.solvers.engine` and
:mod:`cablewec.solvers.extremes` do. Tolerances are handed to the compiled code as arguments
(never read as numba globals), so a change in :mod:`cablewec.tolerances` never meets a stale
compiled cache.

* :mod:`.geometry` -- the wrench matrix ``W = [S w_e]`` (Eq. 1-2) of a pose, built in compiled
  code (the fast path; :func:`cablewec.wrench_matrix.wrench_matrix` stays the reference).
* :mod:`.zonotope` -- the WEC of all-else-fixed queries (Eq. 4-5) for batches of poses and
  directions, from :mod:`.facets` (the available wrench set's facets by hyperplane shifting, the
  wrench scale), :mod:`.rays` (ray shooting), :mod:`.certificates` (the supporting facet's
  tensions) and :mod:`.basis` (facet selection in basis coordinates); :mod:`.planar` fuses them
  for n = 3.
* :mod:`.sections` -- the extremes over all directions, from the same facets.
* :mod:`.tiny_lp` -- a dense bounded-variable simplex for the tiny LPs of Eq. 7.
* Shared by all: :mod:`.codes` (outcome codes and their one mapping to result statuses),
  :mod:`.tolerance_vectors` (which tolerances each kernel takes, in which order) and
  :mod:`.scratch` (the named per-thread work space).

Threads: numba's OpenMP layer spins while it waits at the end of a parallel region; on a machine
whose cores are busy with other work that turns a 1 ms batch into 15 ms. Unless the user set it,
``OMP_WAIT_POLICY`` defaults to ``PASSIVE`` here (read once, when the OpenMP runtime starts).
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import contextlib
import functools
import tempfile

import numba  # noqa: E402  (after the OpenMP setting)
import numpy as np

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: no inter-process lock
    fcntl = None


def _lock_path() -> str:
    """The lock file of this install's compile cache: one per user *and* per cache location
    (this package's directory, or ``NUMBA_CACHE_DIR``), so that two installs on one machine
    never wait for each other's compilations."""
    import hashlib

    where = os.environ.get("NUMBA_CACHE_DIR") or os.path.dirname(os.path.abspath(__file__))
    key = hashlib.sha256(os.path.realpath(where).encode()).hexdigest()[:16]
    return os.path.join(tempfile.gettempdir(), f"cablewec-numba-{os.getuid()}-{key}.lock")


@contextlib.contextmanager
def _compile_lock():
    """An inter-process lock (one per user) held while a kernel is compiled or loaded.

    numba's on-disk cache keeps one index per function and numbers its overloads; two processes
    storing different overloads of one function at once (a kernel's inner functions get one
    overload per calling context) can leave the index naming the other's code. Holding this lock
    around every compilation makes the stores one at a time.
    """
    if fcntl is None:
        yield
        return
    path = _lock_path()
    try:
        f = open(path, "a")  # noqa: SIM115  (held for the block below)
    except OSError:  # no writable temporary directory: compile unlocked (the race is rare)
        yield
        return
    with f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def entry(*outputs: int):
    """Mark a compiled kernel called from Python, with the positions of its output arrays.

    * Every input array reaches the kernel C-contiguous and writable (copied if it is not: the
      robot's arrays are read-only), so each kernel has exactly one signature.
    * Output arrays are written in place and never copied: one that is not C-contiguous and
      writable is a programming error (raised, not worked around).
    * The first call of a signature in a process compiles it (or loads it from numba's cache)
      under :func:`_compile_lock`, so concurrent first runs never mix their cache entries.
    """

    def wrap(kernel):
        ready = set()

        @functools.wraps(kernel)
        def call(*args):
            args = list(args)
            for i, a in enumerate(args):
                if not isinstance(a, np.ndarray):
                    continue
                ok = a.flags.c_contiguous and a.flags.writeable
                if i in outputs:
                    if not ok:
                        raise ValueError(f"{kernel.__name__}: output argument {i} must be a "
                                         "C-contiguous writable array")
                elif not ok:
                    args[i] = np.array(a, order="C", copy=True)
            # arrays are all C-contiguous and writable now: dtype and rank fix their numba type
            key = tuple((a.dtype.char, a.ndim) if isinstance(a, np.ndarray) else type(a)
                        for a in args)
            if key not in ready:
                with _compile_lock():
                    kernel.compile(tuple(numba.typeof(a) for a in args))
                ready.add(key)
            return kernel(*args)

        call.kernel = kernel
        return call

    return wrap


def chunk_count(work: int) -> int:
    """Chunks a compiled parallel loop over ``work`` items is cut into: 8 per thread (balance),
    at most one per item."""
    return int(max(1, min(work, 8 * numba.get_num_threads())))
