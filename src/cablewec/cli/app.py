"""The Typer application that every command module registers on."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="cablewec",
    help=(
        "Wrench Exertion Capability of cable-driven parallel robots (Boschetti & Trevisani, "
        "Robotics 2018): the largest force or torque the cables can exert on the platform "
        "along a direction, with the other wrench components fixed, bounded or free.\n\n"
        "Examples:\n\n"
        "\b\n"
        "  cablewec wec examples/planar_crossed.toml --pose -0.2,0.2 --direction +x\n"
        "  cablewec wec examples/suspended_4.toml --pose -0.2,0.2 --bound f_o=0:5 \\\n"
        "      --json\n"
        "  cablewec COMMAND --help"
    ),
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            v = version("cablewec")
        except PackageNotFoundError:  # pragma: no cover - run from a source tree
            v = "(not installed)"
        print(f"cablewec {v}")
        raise typer.Exit()


@app.callback()
def _root(
    show_version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                      help="Print the version and exit."),
) -> None:
    """Wrench Exertion Capability of cable-driven parallel robots."""


#: ``cablewec import FORMAT ...`` and ``cablewec export FORMAT ...``: robots from and to other
#: tools' files (one command per format, e.g. cli/caspr_cmd.py).
import_app = typer.Typer(name="import", help="Read a robot from another tool's model files into a "
                         "robot file.", no_args_is_help=True, rich_markup_mode=None)
export_app = typer.Typer(name="export", help="Write a robot file as another tool's model files.",
                         no_args_is_help=True, rich_markup_mode=None)
app.add_typer(import_app)
app.add_typer(export_app)
