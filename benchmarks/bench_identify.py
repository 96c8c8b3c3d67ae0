"""Identification of the thesis-like arm from 60 s of multisine at SNR 20 dB (issue 16).

50 seeded noise realisations per arm (one flexible pair: the thesis arm (3.1)-(3.2); two pairs:
a second pair at 210/240 rad/s added), periodic nonparametric estimate, exact-delay fit with
weights 1/std. Reported per parameter: the largest and RMS relative error over the 50 records,
the share within the goal (K, Td ±2 %, frequencies ±1 %, dampings ±20 %) and the share of 95 %
intervals covering the truth. Baseline in the same run: what one reads off the same estimate by
hand — delay from the phase slope, K from the low-frequency level, resonance from the highest
peak (the fit's best starting candidate). Also the output-error fit to the raw time record.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

import smithpred as sp
from smithpred.identify.frequency import _Problem
from smithpred.identify.model import ArmModel, candidates

REPEATS = 50
TS = 0.002
DURATION = 60.0
ARMS = {
    1: (sp.FlexibleArm.thesis(), (5.0, 250.0)),
    2: (sp.FlexibleArm(K=20.0, Td=0.2, omega0=95.0, zeta0=0.15,
                       modes=((115.0, 0.22, 125.0, 0.06), (210.0, 0.1, 240.0, 0.04))),
        (5.0, 400.0)),
}


def _goal(name: str) -> float:
    return 0.2 if name.startswith("zeta") else 0.01 if name.startswith("omega") else 0.02


def _noisy(y: np.ndarray, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return y + np.sqrt(np.mean(y**2)) / 10 * rng.standard_normal(y.size)


def _baseline(model: ArmModel, frd) -> dict[str, float]:
    w = 1 / frd.std
    c = candidates(model, frd.omega, frd.response, w * np.abs(frd.response))
    prob = _Problem(model, frd.omega, frd.response, w)
    best = c[int(np.argmin([np.sum(prob.log_residual(x) ** 2) for x in c]))]
    return model.arm(best).parameters()


def _run(n_modes: int) -> tuple[list[str], dict[str, np.ndarray], list[float], list[str]]:
    arm, band = ARMS[n_modes]
    ms = sp.multisine(*band, DURATION, TS)
    y = np.asarray(sp.simulate(arm.transfer_function(), ms.t, ms, max_step=TS / 8).y)
    truth = arm.parameters()
    names = list(truth)
    err, base, cover, times, poor = [], [], [], [], []
    model = ArmModel(n_modes)
    for seed in range(REPEATS):
        frd = sp.frequency_response_from_data(ms.t, ms.u, _noisy(y, seed), periods=ms.periods)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", sp.errors.PoorFitWarning)
            fit = sp.identify_frequency_response(frd.omega, frd.response, n_modes=n_modes,
                                                 weights=1 / frd.std, seed=seed)
        times.append(time.perf_counter() - t0)
        got, ci = fit.arm.parameters(), fit.ci(0.95)
        err.append([got[n] / truth[n] - 1 for n in names])
        cover.append([ci[n].contains(truth[n]) for n in names])
        b = _baseline(model, frd)
        base.append([b[n] / truth[n] - 1 for n in names])
        if fit.quality != "good":
            poor.append(f"seed {seed}: {'; '.join(fit.notes)}")
    return names, {"err": np.array(err), "base": np.array(base),
                   "cover": np.array(cover)}, times, poor


def _time_domain() -> tuple[float, float, dict[str, float]]:
    arm, band = ARMS[1]
    ms = sp.multisine(*band, DURATION, TS)
    y = np.asarray(sp.simulate(arm.transfer_function(), ms.t, ms.u).y)
    times, worst = [], {n: 0.0 for n in arm.parameters()}
    for seed in range(5):
        yn = _noisy(y, 100 + seed) + 1.0 + 0.2 * ms.t
        t0 = time.perf_counter()
        fit = sp.identify_time_response(ms.t, ms.u, yn, n_modes=1, periods=ms.periods,
                                        seed=seed)
        times.append(time.perf_counter() - t0)
        for n, v in arm.parameters().items():
            worst[n] = max(worst[n], abs(fit.arm.parameters()[n] / v - 1))
    return float(np.median(times)), float(np.max(times)), worst


def main() -> str:
    sp.identify_frequency_response(np.geomspace(1, 300, 60),  # warm imports
                                   sp.FlexibleArm.thesis().transfer_function()
                                   .frequency_response(np.geomspace(1, 300, 60)), n_modes=1)
    lines = [
        "## Identification from data (issue 16)",
        "",
        f"{REPEATS} records per arm: {DURATION:g} s of Schroeder multisine sampled at "
        f"{TS * 1e3:g} ms (lines in 5–250 rad/s for one flexible pair, 5–400 rad/s for two), "
        "exact-delay simulation, white noise at SNR 20 dB, periodic estimate (first period "
        "dropped), exact-delay fit with weights 1/std and 8 starts. Errors are relative; "
        "'within goal' and '95 % CI covers' are shares of the records. Baseline: the estimate "
        "read off by hand (phase-slope delay, low-frequency gain, peak picking; the fit's best "
        "starting candidate).",
    ]
    for n_modes in (1, 2):
        names, r, times, poor = _run(n_modes)
        err, base, cover = r["err"], r["base"], r["cover"]
        lines += ["", f"### {n_modes} flexible pair{'s' if n_modes > 1 else ''}", "",
                  "| parameter | max error | RMS error | within goal | 95 % CI covers | "
                  "baseline max error |", "|---|---|---|---|---|---|"]
        for j, name in enumerate(names):
            ok = np.mean(np.abs(err[:, j]) <= _goal(name))
            lines.append(
                f"| {name} (goal ±{100 * _goal(name):g} %) | {100 * np.max(np.abs(err[:, j])):.3f}"
                f" % | {100 * np.sqrt(np.mean(err[:, j] ** 2)):.3f} % | {100 * ok:.0f} % | "
                f"{100 * np.mean(cover[:, j]):.0f} % | {100 * np.max(np.abs(base[:, j])):.1f} % |")
        lines += ["", f"All 95 % intervals of a record cover the truth in "
                  f"{100 * np.mean(np.all(cover, axis=1)):.0f} % of the records "
                  f"({cover.shape[1]} parameters each; 0.95^{cover.shape[1]} = "
                  f"{100 * 0.95 ** cover.shape[1]:.0f} % if independent). Fit time: median "
                  f"{np.median(times):.2f} s, max {np.max(times):.2f} s (goal ≤ 10 s). "
                  f"Flagged poor: {len(poor)} of {REPEATS}" + (f" ({'; '.join(poor[:3])})"
                                                                  if poor else "") + "."]
    med, worst_t, worst = _time_domain()
    lines += ["", "### Output-error fit to the time record (1 pair, offset and drift added)", "",
              f"5 records: fit time median {med:.2f} s, max {worst_t:.2f} s; largest errors "
              + ", ".join(f"{n} {100 * v:.2f} %" for n, v in worst.items()) + "."]
    text = "\n".join(lines)
    print(text)
    return text
