"""Compiled kernels (numba ``@njit``) behind the validated public wrappers.

Nothing here validates its input: the callers in :mod:`cablewec.solvers.engine` and
:mod:`cablewec.solvers.extremes` do. Tolerances are handed to the compiled code as arguments
(never read as numba globals), so a change in :mod:`cablewec._base.tolerances` never meets a stale
compiled cache.

* :mod:`.geometry` -- the wrench matrix ``W = [S w_e]`` (Eq. 1-2) of a pose, built in compiled
  code (the fast path; :func:`cablewec.model.wrench_matrix.wrench_matrix` stays the reference).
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

Cache: numba keys each cached kernel on its own source file only, so after an edit to a helper
module a caller in another module would load code compiled from the old helper. At import,
:func:`refresh_cache` compares a digest of all the sources here with the one recorded beside the
cache and, if they differ, deletes this package's cached kernels first.

Threads: numba's OpenMP layer spins while it waits at the end of a parallel region; on a machine
whose cores are busy with other work that makes a short batch many times slower
(docs/performance.md). Unless the user set it, ``OMP_WAIT_POLICY`` defaults to ``PASSIVE`` here
(read once, when the OpenMP runtime starts).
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


#: The file beside this package's numba cache holding the digest of the sources it was compiled
#: from (see :func:`refresh_cache`).
DIGEST_FILE = "cablewec-kernels.digest"


def source_digest() -> str:
    """SHA-256 of this package's sources (every ``*.py`` here, names and bytes, sorted)."""
    import glob
    import hashlib

    h = hashlib.sha256()
    for path in sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                              "*.py"))):
        h.update(os.path.basename(path).encode() + b"\0")
        with open(path, "rb") as f:
            h.update(f.read())
        h.update(b"\0")
    return h.hexdigest()


def cache_dir() -> str:
    """The directory numba caches this package's kernels in: under ``NUMBA_CACHE_DIR`` when it is
    set (numba's ``UserProvidedCacheLocator``), else ``__pycache__`` beside the sources
    (``InTreeCacheLocator``) or, when that cannot be written, numba's user-wide directory
    (``UserWideCacheLocator``). The subdirectory name is numba's
    ``_CacheLocator.get_suitable_cache_subpath`` (a test checks it against numba's)."""
    import hashlib

    here = os.path.dirname(os.path.abspath(__file__))
    subpath = f"{os.path.basename(here)}_{hashlib.sha1(here.encode()).hexdigest()}"
    if numba.config.CACHE_DIR:
        return os.path.join(numba.config.CACHE_DIR, subpath)
    in_tree = os.path.join(here, "__pycache__")
    if os.access(in_tree if os.path.isdir(in_tree) else here, os.W_OK):
        return in_tree
    from numba.misc.appdirs import AppDirs

    return os.path.join(AppDirs(appname="numba", appauthor=False).user_cache_dir, subpath)


def refresh_cache(where: str, digest: str) -> bool:
    """Delete the compiled kernels cached in ``where`` (``*.nbi``, ``*.nbc``) unless they were
    compiled from the sources of ``digest``; then record ``digest`` there. True if it deleted.

    numba keys each cached function on its own file only: after an edit to a helper module a
    caller in another module would load code compiled from the old helper. Run at import, before
    any kernel loads. Does nothing when ``where`` cannot be written (a read-only install: nothing
    in it can be refreshed anyway). Holds :func:`_compile_lock`, so that no other process loads or
    stores a kernel meanwhile.
    """
    import glob

    stamp = os.path.join(where, DIGEST_FILE)

    def recorded():
        try:
            with open(stamp) as f:
                return f.read().strip()
        except OSError:
            return None

    if recorded() == digest:  # the common case: no lock, one small read
        return False
    try:
        os.makedirs(where, exist_ok=True)
    except OSError:
        return False
    if not os.access(where, os.W_OK):
        return False
    with _compile_lock():
        if recorded() == digest:  # another process refreshed it meanwhile
            return False
        stale = glob.glob(os.path.join(where, "*.nbi")) + glob.glob(os.path.join(where, "*.nbc"))
        try:
            for path in stale:
                with contextlib.suppress(FileNotFoundError):
                    os.remove(path)
            tmp = f"{stamp}.{os.getpid()}.tmp"
            with open(tmp, "w") as f:
                f.write(digest + "\n")
            os.replace(tmp, stamp)
        except OSError:  # half refreshed: the digest is not recorded, the next import retries
            return bool(stale)
    return bool(stale)


def _load_without_registries(kernel) -> bool:
    """Let ``kernel`` load its cached code without numba's lowering registries; True if it can.

    numba's ``Cache.load_overload`` refreshes the CPU target before it loads: it imports and
    installs every lowering registry (much of numba's start-up: docs/performance.md), which
    only a *compilation* uses. Loading machine code from the cache needs the NRT runtime alone, so
    this kernel's cache gets a ``load_overload`` that initialises the runtime and loads, nothing
    more.
    The code loaded is the cache's own, byte for byte, so results are unchanged; a cache miss
    still compiles through numba's pipeline, which refreshes the target itself. When the
    installed numba lacks the internals this relies on, the kernel loads the ordinary way
    (slower, never different); ``tests/test_kernels_cache.py`` checks that this numba has them.
    """
    cache = getattr(kernel, "_cache", None)
    try:
        from numba.core.runtime import rtsys

        load = cache._load_overload
        guard = cache._guard_against_spurious_io_errors
    except (AttributeError, ImportError):  # pragma: no cover - another numba's internals
        return False

    def load_overload(sig, target_context):
        rtsys.initialize(target_context)
        with guard():
            return load(sig, target_context)
        return None  # the guard swallowed an I/O error: compile instead

    cache.load_overload = load_overload
    return True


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
        call_fast_load = _load_without_registries(kernel)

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
        call.fast_load = call_fast_load
        return call

    return wrap


def chunk_count(work: int) -> int:
    """Chunks a compiled parallel loop over ``work`` items is cut into: 8 per thread (balance),
    at most one per item."""
    return int(max(1, min(work, 8 * numba.get_num_threads())))


with contextlib.suppress(OSError):
    refresh_cache(cache_dir(), source_digest())
