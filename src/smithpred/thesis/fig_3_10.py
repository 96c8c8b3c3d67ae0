"""Fig. 3.10: robust stability (3.5)-(3.6) under ±20 % parameter variations.

Thesis (Section 3.3): varying each of the 8 parameters of (3.1)-(3.2) by ±20 % gives a family of
multiplicative uncertainties Δm; "all of these |Δm(jω)| (red lines) remain below the graph of
1/|T0(jω)| for proposed controllers, hence satisfying the robust stability inequality (3.6)" and
"the benchmark controller of [17] shows an unstable response for combined perturbations".

Computed with analysis.robust_stability: the 16 one-at-a-time members and all 2^8 = 256 corners
of the box, each with the small-gain test (3.6) on a frequency grid and an exact closed-loop
stability verdict. The benchmark is the reconstruction of MATH.md §9 with the design layer's
default (PD) disturbance controller, so its verdict is only as good as that reconstruction.
"""

from __future__ import annotations

import numpy as np

from .. import analysis
from .compare import claim_row, fmt
from .context import LABELS, SETPOINT_IDS, ThesisContext
from .plotting import new_figure, style_axes
from .result import DataTable, Item

ID = "fig-3.10"
KIND = "figure"
TITLE = "Fig. 3.10: Illustration of robust stability (±20 % parameter variations)"

REL = 0.2
PROPOSED = ("2.3.2", "2.3.3")


def build(ctx: ThesisContext) -> Item:
    """|Δm| of the one-at-a-time family vs 1/|T0|; verdicts for it and for the corners."""
    w = ctx.settings.omega(1e-2, 1e4)
    single = analysis.one_at_a_time(ctx.arm, rel=REL)
    box = analysis.corners(ctx.arm, rel=REL)
    fig, axes = new_figure(1, 3, width=13.0, height=4.2)
    results: dict[str, dict] = {}
    columns: dict[str, np.ndarray] = {"omega": w}
    for ax, i in zip(axes[0], SETPOINT_IDS, strict=True):
        c = ctx.controllers[i]
        rs1 = analysis.robust_stability(c, ctx.arm, single, omega=w)
        rs2 = analysis.robust_stability(c, ctx.arm, box, omega=w, curves=False)
        for k, label in enumerate(rs1.labels):
            ax.loglog(w, rs1.delta[k], color="tab:red", linewidth=0.7, alpha=0.8,
                      label="|Δm(jω)|, one parameter ±20 %" if k == 0 else None)
            columns[f"abs_dm_{i}_{label.replace(' ', '')}"] = rs1.delta[k]
        ax.loglog(w, rs1.bound, color="tab:blue", linewidth=1.8, label="1/|T0(jω)|")
        columns[f"inv_abs_T0_{i}"] = rs1.bound
        worst = int(np.argmax(rs1.peak))
        ax.set_title(f"{LABELS[i]}\nmax |Δm T0| = {fmt(float(rs1.peak[worst]), 3)} "
                     f"({rs1.labels[worst]})", fontsize="small")
        ax.set_ylim(1e-3, 1e3)
        style_axes(ax, "ω (rad/s)", "magnitude", legend=i == SETPOINT_IDS[0])
        unstable = [lab for lab, st in zip(box.labels, rs2.stable, strict=True) if not st]
        results[i] = {
            "one_at_a_time_robust": rs1.robustly_stable,
            "one_at_a_time_closed_loop_stable": rs1.all_stable,
            "one_at_a_time_max_peak": float(np.max(rs1.peak)),
            "one_at_a_time_worst_member": rs1.labels[worst],
            "corners_robust": rs2.robustly_stable,
            "corners_closed_loop_stable": rs2.all_stable,
            "corners_unstable_count": len(unstable),
            "corners_count": len(box.labels),
            "corners_max_peak": float(np.max(rs2.peak)),
        }
    rows = [
        claim_row(f"§3.3/Fig. 3.10: {i}: every one-at-a-time ±20 % |Δm| stays below 1/|T0| "
                  "(3.6)", "all below (robustly stable)",
                  f"max_ω |Δm T0| = {fmt(results[i]['one_at_a_time_max_peak'], 3)} over 16 "
                  f"members (worst: {results[i]['one_at_a_time_worst_member']})",
                  results[i]["one_at_a_time_robust"],
                  why="Some member violates |Δm(jω)| < 1/|T0(jω)| on the grid.")
        for i in PROPOSED
    ]
    rs_p = analysis.robust_stability(ctx.benchmark_proportional, ctx.arm, box, omega=w,
                                     curves=False)
    unstable_p = int(np.sum(~np.asarray(rs_p.stable)))
    results["matausek_micic_proportional_Cd"] = {
        "corners_robust": rs_p.robustly_stable,
        "corners_closed_loop_stable": rs_p.all_stable,
        "corners_unstable_count": unstable_p,
    }
    mm = results["matausek_micic"]
    rows.append(claim_row(
        "§3.3: the benchmark is unstable for combined perturbations of the parameters",
        "unstable for combined perturbations",
        f"{mm['corners_unstable_count']} of {mm['corners_count']} corners of the ±20 % box "
        f"unstable (exact verdicts); proposed: " + ", ".join(
            f"{i} {results[i]['corners_unstable_count']}" for i in PROPOSED),
        not mm["corners_closed_loop_stable"],
        why="Every corner of the ±20 % box is stable with the reconstructed benchmark.",
        note="Depends on the reconstructed benchmark (MATH.md §9), whose structure and "
             "disturbance controller the thesis does not give: with the default PD disturbance "
             f"controller {mm['corners_unstable_count']} corners are unstable, with the "
             f"proportional rule K0 = 1/(e K̂ L) {unstable_p}."))
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Red: |Δm(jω)| = |P/P0 − 1| for each of the 8 plant parameters (K, Td, ω̃1, ζ̃1, ω1, "
            "ζ1, ω0, ζ0) moved alone by ±20 %; blue: 1/|T0(jω)| of the nominal loop. (3.6) holds "
            "where red stays below blue. The verdicts for all 256 combined corners (exact "
            "closed-loop stability and (3.6)) are in results.json under robust_stability."),
        data=DataTable.from_columns(columns),
        figure=fig,
        results={"robust_stability": results},
        comparison=tuple(rows),
    )
