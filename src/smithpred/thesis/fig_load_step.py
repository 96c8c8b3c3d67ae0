"""Beyond the thesis: time-domain rejection of a unit step load torque, every controller.

The design objectives of 2.3.1-2.3.4 (and the benchmark's) include zero steady-state error for a
constant load: checked as |y| over the last second below 1 % of the peak deviation.
"""

from __future__ import annotations

import numpy as np

from ..simulate import iae
from .compare import claim_row, fmt
from .context import CONTROLLER_IDS, LABELS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-load-step"
KIND = "figure"
TITLE = "Beyond the thesis: rejection of a unit step load torque (time domain)"

HORIZON = 20.0
FINAL_FRACTION = 0.01


def build(ctx: ThesisContext) -> Item:
    """y(t) for d = unit step at t = 0, r = 0."""
    t = ctx.settings.time(HORIZON)
    fig, axes = new_figure(width=10.5, legend_width=2.7)
    ax = axes[0, 0]
    columns: dict[str, np.ndarray] = {"t": t}
    results = {}
    last = t >= t[-1] - 1.0
    for i in CONTROLLER_IDS:
        y = np.asarray(ctx.step(ctx.loops[i], t, input="d").y)[0]
        columns[f"y_{i}"] = y
        ax.plot(t, y, color=COLORS[i], label=LABELS[i])
        results[i] = {"peak_abs_y": float(np.max(np.abs(y))),
                      "final_abs_y": float(np.max(np.abs(y[last]))),
                      "iae": float(iae(t, y))}
    style_axes(ax, "time (s)", "velocity y (rad/s)", legend="outside")
    ok = {i: r["final_abs_y"] <= FINAL_FRACTION * r["peak_abs_y"] for i, r in results.items()}
    row = claim_row(
        "§2.3: every design (and the benchmark) rejects a constant load in steady state",
        "zero steady-state error",
        "; ".join(f"{i}: final |y| {fmt(r['final_abs_y'] / r['peak_abs_y'], 2)} × peak"
                  for i, r in results.items()) + f" (criterion ≤ {FINAL_FRACTION:g})",
        all(ok.values()),
        why="Not settled to zero within the horizon: " + ", ".join(i for i, v in ok.items()
                                                                    if not v) + ".")
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Velocity response to a unit step of the load torque d at the plant input (r = 0), "
            "nominal plant with exact delays. Type-2 controllers (2.3.2, 2.3.4) also reject "
            "ramps; the peak is set mostly by the delay, during which no controller can act."),
        data=DataTable.from_columns(columns),
        figure=fig,
        results={"load_rejection": {"step": results}},
        comparison=(row,),
    )
