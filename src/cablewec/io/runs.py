"""Long runs in chunks, with checkpoints so that an interrupted run can be resumed.

A run over ``total`` items (poses of a map) is cut into chunks of ``chunk_size`` items; chunk
``i`` covers items ``i*chunk_size : min(total, (i+1)*chunk_size)``. With a :class:`Checkpoint`,
every finished chunk is saved (atomically) in a sidecar directory next to the output file,
``FILE.partial/``::

    FILE.partial/manifest.json     format, fingerprint of the inputs, chunk size, total
    FILE.partial/chunk_000000.npz  the arrays of each finished chunk

A resumed run loads the finished chunks and computes only the others. The manifest holds a hash
(SHA-256) of everything the result depends on -- the robot file's bytes, the query, the grid, the
solver -- so resuming with different inputs is refused. Results are assembled in chunk order, so a
resumed run yields exactly the arrays of an uninterrupted one; the caller removes the sidecar once
the output is written (:meth:`Checkpoint.remove`).
"""

from __future__ import annotations

import hashlib
import io
import json
import shutil
import sys
import time
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import CablewecError
from .output import atomic_write_bytes, write_failed

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: no lock
    fcntl = None

FORMAT = "cablewec-run-1"
MANIFEST = "manifest.json"


def sidecar_path(out) -> Path:
    """The checkpoint directory of output file ``out``: ``out`` + ``.partial``."""
    out = Path(out)
    return out.with_name(out.name + ".partial")


def fingerprint(inputs: Mapping) -> str:
    """SHA-256 (hex) of a JSON-serialisable mapping, keys sorted, floats written exactly."""
    text = json.dumps(dict(inputs), sort_keys=True, allow_nan=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def file_digest(path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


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
        if directory.exists() and not directory.is_dir():
            raise CablewecError("exists and is not a checkpoint directory", source=str(directory))
        try:
            directory.mkdir(exist_ok=True)
        except OSError as e:
            raise write_failed(directory, e) from None
        lock = _lock_directory(directory)
        try:
            return cls._open_locked(directory, digest, manifest, lock, inputs, total,
                                    chunk_size, default_chunk)
        except BaseException:
            lock.close()
            raise

    @classmethod
    def _open_locked(cls, directory, digest, manifest, lock, inputs, total, chunk_size,
                     default_chunk) -> Checkpoint:
        if manifest.is_file():
            try:
                old = json.loads(manifest.read_text())
                ok = old.get("format") == FORMAT
                old_digest, old_chunk = old["fingerprint"], int(old["chunk_size"])
                old_total = int(old["total"])
            except (OSError, ValueError, KeyError, TypeError):
                ok = False
            if not ok:
                raise CablewecError("is not a cablewec checkpoint that can be resumed; remove "
                                    "it or run without --resume", source=str(directory))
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
        size = default_chunk if chunk_size is None else int(chunk_size)
        if size <= 0:
            raise CablewecError(f"chunk size must be a positive integer, got {size}",
                                field="chunk_size")
        body = {"format": FORMAT, "fingerprint": digest, "chunk_size": size, "total": total,
                "inputs": json.loads(json.dumps(dict(inputs), allow_nan=True))}
        atomic_write_bytes(manifest, json.dumps(body, indent=1, sort_keys=True).encode(),
                           defer=False)
        return cls(directory, digest, size, total, frozenset(), lock)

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
        """Delete the sidecar directory (after the output is written) and release its lock."""
        shutil.rmtree(self.directory, ignore_errors=True)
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
    try:
        f = open(path, "a")  # noqa: SIM115  (held until the run ends)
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
    runner : cablewec.distribute.Runner, optional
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
