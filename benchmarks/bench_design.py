"""Velocity design speed and accuracy: the linear interpolation solve
(docs/math/internal-model-design.md) and the loop."""

from __future__ import annotations

import time

import numpy as np

import smithpred as sp


def _best(fn, repeat: int = 5) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _problem(n_sin: int, mult: int, system_type: int):
    sinusoids = [(0.7 + 1.3 * k, mult) for k in range(n_sin)]
    r = system_type + 2 * n_sin * mult
    poles = list(-np.linspace(0.5, 4.0, r - 1))
    return {"Td_hat": 0.2, "a": 1.0, "system_type": system_type, "sinusoids": sinusoids,
            "free_poles": poles}


def main() -> str:
    rows = []
    for n_sin, mult, m0 in [(0, 1, 1), (1, 1, 1), (1, 1, 2), (2, 1, 2), (3, 2, 2), (4, 2, 2)]:
        prob = _problem(n_sin, mult, m0)
        t = _best(lambda p=prob: sp.design.internal_model_design(**p))
        d = sp.design.internal_model_design(**prob)
        r = m0 + 2 * n_sin * mult
        rows.append(f"| {r} | {m0} | {n_sin} x mult {mult} | {t * 1e3:.2f} | "
                    f"{d.condition_number:.3g} | {d.verify().max_relative:.2g} |")
    arm = sp.FlexibleArm.thesis()
    d = sp.design.constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    c = sp.SmithPredictor(d, 20.0, modes_hat=arm)
    t_loop = _best(lambda: sp.velocity_loop(arm, c))
    loop = sp.velocity_loop(arm, c)
    w = np.logspace(-2, 3, 2000)
    t_freq = _best(lambda: loop.frequency_response(w))
    text = "\n".join([
        "## Velocity design (internal-model interpolation)",
        "",
        "One linear solve per design; r real equations (docs/math/internal-model-design.md). "
        "Time is the best of 5.",
        "",
        "| r | type | sinusoids | design (ms) | cond (equilibrated) | max relative residual |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        f"Flexible-arm velocity loop (2.3.3, thesis arm): build {t_loop * 1e3:.1f} ms, exact "
        f"frequency response on {w.size} points {t_freq * 1e3:.1f} ms.",
        "",
    ])
    print(text)
    return text


if __name__ == "__main__":
    main()
