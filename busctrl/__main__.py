"""``python -m busctrl``: the command line."""

import sys

from busctrl.cli import main

if __name__ == "__main__":
    sys.exit(main())
