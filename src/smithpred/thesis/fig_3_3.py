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

#: Length of the zoomed panel (s).
ZOOM_S = 0.3


def build(ctx: ThesisContext) -> Item:
    """Torque u(t) of the unit set-point steps (same simulations as Fig. 3.2)."""
    t = ctx.setpoint_time
    fig, axes = new_figure(1, 2, width=11.0)
    ax, zoom = axes[0, 0], axes[0, 1]
    columns: dict[str, np.ndarray] = {"t": t}
    peaks = []
    early = t <= ZOOM_S
    for i in SETPOINT_IDS:
        u = np.asarray(ctx.setpoint[i].y)[1]
        columns[f"u_{i}"] = u
        peaks.append(f"{LABELS[i]}: {fmt(float(np.max(np.abs(u))), 3)}")
        ax.plot(t, u, color=COLORS[i], label=LABELS[i])
        zoom.plot(t[early], u[early], color=COLORS[i], marker=".", markersize=3)
    filtered = [np.asarray(ctx.setpoint[i].y)[1] for i in SETPOINT_IDS if ctx.omega_h[i]]
    top = 1.3 * max(float(np.max(u)) for u in filtered)
    ax.set_ylim(-0.2 * top, top)
    ax.set_title("whole response (vertical scale of the filtered designs)", fontsize="medium")
    zoom.set_title(f"first {ZOOM_S:g} s, full scale (output samples)", fontsize="medium")
    style_axes(ax, "time (s)", "torque demand u (N·m)")
    style_axes(zoom, "time (s)", "torque demand u (N·m)", legend=False)
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "The controller outputs u (torque demand, plant input) during the set-point steps of "
            "Fig. 3.2. Peak |u|: " + "; ".join(peaks) + ". The benchmark has no reference "
            "filter, so its unit step reaches R̂ε^(-1) (a filtered double differentiator around "
            "the rigid mode) directly and the torque jumps at t = 0 (right panel); the filtered "
            "designs start smoothly. In steady state u → 0, since the plant integrates."),
        data=DataTable.from_columns(columns),
        figure=fig,
    )
