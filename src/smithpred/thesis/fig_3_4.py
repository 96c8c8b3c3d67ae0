"""Fig. 3.4: |T_yd(jω)| = |P0/(1 + P0 Cv)| of 2.3.2, 2.3.3 and the benchmark (Section 3.2.2).

Thesis claims: 2.3.2 rejects constant disturbances fastest (two poles of Cv at 0, so
|T_yd| ∝ ω² at low frequency instead of ∝ ω); the benchmark and 2.3.3 react almost the same to
constant disturbances; 2.3.3 "completely suppresses" the 1.5 rad/s sinusoid (Cv has poles at
±1.5j, so T_yd(±1.5j) = 0 exactly); no controller is best at every frequency (waterbed).
"""

from __future__ import annotations

import numpy as np

from .compare import claim_row, fmt
from .context import LABELS, SETPOINT_IDS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-3.4"
KIND = "figure"
TITLE = "Fig. 3.4: Disturbance rejection property of the controllers, |T_yd(jω)|"

#: Low frequency at which constant-disturbance rejection is compared (rad/s).
LOW = 0.01
#: "almost the same": low-frequency magnitudes within this factor of each other.
ALMOST_SAME = 2.0
SHORT = {"2.3.2": "2.3.2", "2.3.3": "2.3.3", "matausek_micic": "benchmark"}


def build(ctx: ThesisContext) -> Item:
    """|T_yd| on the shared grid, plus exact values at LOW and at ω_d = 1.5 rad/s."""
    w = ctx.omega
    mags = {i: ctx.disturbance_magnitude[i] for i in SETPOINT_IDS}
    at = {i: np.abs(ctx.disturbance[i].frequency_response(np.array([LOW, 1.5]))) for i in
          SETPOINT_IDS}
    low = {i: float(v[0]) for i, v in at.items()}
    at_wd = {i: float(v[1]) for i, v in at.items()}
    fig, axes = new_figure()
    ax = axes[0, 0]
    for i in SETPOINT_IDS:
        ax.loglog(w, mags[i], color=COLORS[i], label=LABELS[i])
    ax.axvline(1.5, color="k", linewidth=0.6, linestyle=":")
    ax.set_ylim(bottom=max(1e-6, min(float(np.min(m[m > 0])) for m in mags.values())))
    style_axes(ax, "ω (rad/s)", "|T_yd(jω)|")
    best = np.argmin(np.vstack([mags[i] for i in SETPOINT_IDS]), axis=0)
    winners = sorted({SETPOINT_IDS[k] for k in best})
    ratio = low["matausek_micic"] / low["2.3.3"]
    rows = (
        claim_row("§3.2.2: 2.3.2 rejects constant disturbances fastest (lowest |T_yd| at low ω)",
                  "2.3.2 fastest",
                  f"|T_yd(j{LOW:g})|: " + ", ".join(f"{SHORT[i]} {fmt(low[i], 3)}"
                                                    for i in SETPOINT_IDS),
                  min(low, key=low.get) == "2.3.2",
                  why="Another controller has a lower |T_yd| at low frequency."),
        claim_row("§3.2.2: the benchmark and 2.3.3 react almost the same to constant "
                  "disturbances",
                  "almost the same",
                  f"|T_yd(j{LOW:g})| ratio benchmark/2.3.3 = {fmt(ratio, 3)} "
                  f"(criterion: within a factor {ALMOST_SAME:g})",
                  1 / ALMOST_SAME <= ratio <= ALMOST_SAME,
                  why="Both are type 1 (|T_yd| ≈ ω/k_i at low ω) but their integral gains k_i "
                      "differ by more than the criterion."),
        claim_row("§3.2.2: 2.3.3 completely suppresses the 1.5 rad/s sinusoid",
                  "|T_yd(j1.5)| = 0",
                  f"|T_yd(j1.5)| = {at_wd['2.3.3']:.1e} (2.3.2: {fmt(at_wd['2.3.2'], 3)}, "
                  f"benchmark: {fmt(at_wd['matausek_micic'], 3)})",
                  at_wd["2.3.3"] <= 1e-6 * at_wd["2.3.2"],
                  why="Cv does not have its poles exactly at ±1.5j."),
        claim_row("§3.2.2: no controller has the lowest |T_yd| at all frequencies (waterbed)",
                  "none best everywhere",
                  "lowest somewhere on the grid: " + ", ".join(SHORT[i] for i in winners),
                  len(winners) > 1,
                  why="One controller has the lowest |T_yd| on the whole grid."),
    )
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Magnitude of the transfer function from a torque disturbance at the plant input to "
            "the velocity, for the nominal plant with exact delays. The dotted line marks "
            "ω_d = 1.5 rad/s, where the notch of 2.3.3 is exact (T_yd(j1.5) = 0). The "
            "resonances near 95–125 rad/s are the arm's flexible modes."),
        data=DataTable.from_columns({"omega": w, **{f"abs_Tyd_{i}": mags[i]
                                                    for i in SETPOINT_IDS}}),
        figure=fig,
        results={"disturbance": {i: {"abs_Tyd_at_0.01": low[i], "abs_Tyd_at_1.5": at_wd[i]}
                                 for i in SETPOINT_IDS}},
        comparison=rows,
    )
