"""Polynomials and roots as text, for the answers of ``smithpred design|simulate|analyze`` and
the messages the web API shares with them."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

__all__ = ["poly_str", "roots_str"]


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
