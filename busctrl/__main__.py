"""``python -m busctrl``: the command line."""

import sys

from busctrl.cli import main

sys.exit(main())
