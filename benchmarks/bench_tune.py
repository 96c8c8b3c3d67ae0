"""Tuning (sp.tune) and the robust Q design against the thesis's own designs and against what a
user would otherwise do: a coarse hand grid over (a, e, f) checked with sp.margins and
sp.robust_stability. Goals of issue #15 (thesis arm, K̂ = 20, T̂d = 0.2, ε = 1e-3, ω_d = 1.5)."""

from __future__ import annotations

import itertools
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import smithpred as sp

T = np.linspace(0.0, 30.0, 3001)
CONSTRAINTS = {"vector_margin": 0.599, "delay_margin_s": 0.2, "robust": True}
BOUNDS = {"a": (0.5, 3.0), "e": (0.2, 6.0), "f": (0.5, 10.0)}


def _iae(arm, cv) -> float:
    return sp.iae(T, sp.step_response(sp.velocity_loop(arm, cv), T, input="d").output("y"))


def _grid_search(arm, corners) -> tuple[float, tuple, int, float]:
    """The hand search: a 4 x 4 x 4 grid, exact margins everywhere, corners where it can win."""
    t0 = time.perf_counter()
    best, arg = np.inf, None
    for a, e, f in itertools.product(np.geomspace(0.5, 3.0, 4), np.geomspace(0.2, 6.0, 4),
                                     np.geomspace(0.5, 10.0, 4)):
        cv = sp.SmithPredictor(sp.design.constant_sinusoid_rejection(a, e, f, 1.5, 0.2), 20.0,
                               modes_hat=arm)
        m = sp.margins(sp.loop_gain(arm, cv))
        if not (m.stable and m.vector_margin >= 0.599 and m.delay_margin_s >= 0.2):
            continue
        j = _iae(arm, cv)
        if j < best and sp.robust_stability(cv, arm, corners, curves=False).all_stable:
            best, arg = j, (a, e, f)
    return best, arg, 64, time.perf_counter() - t0


def main() -> str:
    arm = sp.FlexibleArm.thesis()
    corners = sp.corners(arm, 0.2)
    oaat = sp.one_at_a_time(arm, 0.2)
    thesis = sp.SmithPredictor(sp.design.constant_sinusoid_rejection(1, 2, 3, 1.5, 0.2), 20.0,
                               modes_hat=arm)
    j0 = _iae(arm, thesis)
    m0 = sp.margins(sp.loop_gain(arm, thesis))
    n0 = int(sp.robust_stability(thesis, arm, corners, curves=False).stable.sum())
    with ProcessPoolExecutor(2) as pool:
        loop = sp.velocity_loop(arm, thesis)
        list(pool.map(sp.step_response, [loop] * 2, [T] * 2))  # warm the workers (numba)
        load = os.getloadavg()
        t0 = time.perf_counter()
        r = sp.tune(arm, "constant_sinusoid", fixed={"omega_d": 1.5}, bounds=BOUNDS,
                    constraints=CONSTRAINTS, family=corners, maxiter=6, popsize=5,
                    executor=pool)
        t_tune = time.perf_counter() - t0
    m = sp.margins(sp.loop_gain(arm, r.controller))
    rs = sp.robust_stability(r.controller, arm, corners, curves=False)
    j_grid, arg, n_grid, t_grid = _grid_search(arm, corners)
    gain = 1 - r.objective_value / j0

    W = sp.uncertainty_weight(arm, oaat, order=6)
    t0 = time.perf_counter()
    d = sp.design.robust_internal_model_design(0.2, 2.0, 1, [(1.5, 1)], weight=W,
                                               performance_weight=sp.tf([0.33], [1, 0]), order=7)
    t_rob = time.perf_counter() - t0
    rows = []
    designs = {
        "2.3.1 (a = 1)": sp.design.constant_rejection(1.0, 0.2),
        "2.3.2 (a = 1.75, e = 0.75)": sp.design.constant_ramp_rejection(1.75, 0.75, 0.2),
        "2.3.3 (a = 1, e = 2, f = 3)": sp.design.constant_sinusoid_rejection(1, 2, 3, 1.5, 0.2),
        "robust Q (a = 2, order 7, Wp = 0.33/s)": d,
    }
    peaks = {}
    for name, des in designs.items():
        cv = sp.SmithPredictor(des, 20.0, modes_hat=arm)
        peaks[name] = sp.robust_stability(cv, arm, oaat, curves=False).peak.max()
        rows.append(f"| {name} | {peaks[name]:.4f} | {_iae(arm, cv):.2f} |")
    j_rob = _iae(arm, sp.SmithPredictor(d, 20.0, modes_hat=arm))
    text = "\n".join([
        "## Tuning and the robust Q design (issue #15)",
        "",
        "Thesis arm, K̂ = 20, T̂d = 0.2, ε = 10^-3, ω_d = 1.5. Load-step IAE = ∫₀³⁰ |y| dt for a "
        "unit torque step, exact-delay simulation.",
        "",
        "| constant_sinusoid (2.3.3 family), VM ≥ 0.599, DM ≥ 0.2 s, 256 corners ±20 % stable "
        "| load IAE | VM | DM (s) | corners stable | time (s) |",
        "|---|---|---|---|---|---|",
        f"| thesis 2.3.3 (a = 1, e = 2, f = 3) | {j0:.2f} | {m0.vector_margin:.4f} | "
        f"{m0.delay_margin_s:.3f} | {n0}/256 | |",
        f"| hand grid 4 × 4 × 4, sp.margins + robust_stability (best a, e, f = "
        f"{', '.join(f'{x:.3g}' for x in arg)}) | {j_grid:.2f} | | | | {t_grid:.1f} "
        f"({n_grid} designs, serial) |",
        f"| sp.tune, 2 processes (a = {r.parameters['a']:.3f}, e = {r.parameters['e']:.3f}, "
        f"f = {r.parameters['f']:.3f}) | {r.objective_value:.2f} | {m.vector_margin:.4f} | "
        f"{m.delay_margin_s:.3f} | {int(rs.stable.sum())}/256 | {t_tune:.1f} |",
        "",
        f"sp.tune (maxiter = 6, popsize = 5, seed 0): {r.evaluations} evaluations, "
        f"{sum(e.verified is not None for e in r.history)} with the expensive checks; load IAE "
        f"{100 * gain:.1f} % below the thesis's (goal ≥ 30 %), found in {t_tune:.1f} s on 2 "
        "processes (goal ≤ 60 s). Constraints re-checked here with sp.margins and "
        "sp.robust_stability. Load average during the run (2 cores, shared): "
        f"{load[0]:.1f} → {os.getloadavg()[0]:.1f}.",
        "",
        "| design | max_ω max_i \\|Δm_i T0\\| over ±20 % one at a time | load IAE |",
        "|---|---|---|",
        *rows,
        "",
        f"Robust Q design: {t_rob:.2f} s (cvxpy + Clarabel, W of order 6 from "
        f"sp.uncertainty_weight); peak {peaks['robust Q (a = 2, order 7, Wp = 0.33/s)']:.4f} "
        f"(goal ≤ 0.25), load IAE {j_rob / j0:.2f}× the thesis 2.3.3 (goal ≤ 1.5×).",
    ])
    print(text)
    return text


if __name__ == "__main__":
    main()
