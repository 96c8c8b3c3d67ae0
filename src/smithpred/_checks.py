"""Validation of scalar parameters, shared by every layer: typed errors naming the parameter."""

from __future__ import annotations

import math
from typing import Any

from .errors import InvalidParameterError

__all__ = ["real_number", "positive", "nonnegative"]


def real_number(name: str, value: Any) -> float:
    """``value`` as a finite float, else :class:`InvalidParameterError` naming ``name``."""
    if isinstance(value, bool):
        raise InvalidParameterError(name, value, "must be a real number, not a boolean")
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(name, value, "must be a real number") from exc
    if not math.isfinite(x):
        raise InvalidParameterError(name, value, "must be finite")
    return x


def positive(name: str, value: Any, allowed: str = "must be finite and > 0") -> float:
    """A finite float > 0; ``allowed`` is the message when it is not positive."""
    x = real_number(name, value)
    if x <= 0:
        raise InvalidParameterError(name, value, allowed)
    return x


def nonnegative(name: str, value: Any, allowed: str = "must be finite and >= 0") -> float:
    """A finite float >= 0; ``allowed`` is the message when it is negative."""
    x = real_number(name, value)
    if x < 0:
        raise InvalidParameterError(name, value, allowed)
    return x
