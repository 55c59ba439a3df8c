"""Helpers for long commands: a progress bar on stderr, and Ctrl-C / SIGTERM handled cleanly.

The bar goes to **stderr** only (stdout stays clean for ``--json`` and pipes). It is shown when
stderr is a terminal, or when ``--progress`` forces it; ``--no-progress`` turns it off.

:func:`interruptible` turns SIGTERM into KeyboardInterrupt and a KeyboardInterrupt into one line
on stderr and exit status 130; the writers (:mod:`cablewec.io.output`) are atomic, so nothing is
left half-written.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from typing import Annotated

import typer

ProgressOpt = Annotated[bool | None, typer.Option(
    "--progress/--no-progress", help="Show a progress bar on stderr (default: only when stderr "
    "is a terminal).", show_default=False)]


def progress_wanted(flag: bool | None, stream=None) -> bool:
    """``flag`` when given, else whether ``stream`` (default stderr) is a terminal."""
    if flag is not None:
        return bool(flag)
    stream = sys.stderr if stream is None else stream
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class _Bar:
    """A rich progress bar; calling it with ``(done, total)`` updates it."""

    def __init__(self, description: str, forced: bool):
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        console = Console(file=sys.stderr, force_terminal=True if forced else None,
                          highlight=False)
        self._progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                  MofNCompleteColumn(), TimeElapsedColumn(),
                                  TimeRemainingColumn(), console=console, transient=False)
        self._task = self._progress.add_task(description, total=None)

    def __call__(self, done: int, total: int) -> None:
        self._progress.update(self._task, completed=done, total=total, refresh=True)

    def start(self) -> None:
        self._progress.start()

    def stop(self) -> None:
        self._progress.stop()


@contextlib.contextmanager
def progress_bar(description: str, flag: bool | None) -> Iterator[Callable[[int, int], None]
                                                                   | None]:
    """A callback ``progress(done, total)`` for :func:`cablewec.evaluation.evaluate` and the
    analyses.

    Yields None when no bar is wanted (:func:`progress_wanted`), so the callback can be handed
    on unchanged.
    """
    if not progress_wanted(flag):
        yield None
        return
    bar = _Bar(description, forced=bool(flag))
    bar.start()
    try:
        yield bar
    finally:
        bar.stop()


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises KeyboardInterrupt (the Ctrl-C path: clean up, exit 130).

    Only in the main thread; the previous handler is restored afterwards.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextlib.contextmanager
def interruptible(note: str | None = None) -> Iterator[None]:
    """Run a long command body: SIGTERM acts like Ctrl-C, and either prints one line
    ``cablewec: interrupted[; note]`` on stderr and exits with status 130."""
    try:
        with sigterm_as_interrupt():
            yield
    except KeyboardInterrupt:
        msg = "cablewec: interrupted" + (f"; {note}" if note else "")
        print(msg, file=sys.stderr)
        raise typer.Exit(130) from None
