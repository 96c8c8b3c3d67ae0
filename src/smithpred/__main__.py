"""``python -m smithpred``: the command-line interface (see :mod:`smithpred.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":  # importing the module (e.g. for the API docs) runs nothing
    sys.exit(main())
