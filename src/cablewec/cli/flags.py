"""The command line's names for the library's parameters, in one place.

Library errors name the parameter a Python caller passed (``fix``, ``tension``, ``pose``,
``extra_wrench`` ...); the command line prints the flag a shell user typed instead. Fields that
are already flags (raised by the CLI itself) pass through. An error that names a file (its
``source``) names that file's field and is not translated (``cablewec.cli.main``): a command-line
value looked up in a file is an error of the parameter, with the file in its message.
"""

from __future__ import annotations

#: Parameter -> flag, the same for every command.
FLAGS = {
    "pose": "--pose",
    "euler": "--euler",
    "quat": "--quat",
    "direction": "--direction",
    "fix": "--fix",
    "bound": "--bound",
    "free": "--free",
    "tension": "--tension",
    "extra_wrench": "--external-wrench",
    "solver": "--solver",
    "grid": "--grid",
    "step_deg": "--step",
    "chunk_size": "--chunk",
    "method": "--method",
    "index": "--index",
    "kind": "--workspace",
    "count": "--directions",
    "examples": "--examples",
    "only": "--only",
    "cable_set": "--cable-set",
    "lose": "--lose",
    "task": "TASK_FILE",
    "min_value": "--min",
    "depth": "--depth",
    "tolerance": "--tolerance",
    "time_limit": "--time-limit",
    "samples": "--samples",
    "workers": "--workers",
    "scheduler": "--scheduler",
}
#: ... and where a command names it otherwise.
COMMAND_FLAGS = {
    "workspace": {"kind": "--kind"},
    "import": {"name": "--name"},
    "export": {"name": "--name"},
}


def flag_for(field: str | None, command: str | None) -> str | None:
    """The flag a shell user knows ``field`` by in ``command`` (the field itself if none)."""
    if field is None or field.startswith("-"):
        return field
    return COMMAND_FLAGS.get(command or "", {}).get(field) or FLAGS.get(field, field)
