"""Figure construction helpers: object-oriented matplotlib (no pyplot, no global state)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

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
               height: float = 4.2) -> tuple[Figure, np.ndarray]:
    """A constrained-layout figure and its axes as a 2-D array (``axes[i, j]``)."""
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def style_axes(ax: Axes, xlabel: str, ylabel: str, *, legend: bool = True) -> None:
    """Labels, a light grid and (if there are labelled artists) a legend."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3, linewidth=0.6)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="small", framealpha=0.85)


def thin(n: int, max_points: int = 1500) -> slice:
    """A slice keeping at most ``max_points`` of ``n`` samples (for plotting only)."""
    step = max(1, int(np.ceil(n / max_points)))
    return slice(None, None, step)
