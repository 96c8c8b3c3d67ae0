"""Figure construction helpers: object-oriented matplotlib (no pyplot, no global state)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, NullFormatter

__all__ = ["new_figure", "COLORS", "style_axes", "thin"]

#: Colour per controller id, used consistently across figures.
COLORS = {
    "2.3.1": "tab:green",
    "2.3.2": "tab:blue",
    "2.3.3": "tab:red",
    "2.3.4": "tab:purple",
    "matausek_micic": "tab:gray",
    "retuned": "tab:orange",
}


def new_figure(nrows: int = 1, ncols: int = 1, *, width: float = 8.0,
               height: float = 4.2, legend_width: float = 0.0) -> tuple[Figure, np.ndarray]:
    """A figure with fixed margins (in inches, so they do not depend on its size) and its axes
    as a 2-D array (``axes[i, j]``). Fixed margins avoid a layout pass at every save.
    ``legend_width`` (inches) is kept free right of the axes for ``style_axes(...,
    legend="outside")``."""
    fig = Figure(figsize=(width, height))
    left, right, bottom, top, gap_w, gap_h = 0.95, 0.2 + legend_width, 0.55, 0.4, 1.05, 0.75
    axis_w = (width - left - right - gap_w * (ncols - 1)) / ncols
    axis_h = (height - bottom - top - gap_h * (nrows - 1)) / nrows
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                        top=1 - top / height, wspace=gap_w / axis_w, hspace=gap_h / axis_h)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _decade_label(x: float, _pos: int) -> str:
    """``10ⁿ`` at exact decades (plain text: no mathtext), empty elsewhere."""
    if x <= 0:
        return ""
    e = int(round(np.log10(x)))
    return "10" + str(e).translate(_SUPERSCRIPT) if abs(np.log10(x) - e) < 1e-9 else ""


#: Font size of legends (points): with the report showing figures at their own size, nothing
#: drawn is smaller than 9 pt.
LEGEND_FONTSIZE = 9


def style_axes(ax: Axes, xlabel: str, ylabel: str, *, legend: bool | str = True) -> None:
    """Labels, a light grid and (if there are labelled artists) a legend: inside the axes at
    matplotlib's best place, or, with ``legend="outside"``, right of the axes, off the data
    (make room with ``new_figure(..., legend_width=...)``)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
        if scale == "log":
            axis.set_major_formatter(FuncFormatter(_decade_label))
            axis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="both", alpha=0.3, linewidth=0.6)
    if legend == "outside" and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=LEGEND_FONTSIZE, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  borderaxespad=0.0, frameon=False)
    elif legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=LEGEND_FONTSIZE, framealpha=0.85)


def thin(n: int, max_points: int = 1500) -> slice:
    """A slice keeping at most ``max_points`` of ``n`` samples (for plotting only)."""
    step = max(1, int(np.ceil(n / max_points)))
    return slice(None, None, step)
