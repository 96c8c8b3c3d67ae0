"""Fig. 3.2: set-point responses of 2.3.2 (H: ω_h = 0.5), 2.3.3 (H cancelling T0's real zero)
and the Matausek–Mićić benchmark; results ``setpoint.<id>``.

Thesis (Section 3.2.1): "The proposed controller in Section 2.3.3 [has] a faster response: %2
settling time of 5.1 sec. The settling time of the design in Section 2.3.3 and the alternative
controller are 8.46 and 13.12 respectively." The text names 2.3.3 twice; the computation
settles the attribution (see the comparison rows): 5.1 s is 2.3.3 and 8.46 s is 2.3.2. With
H = 1/(1 + s/0.5) alone the 2.3.2 response cannot settle (2 %) before ln 50/0.5 ≈ 7.8 s plus
the delay, so 5.1 s cannot be 2.3.2's.

The benchmark's Tr was calibrated from the 13.12 s (``docs/math/benchmark.md``,
design.benchmark), so that row agrees by construction.
"""

from __future__ import annotations

import numpy as np

from .. import design
from .compare import fmt, number_row
from .context import LABELS, SETPOINT_IDS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import ComparisonRow, DataTable, Item

ID = "fig-3.2"
KIND = "figure"
TITLE = "Fig. 3.2: Setpoint responses"

#: Relative tolerance for settling times (the thesis read them off its own simulation).
SETTLING_REL_TOL = 0.03
#: The thesis's ω_h for 2.3.3 (Section 3.1), simulated for comparison.
THESIS_OMEGA_H_2_3_3 = 0.48


def _settling_rows(ctx: ThesisContext, thesis_wh_settling: float) -> list[ComparisonRow]:
    ts = {i: float(ctx.setpoint_info[i].settling_time) for i in SETPOINT_IDS}
    direct = abs(ts["2.3.3"] - 5.1) + abs(ts["2.3.2"] - 8.46)
    swapped = abs(ts["2.3.3"] - 8.46) + abs(ts["2.3.2"] - 5.1)
    owner_51, owner_846 = ("2.3.3", "2.3.2") if direct <= swapped else ("2.3.2", "2.3.3")
    resolution = (f"The text names 2.3.3 for both 5.1 s and 8.46 s; computed, 2.3.3 settles in "
                  f"{fmt(ts['2.3.3'], 3)} s and 2.3.2 in {fmt(ts['2.3.2'], 3)} s, so 5.1 s is "
                  f"{owner_51}'s and 8.46 s is {owner_846}'s.")
    tol = f" (tolerance {SETTLING_REL_TOL:.0%})"
    why_51 = (f"{resolution} With H cancelling the real zero (ω_h = {fmt(ctx.omega_h['2.3.3'])}) "
              f"2.3.3 settles in {fmt(ts['2.3.3'], 3)} s; with the thesis's own ω_h = 0.48, "
              f"which does not cancel it, in {fmt(thesis_wh_settling, 3)} s — the thesis's "
              "5.1 s belongs to ω_h = 0.48 (next rows).")
    rows = [
        number_row(f"§3.2.1: 2 % settling time, 5.1 s (attributed to {owner_51})", "5.1",
                   ts[owner_51], rel_tol=SETTLING_REL_TOL, unit=" s", digits=3,
                   why=why_51 if owner_51 == "2.3.3" else
                   f"{resolution} Ours is outside the tolerance{tol}.",
                   note=resolution + tol),
        number_row(f"§3.2.1: 2 % settling time, 8.46 s (printed '2.3.3', computed: {owner_846})",
                   "8.46", ts[owner_846], rel_tol=SETTLING_REL_TOL, unit=" s", digits=3,
                   why=f"{resolution} Ours is outside the tolerance{tol}.",
                   note=resolution + tol),
        number_row("§3.2.1: 2 % settling time of the Matausek–Mićić benchmark", "13.12",
                   ts["matausek_micic"], rel_tol=SETTLING_REL_TOL, unit=" s", digits=4,
                   why="The benchmark's Tr was calibrated from this number, so a difference "
                       "means the loop with the arm's flexible modes departs from "
                       "e^(−Ls)/(Tr s + 1).",
                   note="Agrees by construction: Tr = (13.12 − L)/ln 50 was calibrated from "
                        "it" + tol + "."),
    ]
    rows.append(number_row(
        "§3.2.1: 2 % settling time of 2.3.3 with the thesis's own ω_h = 0.48", "5.1",
        thesis_wh_settling, rel_tol=SETTLING_REL_TOL, unit=" s", digits=3,
        why="H = 1/(1 + s/0.48) leaves T0's zero at −0.4132 uncancelled, which changes the "
            "slow tail of the response.",
        note=f"With ω_h = 0.48 the zero at −0.4132 is not cancelled and the response settles "
             f"faster ({fmt(thesis_wh_settling, 3)} s vs {fmt(ts['2.3.3'], 3)} s with the zero "
             f"cancelled): the thesis's 5.1 s is this configuration{tol}."))
    return rows


def build(ctx: ThesisContext) -> Item:
    """Set-point (unit step in r) responses of y; metrics and settling-time comparison."""
    t = ctx.setpoint_time
    thesis_wh = ctx.step(
        design.velocity_loop(ctx.arm, ctx.controllers["2.3.3"],
                             H=design.reference_filter(THESIS_OMEGA_H_2_3_3)), t, input="r")
    y_thesis_wh = np.asarray(thesis_wh.y)[0]
    thesis_info = ctx.unit_step_info(t, y_thesis_wh)
    fig, axes = new_figure()
    ax = axes[0, 0]
    columns: dict[str, np.ndarray] = {"t": t}
    results = {}
    for i in SETPOINT_IDS:
        resp = ctx.setpoint[i]
        y, u = np.asarray(resp.y)[0], np.asarray(resp.y)[1]
        info = ctx.setpoint_info[i]
        columns[f"y_{i}"] = y
        wh = ctx.omega_h[i]
        label = LABELS[i] + (f", ω_h = {fmt(wh)}" if wh is not None else "")
        ax.plot(t, y, color=COLORS[i], label=label)
        results[i] = {
            "settling_time_s": float(info.settling_time),
            "overshoot_pct": float(info.overshoot_pct),
            "rise_time_s": float(info.rise_time),
            "peak_torque": float(np.max(np.abs(u))),
            "omega_h": wh,
        }
    columns["y_2.3.3_thesis_omega_h_0.48"] = y_thesis_wh
    ax.plot(t, y_thesis_wh, color=COLORS["2.3.3"], linestyle="--", linewidth=1.0,
            label="2.3.3 with the thesis's ω_h = 0.48")
    ax.axhline(1.0, color="k", linewidth=0.6, linestyle=":")
    ax.axhspan(0.98, 1.02, color="k", alpha=0.06, linewidth=0)
    style_axes(ax, "time (s)", "velocity y (rad/s)")
    results["2.3.3"]["settling_time_s_thesis_omega_h_0.48"] = float(thesis_info.settling_time)
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Unit set-point steps on the nominal plant (3.1)-(3.2) with exact delays, "
            "K̂ = 20, T̂d = 0.2 s, ε = 10⁻³. 2.3.2 uses H = 1/(1 + s/0.5) (its T0 has no real "
            "zero); 2.3.3 uses H cancelling its real zero at −0.4132 (dashed: the thesis's "
            "ω_h = 0.48); the benchmark follows e^(−0.2s)/(Tr s + 1). The grey band is the ±2 % "
            "settling band."),
        data=DataTable.from_columns(columns),
        figure=fig,
        results={"setpoint": results},
        comparison=tuple(_settling_rows(ctx, float(thesis_info.settling_time))),
    )
