"""Beyond the thesis: tuned and robust designs (the two open ends of Ch. 4).

Left: the thesis's 2.3.3 (a = 1, e = 2, f = 3) next to :func:`smithpred.tune` over (a, e, f) of
the same family, constrained to the thesis's own VM (0.599), DM >= 0.2 s and exact stability of
all 256 corners of the ±20 % box; unit load-step responses. Right: the robust Q design
(:func:`smithpred.design.robust_internal_model_design`, W from :func:`smithpred.uncertainty_weight`
of the one-at-a-time ±20 % family, Wp = 0.33/s) next to the thesis's designs: max_ω |Δm T0| over
that family and the largest uniform uncertainty level (:func:`smithpred.stability_level`).
``--quick`` runs the tuner with a smaller budget (20 evaluations instead of 72) and leaves the
levels out (they take a bisection of exact verdicts per design).
"""

from __future__ import annotations

import numpy as np

from .. import analysis, design
from ..lti import tf
from ..simulate import iae, step_info
from ..tune import tune
from .compare import claim_row, fmt
from .context import ThesisContext
from .plotting import new_figure, style_axes
from .result import DataTable, Item

ID = "beyond-tune"
KIND = "figure"
TITLE = "Beyond the thesis: tuned and robust designs"

HORIZON = 30.0
BOUNDS = {"a": (0.5, 3.0), "e": (0.2, 6.0), "f": (0.5, 10.0)}


def _summary(ctx: ThesisContext, controller, t: np.ndarray) -> dict:
    loop = design.velocity_loop(ctx.arm, controller)
    y = np.asarray(ctx.step(loop, t, input="d").y)[0]
    m = analysis.margins(analysis.loop_gain(ctx.arm, controller))
    yr = np.asarray(ctx.step(loop, t, input="r").y)[0]
    return {"y": y, "iae": float(iae(t, y)), "vm": m.vector_margin, "dm": m.delay_margin_s,
            "pm": m.phase_margin_deg, "settling": step_info(t, yr, steady_state=1.0).settling_time}


def build(ctx: ThesisContext) -> Item:
    """The tuned 2.3.3-family design and the robust Q design against the thesis's designs."""
    quick = ctx.settings.quick
    t = ctx.settings.time(HORIZON)
    arm = ctx.arm
    box = analysis.corners(arm, 0.2)
    single = analysis.one_at_a_time(arm, 0.2)
    r = tune(arm, "constant_sinusoid", fixed={"omega_d": 1.5}, bounds=BOUNDS,
             constraints={"vector_margin": 0.599, "delay_margin_s": 0.2, "robust": True},
             family=box, maxiter=0 if quick else 2, popsize=2 if quick else 4)
    base = _summary(ctx, ctx.controllers["2.3.3"], t)
    tuned = _summary(ctx, r.controller, t)
    W = analysis.uncertainty_weight(arm, single, order=6)
    d = design.robust_internal_model_design(0.2, 2.0, 1, [(1.5, 1)], weight=W,
                                            performance_weight=tf([0.33], [1, 0]), order=7)
    controllers = {"2.3.2": ctx.controllers["2.3.2"], "2.3.3": ctx.controllers["2.3.3"],
                   "robust Q": ctx.smith(d)}
    robust = {}
    for name, c in controllers.items():
        rs = analysis.robust_stability(c, arm, single, curves=False)
        lvl = None if quick else analysis.stability_level(c, arm, tol=0.02)
        robust[name] = {"peak": float(np.max(rs.peak)),
                        "level_exact": None if lvl is None else lvl.exact,
                        "level_small_gain": None if lvl is None else lvl.small_gain,
                        "iae": _summary(ctx, c, t)["iae"] if name == "robust Q" else None}
    robust["robust Q"]["gamma"] = d.coefficients["gamma"]
    fig, axes = new_figure(1, 2, width=11.0, height=4.2)
    ax = axes[0, 0]
    ax.plot(t, base["y"], "--", label=f"thesis 2.3.3: IAE {fmt(base['iae'], 3)}")
    ax.plot(t, tuned["y"], label=f"tuned (a = {fmt(r.parameters['a'], 3)}, e = "
            f"{fmt(r.parameters['e'], 3)}, f = {fmt(r.parameters['f'], 3)}): IAE "
            f"{fmt(tuned['iae'], 3)}")
    style_axes(ax, "time (s)", "y, unit load step (rad/s)")
    ax = axes[0, 1]
    names = list(robust)
    ax.bar(np.arange(3) - (0.0 if quick else 0.2), [robust[n]["peak"] for n in names], 0.4,
           label="max |Δm T0|, ±20 % one at a time")
    if not quick:
        ax.bar(np.arange(3) + 0.2, [robust[n]["level_exact"] for n in names], 0.4,
               label="largest uniform level, exactly stable")
    ax.set_xticks(np.arange(3), names)
    ax.set_ylim(0.0, 1.2)
    style_axes(ax, "", "", legend=False)
    ax.legend(fontsize=9, loc="upper center", ncol=1, framealpha=0.85)
    gain = 1 - tuned["iae"] / base["iae"]
    rows = [
        claim_row("Ch. 4: optimising the parameters for other measures is possible (tuned "
                  "2.3.3 family, same VM, DM ≥ 0.2 s, 256 corners stable)",
                  "possible (not done)",
                  f"load IAE {fmt(tuned['iae'], 4)} vs {fmt(base['iae'], 4)} "
                  f"({fmt(100 * gain, 3)} % lower); VM {fmt(tuned['vm'], 4)}, DM "
                  f"{fmt(tuned['dm'], 3)} s; {r.evaluations} evaluations",
                  gain > 0 and all(c.met for c in r.constraints),
                  why="The tuned design is not better than the thesis's."),
        claim_row("Ch. 4: with a bound on Δm, H∞ techniques can modify C0 (robust Q vs "
                  "2.3.3)", "possible (not done)",
                  f"max |Δm T0| {fmt(robust['robust Q']['peak'], 3)} vs "
                  f"{fmt(robust['2.3.3']['peak'], 3)}" + ("" if quick else
                  f"; uniform level {fmt(robust['robust Q']['level_exact'], 3)} vs "
                  f"{fmt(robust['2.3.3']['level_exact'], 3)}"),
                  robust["robust Q"]["peak"] < robust["2.3.3"]["peak"],
                  why="The robust design does not lower max |Δm T0|."),
    ]
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Left: unit load-step responses (nominal plant, exact delays) of the thesis's 2.3.3 "
            "and of sp.tune's design of the same family under the thesis's VM, DM ≥ 0.2 s and "
            "exact stability of the 256 corners of ±20 % (settling times of a setpoint step "
            f"without filter: {fmt(base['settling'], 3)} s and {fmt(tuned['settling'], 3)} s). "
            "Right: max_ω |Δm T0| over the one-at-a-time ±20 % family and the largest uniform "
            "level ρ (every parameter ±ρ alone) with every member exactly stable (full run "
            "only), for 2.3.2, 2.3.3 and the convex robust Q design (γ = max |W T0| = "
            f"{fmt(robust['robust Q']['gamma'], 3)} with the rational bound W)."),
        data=DataTable.from_columns({"t": t, "y_2_3_3": base["y"], "y_tuned": tuned["y"]}),
        figure=fig,
        results={"tuned": {"parameters": dict(r.parameters), "iae": tuned["iae"],
                           "iae_thesis": base["iae"], "vector_margin": tuned["vm"],
                           "delay_margin_s": tuned["dm"], "phase_margin_deg": tuned["pm"],
                           "settling_s": tuned["settling"], "settling_thesis_s": base["settling"],
                           "evaluations": r.evaluations},
                 "robust": robust},
        comparison=tuple(rows),
    )
