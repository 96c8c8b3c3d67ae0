"""Fig. 3.10: robust stability (3.5)-(3.6) under ±20 % parameter variations.

Thesis (Section 3.3): varying each of the 8 parameters of (3.1)-(3.2) by ±20 % gives a family of
multiplicative uncertainties Δm; "all of these |Δm(jω)| (red lines) remain below the graph of
1/|T0(jω)| for proposed controllers, hence satisfying the robust stability inequality (3.6)" and
"the benchmark controller of [17] shows an unstable response for combined perturbations".

Computed with analysis.robust_stability: the 16 one-at-a-time members and all 2^8 = 256 corners
of the box, each with the small-gain test (3.6) on a frequency grid and an exact closed-loop
stability verdict. The benchmark is the reconstruction of ``docs/math/benchmark.md`` with the
design layer's default (PD) disturbance controller, so its verdict is only as good as that
reconstruction.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .. import analysis
from .compare import claim_row, fmt
from .context import LABELS, SETPOINT_IDS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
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
    results: dict[str, dict] = {}
    columns: dict[str, np.ndarray] = {"omega": w}
    bounds: dict[str, tuple[np.ndarray, str]] = {}
    for i in SETPOINT_IDS:
        c = ctx.controllers[i]
        rs1 = analysis.robust_stability(c, ctx.arm, single, omega=w)
        rs2 = analysis.robust_stability(c, ctx.arm, box, omega=w, curves=False)
        for k, label in enumerate(rs1.labels):
            columns[f"abs_dm_{i}_{label.replace(' ', '')}"] = rs1.delta[k]
        columns[f"inv_abs_T0_{i}"] = rs1.bound
        worst = int(np.argmax(rs1.peak))
        bounds[i] = (rs1.bound, f"{fmt(float(rs1.peak[worst]), 3)} ({_pretty(rs1.labels[worst])})")
        delta, labels = rs1.delta, rs1.labels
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
    fig = _figure(w, delta, labels, bounds)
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
        note="Depends on the reconstructed benchmark (docs/math/benchmark.md), whose structure and "
             "disturbance controller the thesis does not give: with the default PD disturbance "
             f"controller {mm['corners_unstable_count']} corners are unstable, with the "
             f"proportional rule K0 = 1/(e K̂ L) {unstable_p}."))
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "One panel per plant parameter (K, Td, ω̃1, ζ̃1, ω1, ζ1, ω0, ζ0): black, |Δm(jω)| = "
            "|P/P0 − 1| with that parameter alone at +20 % (solid) and −20 % (dashed); in "
            "colour, 1/|T0(jω)| of each nominal loop. (3.6) holds where black stays below the "
            "colour. Δm depends on the plant only, so it is the same for every controller; for "
            "K and Td the two signs give the same |Δm|. The last panel is the largest |Δm| of "
            "all 16 members. The verdicts for all 256 combined corners (exact closed-loop "
            "stability and (3.6)) are in results.json under robust_stability."),
        data=DataTable.from_columns(columns),
        figure=fig,
        results={"robust_stability": results},
        comparison=tuple(rows),
    )


#: Plot names of the parameters of :meth:`FlexibleArm.parameters` for the thesis arm.
PARAMETER_NAMES = {"K": "K", "Td": "Td", "omega_tilde1": "ω̃1", "zeta_tilde1": "ζ̃1",
                   "omega1": "ω1", "zeta1": "ζ1", "omega0": "ω0", "zeta0": "ζ0"}


def _pretty(label: str) -> str:
    """``"omega1 -20%"`` → ``"ω1 −20 %"``."""
    name, change = label.rsplit(" ", 1)
    return f"{PARAMETER_NAMES.get(name, name)} {change[:-1].replace('-', '−')} %"


def _figure(w: np.ndarray, delta: np.ndarray, labels: tuple[str, ...],
            bounds: dict[str, tuple[np.ndarray, str]]) -> Figure:
    """One panel per parameter (its −20 % and +20 % |Δm| against every controller's 1/|T0|),
    and a last panel with the largest |Δm| of all 16 members; legend above the panels."""
    names = list(dict.fromkeys(label.rsplit(" ", 1)[0] for label in labels))
    fig, axes = new_figure(3, 3, width=10.5, height=9.6)
    fig.subplots_adjust(top=1 - 1.05 / 9.6)
    panels = list(axes.ravel())
    for ax, name in zip(panels, names + ["all"], strict=True):
        if name == "all":
            ax.loglog(w, np.max(delta, axis=0), color="k", linewidth=1.0)
            ax.set_title("largest |Δm| of all 16 members", fontsize=10)
        else:
            for k, label in enumerate(labels):
                if label.rsplit(" ", 1)[0] == name:
                    minus = label.endswith("-20%")
                    ax.loglog(w, delta[k], color="k", linewidth=1.0,
                              linestyle="--" if minus else "-")
            ax.set_title(f"{PARAMETER_NAMES.get(name, name)} ± 20 %", fontsize=10)
        for i, (bound, _) in bounds.items():
            ax.loglog(w, bound, color=COLORS[i], linewidth=1.8)
        ax.set_ylim(1e-3, 1e3)
        ax.set_xlim(w[0], w[-1])
        ax.tick_params(labelsize=9)
        style_axes(ax, "ω (rad/s)" if ax in axes[-1] else "",
                   "magnitude" if ax in axes[:, 0] else "", legend=False)
    handles = [Line2D([], [], color=COLORS[i], linewidth=1.8,
                      label=f"1/|T0(jω)|, {LABELS[i]}: max |Δm T0| = {peak}")
               for i, (_, peak) in bounds.items()]
    handles += [Line2D([], [], color="k", linewidth=1.0, label="|Δm(jω)|, parameter +20 %"),
                Line2D([], [], color="k", linewidth=1.0, linestyle="--",
                       label="|Δm(jω)|, parameter −20 %")]
    fig.legend(handles=handles, loc="upper center", ncols=2, fontsize=9, frameon=False,
               bbox_to_anchor=(0.5, 1.0))
    return fig
