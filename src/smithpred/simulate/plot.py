"""Plot of a :class:`~smithpred.simulate.core.TimeResponse`: one panel per output.

matplotlib is imported on first use. Panels share the time axis; each is labelled with the
output's name and, when given, its unit; the inputs can be added as further panels.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import DimensionMismatchError, InvalidParameterError

__all__ = ["plot_time_response"]


def _names(names: tuple[str, ...] | None, count: int, stem: str) -> list[str]:
    return list(names) if names else [f"{stem}{i}" if count > 1 else stem for i in range(count)]


def _label(name: str, units: Mapping[str, str]) -> str:
    unit = units.get(name)
    return f"{name} [{unit}]" if unit else name


def plot_time_response(resp: Any, units: Mapping[str, str] | None = None, inputs: bool = False,
                       axes: Any = None, label: str | None = None):
    """One panel per output (and per input with ``inputs=True``) against time.

    Parameters
    ----------
    resp : TimeResponse
    units : mapping of str to str, optional
        Unit of each signal by name (``{"y": "rad/s", "u": "N·m"}``), shown on its axis.
    inputs : bool
        Also draw the inputs, one panel each, below the outputs.
    axes : sequence of matplotlib Axes, optional
        One per panel, to draw into (e.g. to overlay two responses); a new figure otherwise.
    label : str, optional
        Legend label of the curves (for overlays).

    Returns
    -------
    matplotlib.figure.Figure
    """
    units = dict(units or {})
    if not all(isinstance(k, str) and isinstance(v, str) for k, v in units.items()):
        raise InvalidParameterError("units", units, "a mapping of signal names to unit strings")
    ys = np.atleast_2d(resp.y)
    rows = [(n, y) for n, y in zip(_names(resp.output_names, ys.shape[0], "y"), ys, strict=True)]
    if inputs:
        us = np.atleast_2d(resp.u)
        rows += list(zip(_names(resp.input_names, us.shape[0], "u"), us, strict=True))
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axs = plt.subplots(len(rows), 1, sharex=True, squeeze=False,
                                figsize=(7.0, 1.2 + 1.9 * len(rows)))
        axs = axs[:, 0]
    else:
        axs = np.atleast_1d(np.asarray(axes, dtype=object))
        if axs.size != len(rows):
            raise DimensionMismatchError(f"axes: {len(rows)} panels to draw, {axs.size} axes given")
        fig = axs[0].figure
    for ax, (name, values) in zip(axs, rows, strict=True):
        ax.plot(resp.t, values, label=label)
        ax.set_ylabel(_label(name, units))
        ax.grid(True, alpha=0.3)
        if label is not None:
            ax.legend(loc="best", fontsize="small")
    axs[-1].set_xlabel("time [s]")
    return fig
