"""``python -m flexlink``: the command line (see :mod:`flexlink.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
