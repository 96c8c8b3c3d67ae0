"""Fig. 2.4: unit step response of P = 1/(s(s + 1)) with C = 5 behind H = 1/(1 + s/ω_h).

Thesis claims (Section 2.5): the overshoot is largest without the filter (ω_h = ∞), there is no
overshoot for ω_h = 0.5 rad/s, and the response is fastest without the filter.

Closed form: without H the loop is 5/(s² + s + 5) (ζ = 1/(2√5) ≈ 0.224, overshoot
exp(−πζ/√(1 − ζ²)) ≈ 48.6 %); with ω_h = 0.5 the real filter pole −0.5 has the same real part as
the complex pair −0.5 ± 2.18j, so the response is 1 − e^(−t/2)(A + B cos + C sin) and stays below 1.
"""

from __future__ import annotations

import numpy as np

from .. import design
from ..lti import feedback, series, tf
from .compare import claim_row, fmt
from .context import ThesisContext
from .plotting import new_figure, style_axes
from .result import DataTable, Item

ID = "fig-2.4"
KIND = "figure"
TITLE = "Fig. 2.4: Unit step response of a closed loop system for different cut-off frequencies"

#: Cut-off frequencies (rad/s); None is "no filter" (ω_h = ∞).
OMEGA_H = (None, 5.0, 2.0, 1.0, 0.5)
HORIZON = 15.0


def _label(wh: float | None) -> str:
    return "no filter (ω_h = ∞)" if wh is None else f"ω_h = {fmt(wh)} rad/s"


def build(ctx: ThesisContext) -> Item:
    """Step responses of H·T for the cut-off frequencies :data:`OMEGA_H`."""
    loop = feedback(series(tf([5.0], [1.0]), tf([1.0], [1.0, 1.0, 0.0])))
    t = ctx.settings.time(HORIZON)
    fig, axes = new_figure()
    ax = axes[0, 0]
    columns: dict[str, np.ndarray] = {"t": t}
    infos = []
    for wh in OMEGA_H:
        sys = loop if wh is None else series(design.reference_filter(wh), loop)
        y = np.asarray(ctx.step(sys, t).y).ravel()
        infos.append(ctx.unit_step_info(t, y))
        columns["y_no_filter" if wh is None else f"y_omega_h_{wh:g}"] = y
        ax.plot(t, y, label=_label(wh))
    ax.axhline(1.0, color="k", linewidth=0.6, linestyle=":")
    ax.set_title("P = 1/(s(s + 1)), C = 5, H = 1/(1 + s/ω_h)")
    style_axes(ax, "time (s)", "output y")
    overshoot = [float(i.overshoot_pct) for i in infos]
    rise = [float(i.rise_time) for i in infos]
    k05 = OMEGA_H.index(0.5)
    rows = (
        claim_row("§2.5/Fig. 2.4: overshoot is largest without the filter",
                  "maximum for ω_h = ∞",
                  ", ".join(f"{_label(w)}: {fmt(o, 3)} %" for w, o in zip(OMEGA_H, overshoot,
                                                                           strict=True)),
                  overshoot[0] == max(overshoot),
                  why="A filtered response overshoots more than the unfiltered one."),
        claim_row("§2.5/Fig. 2.4: no overshoot for ω_h = 0.5 rad/s", "no overshoot",
                  f"overshoot {fmt(overshoot[k05], 3)} %", overshoot[k05] <= 0.05,
                  why="The ω_h = 0.5 response exceeds its final value."),
        claim_row("§2.5/Fig. 2.4: fastest response without the filter",
                  "fastest for ω_h = ∞",
                  f"10–90 % rise time {fmt(rise[0], 3)} s (no filter) vs "
                  f"{fmt(min(rise[1:]), 3)} s (fastest filtered)",
                  rise[0] == min(rise),
                  why="A filtered response rises faster than the unfiltered one."),
    )
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "The illustrative loop of Section 2.5: P = 1/(s(s + 1)) in unity feedback with C = 5 "
            "(closed loop 5/(s² + s + 5), ζ ≈ 0.22), preceded by the reference filter "
            "H = 1/(1 + s/ω_h). Lowering ω_h trades overshoot for speed; H leaves the feedback "
            "loop (and so disturbance rejection and margins) unchanged."),
        data=DataTable.from_columns(columns),
        figure=fig,
        results={"reference_filter_example": {
            "omega_h": [None if w is None else w for w in OMEGA_H],
            "overshoot_pct": overshoot,
            "rise_time_s": rise,
        }},
        comparison=rows,
    )
