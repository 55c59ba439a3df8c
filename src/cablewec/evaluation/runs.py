"""Long runs in chunks, with checkpoints so that an interrupted run can be resumed.

A run over ``total`` items (poses of a map) is cut into chunks of ``chunk_size`` items; chunk
``i`` covers items ``i*chunk_size : min(total, (i+1)*chunk_size)``. With a :class:`Checkpoint`,
every finished chunk is saved (atomically) in a sidecar directory next to the output file,
``FILE.partial/``::

    FILE.partial/manifest.json     format, fingerprint of the inputs, chunk size, total
    FILE.partial/chunk_000000.npz  the arrays of each finished chunk
    FILE.partial/lock              held (flock) by the run using it

The manifest is the marker of a directory cablewec made: the directory is created with it in one
step (made and locked under a temporary name, then renamed). A ``FILE.partial`` that is not such
a directory -- a symbolic link, a file, a directory without the manifest or holding anything else
-- is refused with one line, never written into; :meth:`Checkpoint.remove` deletes only the files
above (and the temporaries of their atomic writes), then the directory if it is empty.

A resumed run loads the finished chunks and computes only the others. The manifest holds a hash
(SHA-256) of everything the result depends on -- the robot file's bytes, the query, the grid, the
solver -- so resuming with different inputs is refused. Results are assembled in chunk order, so a
resumed run yields exactly the arrays of an uninterrupted one; the caller removes the sidecar once
the output is written (:meth:`Checkpoint.remove`).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import re
import stat
import sys
import tempfile
import time
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cablewec._base.atomic import _pid_alive, atomic_write_bytes, write_failed
from cablewec._base.errors import CablewecError
from cablewec._base.reading import read_input_bytes

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: no lock
    fcntl = None

FORMAT = "cablewec-run-1"
MANIFEST = "manifest.json"
#: A manifest is a few kB (the inputs' JSON); a bigger file is not one cablewec wrote.
MANIFEST_LIMIT = 16 * 2**20


def sidecar_path(out) -> Path:
    """The checkpoint directory of output file ``out``: ``out`` + ``.partial``."""
    out = Path(out)
    return out.with_name(out.name + ".partial")


def is_checkpoint(out) -> bool:
    """Whether output file ``out`` has a checkpoint directory cablewec made (one ``--resume``
    would continue; anything else there is refused, see :meth:`Checkpoint.open`)."""
    try:
        _check_foreign(sidecar_path(out))
    except CablewecError:
        return False
    return True


def fingerprint(inputs: Mapping) -> str:
    """SHA-256 (hex) of a JSON-serialisable mapping, keys sorted, floats written exactly."""
    text = json.dumps(dict(inputs), sort_keys=True, allow_nan=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def file_digest(path) -> str:
    """SHA-256 (hex) of an input file's bytes (read as every input is, bounded:
    :func:`cablewec._base.reading.read_input_bytes`)."""
    return hashlib.sha256(read_input_bytes(path, "an input file")).hexdigest()


def chunk_bounds(total: int, chunk_size: int) -> list[tuple[int, int]]:
    """``[(start, stop), ...]`` of the chunks of a run over ``total`` items."""
    return [(s, min(total, s + chunk_size)) for s in range(0, total, chunk_size)]


@dataclass(frozen=True)
class Checkpoint:
    """The sidecar directory of a resumable run (use :meth:`open`)."""

    directory: Path
    digest: str
    chunk_size: int
    total: int
    resumed: frozenset = field(default_factory=frozenset)
    #: The open lock file that keeps a second run out of this checkpoint (see :meth:`open`).
    lock: object = field(default=None, repr=False, compare=False)

    @classmethod
    def open(cls, out, *, inputs: Mapping, total: int, chunk_size: int | None,
             default_chunk: int) -> Checkpoint:
        """Open (resume) or create the checkpoint of output file ``out``.

        Parameters
        ----------
        out : path
            The output file; the sidecar is :func:`sidecar_path` of it.
        inputs : mapping
            Everything the result depends on (JSON-serialisable); hashed into the manifest.
        total : int
            Number of items of the run.
        chunk_size : int or None
            Items per chunk; None takes the existing checkpoint's, else ``default_chunk``.

        Raises
        ------
        CablewecError
            If an existing checkpoint was made with other inputs, another total or another
            chunk size, or cannot be read.
        """
        directory = sidecar_path(out)
        digest = fingerprint(inputs)
        manifest = directory / MANIFEST
        _remove_stale_new_directories(directory)
        size = default_chunk if chunk_size is None else int(chunk_size)
        if not os.path.lexists(directory):
            if size <= 0:
                raise CablewecError(f"chunk size must be a positive integer, got {size}",
                                    field="chunk_size")
            body = {"format": FORMAT, "fingerprint": digest, "chunk_size": size, "total": total,
                    "inputs": json.loads(json.dumps(dict(inputs), allow_nan=True))}
            made = _create_directory(directory, body)
            if made is not None:
                return cls(directory, digest, size, total, frozenset(), made)
            # another run created it first: resume it as any existing checkpoint
        _check_foreign(directory)
        lock = _lock_directory(directory)
        try:
            _check_foreign(directory)  # again, now that no cablewec run can change it
            return cls._open_locked(directory, digest, manifest, lock, inputs, total,
                                    chunk_size, default_chunk)
        except BaseException:
            lock.close()
            raise

    @classmethod
    def _open_locked(cls, directory, digest, manifest, lock, inputs, total, chunk_size,
                     default_chunk) -> Checkpoint:
        try:
            old = json.loads(read_input_bytes(manifest, "a checkpoint manifest",
                                              limit=MANIFEST_LIMIT))
            ok = isinstance(old, dict) and old.get("format") == FORMAT
            old_digest, old_chunk = old["fingerprint"], int(old["chunk_size"])
            old_total = int(old["total"])
        except (CablewecError, ValueError, KeyError, TypeError):
            ok = False
        if not ok:
            raise CablewecError(f"is not a cablewec checkpoint that can be resumed; {_WHAT_TO_DO}",
                                source=str(directory))
        if old_digest != digest or old_total != total:
            what = _differences(old.get("inputs", {}), dict(inputs))
            raise CablewecError(f"was made with different inputs ({what}); cannot resume. "
                                f"Remove it or run without --resume", source=str(directory))
        if chunk_size is not None and int(chunk_size) != old_chunk:
            raise CablewecError(f"was made with --chunk {old_chunk}, not {chunk_size}; "
                                f"resume with --chunk {old_chunk} or omit --chunk",
                                source=str(directory))
        done = frozenset(i for i in range(len(chunk_bounds(total, old_chunk)))
                         if (directory / _chunk_name(i)).is_file())
        return cls(directory, digest, old_chunk, total, done, lock)

    def load(self, i: int, expected: int) -> dict[str, np.ndarray] | None:
        """The saved arrays of chunk ``i`` (each ``expected`` rows long), or None if absent.

        A chunk that cannot be read (truncated, corrupt), has other lengths, or was computed
        for other inputs (its stored fingerprint differs from the manifest's) is recomputed;
        a line on stderr says so.
        """
        path = self.directory / _chunk_name(i)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as e:
            return self._discard(path, f"cannot be read ({type(e).__name__})")
        stamp = arrays.pop(_DIGEST_KEY, None)
        if stamp is None or str(stamp) != self.digest:
            return self._discard(path, "was computed for other inputs")
        if not arrays or any(a.shape[:1] != (expected,) for a in arrays.values()):
            return self._discard(path, f"does not hold {expected} rows")
        return arrays

    @staticmethod
    def _discard(path: Path, why: str) -> None:
        print(f"cablewec: note: {path} {why}: recomputing it", file=sys.stderr)
        return None

    def save(self, i: int, arrays: Mapping[str, np.ndarray]) -> None:
        """Save chunk ``i`` atomically (at once, also inside an output transaction), stamped
        with the fingerprint of the inputs."""
        buf = io.BytesIO()
        np.savez(buf, **dict(arrays), **{_DIGEST_KEY: np.array(self.digest)})
        atomic_write_bytes(self.directory / _chunk_name(i), buf.getvalue(), defer=False)

    def remove(self) -> None:
        """Delete the files cablewec wrote in the sidecar directory (after the output is
        written: manifest, chunks, their temporaries, the lock), then the directory if that
        left it empty, and release the lock. Nothing else in it is touched."""
        _remove_own_files(self.directory)
        with contextlib.suppress(OSError):
            self.directory.rmdir()  # only if empty: a file someone added since stays
        self.release()

    def release(self) -> None:
        """Release the lock (the directory stays, for a later --resume)."""
        if self.lock is not None:
            self.lock.close()


#: Entry of each chunk file holding the fingerprint of the inputs it was computed for.
_DIGEST_KEY = "cablewec_fingerprint"
LOCK = "lock"


def _lock_directory(directory: Path):
    """Hold an exclusive lock on ``directory/lock`` for as long as the returned file is open.

    Two runs resuming one checkpoint at once would mix their chunks: the second is refused.
    """
    path = directory / LOCK
    try:  # never through a symbolic link
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0)
                     | getattr(os, "O_CLOEXEC", 0), 0o666)
        f = os.fdopen(fd, "r+b")  # held until the run ends
    except OSError as e:
        raise write_failed(path, e) from None
    if fcntl is not None:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.close()
            raise CablewecError("is in use by another cablewec run (it holds the checkpoint's "
                                "lock); wait for it to finish or use another --out",
                                source=str(directory)) from None
        except OSError:  # a file system without locks: go on unlocked
            pass
    return f


def _chunk_name(i: int) -> str:
    return f"chunk_{i:06d}.npz"


#: What a checkpoint directory holds, all written by cablewec: the manifest, the chunks, the lock,
#: and the temporaries of their atomic writes (:func:`cablewec._base.atomic.atomic_path`).
_OWN_FILE = re.compile(r"manifest\.json|lock|chunk_\d{6,}\.npz"
                       r"|\.(?:manifest\.json|chunk_\d{6,}\.npz)\.\d+\.[^/]*\.tmp\.(?:json|npz)")
_WHAT_TO_DO = ("move it away or remove it (cablewec never deletes what it did not write), or "
               "use another --out")


def _own_files(directory: Path) -> tuple[list[str], list[str]]:
    """``(own, foreign)``: the entries of ``directory`` a cablewec checkpoint holds (regular
    files of those names) and the others."""
    own, foreign = [], []
    for name in sorted(os.listdir(directory)):
        try:
            regular = stat.S_ISREG(os.lstat(directory / name).st_mode)
        except FileNotFoundError:  # pragma: no cover (gone meanwhile)
            continue
        (own if regular and _OWN_FILE.fullmatch(name) else foreign).append(name)
    return own, foreign


def _check_foreign(directory: Path) -> None:
    """Refuse a ``.partial`` that is not a checkpoint directory cablewec made: a symbolic link,
    not a directory, a directory without the manifest (the marker written when cablewec creates
    it), or one holding anything cablewec does not write there."""
    src = str(directory)
    try:
        st = os.lstat(directory)
    except FileNotFoundError:
        raise CablewecError(f"disappeared while opening it; {_WHAT_TO_DO}", source=src) from None
    except OSError as e:
        raise CablewecError(f"cannot read: {e.strerror}", source=src) from None
    if stat.S_ISLNK(st.st_mode):
        raise CablewecError(f"is a symbolic link, not a checkpoint directory cablewec made; "
                            f"{_WHAT_TO_DO}", source=src)
    if not stat.S_ISDIR(st.st_mode):
        raise CablewecError(f"exists and is not a checkpoint directory; {_WHAT_TO_DO}",
                            source=src)
    try:
        own, foreign = _own_files(directory)
    except OSError as e:
        raise CablewecError(f"cannot read: {e.strerror}", source=src) from None
    if foreign:
        names = ", ".join(repr(n) for n in foreign[:3]) + (" ..." if len(foreign) > 3 else "")
        raise CablewecError(f"holds files cablewec did not write ({names}): not a checkpoint "
                            f"directory cablewec made; {_WHAT_TO_DO}", source=src)
    if MANIFEST not in own:
        raise CablewecError(f"has no {MANIFEST}: not a checkpoint directory cablewec made; "
                            f"{_WHAT_TO_DO}", source=src)


def _remove_own_files(directory: Path) -> None:
    """Delete the files a checkpoint holds (:data:`_OWN_FILE`, the lock last), nothing else."""
    try:
        own, _ = _own_files(directory)
    except OSError:
        return
    for name in sorted(own, key=lambda n: n == LOCK):
        with contextlib.suppress(OSError):
            os.unlink(directory / name)


def _new_directory_prefix(directory: Path) -> str:
    return f".{directory.name}."


def _create_directory(directory: Path, manifest: Mapping):
    """Create the checkpoint directory with its manifest in one step: both are made in a new
    temporary directory beside it, locked, which is then renamed to ``directory``. Returns the
    lock, or None if ``directory`` appeared meanwhile (another run made it first)."""
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f"{_new_directory_prefix(directory)}{os.getpid()}.",
                                    suffix=".tmp", dir=directory.parent))
    except OSError as e:
        raise write_failed(directory, e) from None
    lock = None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)
        lock = _lock_directory(tmp)
        atomic_write_bytes(tmp / MANIFEST, json.dumps(manifest, indent=1, sort_keys=True)
                           .encode(), defer=False)
        try:
            os.rename(tmp, directory)  # fails if a non-empty directory or a file is there
        except OSError as e:
            if os.path.lexists(directory):
                _remove_own_files(tmp)
                tmp.rmdir()
                lock.close()
                return None
            raise write_failed(directory, e) from None
    except BaseException:
        if lock is not None:
            lock.close()
        if tmp.is_dir():
            _remove_own_files(tmp)
            with contextlib.suppress(OSError):
                tmp.rmdir()
        raise
    return lock


def _remove_stale_new_directories(directory: Path) -> None:
    """Remove what a run killed while creating ``directory`` left (its temporary directory,
    named ``.NAME.PID.XXXX.tmp``, of a process no longer running); only cablewec's files."""
    prefix = _new_directory_prefix(directory)
    try:
        names = os.listdir(directory.parent)
    except OSError:
        return
    for name in names:
        if not (name.startswith(prefix) and name.endswith(".tmp")):
            continue
        pid = name[len(prefix):].split(".", 1)[0]
        path = directory.parent / name
        if not pid.isdigit() or _pid_alive(int(pid)) or path.is_symlink() or not path.is_dir():
            continue
        _remove_own_files(path)
        with contextlib.suppress(OSError):
            path.rmdir()


def _differences(old: Mapping, new: Mapping) -> str:
    keys = sorted(set(old) | set(new))
    diff = [k for k in keys if json.dumps(old.get(k), sort_keys=True, allow_nan=True)
            != json.dumps(new.get(k), sort_keys=True, allow_nan=True)]
    if not diff:
        return "the inputs differ"
    return ", ".join(diff) + (" differs" if len(diff) == 1 else " differ")


@dataclass(frozen=True)
class RunResult:
    """Arrays of a chunked run, concatenated in chunk order, with bookkeeping."""

    arrays: dict[str, np.ndarray]
    chunks: int
    resumed_chunks: int
    seconds: float


def run_chunks(total: int, compute: Callable[[int, int], Mapping[str, np.ndarray]], *,
               chunk_size: int, checkpoint: Checkpoint | None = None,
               progress: Callable[[int, int], None] | None = None,
               on_chunk: Callable[[Mapping[str, np.ndarray]], None] | None = None,
               keep: bool = True, runner=None) -> RunResult:
    """Run ``compute(start, stop)`` over the chunks of ``total`` items and concatenate.

    Parameters
    ----------
    total : int
    compute : callable(start, stop) -> mapping of str to ndarray (stop - start, ...)
    chunk_size : int
        Items per chunk (a checkpoint's own chunk size takes precedence).
    checkpoint : Checkpoint, optional
        Finished chunks are loaded from it, new ones saved to it.
    progress : callable(done, total), optional
        Called with the number of items done after each chunk (also resumed ones).
    on_chunk : callable(arrays), optional
        Called with each chunk's arrays, in chunk order (to accumulate a summary).
    keep : bool
        Keep and concatenate the chunks' arrays; with False the result holds no arrays and
        memory stays that of one chunk whatever ``total`` is.
    runner : cablewec.evaluation.distribute.Runner, optional
        Where the chunks not in the checkpoint are computed (:meth:`Runner.imap`: a local pool
        of processes, a Dask cluster); ``compute`` must then pickle with cloudpickle. Saving,
        ``on_chunk``, ``progress`` and the concatenation stay here, in chunk order, so the
        arrays are those of a serial run. None: in this process.

    Returns
    -------
    RunResult
        Arrays concatenated along axis 0, in chunk order (empty mapping unless ``keep``).
    """
    t0 = time.perf_counter()
    size = checkpoint.chunk_size if checkpoint is not None else max(1, int(chunk_size))
    parts: list[Mapping[str, np.ndarray]] = []
    resumed = 0
    bounds = chunk_bounds(total, size)
    # with a runner, the workers compute the chunks not saved in the checkpoint; one saved but
    # unreadable (it is discarded when loaded) is then computed here
    saved = checkpoint.resumed if checkpoint is not None else frozenset()
    computed = None
    if runner is not None:
        computed = runner.imap(lambda ab: compute(*ab),
                               [b for i, b in enumerate(bounds) if i not in saved])
    try:
        for i, (start, stop) in enumerate(bounds):
            got = (checkpoint.load(i, stop - start)
                   if checkpoint is not None and (runner is None or i in saved) else None)
            if got is None:
                part = (next(computed) if computed is not None and i not in saved
                        else compute(start, stop))
                got = {k: np.asarray(v) for k, v in part.items()}
                if checkpoint is not None:
                    checkpoint.save(i, got)
            else:
                resumed += 1
            if on_chunk is not None:
                on_chunk(got)
            if keep:
                parts.append(got)
            if progress is not None:
                progress(stop, total)
    finally:
        if computed is not None:
            computed.close()  # cancels the tasks not yet collected (an error, Ctrl-C)
    if not bounds:
        raise CablewecError("nothing to compute: the run has no items")
    arrays = ({k: np.concatenate([p[k] for p in parts], axis=0) for k in parts[0]}
              if keep else {})
    return RunResult(arrays, len(bounds), resumed, time.perf_counter() - t0)
