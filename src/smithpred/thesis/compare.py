"""Building the rows of the thesis-vs-smithpred comparison table, and number formatting.

A printed thesis number ``x`` with ``k`` decimals matches ours when ours rounds to it, i.e.
``|ours - x| <= 0.5 * 10**-k`` (plus a hair for binary floating point). Quantities the thesis
read off a simulation or a plot get an explicit relative tolerance instead.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .result import ComparisonRow

__all__ = [
    "printed_tolerance",
    "number_row",
    "claim_row",
    "poly_row",
    "fmt",
    "format_poly",
    "format_ratio",
    "poly_json",
    "tf_polys",
    "tf_json",
    "roots_json",
    "format_roots",
]

_SUPERSCRIPT = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")


def _parse(text: str) -> float:
    return float(text.replace("−", "-").replace(" ", ""))


def printed_tolerance(text: str) -> float:
    """Half a unit of the last digit printed in ``text`` (``"3.68"`` -> 0.005, ``"3"`` -> 0.5)."""
    body = text.replace("−", "-").strip()
    decimals = len(body.split(".")[1]) if "." in body else 0
    return 0.5 * 10.0**-decimals * (1 + 1e-9)


def fmt(x: float, digits: int = 4) -> str:
    """``x`` with ``digits`` significant digits, no exponent for ordinary magnitudes."""
    if not np.isfinite(x):
        return "∞" if x > 0 else ("−∞" if x < 0 else "nan")
    if x == 0:
        return "0"
    mag = int(np.floor(np.log10(abs(x))))
    if -4 <= mag < 6:
        decimals = max(digits - 1 - mag, 0)
        text = f"{x:.{decimals}f}"
        if "." in text:
            text = text.rstrip("0").rstrip(".")
        return text.replace("-", "−")
    return f"{x:.{digits - 1}e}".replace("-", "−")


def number_row(
    quantity: str,
    thesis: str,
    ours: float,
    *,
    why: str,
    rel_tol: float | None = None,
    digits: int = 4,
    unit: str = "",
    note: str = "",
) -> ComparisonRow:
    """Compare one printed number with ours.

    Parameters
    ----------
    quantity : str
        What is compared (with its thesis reference).
    thesis : str
        The number as printed in the thesis (``"3.68"``, ``"−0.6"``).
    ours : float
        Our value.
    why : str
        The sentence explaining a difference (used only if the row differs).
    rel_tol : float, optional
        Relative tolerance; default: the printed precision of ``thesis``.
    digits : int
        Significant digits of our value in the table.
    unit : str
        Appended to both values (e.g. ``" s"``).
    note : str
        The note of a matching row (e.g. the tolerance used).
    """
    value = _parse(thesis)
    tol = rel_tol * abs(value) if rel_tol is not None else printed_tolerance(thesis)
    ok = bool(np.isfinite(ours) and abs(ours - value) <= tol)
    return ComparisonRow(
        quantity, thesis + unit, fmt(ours, digits) + unit, "match" if ok else "differs",
        note if ok else why,
    )


def claim_row(quantity: str, thesis: str, ours: str, holds: bool, *, why: str,
              note: str = "") -> ComparisonRow:
    """A qualitative claim of the thesis and whether our computation confirms it."""
    return ComparisonRow(quantity, thesis, ours, "match" if holds else "differs",
                         note if holds else why)


def poly_row(
    quantity: str,
    thesis: str,
    thesis_coeffs: Sequence[str],
    ours: Sequence[float],
    *,
    why: str,
    var: str = "s",
) -> ComparisonRow:
    """Compare a printed polynomial coefficient by coefficient (each to its printed precision).

    ``thesis_coeffs`` are the printed coefficients as strings, descending powers; ``ours`` the
    computed ones. Different lengths differ.
    """
    ours = np.asarray(ours, dtype=float)
    ok = len(thesis_coeffs) == len(ours) and all(
        abs(o - _parse(t)) <= printed_tolerance(t)
        for t, o in zip(thesis_coeffs, ours, strict=False)
    )
    return ComparisonRow(quantity, thesis, format_poly(ours, var), "match" if ok else "differs",
                         "" if ok else why)


def format_poly(coeffs: Sequence[float], var: str = "s", digits: int = 4) -> str:
    """A polynomial in descending powers as text: ``5.433s² + 6.147s + 2.297``."""
    coeffs = np.asarray(coeffs, dtype=float)
    n = len(coeffs) - 1
    terms: list[str] = []
    for k, c in enumerate(coeffs):
        if c == 0 and len(coeffs) > 1:
            continue
        power = n - k
        mag = fmt(abs(c), digits)
        if power > 0 and mag == "1":
            mag = ""
        body = mag + (var if power >= 1 else "") + (
            str(power).translate(_SUPERSCRIPT) if power >= 2 else ""
        )
        sign = "−" if c < 0 else "+"
        terms.append(("−" + body if sign == "−" else body) if not terms else f" {sign} {body}")
    return "".join(terms) if terms else "0"


def format_ratio(num: Sequence[float], den: Sequence[float], var: str = "s") -> str:
    """``(num)/(den)`` as text."""
    return f"({format_poly(num, var)})/({format_poly(den, var)})"


def _trim(c: np.ndarray) -> np.ndarray:
    nz = np.flatnonzero(c)
    return c[nz[0]:] if nz.size else np.zeros(1)


def poly_json(num: Sequence[float], den: Sequence[float]) -> dict[str, list[float]]:
    """``{"num": [...], "den": [...]}`` in descending powers with a monic denominator."""
    num = _trim(np.asarray(num, dtype=float))
    den = _trim(np.asarray(den, dtype=float))
    lead = den[0]
    return {"num": (num / lead).tolist(), "den": (den / lead).tolist()}


def tf_polys(sys: Any) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and monic denominator (descending) of a SISO ``control.TransferFunction``."""
    num = _trim(np.asarray(sys.num[0][0], dtype=float))
    den = _trim(np.asarray(sys.den[0][0], dtype=float))
    return num / den[0], den / den[0]


def tf_json(sys: Any) -> dict[str, list[float]]:
    """:func:`poly_json` of a SISO ``control.TransferFunction``."""
    return poly_json(*tf_polys(sys))


def roots_json(roots: Sequence[complex]) -> list[Any]:
    """Roots as JSON: real numbers for real roots, ``[re, im]`` pairs otherwise, sorted."""
    arr = np.asarray(roots, dtype=complex)
    arr = arr[np.lexsort((arr.imag, arr.real))]
    return [float(r.real) if abs(r.imag) <= 1e-9 * max(1.0, abs(r)) else [float(r.real),
            float(r.imag)] for r in arr]


def format_roots(roots: Sequence[complex], digits: int = 4) -> str:
    """Roots as text, conjugate pairs written once as ``a ± bj``."""
    arr = np.asarray(roots, dtype=complex)
    arr = arr[np.lexsort((arr.imag, arr.real))]
    parts = []
    for r in arr:
        if abs(r.imag) <= 1e-9 * max(1.0, abs(r)):
            parts.append(fmt(r.real, digits))
        elif r.imag > 0:
            parts.append(f"{fmt(r.real, digits)} ± {fmt(r.imag, digits)}j")
    return ", ".join(parts)
