"""Shared plumbing of the arm-file commands (``design``, ``simulate``, ``analyze``): loading and
building the arm, formatting polynomials and roots, and writing results.

Nothing is written until a command has computed everything, so an invalid file or a refused
design leaves the output directory untouched.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ..config.build import ArmSetup, build
from ..config.parse import load_config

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


def print_json(data: Any) -> None:
    print(json.dumps(data, indent=2, sort_keys=False))


def prepare_out(path: Path) -> Path:
    """Create the output directory (called only after everything has been computed)."""
    path.mkdir(parents=True, exist_ok=True)
    return path


def check_out(path: Path, command: str) -> str | None:
    """An error message if ``path`` cannot be an output directory, else None (nothing made)."""
    if path.exists() and not path.is_dir():
        return f"smithpred {command}: error: --out {path} exists and is not a directory"
    return None
