"""``python -m cablewec.cli``: the same command line as ``cablewec``."""

import sys

from cablewec.cli import script

sys.exit(script())
