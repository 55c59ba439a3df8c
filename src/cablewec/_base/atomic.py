"""Atomic writes and output transactions: every file and directory cablewec writes.

Every file goes through :func:`atomic_path`: it is written to a temporary file in the target's
directory (``.NAME.PID.XXXX.tmpSUFFIX``), flushed to disk (``fsync``) and moved over the target
with ``os.replace``. An interrupted write therefore never leaves a truncated target, and an
existing target stays untouched until the new file is complete; a directory store (``.zarr``)
is filled in a temporary directory and renamed over its target the same way
(:func:`atomic_directory`). Inside an :func:`output_transaction` the targets are replaced only
when every output of the block is complete (all or none). The temporaries of a killed write are
removed by the next write of the same target (:func:`remove_stale_temporaries`).
"""

from __future__ import annotations

import contextlib
import contextvars
import io
import os
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from cablewec._base.errors import CablewecError, WriteError


# -- files -----------------------------------------------------------------------------------------
def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # pragma: no cover (platforms without directory fds)
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def _new_file_mode(target: Path) -> int:
    try:
        return os.stat(target).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def check_directory(target: Path) -> Path:
    """The directory of the file ``target``, which must exist; ``target`` must not be a
    directory."""
    directory = target.parent
    if not directory.is_dir():
        raise CablewecError(f"directory {str(directory)!r} does not exist", source=str(target))
    if target.is_dir():
        raise CablewecError("is a directory, not a file", source=str(target))
    return directory


def write_failed(target, err: OSError) -> WriteError:
    """The one-line error for an output that could not be written (exit status 1)."""
    why = err.strerror or str(err)
    return WriteError(f"cannot write: {why} (errno {err.errno})" if err.errno else
                      f"cannot write: {why}", source=str(target))


def _temp_prefix(target: Path) -> str:
    return f".{target.name}."


def new_temporary(target: Path) -> Path:
    """A new empty file ``.NAME.PID.XXXX.tmpSUFFIX`` beside ``target`` (the name
    :func:`remove_stale_temporaries` knows); an operating-system error is the write's one-line
    error (:func:`write_failed`)."""
    try:
        fd, name = tempfile.mkstemp(prefix=f"{_temp_prefix(target)}{os.getpid()}.",
                                    suffix=f".tmp{target.suffix}", dir=target.parent)
        os.close(fd)
    except OSError as e:
        raise write_failed(target, e) from None
    return Path(name)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


def remove_stale_temporaries(target) -> list[Path]:
    """Remove the temporary files that an earlier, killed write of ``target`` left behind.

    Temporary files are named ``.NAME.PID.XXXX.tmpSUFFIX`` beside the target; one whose process
    no longer runs can never be finished (``kill -9`` during the final write) and is deleted.
    Returns the paths removed.
    """
    target = Path(target)
    prefix, suffix = _temp_prefix(target), f".tmp{target.suffix}"
    removed = []
    try:
        names = os.listdir(target.parent)
    except OSError:
        return removed
    for name in names:
        if not (name.startswith(prefix) and name.endswith(suffix)):
            continue
        pid_text = name[len(prefix):].split(".", 1)[0]
        if not pid_text.isdigit() or _pid_alive(int(pid_text)):
            continue
        with contextlib.suppress(OSError):
            os.unlink(target.parent / name)
            removed.append(target.parent / name)
    return removed


@dataclass
class _Staged:
    tmp: Path
    target: Path
    mode: int
    directory: bool = False  # a directory store (.zarr): :func:`atomic_directory`

    def discard(self) -> None:
        if self.directory:
            shutil.rmtree(self.tmp, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                os.unlink(self.tmp)

    def commit(self) -> None:
        if self.directory:
            replace_directory(self.tmp, self.target)
        else:
            os.chmod(self.tmp, self.mode)
            os.replace(self.tmp, self.target)


#: The staging list of the innermost :func:`output_transaction`, or None.
_STAGE: contextvars.ContextVar[list[_Staged] | None] = contextvars.ContextVar(
    "cablewec_output_stage", default=None)


@contextlib.contextmanager
def output_transaction() -> Iterator[None]:
    """Write several outputs all or none.

    Inside the block every :func:`atomic_path` (and so every table and figure writer) writes its
    complete file beside its target but replaces nothing; when the block ends normally every
    target is replaced in turn, and when it raises every temporary file is removed and every
    target is untouched. Checkpoint chunks (``defer=False``) are written at once.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> try:
    ...     with output_transaction():
    ...         _ = atomic_write_bytes(d / "a.txt", b"new")
    ...         raise RuntimeError("the second output failed")
    ... except RuntimeError:
    ...     pass
    >>> sorted(p.name for p in d.iterdir())
    []
    """
    outer = _STAGE.get()
    if outer is not None:  # nested: the outer transaction commits
        yield
        return
    staged: list[_Staged] = []
    token = _STAGE.set(staged)
    try:
        yield
    except BaseException:
        for st in staged:
            st.discard()
        raise
    finally:
        _STAGE.reset(token)
    for i, st in enumerate(staged):
        try:
            st.commit()
        except OSError as e:
            for rest in staged[i:]:
                rest.discard()
            raise write_failed(st.target, e) from None
    for directory in {st.target.parent for st in staged}:
        _fsync_dir(directory)


@contextlib.contextmanager
def atomic_path(path, *, defer: bool = True) -> Iterator[Path]:
    """A temporary path to write in place of ``path``; it replaces ``path`` only on success.

    The temporary file lives in the same directory and keeps the target's suffix (so writers that
    pick a format from the name, like ``matplotlib.figure.Figure.savefig``, work). When the block
    ends normally the file is fsynced and moved over ``path`` with ``os.replace`` -- or, inside an
    :func:`output_transaction` (and ``defer``), when the transaction ends. When it raises
    (including ``KeyboardInterrupt``) the temporary file is removed and ``path`` is untouched. An
    operating-system error (read-only file system, full disk) becomes a :class:`WriteError`
    naming ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("hello")
    >>> (d / "a.txt").read_text()
    'hello'
    """
    target = Path(path)
    directory = check_directory(target)
    mode = _new_file_mode(target)
    remove_stale_temporaries(target)
    tmp = new_temporary(target)
    stage = _STAGE.get() if defer else None
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        if stage is not None:
            stage.append(_Staged(tmp, target, mode))
            return
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise write_failed(target, e) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(directory)


@contextlib.contextmanager
def atomic_open(path, mode: str = "wb", **kwargs) -> Iterator[io.IOBase]:
    """Open a file for writing that replaces ``path`` atomically when the block ends normally.

    ``mode`` is ``"wb"`` or ``"w"`` (``kwargs`` go to :func:`open`, e.g. ``encoding``). Use it to
    hand a file object to a writer, e.g. ``fig.savefig(f, format="png")``.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open writes new files: mode must be 'w' or 'wb', got {mode!r}")
    with atomic_path(path) as tmp, open(tmp, mode, **kwargs) as f:
        yield f
        f.flush()


def atomic_write_bytes(path, data: bytes, *, defer: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_path`); returns the path."""
    with atomic_path(path, defer=defer) as tmp, open(tmp, "wb") as f:
        f.write(data)
    return Path(path)


# -- atomic directories ----------------------------------------------------------------------------
def _stale_directories(target: Path) -> None:
    prefix, suffix = _temp_prefix(target), f".tmp{target.suffix}"
    with contextlib.suppress(OSError):
        for name in os.listdir(target.parent):
            if not (name.startswith(prefix) and (name.endswith(suffix) or name.endswith(".old"))):
                continue
            pid_text = name[len(prefix):].split(".", 1)[0]
            if pid_text.isdigit() and not _pid_alive(int(pid_text)):
                shutil.rmtree(target.parent / name, ignore_errors=True)


def replace_directory(tmp: Path, target: Path) -> None:
    """Move the complete directory ``tmp`` over ``target`` (an earlier store is moved aside,
    then deleted): ``target`` is always either the old store or the new one."""
    old = None
    if target.exists():
        old = target.parent / f"{_temp_prefix(target)}{os.getpid()}.{tmp.name[-8:]}.old"
        os.replace(target, old)
    try:
        os.replace(tmp, target)
    except OSError:
        if old is not None:
            os.replace(old, target)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def atomic_directory(path) -> Iterator[Path]:
    """A temporary directory to fill in place of the directory ``path``; it replaces ``path``
    only when the block ends normally (inside an :func:`output_transaction`: when the
    transaction ends). On an error or an interruption it is removed and ``path`` is
    untouched."""
    target = Path(path)
    if not target.parent.is_dir():
        raise CablewecError(f"directory {str(target.parent)!r} does not exist",
                            source=str(target))
    _stale_directories(target)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f"{_temp_prefix(target)}{os.getpid()}.",
                                    suffix=f".tmp{target.suffix}", dir=target.parent))
    except OSError as e:
        raise write_failed(target, e) from None
    stage = _STAGE.get()
    try:
        yield tmp
        if stage is not None:
            stage.append(_Staged(tmp, target, 0, directory=True))
            return
        replace_directory(tmp, target)
    except OSError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise write_failed(target, e) from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _fsync_dir(target.parent)
