"""Fig. 3.3: the torque demands u of the set-point responses of Fig. 3.2.

The thesis shows the curves without numbers; ``setpoint.<id>.peak_torque`` (Fig. 3.2's entry)
records max |u|. With the approximate inverse R̂ε^(-1) (ε = 10⁻³) the controller is biproper up to
the (1 + εs)² roll-off, so the torque's initial jump is large when H is absent (benchmark).
"""

from __future__ import annotations

import numpy as np

from .compare import fmt
from .context import LABELS, SETPOINT_IDS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-3.3"
KIND = "figure"
TITLE = "Fig. 3.3: Corresponding torque demands"


def build(ctx: ThesisContext) -> Item:
    """Torque u(t) of the unit set-point steps (same simulations as Fig. 3.2)."""
    t = ctx.setpoint_time
    fig, axes = new_figure()
    ax = axes[0, 0]
    columns: dict[str, np.ndarray] = {"t": t}
    peaks = []
    for i in SETPOINT_IDS:
        u = np.asarray(ctx.setpoint[i].y)[1]
        columns[f"u_{i}"] = u
        peaks.append(f"{LABELS[i]}: {fmt(float(np.max(np.abs(u))), 3)}")
        ax.plot(t, u, color=COLORS[i], label=LABELS[i])
    style_axes(ax, "time (s)", "torque demand u")
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "The controller outputs u (torque demand, plant input) during the set-point steps of "
            "Fig. 3.2. Peak |u|: " + "; ".join(peaks) + ". In steady state u → 0, since the "
            "plant integrates."),
        data=DataTable.from_columns(columns),
        figure=fig,
    )
