"""Beyond the thesis: from data to controller — identify the arm, design on the fit, verify.

The thesis designs from a known model (3.1)-(3.2). Here the thesis arm is only *measured*:
60 s of a Schroeder multisine (lines in 5-250 rad/s, sampled at 2 ms) drives the exact-delay
simulator, white noise is added at a signal-to-noise ratio of 20 dB, the periodic nonparametric
estimate and the exact-delay fit (:func:`smithpred.identify_frequency_response`) give the arm
with 95 % intervals, the 2.3.3 design of Section 3.1 (a = 1, e = 2, f = 3, ω_d = 1.5) is solved
for the identified T̂d and built with the identified K̂ and R̂0, and that controller is verified
on the true arm: exact stability, margins (3.3), and the robust-stability test (3.6) with the
fit's weight W, ``max |W T0| < 1`` over the measured band.
"""

from __future__ import annotations

import numpy as np

from .. import analysis, design
from ..identify import frequency_response_from_data, identify_frequency_response, multisine
from ..simulate import simulate
from .compare import claim_row, fmt
from .context import DESIGN_PARAMETERS, EPS, ThesisContext
from .plotting import COLORS, new_figure, style_axes
from .result import DataTable, Item

ID = "fig-identify"
KIND = "figure"
TITLE = "Beyond the thesis: from data to controller (identified arm, 2.3.3 designed on it)"

BAND = (5.0, 250.0)
DURATION = 60.0
TS = 0.002
SNR_DB = 20.0
SEED = 2013
GOALS = {"K": 0.02, "Td": 0.02, "omega": 0.01, "zeta": 0.20}


def _goal(name: str) -> float:
    kind = "zeta" if name.startswith("zeta") else "omega" if name.startswith("omega") else name
    return GOALS[kind]


def build(ctx: ThesisContext) -> Item:
    """Identify, design, verify (module docstring)."""
    arm = ctx.arm
    ms = multisine(*BAND, DURATION, TS, seed=SEED)
    y = np.asarray(simulate(arm.transfer_function(), ms.t, ms, max_step=TS / 8).y)
    rng = np.random.default_rng(SEED)
    y = y + np.sqrt(np.mean(y**2)) / 10 ** (SNR_DB / 20) * rng.standard_normal(y.size)
    frd = frequency_response_from_data(ms.t, ms.u, y, periods=ms.periods)
    fit = identify_frequency_response(frd.omega, frd.response, n_modes=1,
                                      weights=1.0 / frd.std, seed=SEED, starts=4)
    est = fit.arm
    d = design.constant_sinusoid_rejection(**DESIGN_PARAMETERS["2.3.3"], Td_hat=est.Td)
    cv = design.SmithPredictor(d, K_hat=est.K, modes_hat=est, eps=EPS)
    on_true = analysis.margins(analysis.loop_gain(arm, cv))
    nominal = analysis.margins(ctx.loop_gains["2.3.3"])
    w = frd.omega
    T0 = analysis.complementary_sensitivity(est, cv).frequency_response(w)
    Wm = np.abs(fit.uncertainty_weight(1j * w))
    P_true = arm.transfer_function().frequency_response(w)
    P_fit = est.transfer_function().frequency_response(w)
    rel = np.abs(P_true / P_fit - 1.0)
    peak = float(np.max(Wm * np.abs(T0)))

    truth, got, ci = arm.parameters(), est.parameters(), fit.ci(0.95)
    errors = {n: got[n] / v - 1.0 for n, v in truth.items()}
    within = all(abs(errors[n]) <= _goal(n) for n in truth)
    covered = sum(ci[n].contains(v) for n, v in truth.items())

    fig, axes = new_figure(1, 2, width=10.0)
    ax = axes[0, 0]
    ax.loglog(w, np.abs(frd.response), ".", ms=3, color="tab:gray", label="measured (20 dB)")
    ax.loglog(w, np.abs(P_fit), color=COLORS["2.3.3"], label="identified")
    ax.loglog(w, np.abs(P_true), "--", color="black", linewidth=0.8, label="true (3.1)-(3.2)")
    style_axes(ax, "ω (rad/s)", "|P(jω)|")
    ax = axes[0, 1]
    ax.loglog(w, rel, color="black", linewidth=0.8, label="|P_true/P_fit − 1|")
    ax.loglog(w, Wm, color="tab:orange", label="|W| (fit's weight)")
    ax.loglog(w, 1.0 / np.abs(T0), color="tab:blue", label="1/|T0| (2.3.3 on the fit)")
    style_axes(ax, "ω (rad/s)", "relative error")

    names = list(truth)
    row_goals = claim_row(
        "Beyond the thesis: identification of (3.1)-(3.2) from 60 s of multisine at SNR 20 dB "
        "(goals: K, Td ±2 %, frequencies ±1 %, dampings ±20 %)",
        "— (the thesis assumes the model known)",
        ", ".join(f"{n} {100 * errors[n]:+.2f} %" for n in names)
        + f"; {covered}/{len(names)} true values inside the 95 % intervals",
        within, why="An identified parameter misses its accuracy goal on this record.")
    row_verify = claim_row(
        "Beyond the thesis: 2.3.3 designed on the identified arm, verified on the true arm",
        "— (designs use the true model)",
        f"stable (exact) {on_true.stable}; PM {fmt(on_true.phase_margin_deg, 4)}° "
        f"(nominal design {fmt(nominal.phase_margin_deg, 4)}°), DM "
        f"{fmt(on_true.delay_margin_s, 3)} s ({fmt(nominal.delay_margin_s, 3)} s), VM "
        f"{fmt(on_true.vector_margin, 3)} ({fmt(nominal.vector_margin, 3)}); "
        f"max|W T0| = {fmt(peak, 3)} over the band",
        bool(on_true.stable and peak < 1.0),
        why="The controller designed on the identified model is not robustly stable on the "
            "true arm.")
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "The thesis arm measured instead of known: 60 s of a Schroeder multisine "
            f"({w.size} lines every {w[1] - w[0]:.2f} rad/s from {w[0]:.1f} to {w[-1]:.0f} "
            "rad/s, Ts = 2 ms) through the exact-delay simulator, white noise at 20 dB SNR, "
            f"the periodic frequency-response estimate ({ms.periods - 1} periods averaged) and the "
            "exact-delay least-squares fit with its 95 % intervals. Left: measured, identified "
            "and true |P|. Right: the true relative model error, the fit's rational bound |W| "
            "and 1/|T0| of 2.3.3 designed on the identified arm — |W| below 1/|T0| is the "
            "robust-stability test (3.6) for every plant the weight covers. The controller is "
            "then checked on the true arm: exact stability and margins close to the nominal "
            "design's."),
        data=DataTable.from_columns({
            "omega": w, "H_re": frd.response.real, "H_im": frd.response.imag, "H_std": frd.std,
            "fit_abs": np.abs(P_fit), "true_abs": np.abs(P_true), "relative_error": rel,
            "W_abs": Wm, "inv_T0_abs": 1.0 / np.abs(T0)}),
        figure=fig,
        results={"identification": {
            "experiment": {"band_rad_s": list(BAND), "duration_s": DURATION, "Ts_s": TS,
                           "snr_db": SNR_DB, "periods": ms.periods, "lines": int(w.size)},
            "parameters": {n: {"true": truth[n], "identified": got[n], "std": fit.std[n],
                               "ci95": [ci[n].lower, ci[n].upper],
                               "relative_error": errors[n]} for n in names},
            "fit_percent": fit.fit_percent, "quality": fit.quality,
            "design_2_3_3_on_fit": {
                "stable_on_true_arm": bool(on_true.stable),
                "phase_margin_deg": on_true.phase_margin_deg,
                "delay_margin_s": on_true.delay_margin_s,
                "vector_margin": on_true.vector_margin,
                "nominal_phase_margin_deg": nominal.phase_margin_deg,
                "nominal_delay_margin_s": nominal.delay_margin_s,
                "nominal_vector_margin": nominal.vector_margin,
                "max_W_T0": peak}}},
        comparison=(row_goals, row_verify),
    )
