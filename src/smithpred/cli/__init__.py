"""Command-line interface ``smithpred`` (a thin adapter: no algorithms live here).

Each sub-command lives in its own module exposing ``register(subparsers)``, which adds a parser
whose ``func`` attribute runs the command and returns the exit code (0 success, 2 invalid input,
3 an unstable closed loop: ``simulate`` and ``analyze``).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence

import numpy as np

from ..errors import SmithPredError

#: Modules (relative to this package) that register sub-commands, in help order.
COMMAND_MODULES = ("plant", "init_cmd", "design_cmd", "simulate_cmd", "analyze_cmd", "reproduce",
                   "export_cmd", "identify_cmd", "tune_cmd", "serve_cmd")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = argparse.ArgumentParser(
        prog="smithpred",
        description="Smith-predictor controllers for integrating plants with time delay and "
        "flexible modes (exact delays).",
    )
    parser.add_argument("--version", action="version", version=f"smithpred {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``smithpred`` command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        # floating-point trouble is the library's to detect and report (typed errors, checked
        # results); numpy's RuntimeWarnings are not messages for the user
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            return int(args.func(args) or 0)
    except SmithPredError as exc:
        print(f"smithpred {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
