"""``smithpred init arm.toml``: write the commented example arm file (the thesis arm)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "init",
        help="write a commented example arm file (the thesis arm) to edit for your own arm",
        description="Write the commented example arm file: the thesis arm (3.1)-(3.2) with the "
        "design of 2.3.3. Every key is documented in its comments.",
    )
    p.add_argument("path", type=Path, help="file to write, e.g. arm.toml")
    p.add_argument("--force", action="store_true", help="overwrite the file if it exists")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..config import EXAMPLE_TOML

    path: Path = args.path
    if path.is_dir():
        print(f"smithpred init: error: {path} is a directory; give a file name", file=sys.stderr)
        return 2
    if path.exists() and not args.force:
        print(f"smithpred init: error: {path} exists; use --force to overwrite it",
              file=sys.stderr)
        return 2
    try:
        with open(path, "w" if args.force else "x", encoding="utf-8") as out:
            out.write(EXAMPLE_TOML)
    except OSError as exc:
        print(f"smithpred init: error: cannot write {path} ({exc.strerror})", file=sys.stderr)
        return 2
    print(f"wrote {path} (the thesis arm); edit it, then run")
    print(f"  smithpred design {path}")
    print(f"  smithpred simulate {path} --out results")
    print(f"  smithpred analyze {path} --out results")
    return 0
