"""Fig. 3.9: |T_yd(jω)| of 2.3.3 and of the re-tuned controller (Section 3.3).

The "slight performance loss" of the re-tuning in disturbance rejection is measured by the peak
of |T_yd| and its low-frequency level; both controllers keep the exact notch at 1.5 rad/s (the
re-tuned C0 is redesigned for T̂d = 0.28, and the predictor uses that T̂d).
"""

from __future__ import annotations

import numpy as np

from .. import analysis
from .compare import claim_row, fmt
from .context import LABELS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-3.9"
KIND = "figure"
TITLE = "Fig. 3.9: Disturbance rejection, 2.3.3 and the re-tuned controller"


def build(ctx: ThesisContext) -> Item:
    """|T_yd| on the shared grid for both controllers."""
    w = ctx.omega
    tyd = analysis.disturbance_transfer(ctx.arm, ctx.retuned)
    nominal = ctx.disturbance_magnitude["2.3.3"]
    retuned = np.abs(tyd.frequency_response(w))
    fig, axes = new_figure()
    ax = axes[0, 0]
    ax.loglog(w, nominal, color=COLORS["2.3.3"], label=LABELS["2.3.3"])
    ax.loglog(w, retuned, color=COLORS["retuned"], label=LABELS["retuned"])
    ax.set_ylim(bottom=1e-6)
    style_axes(ax, "ω (rad/s)", "|T_yd(jω)|")
    peak0, peak1 = float(np.max(nominal)), float(np.max(retuned))
    row = claim_row(
        "§3.3/Fig. 3.9: better margins at the expense of slight performance loss (disturbance)",
        "slightly worse rejection",
        f"peak |T_yd| {fmt(peak0, 4)} → {fmt(peak1, 4)} ({100 * (peak1 / peak0 - 1):+.0f} %); "
        f"|T_yd(j0.01)| {fmt(float(nominal[0]), 3)} → {fmt(float(retuned[0]), 3)}",
        peak1 >= peak0 or float(retuned[0]) >= float(nominal[0]),
        why="The re-tuned controller rejects disturbances at least as well everywhere.",
        note="Criterion: a loss exists (larger peak or low-frequency |T_yd|); whether its size "
             "is 'slight' is left to the reader.")
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "|T_yd(jω)| = |P0/(1 + P0 Cv)| of the nominal 2.3.3 controller and of the re-tuned "
            "one (K̂ = 28.5, T̂d = 0.28 s, C0 redesigned), nominal plant, exact delays."),
        data=DataTable.from_columns({"omega": w, "abs_Tyd_2.3.3": nominal,
                                     "abs_Tyd_retuned": retuned}),
        figure=fig,
        results={"disturbance": {"retuned": {"peak_abs_Tyd": peak1}}},
        comparison=(row,),
    )
