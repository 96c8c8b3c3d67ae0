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
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from ..config.build import ArmSetup, build
from ..config.parse import load_config
from ..errors import SmithPredError

#: Resolution of the PNG figures the commands write.
FIGURE_DPI = 200


def add_file_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", type=Path, help="the arm file (write one with `smithpred init`)")


def load_setup(args: argparse.Namespace) -> ArmSetup:
    """Load, validate and build the arm file of ``args.file``; print modelling warnings."""
    setup = build(load_config(args.file))
    for note in setup.warnings:
        print(f"smithpred {args.command}: warning: {note}", file=sys.stderr)
    return setup


def poly_str(coefficients: Iterable[float], var: str = "s") -> str:
    """A descending polynomial as text.

    Examples
    --------
    >>> poly_str([1.0, -1.117, 0.0, -0.6])
    's^3 - 1.117 s^2 - 0.6'
    >>> poly_str([-2.0, 1.0])
    '-2 s + 1'
    """
    c = np.trim_zeros(np.asarray(list(coefficients), dtype=float), "f")
    if c.size == 0:
        return "0"
    terms = []
    n = c.size - 1
    for k, value in enumerate(c):
        if value == 0:
            continue
        power = n - k
        mag = abs(value)
        body = f"{mag:.6g}" if power == 0 or mag != 1 else ""
        if power >= 1:
            body += (" " if body else "") + (var if power == 1 else f"{var}^{power}")
        sign = "-" if value < 0 else "+"
        terms.append((sign, body))
    first_sign, first = terms[0]
    text = ("-" if first_sign == "-" else "") + first
    return text + "".join(f" {sign} {body}" for sign, body in terms[1:])


def tf_polys(sys_tf: Any) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (descending) of a SISO ``control.TransferFunction``."""
    return (np.asarray(sys_tf.num[0][0], dtype=float), np.asarray(sys_tf.den[0][0], dtype=float))


def tf_json(sys_tf: Any) -> dict[str, list[float]]:
    num, den = tf_polys(sys_tf)
    return {"num": [float(x) for x in num], "den": [float(x) for x in den]}


def roots_str(roots: Iterable[complex]) -> str:
    """Roots as text, a conjugate pair once with ±, repeated roots counted.

    Examples
    --------
    >>> roots_str([-1, -1, -1 + 2j, -1 - 2j, -0.5])
    '-1 ± 2j, -1 (x2), -0.5'
    """
    out: list[str] = []
    seen: list[complex] = []
    items = sorted((complex(r) for r in roots), key=lambda z: (z.real, -z.imag))
    for z in items:
        if z.imag < 0 and any(abs(z.conjugate() - w) < 1e-9 * max(1, abs(z)) for w in seen):
            continue
        seen.append(z)
        if abs(z.imag) <= 1e-12 * max(1.0, abs(z)):
            out.append(f"{z.real:.6g}")
        else:
            out.append(f"{z.real:.6g} ± {abs(z.imag):.6g}j")
    counted: list[str] = []
    for text in dict.fromkeys(out):
        k = out.count(text)
        counted.append(text if k == 1 else f"{text} (x{k})")
    return ", ".join(counted) if counted else "none"


def complex_json(values: Iterable[complex]) -> list[dict[str, float]]:
    return [{"re": float(np.real(v)), "im": float(np.imag(v))} for v in values]


def number_json(value: Any) -> float | None:
    """A float for JSON (None for NaN/inf, which JSON cannot hold)."""
    if value is None:
        return None
    x = float(value)
    return x if np.isfinite(x) else None


def finite_json(data: Any) -> Any:
    """``data`` with every non-finite float replaced by None (JSON has no NaN or inf).

    Examples
    --------
    >>> finite_json({"a": [1.0, float("nan")], "b": float("inf")})
    {'a': [1.0, None], 'b': None}
    """
    if isinstance(data, dict):
        return {k: finite_json(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [finite_json(v) for v in data]
    if isinstance(data, float | np.floating):
        return float(data) if np.isfinite(data) else None
    return data


def print_json(data: Any) -> None:
    print(json.dumps(finite_json(data), indent=2, sort_keys=False, allow_nan=False))


def prepare_out(path: Path) -> Path:
    """Create the output directory (called only after everything has been computed)."""
    path.mkdir(parents=True, exist_ok=True)
    return path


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


def all_finite(*arrays: Any) -> bool:
    """True when every entry of every array is finite (nothing NaN/inf to print or write)."""
    return all(bool(np.all(np.isfinite(np.asarray(a, dtype=float)))) for a in arrays)


def unstable_message(closed_loop: Any) -> str:
    """``closed loop UNSTABLE (exact verdict): rightmost roots ...`` of a closed loop."""
    from ..analysis import rightmost_roots

    try:
        roots = rightmost_roots(closed_loop, n=4)
        where = f"rightmost roots {roots_str(roots)}" if roots.size else "roots not located"
    except SmithPredError as exc:
        where = f"roots not located ({exc})"
    return f"closed loop UNSTABLE (exact verdict): {where}"
