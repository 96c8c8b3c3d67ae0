"""Robustness sweeps with exact stability verdicts: the VM map of Fig. 3.7 (200 × 200) and a
Monte Carlo of 10^4 perturbed plants (3.6), serial and on two processes; plus single analyses."""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import smithpred as sp


def _best(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> str:
    arm = sp.FlexibleArm.thesis()
    d3 = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    cv = sp.SmithPredictor(d3, 20.0, modes_hat=arm)
    K = np.linspace(1.0, 60.0, 200)
    Td = np.linspace(0.0, 0.55, 200)
    t_map = _best(lambda: sp.vector_margin_map(cv, arm, K=K, Td=Td))
    vmap = sp.vector_margin_map(cv, arm, K=K, Td=Td)
    fam = sp.monte_carlo(arm, rel=0.2, n=10_000, seed=0)
    w = np.geomspace(1e-2, 1e4, 800)
    t_mc = _best(lambda: sp.robust_stability(cv, arm, fam, omega=w, curves=False), repeat=2)
    with ProcessPoolExecutor(2) as pool:
        sp.robust_stability(cv, arm, sp.one_at_a_time(arm), executor=pool)  # warm the workers
        t_mc2 = _best(lambda: sp.robust_stability(cv, arm, fam, omega=w, executor=pool,
                                                  curves=False), 2)
        t_map2 = _best(lambda: sp.vector_margin_map(cv, arm, K=K, Td=Td, executor=pool))
    res = sp.robust_stability(cv, arm, fam, omega=w, curves=False)
    G = sp.loop_gain(arm, cv)
    t_margins = _best(lambda: sp.margins(G))
    loop = sp.velocity_loop(arm, cv)
    t_stable = _best(lambda: sp.is_stable(loop))
    t_roots = _best(lambda: sp.rightmost_roots(loop, n=8))
    text = "\n".join([
        "## Robustness analysis (exact stability verdicts)",
        "",
        "Design 2.3.3 with the thesis arm (K̂ = 20, T̂d = 0.2, ε = 10^-3); time is the best of "
        "3 (2 for the Monte Carlo).",
        "",
        "| task | serial (s) | 2 processes (s) | notes |",
        "|---|---|---|---|",
        f"| VM map 200 × 200 (Fig. 3.7), exact verdicts | {t_map:.2f} | {t_map2:.2f} | target "
        f"≤ 2 s; {vmap.stable.mean() * 100:.1f}% of the grid stable |",
        f"| Monte Carlo 10^4 plants ±20% (3.6) + exact verdicts | {t_mc:.2f} | {t_mc2:.2f} | "
        f"{len(fam) / t_mc:.0f} plants/s serial, {len(fam) / t_mc2:.0f} plants/s on 2 "
        f"processes; {res.stable.mean() * 100:.1f}% stable, (3.6) holds for "
        f"{res.small_gain.mean() * 100:.1f}% |",
        f"| margins(P·Cv) | {t_margins * 1e3:.0f} ms | | all crossovers, GM interval, DM, VM |",
        f"| is_stable(velocity loop) | {t_stable * 1e3:.0f} ms | | argument principle on χ |",
        f"| rightmost_roots(velocity loop, n=8) | {t_roots * 1e3:.0f} ms | | spectral + Newton |",
        "",
    ])
    print(text)
    return text


if __name__ == "__main__":
    main()
