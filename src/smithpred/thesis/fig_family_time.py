"""Beyond the thesis: set-point responses over the whole ±20 % plant family (time domain).

The thesis judges robustness in the time domain by one or two perturbed responses (Td + 20 %,
Fig. 3.13; the flexible modes ± 20 %, Fig. 3.14, both for the position loops). Here every
velocity design 2.3.1-2.3.4 is simulated, exactly, over a Monte-Carlo family of plants with all
8 parameters of (3.1)-(3.2) uniform in ±20 % (:func:`smithpred.family_step_responses`), and the
spread of settling time, overshoot and peak torque is given as percentiles. Checked: every
member settles within the horizon (robust stability seen in the time domain, 3.3).
"""

from __future__ import annotations

import numpy as np

from ..analysis import family_step_responses, monte_carlo
from .compare import claim_row, fmt
from .context import DESIGN_IDS, LABELS, SETPOINT_HORIZON, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-family-time"
KIND = "figure"
TITLE = ("Beyond the thesis: set-point responses of the velocity designs over the ±20 % "
         "plant family")

REL = 0.2
SEED = 0
PERCENTILES = (5.0, 50.0, 95.0)


def members(ctx: ThesisContext) -> int:
    """Monte-Carlo family size (smaller with ``--quick``)."""
    return 40 if ctx.settings.quick else 150


def build(ctx: ThesisContext) -> Item:
    """Family step responses of r for each velocity design, with its reference filter."""
    t = ctx.settings.time(SETPOINT_HORIZON)
    n = members(ctx)
    family = monte_carlo(ctx.arm, REL, n=n, seed=SEED)
    fig, axes = new_figure(1, 2, width=11.0, height=4.4)
    band, hist = axes[0, 0], axes[0, 1]
    rows: dict[str, list] = {"design": [], "quantity": []}
    for q in PERCENTILES:
        rows[f"p{q:g}"] = []
    rows["nominal"] = []
    results, unsettled, settling = {}, {}, {}
    for i in DESIGN_IDS:
        fam = family_step_responses(ctx.controllers[i], family, t, H=ctx.reference_filter(i),
                                    tol=ctx.settings.sim_tol)
        info = fam.step_info(steady_state=1.0)
        p = fam.percentiles(PERCENTILES, steady_state=1.0)
        y = fam.output("y")
        lo, mid, hi = np.percentile(y, [PERCENTILES[0], 50.0, PERCENTILES[-1]], axis=0)
        band.fill_between(t, lo, hi, color=COLORS[i], alpha=0.25, lw=0)
        band.plot(t, mid, color=COLORS[i], lw=1.2, label=f"{i}: median, 5-95 %")
        band.plot(t, ctx.setpoint[i].y[0], color=COLORS[i], lw=0.8, ls="--")
        settling[i] = info.settling_time[np.isfinite(info.settling_time)]
        nominal = ctx.setpoint_info[i]
        peak_u = float(np.max(np.abs(ctx.setpoint[i].y[1])))
        for key, label, nom in (("settling_time", "2 % settling time (s)", nominal.settling_time),
                                ("overshoot_pct", "overshoot (%)", nominal.overshoot_pct),
                                ("peak_torque", "peak torque max|u|", peak_u)):
            rows["design"].append(i)
            rows["quantity"].append(label)
            for q, v in zip(PERCENTILES, getattr(p, key), strict=True):
                rows[f"p{q:g}"].append(float(v))
            rows["nominal"].append(float(nom))
        unsettled[i] = int(np.sum(~np.isfinite(info.settling_time)))
        results[i] = {"members": n, "unsettled": unsettled[i],
                      **{k: [float(v) for v in vals] for k, vals in p.as_dict().items()}}
    every = np.concatenate(list(settling.values()))
    bins = np.linspace(np.floor(every.min()), np.ceil(every.max()), 61)
    for i, values in settling.items():
        hist.hist(values, bins=bins, histtype="step", color=COLORS[i], lw=1.4, label=LABELS[i])
    style_axes(band, "time (s)", "velocity y (rad/s)")
    band.set_title("dashed: nominal plant")
    style_axes(hist, "2 % settling time (s)", f"plants (of {n})")
    ok = all(v == 0 for v in unsettled.values())
    row = claim_row(
        "§3.3: the designs stay robustly stable for ±20 % parameter variations",
        "stable (frequency domain, Fig. 3.10)",
        f"every one of {n} Monte-Carlo plants settles within {SETPOINT_HORIZON:g} s for every "
        "design; median settling times " + ", ".join(
            f"{i}: {fmt(results[i]['settling_time'][1], 3)} s" for i in DESIGN_IDS),
        ok,
        why="Some members do not settle within the horizon: " + ", ".join(
            f"{i}: {k}" for i, k in unsettled.items() if k) + ".")
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            f"Unit set-point steps of the velocity loops (Fig. 2.2, each design with its reference "
            f"filter) for {n} plants with all 8 parameters of (3.1)-(3.2) uniform in ±20 % "
            f"(seed {SEED}), every delay exact; controllers unchanged (K̂ = 20, T̂d = 0.2). Left: "
            "median and 5-95 % band of y over the family, the nominal response dashed; right: "
            "histograms of the 2 % settling time. The table gives the 5th/50th/95th "
            "percentiles of settling time, overshoot and peak torque next to the nominal "
            "values. The thesis shows single perturbed curves (Figs. 3.13-3.14, position loops)."),
        figure=fig,
        table=DataTable.from_columns(rows),
        results={"time_family": {"rel": REL, "seed": SEED, "percentiles": list(PERCENTILES),
                                 "designs": results}},
        comparison=(row,),
    )
