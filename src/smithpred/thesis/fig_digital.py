"""Beyond the thesis: the digital implementation of 2.3.3 (sampled Smith predictor).

The controller of 2.3.3 (Section 3.1, with H) is discretised at Ts = 1 ... 20 ms
(:func:`smithpred.discretise`: FIR window, C0 re-solved in discrete time, δ-operator sections)
and closed around the continuous thesis plant with its exact delay through a ZOH
(:func:`smithpred.sampled_loop`). Checked: at 1 ms the sampled step response stays within 2e-3
of the continuous one and the VM within 5 % of the continuous VM; reported: the largest Ts of
the sweep up to which the loop is stable with VM >= 0.5.
"""

from __future__ import annotations

import numpy as np

from .. import digital
from .compare import claim_row, fmt
from .context import ThesisContext
from .plotting import COLORS, new_figure, style_axes, thin
from .result import DataTable, Item

ID = "fig-digital"
KIND = "figure"
TITLE = "Beyond the thesis: digital implementation of 2.3.3 (sampled-data loop, Ts = 1-20 ms)"

STEP_TS = (0.001, 0.005, 0.01, 0.02)
SWEEP_TS = tuple(np.arange(1, 21) * 1e-3)
VM_MIN = 0.5


def build(ctx: ThesisContext) -> Item:
    """Sampled step responses and the margins against Ts."""
    cv, H = ctx.controllers["2.3.3"], ctx.reference_filter("2.3.3")
    cont = ctx.setpoint["2.3.3"]
    t, yc = cont.t, np.asarray(cont.y[0])
    points = digital.sample_time_sweep(ctx.arm, cv, SWEEP_TS, H=H)
    by_ts = {round(p.Ts, 9): p for p in points}
    cm = ctx.margins["2.3.3"]
    fig, axes = new_figure(2, 2, height=7.0)
    ax = axes[0, 0]
    ax.plot(t, yc, color="black", linewidth=1.6, label="continuous (exact delay)")
    columns: dict[str, np.ndarray] = {"t": t, "y_continuous": yc}
    dev = {}
    for ts, color in zip(STEP_TS, ("tab:red", "tab:orange", "tab:green", "tab:blue"),
                         strict=True):
        p = by_ts[round(ts, 9)]
        label = f"Ts = {ts * 1e3:g} ms"
        if p.stable:
            loop = digital.sampled_loop(ctx.arm, digital.discretise(cv, ts, H=H))
            y = np.asarray(loop.simulate(t, r=1.0).output("y"))
            dev[ts] = float(np.max(np.abs(y - yc)))
            columns[f"y_Ts_{ts * 1e3:g}ms"] = y
            ax.plot(t, y, color=color, linewidth=0.9, linestyle="--", label=label)
            axes[0, 1].semilogy(t[thin(t.size)], np.maximum(np.abs(y - yc), 1e-12)[thin(t.size)],
                                color=color, label=label)
        else:
            dev[ts] = float("inf")
            ax.plot([], [], color=color, linestyle="--", label=f"{label}: unstable")
    style_axes(ax, "time (s)", "velocity y (rad/s)")
    style_axes(axes[0, 1], "time (s)", "|y_sampled − y_continuous|")
    ms = np.array([p.Ts * 1e3 for p in points])  # unstable points are NaN: lines break there
    bad = np.array([p.Ts * 1e3 for p in points if not p.stable])
    ax = axes[1, 0]
    ax.plot(ms, [_m(p, "vector_margin") for p in points], "o-", color=COLORS["2.3.3"],
            label="VM")
    ax.plot(ms, [_m(p, "gain_margin_upper") for p in points], "s-", color="tab:blue",
            label="GM (upper)")
    ax.axhline(VM_MIN, color="gray", linestyle=":", linewidth=1.0, label=f"VM = {VM_MIN}")
    if bad.size:
        ax.plot(bad, np.zeros(bad.size), "kx", label="unstable")
    style_axes(ax, "sample time Ts (ms)", "margin")
    ax = axes[1, 1]
    ax.plot(ms, [_m(p, "phase_margin_deg") for p in points], "o-", color="tab:purple",
            label="PM (deg)")
    ax.plot(ms, [_m(p, "delay_margin_s") * 100 for p in points], "s-", color="tab:brown",
            label="DM (s) × 100")
    style_axes(ax, "sample time Ts (ms)", "PM (deg), DM (s) × 100")
    ts_max = digital.largest_sample_time(points, VM_MIN)
    table = DataTable.from_columns({
        "Ts_ms": [p.Ts * 1e3 for p in points],
        "stable": ["yes" if p.stable else "no" for p in points],
        "spectral_radius": [p.spectral_radius for p in points],
        "GM_upper": [_m(p, "gain_margin_upper") for p in points],
        "PM_deg": [_m(p, "phase_margin_deg") for p in points],
        "DM_s": [_m(p, "delay_margin_s") for p in points],
        "VM": [_m(p, "vector_margin") for p in points],
    })
    p1 = by_ts[0.001]
    rows = (
        claim_row("Beyond the thesis: sampled at Ts = 1 ms, the unit step stays close to the "
                  "continuous one", "max |Δy| < 2e-3 (issue target)", fmt(dev[0.001], 2),
                  dev[0.001] < 2e-3, why="The sampled controller deviates from the continuous "
                  "design by more than the target at 1 ms."),
        claim_row("Beyond the thesis: sampled VM at Ts = 1 ms within 5 % of the continuous VM",
                  f"VM = {fmt(cm.vector_margin, 3)} (continuous)",
                  fmt(p1.margins.vector_margin, 4) if p1.margins else "unstable",
                  p1.margins is not None
                  and abs(p1.margins.vector_margin / cm.vector_margin - 1) < 0.05,
                  why="Sampling at 1 ms costs more than 5 % of the vector margin."),
    )
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "The 2.3.3 controller (with H) sampled at Ts and closed around the continuous "
            "thesis plant with its exact delay through a zero-order hold; the moving integral "
            "is an exact FIR window, C0 is re-solved in discrete time so the poles at z = 1 "
            "and e^(±j1.5Ts) are exact, and R̂ε^(-1) (Tustin) and H are δ-operator sections. "
            "Top: unit-step velocity against the continuous exact-delay response and the "
            "deviation. Bottom: margins of the sampled loop gain on the unit circle against "
            f"Ts (exact spectral-radius verdict; x = unstable). The loop keeps VM >= {VM_MIN} "
            f"up to Ts = {ts_max * 1e3:g} ms on this 1 ms grid; beyond, the lightly damped "
            "modes (95-125 rad/s) approach the Nyquist frequency π/Ts and the inverse filter "
            "R̂ε^(-1) can no longer cancel them."),
        data=DataTable.from_columns(columns),
        figure=fig,
        table=table,
        results={"digital": {
            "step_deviation": {f"{ts * 1e3:g}ms": (v if np.isfinite(v) else None)
                               for ts, v in dev.items()},
            "largest_Ts_with_VM_0.5_s": ts_max,
            "continuous_VM": cm.vector_margin,
            "sweep": [{"Ts": p.Ts, "stable": p.stable, "spectral_radius": p.spectral_radius,
                       **{k: _json(_m(p, key)) for k, key in (
                           ("VM", "vector_margin"), ("PM_deg", "phase_margin_deg"),
                           ("GM_upper", "gain_margin_upper"), ("DM_s", "delay_margin_s"))}}
                      for p in points],
        }},
        comparison=rows,
    )


def _m(p, key: str) -> float:
    value = getattr(p.margins, key) if p.margins is not None else None
    return float("nan") if value is None else float(value)


def _json(x: float) -> float | None:
    return x if np.isfinite(x) else None
