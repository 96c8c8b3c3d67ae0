"""Short ``repr`` of result dataclasses: scalars to 4 digits, arrays by shape and range.

Results hold long arrays (frequency grids, maps, crossover lists); their default dataclass
``repr`` runs to kilobytes. :func:`compact_repr` names every field with a short value instead.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

__all__ = ["compact_repr", "value_text"]

_SHORT = 6


def _scalar(v: Any) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (complex, np.complexfloating)):
        c = complex(v)
        return f"{c.real:.4g}{c.imag:+.4g}j"
    return f"{float(v):.4g}"


def value_text(v: Any) -> str:
    """A short text for one field value."""
    if v is None or isinstance(v, str):
        return repr(v)
    if isinstance(v, (bool, int, float, complex, np.number, np.bool_)):
        return _scalar(v)
    if isinstance(v, np.ndarray):
        if v.size <= _SHORT and v.ndim <= 1:
            return "[" + ", ".join(_scalar(x) for x in v.tolist()) + "]"
        shape = "x".join(str(n) for n in v.shape)
        if v.dtype.kind in "fi" and v.size and np.isfinite(v).any():
            return f"<{shape} array, {np.nanmin(v):.4g} .. {np.nanmax(v):.4g}>"
        if v.dtype.kind == "b":
            return f"<{shape} array, {int(v.sum())} True>"
        return f"<{shape} {v.dtype.kind} array>"
    if isinstance(v, (tuple, list)):
        if len(v) <= 3 and all(isinstance(x, (str, int, float, np.number)) for x in v):
            return "(" + ", ".join(value_text(x) for x in v) + ("," if len(v) == 1 else "") + ")"
        kinds = sorted({type(x).__name__ for x in v})
        return f"<{len(v)} {'/'.join(kinds) or 'items'}>"
    if dataclasses.is_dataclass(v) or hasattr(v, "ninputs"):
        text = repr(v)
        return text if len(text) <= 80 else f"<{type(v).__name__}>"
    text = repr(v)
    return text if len(text) <= 80 else f"<{type(v).__name__}>"


def compact_repr(obj: Any, fields: tuple[str, ...] | None = None) -> str:
    """``Name(field=value, ...)`` with :func:`value_text` values (all fields by default)."""
    names = fields or tuple(f.name for f in dataclasses.fields(obj))
    inner = ", ".join(f"{n}={value_text(getattr(obj, n))}" for n in names)
    return f"{type(obj).__name__}({inner})"
