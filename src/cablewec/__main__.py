"""``python -m cablewec``: the same as the ``cablewec`` command."""

import sys

from cablewec.cli import script

sys.exit(script())
