"""What the commands write and print: ``--out`` split into figures and data files, both written
all or none (plot, workspace, compare), and the summary, as text or ``--json``."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from cablewec.cli.common import print_json
from cablewec.outputs import figure_from, once, split_outs, write_outputs  # noqa: F401


def interactive_backend() -> str | None:
    """The name of matplotlib's backend when it can open a window here, else None (e.g. Agg:
    no display, or ``MPLBACKEND=Agg``)."""
    import matplotlib
    from matplotlib.backends import BackendFilter, backend_registry

    name = matplotlib.get_backend()  # resolves the automatic choice: Agg without a display
    return name if name.lower() in backend_registry.list_builtin(BackendFilter.INTERACTIVE) \
        else None


def show_or_note(figs: list[Path], tables: list[Path], figure: Callable[[], object],
                 json_out: bool) -> None:
    """``plot ...`` given no file to write: draw the figure in a window when one can be shown
    (not with ``--json``: a script reads the output), else say on stderr that ``-o FILE``
    saves it. Exit status 0 either way: the analysis ran and its summary was printed."""
    if figs or tables:
        return
    backend = None if json_out else interactive_backend()
    if backend is None:
        why = "with --json" if json_out else "here (no display)"
        print(f"cablewec: note: no figure window is opened {why}; add -o FILE.png (or .svg, "
              f".pdf) to save the figure", file=sys.stderr)
        return
    import matplotlib.pyplot as plt

    figure()
    plt.show()


def emit(d: dict, written: list[str], json_out: bool, text: str) -> None:
    """Print the JSON summary (``to_dict()`` plus ``written``) or the text summary."""
    if json_out:
        out = dict(d)
        out["written"] = written
        print_json(out)
        return
    sys.stdout.write(text.rstrip("\n") + "\n")
    for w in written:
        sys.stdout.write(f"written: {w}\n")


def report(d: dict, outs: list[Path], robot, json_out: bool,
           summary: Callable[[dict, str], str]) -> None:
    """Print the ``to_dict()`` of a map or sweep written to ``outs`` (``out``: the first,
    ``written``: all, and ``robot``: its name, added): as JSON, or as
    ``summary(d, robot.name)``."""
    d["out"] = str(outs[0]) if outs else None
    d["written"] = [str(t) for t in outs]
    d["robot"] = robot.name
    if json_out:
        print_json(d)
    else:
        sys.stdout.write(summary(d, robot.name))


def empty_note(ws, robot) -> None:
    """A note on stderr when the workspace a map is evaluated over is empty."""
    if ws.kind != "grid" and not ws.mask.any():
        hint = (" (a robot with m <= n cables has no wrench closure: try --workspace sfw)"
                if ws.kind == "sew" else "")
        where = "at these poses" if ws.is_pose_list else "on this grid"
        print(f"cablewec: note: the {ws.kind.upper()} of {robot.name} is empty {where}"
              f"{hint}", file=sys.stderr)
