"""Fig. 3.8: set-point responses of 2.3.3 and of the controller re-tuned from Fig. 3.7.

Thesis (Section 3.3): "if the ratio K/K̂ is decreased to 0.7 (i.e. K̂ is chosen as 28.5) and the
difference Td − T̂d is decreased to −0.08 (i.e. T̂d is chosen as 0.28), vector margin becomes
0.794. That also leads to increase in the other stability margins." and (Figs. 3.8-3.9) "better
stability margins are obtained with the expense of slight performance loss".

What is computed (results ``vm_map.retuned``): the controller actually re-tuned to K̂ = 28.5,
T̂d = 0.28 on the nominal plant. Its C0 is redesigned for T̂d = 0.28, since the interpolation
conditions (2.16), (2.23) contain T̂d: keeping the T̂d = 0.2 C0 would break the internal model
(1 + C0(0)·T̂d = 1 − 0.28/0.2 ≠ 0, so Cv would lose its pole at 0). The VM of the map point
(0.7943, Fig. 3.7) is not the VM of the re-tuned loop: the map point's loop gain is
0.7·C0 e^(−0.12s)/(s + C0(1 − e^(−0.2s))), the re-tuned one 0.702·C0' e^(−0.2s)/(s + C0'(1 −
e^(−0.28s))) — the same ratio and mismatch, but a longer absolute delay and a different C0.
"""

from __future__ import annotations

import numpy as np

from .compare import claim_row, fmt, number_row
from .context import LABELS, RETUNED_K_HAT, RETUNED_TD_HAT, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-3.8"
KIND = "figure"
TITLE = "Fig. 3.8: Step responses, 2.3.3 and the re-tuned controller (K̂ = 28.5, T̂d = 0.28)"


def build(ctx: ThesisContext) -> Item:
    """Set-point responses and torques, nominal vs re-tuned; the re-tuning's margins."""
    t = ctx.setpoint_time
    nominal = np.asarray(ctx.setpoint["2.3.3"].y)
    retuned = np.asarray(ctx.retuned_setpoint.y)
    info_n = ctx.setpoint_info["2.3.3"]
    info_r = ctx.unit_step_info(t, retuned[0])
    fig, axes = new_figure(1, 2, width=11.0)
    for k, (ax, label) in enumerate(zip(axes[0], ("velocity y (rad/s)", "torque demand u (N·m)"),
                                        strict=True)):
        ax.plot(t, nominal[k], color=COLORS["2.3.3"],
                label=f"{LABELS['2.3.3']}, ω_h = {fmt(ctx.omega_h['2.3.3'])}")
        ax.plot(t, retuned[k], color=COLORS["retuned"],
                label=f"{LABELS['retuned']}, ω_h = {fmt(ctx.retuned_omega_h)}")
        style_axes(ax, "time (s)", label, legend=k == 0)
    m0, m1, mk = ctx.margins["2.3.3"], ctx.retuned_margins, ctx.retuned_kept_C0_margins
    pairs = {"GM upper": (m0.gain_margin_upper, m1.gain_margin_upper),
             "PM (deg)": (m0.phase_margin_deg, m1.phase_margin_deg),
             "DM (s)": (m0.delay_margin_s, m1.delay_margin_s),
             "VM": (m0.vector_margin, m1.vector_margin)}
    increased = all(b > a for a, b in pairs.values())
    why_vm = ("The map point's loop gain is 0.7·C0 e^(−0.12s)/(s + C0(1 − e^(−0.2s))) while the "
              "re-tuned controller on the nominal plant gives 0.702·C0' e^(−0.2s)/(s + C0'(1 − "
              "e^(−0.28s))): the same K/K̂ and Td − T̂d but a longer absolute delay (and C0' "
              "redesigned for T̂d = 0.28), so the VMs differ; 0.794 is the map value (Fig. 3.7).")
    rows = (
        number_row("§3.3: VM of the controller re-tuned to K̂ = 28.5, T̂d = 0.28 (C0 redesigned "
                   "for T̂d = 0.28), nominal plant", "0.794", float(m1.vector_margin), digits=3,
                   why=why_vm),
        number_row("§3.3: the same re-tuning keeping the C0 designed for T̂d = 0.2", "0.794",
                   float(mk.vector_margin), digits=3,
                   why=why_vm.replace(" (and C0' redesigned for T̂d = 0.28)", "")
                   + " Keeping C0 also breaks the type-1 condition 1 + C0(0)T̂d = 0."),
        claim_row("§3.3: the re-tuning 'also leads to increase in the other stability margins'",
                  "all margins increase",
                  "; ".join(f"{k}: {fmt(float(a), 3)} → {fmt(float(b), 3)}"
                            for k, (a, b) in pairs.items()),
                  increased,
                  why="Not every margin of the re-tuned loop is larger than the original's."),
        claim_row("§3.3/Fig. 3.8: better margins at the expense of slight performance loss "
                  "(set-point)", "slower, slightly",
                  f"2 % settling {fmt(float(info_n.settling_time), 3)} s → "
                  f"{fmt(float(info_r.settling_time), 3)} s "
                  f"({100 * (info_r.settling_time / info_n.settling_time - 1):+.0f} %)",
                  float(info_r.settling_time) >= float(info_n.settling_time),
                  why="The re-tuned loop settles faster than the original, so there is no "
                      "set-point performance loss.",
                  note="Criterion: a loss exists (slower settling); whether its size is "
                       "'slight' is left to the reader."),
    )
    results = {"vm_map": {"retuned": {
        "vector_margin": float(m1.vector_margin),
        "K_hat": RETUNED_K_HAT,
        "Td_hat": RETUNED_TD_HAT,
        "C0_redesigned": True,
        "C0_redesigned_note": "C0 is redesigned for T̂d = 0.28 (its interpolation conditions "
                              "contain T̂d); vector_margin_C0_kept keeps the T̂d = 0.2 C0.",
        "vector_margin_C0_kept": float(mk.vector_margin),
        "gain_margin_upper": m1.gain_margin_upper,
        "phase_margin_deg": m1.phase_margin_deg,
        "delay_margin_s": float(m1.delay_margin_s),
        "settling_time_s": float(info_r.settling_time),
        "omega_h": ctx.retuned_omega_h,
    }}}
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Set-point steps (left) and torques (right) of the nominal 2.3.3 controller and of "
            "the controller re-tuned as Section 3.3 proposes, K̂ = 28.5 and T̂d = 0.28 s with C0 "
            "redesigned for the new T̂d (same a, e, f, ω_d), each with H cancelling its own real "
            "zero, both on the nominal plant."),
        data=DataTable.from_columns({"t": t, "y_2.3.3": nominal[0], "u_2.3.3": nominal[1],
                                     "y_retuned": retuned[0], "u_retuned": retuned[1]}),
        figure=fig,
        results=results,
        comparison=rows,
    )
