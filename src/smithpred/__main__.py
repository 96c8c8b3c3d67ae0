"""``python -m smithpred``: the command-line interface (see :mod:`smithpred.cli`)."""

import sys

from .cli import main

sys.exit(main())
