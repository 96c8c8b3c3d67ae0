"""Beyond the thesis: time-domain rejection of a 1.5 rad/s sinusoidal load, every controller.

2.3.3 and 2.3.4 have Cv poles at ±1.5j (2.21)-(2.23), so their steady-state response to
d = sin(1.5t) vanishes; the others only attenuate it by |T_yd(j1.5)|. Checked as the amplitude
over the last two periods: below 1 % of the best non-rejecting controller's.
"""

from __future__ import annotations

import numpy as np

from .compare import claim_row, fmt
from .context import CONTROLLER_IDS, LABELS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-load-sine"
KIND = "figure"
TITLE = "Beyond the thesis: rejection of a sinusoidal load torque sin(1.5t) (time domain)"

HORIZON = 30.0
OMEGA = 1.5
REJECTING = ("2.3.3", "2.3.4")
FRACTION = 0.01


def build(ctx: ThesisContext) -> Item:
    """y(t) for d = sin(1.5 t), r = 0; steady-state amplitudes."""
    t = ctx.settings.time(HORIZON)
    d = np.sin(OMEGA * t)
    window = t >= t[-1] - 2 * (2 * np.pi / OMEGA)
    fig, axes = new_figure(width=10.5, legend_width=2.7)
    ax = axes[0, 0]
    columns: dict[str, np.ndarray] = {"t": t, "d": d}
    results = {}
    for i in CONTROLLER_IDS:
        y = np.asarray(ctx.forced(ctx.loops[i]["y", "d"], t, d).y).ravel()
        columns[f"y_{i}"] = y
        ax.plot(t, y, color=COLORS[i], label=LABELS[i], linewidth=1.0)
        results[i] = {"steady_amplitude": float(np.max(np.abs(y[window]))),
                      "peak_abs_y": float(np.max(np.abs(y)))}
    style_axes(ax, "time (s)", "velocity y (rad/s)", legend="outside")
    others = min(r["steady_amplitude"] for i, r in results.items() if i not in REJECTING)
    amps = {i: results[i]["steady_amplitude"] for i in REJECTING}
    row = claim_row(
        "§2.3.3/2.3.4: sinusoidal loads at ω_d = 1.5 rad/s are rejected in steady state",
        "rejected",
        "amplitude over the last two periods: " + ", ".join(
            f"{i} {fmt(a, 2)}" for i, a in amps.items()) + f" vs {fmt(others, 3)} (best other)",
        all(a <= FRACTION * others for a in amps.values()),
        why="A design with poles at ±1.5j still shows a sinusoid at the end of the horizon "
            "(slow transient or imperfect notch).")
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Velocity response to a load torque d = sin(1.5t) at the plant input (r = 0), "
            "nominal plant with exact delays. 2.3.3 and 2.3.4 place poles of Cv at ±1.5j "
            "(internal model principle), so the sinusoid dies out; 2.3.1, 2.3.2 and the "
            "benchmark leave a steady oscillation of amplitude |T_yd(j1.5)|."),
        data=DataTable.from_columns(columns),
        figure=fig,
        results={"load_rejection": {"sine_1.5": results}},
        comparison=(row,),
    )
