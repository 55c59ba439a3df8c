"""``python -m cablewec.cli``: the same command line as ``cablewec``."""

import sys

from . import main

sys.exit(main())
