"""Fig. 2.3: step response with the exact controller vs its second-order Padé implementation.

The thesis (Section 2.4) replaces e^(−T̂d s) inside Cv by its (2, 2) Padé approximant with the
static-gain compensation K1p and states that the second order "suffices to acquire a satisfactory
result". Here both controllers act on the same exact-delay plant (3.1)-(3.2), T̂d = Td = 0.2 s,
for the two Chapter 3 designs with their reference filters.
"""

from __future__ import annotations

import numpy as np

from .. import design
from .compare import claim_row, fmt
from .context import LABELS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-2.3"
KIND = "figure"
TITLE = "Fig. 2.3: Step response comparison for Td = 0.2 (exact delay vs Padé(2) controller)"

DESIGNS = ("2.3.2", "2.3.3")
#: Largest deviation (fraction of the final value) still called "satisfactory".
SATISFACTORY = 0.05


def build(ctx: ThesisContext) -> Item:
    """Exact-controller responses (shared with Fig. 3.2) vs Padé(2)-controller responses."""
    t = ctx.setpoint_time
    fig, axes = new_figure(2, 2, width=10.0, height=6.0)
    columns: dict[str, np.ndarray] = {"t": t}
    results: dict[str, dict[str, float]] = {}
    for ax, ax_diff, i in zip(axes[0], axes[1], DESIGNS, strict=True):
        impl = design.pade_implementation(ctx.controllers[i], order=2)
        loop = design.velocity_loop(ctx.arm, impl, H=ctx.reference_filter(i))
        y_pade = np.asarray(ctx.step(loop, t, input="r").y)[0]
        y_exact = np.asarray(ctx.setpoint[i].y)[0]
        dev = float(np.max(np.abs(y_pade - y_exact)))
        results[i] = {"max_abs_difference": dev, "K1p": float(impl.K1p)}
        columns[f"y_exact_{i}"] = y_exact
        columns[f"y_pade2_{i}"] = y_pade
        ax.plot(t, y_exact, color=COLORS[i], label="exact e^(−T̂d s) in Cv")
        ax.plot(t, y_pade, color="k", linestyle="--", linewidth=1.0, label="Padé(2) Cv, K1p")
        ax.set_title(LABELS[i])
        style_axes(ax, "", "velocity y (rad/s)")
        ax_diff.plot(t, y_pade - y_exact, color="k", linewidth=1.0)
        style_axes(ax_diff, "time (s)", "y_Padé − y_exact", legend=False)
    worst = max(r["max_abs_difference"] for r in results.values())
    row = claim_row(
        "§2.4/Fig. 2.3: a second-order Padé controller gives a satisfactory result",
        "satisfactory (no number given)",
        "max |y_exact − y_Padé| = " + ", ".join(
            f"{fmt(results[i]['max_abs_difference'], 3)} ({i})" for i in DESIGNS)
        + f" for a unit step; criterion ≤ {SATISFACTORY:g}",
        worst <= SATISFACTORY,
        why="The Padé(2) controller's step response departs from the exact one by more than "
            f"{SATISFACTORY:.0%} of the step, because (1 − Padé)/s differs from "
            "(1 − e^(−T̂d s))/s near the closed-loop bandwidth.")
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Set-point steps of the Chapter 3 designs on the exact-delay plant: solid, the "
            "controller with the exact delay inside the predictor; dashed, its rational "
            "implementation with the (2, 2) Padé approximant and static-gain compensation K1p "
            "(Section 2.4). The plant keeps its exact delay in both. Bottom: the difference."),
        data=DataTable.from_columns(columns),
        figure=fig,
        results={"pade": results},
        comparison=(row,),
    )
