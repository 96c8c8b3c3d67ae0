"""Position control items (Figs. 3.11-3.14): shared plotting and the design comparison rows.

Not a registry entry: the modules ``fig_3_11`` ... ``fig_3_14`` call these helpers.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure

from .compare import (
    claim_row,
    fmt,
    format_poly,
    format_roots,
    poly_row,
    roots_json,
    tf_json,
    tf_polys,
)
from .context import POSITION_OMEGA_H, POSITION_P, TD_HAT, ThesisContext
from .plotting import new_figure, style_axes
from .result import ComparisonRow, DataTable, Item

__all__ = ["OUTPUTS", "position_figure", "position_columns", "position_item"]

OUTPUTS = ("position", "velocity", "torque")
UNITS = {"position": "position (rad)", "velocity": "velocity (rad/s)",
         "torque": "torque u (N·m)"}
#: |Cp(jω)| at this ω (rad/s) above this bound counts as a pole at s = 0.
PROBE_OMEGA = 1e-6
POLE_BOUND = 1e4


def position_figure(t: np.ndarray, curves: Mapping[str, tuple[np.ndarray, dict]],
                    title: str,
                    differences: Mapping[str, tuple[np.ndarray, dict]] | None = None) -> Figure:
    """Position, velocity and torque panels; ``curves`` maps a label to (y rows, line style).

    With ``differences`` (label to (rows, style), in the colours of ``curves``), a second row
    of panels shows them: the perturbed minus the nominal response, which the first row cannot
    resolve when the two coincide to the line width."""
    rows = 1 if differences is None else 2
    fig, axes = new_figure(rows, 3, width=11.0, height=3.8 if rows == 1 else 6.9)
    for k, (ax, name) in enumerate(zip(axes[0], OUTPUTS, strict=True)):
        for label, (y, style) in curves.items():
            ax.plot(t, np.asarray(y)[k], label=label, **style)
        if name == "position":
            ax.axhline(1.0, color="k", linewidth=0.6, linestyle=":")
        style_axes(ax, "time (s)" if rows == 1 else "", UNITS[name], legend=k == 0)
    for k, ax in enumerate(axes[1] if differences is not None else ()):
        for label, (y, style) in differences.items():
            ax.plot(t, np.asarray(y)[k], label=label, **style)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        style_axes(ax, "time (s)", f"Δ {UNITS[OUTPUTS[k]]}", legend=False)
    fig.suptitle(title, fontsize="medium")
    return fig


def position_columns(t: np.ndarray, curves: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """CSV columns: t, then <output>_<name> for each response."""
    out: dict[str, np.ndarray] = {"t": t}
    for name, y in curves.items():
        for k, output in enumerate(OUTPUTS):
            out[f"{output}_{name}"] = np.asarray(y)[k]
    return out


def _design_rows(ctx: ThesisContext, approach: str) -> list[ComparisonRow]:
    pd = ctx.position_designs[approach]
    p = POSITION_P[approach]
    a = ctx.designs["2.3.1"].a
    num, den = tf_polys(pd.C0p)
    poles = np.asarray(pd.poles)
    expected = np.sort_complex(np.array([-a, -a, -p, -p], dtype=complex))
    rows = []
    if approach == "direct":
        tp = np.asarray(pd.Tp_numerator, dtype=float)
        rows += [
            poly_row("§3.4 direct (p = 30): C0p numerator", "132s² + 2940s + 900",
                     ["132", "2940", "900"], num,
                     why=f"The 2.6.1 formula C0p = (s + a)²(2ps + p²)/(…) gives (s + 1)²(60s + "
                         f"900) = {format_poly(num)}; the printed polynomial is T_p's numerator "
                         f"(60s + 900)(2.2s + 1) = {format_poly(tp)} with 2940 misprinted for "
                         "2040."),
            poly_row("§3.4 direct (p = 30): C0p denominator", "s³ + 62s² + 889s − 180",
                     ["1", "62", "889", "−180"], den,
                     why="The 2.6.1 formula's denominator s³ + (2a + 2p)s² + (p² + a² − "
                         "2a²T̂d p)s − a²T̂d p² gives these coefficients."),
        ]
    else:
        rows += [
            poly_row("§3.4 indirect (p = 5): C0p numerator", "15s + 25", ["15", "25"], num,
                     why="(2p + p²T̂d)s + p² of 2.6.2 gives these coefficients."),
            poly_row("§3.4 indirect (p = 5): C0p denominator", "s − 5", ["1", "−5"], den,
                     why="s − p²T̂d of 2.6.2 gives these coefficients."),
        ]
    rows.append(claim_row(
        f"§2.6: nominal T_p poles, {approach} approach (−a double, −p double)",
        f"(s + {a:g})²(s + {p:g})²", format_roots(poles),
        poles.size == 4 and bool(np.allclose(np.sort_complex(poles), expected, atol=1e-6)),
        why="The closed position loop's poles are not those placed by the design."))
    cp0 = float(np.abs(pd.Cp.evaluate(1j * PROBE_OMEGA)))
    has_pole = cp0 > POLE_BOUND
    if approach == "direct":
        rows.append(claim_row(
            "§2.6.1: Cp has a pole at s = 0 (C0p(0) = −1/T̂d, (2.40))", "pole at s = 0",
            f"|Cp(j·10⁻⁶)| = {cp0:.3g}", has_pole,
            why="The interpolation condition (2.40) does not hold for this C0p."))
    else:
        rows.append(claim_row(
            "§2.6.2: the 2.3.1 structure gives Cp a pole at s = 0", "pole at s = 0",
            f"|Cp(j·10⁻⁶)| = {fmt(cp0, 4)} (finite)", has_pole,
            why=f"In the indirect structure (1 − P_p1 e^(−T̂d s))/s → 0 at s = 0 (P_p1(0) = 1, "
                f"P_p1'(0) = T̂d), so Cp(0) = C0p(0) = −1/T̂d = {fmt(-1 / TD_HAT)} is finite; "
                "tracking still works because the outer plant P_p1/s integrates."))
    return rows


def position_item(ctx: ThesisContext, approach: str, item_id: str, title: str) -> Item:
    """Figs. 3.11/3.12: the nominal position step of one approach, with its design rows."""
    t = ctx.position_time
    resp = ctx.position_nominal[approach]
    y = np.asarray(resp.y)
    info = ctx.unit_step_info(t, y[0])
    pd = ctx.position_designs[approach]
    fig = position_figure(t, {"nominal plant": (y, {"color": "tab:blue"})},
                          f"{approach} approach, p = {POSITION_P[approach]:g}, "
                          f"H = 1/(1 + s/{POSITION_OMEGA_H:g})")
    results = {approach: {
        "p": POSITION_P[approach],
        "C0p": tf_json(pd.C0p),
        "poles": roots_json(pd.poles),
        "settling_time_s": float(info.settling_time),
        "overshoot_pct": float(info.overshoot_pct),
        "peak_velocity": float(np.max(np.abs(y[1]))),
        "peak_torque": float(np.max(np.abs(y[2]))),
    }}
    num, den = tf_polys(pd.C0p)
    return Item(
        id=item_id, kind="figure", title=title,
        explanation=(
            f"Hierarchical control (Fig. 2.5): the velocity loop of 2.3.1 (a = 1) inside, the "
            f"{approach} Smith-predictor position controller outside with "
            f"C0p = ({format_poly(num)})/({format_poly(den)}); unit position step through "
            f"H = 1/(1 + s/{POSITION_OMEGA_H:g}), nominal plant with exact delays. 2 % settling "
            f"time {fmt(info.settling_time, 3)} s, overshoot {fmt(info.overshoot_pct, 3)} %."),
        data=DataTable.from_columns(position_columns(t, {"nominal": y})),
        figure=fig,
        results={"position": results},
        comparison=tuple(_design_rows(ctx, approach)),
    )


def perturbed_item(ctx: ThesisContext, item_id: str, title: str, arm_true, what: str,
                   key: str, claim: tuple[str, str], tolerance: float,
                   detail: str | None = None) -> Item:
    """Figs. 3.13/3.14: both approaches on a perturbed plant, against the nominal responses,
    and the differences perturbed − nominal in a second row of panels.

    The claim holds when every perturbed position response stays within ``tolerance`` of its
    nominal response (absolute, for a unit step) and settles within the horizon. ``what``
    labels the curves; ``detail`` (default ``what``) states the perturbation in the
    explanation.
    """
    t = ctx.position_time
    curves: dict[str, tuple[np.ndarray, dict]] = {}
    data: dict[str, np.ndarray] = {}
    results: dict[str, dict[str, float | None]] = {}
    colors = {"direct": "tab:blue", "indirect": "tab:red"}
    deviations = []
    differences: dict[str, tuple[np.ndarray, dict]] = {}
    for approach in POSITION_P:
        nominal = np.asarray(ctx.position_nominal[approach].y)
        y = np.asarray(ctx.position_response(approach, arm_true).y)
        info = ctx.unit_step_info(t, y[0])
        dev = float(np.max(np.abs(y[0] - nominal[0])))
        deviations.append((approach, dev, float(info.settling_time)))
        curves[f"{approach}, {what}"] = (y, {"color": colors[approach]})
        curves[f"{approach}, nominal"] = (nominal, {"color": colors[approach], "linestyle": ":",
                                                     "linewidth": 1.0})
        data[approach] = y
        differences[f"{approach}: {what} − nominal"] = (y - nominal, {"color": colors[approach]})
        results[approach] = {f"settling_time_s_{key}": float(info.settling_time),
                             f"max_position_deviation_{key}": dev}
    fig = position_figure(t, curves, f"{detail or what} (dotted: nominal plant)", differences)
    settled = all(np.isfinite(ts) and ts < t[-1] for _, _, ts in deviations)
    holds = settled and all(dev <= tolerance for _, dev, _ in deviations)
    row = claim_row(
        claim[0], claim[1],
        "; ".join(f"{a}: max |Δposition| = {fmt(d, 3)}, 2 % settling {fmt(ts, 3)} s"
                  for a, d, ts in deviations) + f" (criterion ≤ {tolerance:g} and settled)",
        holds,
        why=f"A position response under '{what}' departs from the nominal one by more than "
            f"{tolerance:g} or does not settle within {t[-1]:g} s.")
    return Item(
        id=item_id, kind="figure", title=title,
        explanation=(
            f"Both position controllers (designed for the nominal plant) on the true plant with "
            f"{detail or what}; dotted, the nominal responses of Figs. 3.11-3.12. Bottom row: "
            f"perturbed minus nominal response (largest position difference "
            f"{fmt(max(d for _, d, _ in deviations), 3)} rad)."),
        data=DataTable.from_columns(position_columns(t, data)),
        figure=fig,
        results={"position": results},
        comparison=(row,),
    )
