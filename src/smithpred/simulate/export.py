"""Tables of a :class:`~smithpred.simulate.core.TimeResponse`: CSV files and pandas DataFrames.

Columns: ``t``, then every output, then every input, by signal name (``y0, y1, ...`` and
``u0, u1, ...`` for unnamed signals; an input whose name is also an output's is written
``input:<name>``). pandas is optional: :func:`to_pandas` raises a typed error without it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UnsupportedOperationError

__all__ = ["columns", "to_csv", "to_pandas"]


def _names(names: tuple[str, ...] | None, count: int, stem: str) -> list[str]:
    return list(names) if names else [f"{stem}{i}" if count > 1 else stem for i in range(count)]


def columns(resp: Any) -> tuple[list[str], np.ndarray]:
    """Column names and the table ``(len(t), 1 + ny + nu)``."""
    ys, us = np.atleast_2d(resp.y), np.atleast_2d(resp.u)
    outs = _names(resp.output_names, ys.shape[0], "y")
    ins = [n if n not in outs and n != "t" else f"input:{n}"
           for n in _names(resp.input_names, us.shape[0], "u")]
    return ["t", *outs, *ins], np.column_stack([resp.t, ys.T, us.T])


def to_csv(resp: Any, path: Any) -> Path:
    """Write the response as CSV (header line, shortest round-trip floats); returns the path."""
    names, table = columns(resp)
    out = Path(path)
    lines = [",".join(names)] + [",".join(map(repr, row)) for row in table.tolist()]
    out.write_text("\n".join(lines) + "\n")
    return out


def to_pandas(resp: Any):
    """The response as a ``pandas.DataFrame`` indexed by time ``t``."""
    try:
        import pandas as pd
    except ImportError as exc:
        raise UnsupportedOperationError(
            "to_pandas() needs pandas, which is not installed: pip install pandas "
            "(or use to_csv(path))"
        ) from exc
    names, table = columns(resp)
    return pd.DataFrame(table[:, 1:], index=pd.Index(table[:, 0], name="t"), columns=names[1:])
