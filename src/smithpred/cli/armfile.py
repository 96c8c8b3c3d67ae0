"""Shared plumbing of the arm-file commands (``design``, ``simulate``, ``analyze``): loading and
building the arm, formatting polynomials and roots, and writing results.

The output destination is checked before anything is computed, and every output is written
into a temporary folder that is moved into place only once everything has been computed and
written (:func:`staged_out`), so an invalid file, a refused design or a failure half-way leaves
no partial outputs.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..config.analysis_report import unstable_message
from ..config.build import ArmSetup, build
from ..config.jsonout import all_finite, complex_json, finite_json, number_json, tf_json, tf_polys
from ..config.parse import load_config
from ..config.textout import poly_str, roots_str

#: Resolution of the PNG figures the commands write.
FIGURE_DPI = 200

__all__ = [
    "EXIT_UNSTABLE", "FIGURE_DPI", "add_file_argument", "all_finite", "check_out", "complex_json",
    "finite_json", "load_setup", "number_json", "poly_str", "print_json",
    "roots_str", "staged_out", "tf_json", "tf_polys", "unstable_message",
]


def add_file_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", type=Path, help="the arm file (write one with `smithpred init`)")


def load_setup(args: argparse.Namespace) -> ArmSetup:
    """Load, validate and build the arm file of ``args.file``; print modelling warnings."""
    setup = build(load_config(args.file))
    for note in setup.warnings:
        print(f"smithpred {args.command}: warning: {note}", file=sys.stderr)
    return setup


def print_json(data: Any) -> None:
    print(json.dumps(finite_json(data), indent=2, sort_keys=False, allow_nan=False))


#: Exit code of ``simulate``/``analyze`` when the closed loop is unstable (exact verdict).
EXIT_UNSTABLE = 3

_NAME_MAX = 255


def check_out(path: Path, command: str) -> str | None:
    """An error message if ``path`` cannot be an output directory, else None (nothing made).

    Checked before anything is computed: every component a legal file name (no control
    characters, at most 255 bytes), the nearest existing ancestor a writable directory, and
    ``path`` itself a directory if it exists.
    """
    head = f"smithpred {command}: error: --out {str(path)!r}"
    for part in path.parts:
        if any(ord(ch) < 32 or ord(ch) == 127 for ch in part):
            return f"{head}: a folder name contains a control character (a newline?)"
        if len(os.fsencode(part)) > _NAME_MAX:
            return f"{head}: a folder name is longer than {_NAME_MAX} bytes"
    if path.exists() and not path.is_dir():
        return f"{head} exists and is not a directory"
    ancestor = path
    while not ancestor.exists():
        if ancestor.parent == ancestor:
            break
        ancestor = ancestor.parent
    ancestor = ancestor if ancestor.exists() else Path.cwd()
    if not ancestor.is_dir():
        return f"{head}: {ancestor} is not a directory"
    try:  # the one sure test: make (and remove) a folder where the outputs will be staged
        Path(tempfile.mkdtemp(prefix=".smithpred-", dir=ancestor)).rmdir()
    except OSError as exc:
        return f"{head}: cannot write in {ancestor} ({exc.strerror})"
    return None


@contextmanager
def staged_out(path: Path) -> Iterator[Path]:
    """A temporary folder to write every output into; moved into place at the end.

    The folder sits beside ``path`` (same file system). When the block raises, it is removed
    and nothing appears at ``path``; when it completes, ``path`` is created (with its parents)
    and every file is moved in (existing files of the same names are replaced).
    """
    ancestor = path.parent
    while not ancestor.exists() and ancestor.parent != ancestor:
        ancestor = ancestor.parent
    tmp = Path(tempfile.mkdtemp(prefix=".smithpred-", dir=ancestor))
    try:
        yield tmp
        if path.exists():
            for item in tmp.iterdir():
                os.replace(item, path / item.name)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            os.replace(tmp, path)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
