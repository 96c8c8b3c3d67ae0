"""Deterministic file output of the report: PNG/SVG figures, CSV data, JSON results.

Everything written here is a pure function of the items: no timestamps, fixed matplotlib
metadata, a fixed SVG hash salt, sorted JSON keys and numbers rounded to 10 significant digits
(so that two runs on one machine are byte-identical).
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import InvalidParameterError
from .compare import fmt
from .result import DataTable, Item

__all__ = [
    "freeze_layout",
    "figure_png",
    "figure_svg",
    "render_figure",
    "csv_text",
    "markdown_table",
    "cell_text",
    "json_ready",
    "merge_results",
    "results_json",
    "write_bytes",
]

_RC = {"svg.hashsalt": "smithpred", "svg.fonttype": "path"}
#: Resolution of the PNG figures (the HTML page shows them at 96 px per inch, so text stays
#: sharp on high-density screens and when zoomed).
PNG_DPI = 200


def freeze_layout(fig: Figure) -> None:
    """Run the figure's layout engine once and keep the result (later saves skip it)."""
    FigureCanvasAgg(fig)
    if fig.get_layout_engine() is not None:
        fig.canvas.draw()
        fig.set_layout_engine("none")


def figure_png(fig: Figure) -> bytes:
    """The figure as PNG bytes (no date or software stamp)."""
    freeze_layout(fig)
    buf = io.BytesIO()
    with matplotlib.rc_context(_RC):
        fig.savefig(buf, format="png", dpi=PNG_DPI, metadata={"Software": None})
    return buf.getvalue()


def figure_svg(fig: Figure) -> bytes:
    """The figure as SVG bytes (fixed ids, no date)."""
    freeze_layout(fig)
    buf = io.BytesIO()
    with matplotlib.rc_context(_RC):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    return buf.getvalue()


def render_figure(fig: Figure) -> tuple[bytes, bytes]:
    """PNG and SVG bytes of a figure (runs in a worker process during :func:`reproduce`)."""
    return figure_png(fig), figure_svg(fig)


def _cell(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        if np.isfinite(v):
            return repr(float(v))
        return "inf" if v > 0 else "-inf" if v < 0 else "nan"
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    return str(v)


def csv_text(table: DataTable) -> str:
    """The table as CSV text (full precision floats, header row first)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(table.columns)
    for i in range(table.nrows):
        writer.writerow([_cell(col[i]) for col in table.values])
    return buf.getvalue()


def cell_text(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return fmt(float(v))
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    return str(v).replace("|", "\\|")


def markdown_table(table: DataTable) -> str:
    """The table as a GitHub-flavoured Markdown table (4 significant digits)."""
    lines = ["| " + " | ".join(table.columns) + " |",
             "|" + "|".join("---" for _ in table.columns) + "|"]
    for i in range(table.nrows):
        lines.append("| " + " | ".join(cell_text(col[i]) for col in table.values) + " |")
    return "\n".join(lines) + "\n"


def json_ready(value: Any) -> Any:
    """Convert numpy scalars/arrays to JSON types; non-finite numbers to ``null``; floats to 10
    significant digits."""
    if isinstance(value, Mapping):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [json_ready(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        return float(f"{x:.10g}") if np.isfinite(x) else None
    if value is None or isinstance(value, str):
        return value
    raise InvalidParameterError("results value", value, "must be a number, string, list or dict")


def merge_results(parts: Iterable[tuple[str, Mapping[str, Any]]]) -> dict[str, Any]:
    """Deep-merge the ``results`` of the items; a key set by two items is an error."""
    merged: dict[str, Any] = {}

    def put(dst: dict[str, Any], src: Mapping[str, Any], owner: str, path: str) -> None:
        for key, val in src.items():
            where = f"{path}.{key}" if path else key
            if isinstance(val, Mapping) and isinstance(dst.get(key), dict):
                put(dst[key], val, owner, where)
            elif key in dst:
                raise InvalidParameterError(
                    "results", where, f"is set twice (again by {owner}); keys must be unique"
                )
            elif isinstance(val, Mapping):
                dst[key] = {}
                put(dst[key], val, owner, where)
            else:
                dst[key] = val

    for owner, part in parts:
        put(merged, part, owner, "")
    return merged


def results_json(items: Iterable[Item], meta: Mapping[str, Any]) -> str:
    """``results.json``: the merged item results, ``comparison`` and ``meta`` (sorted keys)."""
    items = list(items)
    merged = merge_results((it.id, it.results) for it in items)
    merged["comparison"] = [row.to_json() for it in items for row in it.comparison]
    merged["meta"] = dict(meta)
    return json.dumps(json_ready(merged), indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_bytes(path: Path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` (creating parent folders)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(data, str):
        path.write_text(data, encoding="utf-8")
    else:
        path.write_bytes(data)
