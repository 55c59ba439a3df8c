"""``python -m cablewec.cli``: the same command line as ``cablewec``."""

import sys

from . import script

sys.exit(script())
