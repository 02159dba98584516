"""``python -m gearmon``: the command line (``gearmon.cli``)."""

import sys

from gearmon.cli import main

sys.exit(main())
