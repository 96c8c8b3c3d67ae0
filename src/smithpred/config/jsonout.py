"""JSON-ready values for the answers of ``smithpred design|simulate|analyze --json`` and of the
web API (NaN and infinities become ``null``, complex numbers ``{"re", "im"}``)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["all_finite", "complex_json", "finite_json", "number_json", "tf_json", "tf_polys"]


def tf_polys(sys_tf: Any) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (descending) of a SISO ``control.TransferFunction``."""
    return (np.asarray(sys_tf.num[0][0], dtype=float), np.asarray(sys_tf.den[0][0], dtype=float))


def tf_json(sys_tf: Any) -> dict[str, list[float]]:
    """``{"num": [...], "den": [...]}`` of a SISO transfer function."""
    num, den = tf_polys(sys_tf)
    return {"num": [float(x) for x in num], "den": [float(x) for x in den]}


def complex_json(values: Iterable[complex]) -> list[dict[str, float]]:
    """Complex numbers as ``[{"re": ..., "im": ...}, ...]``.

    Examples
    --------
    >>> complex_json([1 + 2j])
    [{'re': 1.0, 'im': 2.0}]
    """
    return [{"re": float(np.real(v)), "im": float(np.imag(v))} for v in values]


def number_json(value: Any) -> float | None:
    """A float for JSON (None for NaN/inf, which JSON cannot hold).

    Examples
    --------
    >>> number_json(2), number_json(float("inf")), number_json(None)
    (2.0, None, None)
    """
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
        return float(data) if math.isfinite(data) else None
    return data


def all_finite(*arrays: Any) -> bool:
    """True when every entry of every array is finite (nothing NaN/inf to print or write).

    Examples
    --------
    >>> all_finite([1.0, 2.0], 3.0), all_finite([1.0, float("inf")])
    (True, False)
    """
    return all(bool(np.all(np.isfinite(np.asarray(a, dtype=float)))) for a in arrays)
