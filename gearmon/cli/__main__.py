"""``python -m gearmon.cli``: the command line, as ``python -m gearmon``."""

import sys

from gearmon.cli import main

sys.exit(main())
