"""The ``cablewec`` command line. Thin: it parses, calls the library, prints."""

from __future__ import annotations

import os
import sys

import typer
import typer.main

from cablewec.cli import (  # noqa: F401  (each module registers its command)
    caspr_cmd,
    certify_cmd,
    check_cmd,
    compare_cmd,
    map_cmd,
    optimise_cmd,
    paper_cmd,
    plot_cmd,
    sweep_cmd,
    wec_cmd,
    workspace_cmd,
)
from cablewec.cli.app import app
from cablewec.cli.flags import flag_for

__all__ = ["app", "main", "script"]


def _quiet_stdout() -> None:
    """After a broken pipe (``cablewec ... | head``), drop further output silently."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:  # pragma: no cover
        pass


def _one_line(text: str) -> str:
    """A message as one printable line: control characters (ESC, BEL ... from a robot's name or
    a file's bytes) shown escaped, never sent to the terminal."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text.replace("\n", " "))


_COMMAND: list = []


def click_command():
    """The click command of :data:`app`, built once per process (``typer.main.get_command``, the
    public route; calling ``app`` rebuilds the whole tree, ~20 ms, on every call). A click
    command is reusable: each call parses into its own context."""
    if not _COMMAND:
        _COMMAND.append(typer.main.get_command(app))
    return _COMMAND[0]


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; bad input is one line on stderr and exit status 2, never a traceback."""
    from cablewec._base.errors import CablewecError

    try:
        rv = click_command().main(args=argv, prog_name="cablewec", standalone_mode=False)
        sys.stdout.flush()  # a full device (> /dev/full) fails here, while it can be reported
    except CablewecError as e:
        command = next((a for a in (argv if argv is not None else sys.argv[1:])
                        if not a.startswith("-")), None)
        # a field of a file (the error names it: its source) is that file's, never a flag that
        # shares its name (a robot file's "tension", a poses file's column "pose")
        text = e.render(flag_for(e.field, command) if e.source is None else None)
        print(f"cablewec: error: {_one_line(text)}", file=sys.stderr)
        return e.exit_code
    except typer.TyperException as e:  # typer's public base of its parsing errors
        ctx = getattr(e, "ctx", None)
        if type(e).__name__ == "NoArgsIsHelpError":  # a group called without a command
            print(ctx.get_help() if ctx is not None else str(e))
            return 0
        if hasattr(e, "ctx"):  # a usage error: a bad or missing option or argument
            msg = e.format_message().replace("\n", " ")
            cmd = ctx.command_path if ctx is not None else "cablewec"
            print(f"cablewec: error: {msg} (see '{cmd} --help')", file=sys.stderr)
            return 2
        print(f"cablewec: error: {e.format_message()}", file=sys.stderr)
        return 2
    except (typer.Abort, KeyboardInterrupt):
        print("cablewec: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print("cablewec: error: out of memory: use a smaller grid (fewer --grid points or a "
              "smaller --count), fewer directions, or a smaller --chunk", file=sys.stderr)
        return 2
    except typer.Exit as e:
        # typer turns Ctrl-C into Exit(130) without a word: say it, once
        if e.exit_code == 130 and isinstance(e.__cause__, KeyboardInterrupt):
            print("cablewec: interrupted", file=sys.stderr)
        return e.exit_code
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    except RecursionError:
        print("cablewec: error: input nested too deeply to read", file=sys.stderr)
        return 2
    except OSError as e:  # standard output on a full device, or another write that failed
        _quiet_stdout()
        where = f": {e.filename}" if getattr(e, "filename", None) else " to standard output"
        print(f"cablewec: error: cannot write{where}: {e.strerror or e} (errno {e.errno})",
              file=sys.stderr)
        return 1
    except SystemExit as e:  # rich exits 1 on a broken pipe
        if isinstance(e.__context__, BrokenPipeError):
            _quiet_stdout()
            return 0
        raise
    return rv if isinstance(rv, int) else 0


def script() -> int:
    """The ``cablewec`` script and ``python -m cablewec``: :func:`main`, then a quick exit.

    Before the interpreter shuts down, every live object is moved out of the garbage
    collector's reach (``gc.freeze``): the collections of the shutdown then skip them, which
    shortens a map's exit (numba's and the table's objects; docs/startup.md, route 5); they are
    still freed as the process ends. Nothing is skipped that writes: every output file is closed
    (and renamed into place) before :func:`main` returns, and the interpreter still flushes the
    standard streams and runs its exit handlers. Not done by :func:`main` itself, which tests and
    scripts call many times in one process.
    """
    import gc

    code = main()
    gc.freeze()
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(script())
