"""Exact-delay simulation of the thesis velocity loop vs the Padé route and a method-of-steps ODE.

The loop of design 2.3.3 (a = 1, e = 2, f = 3, ω_d = 1.5, T̂d = 0.2; K̂ = 20, ε = 1e-3;
H = 1/(1 + s/0.48); the thesis arm (3.1)-(3.2)), unit step of r, 20 s on a 2001-point grid, timed
side by side in one process:

* smithpred.step_response at its default accuracy (and a tighter one);
* (a) python-control: the same loop with every delay replaced by its Padé(8) approximant
  (``DelayLTI.pade(8)``), ``control.forced_response`` on the same grid, and (a') with Padé(2);
* (b) the method-of-steps reference of the tests (``tests/simulate/reference.py``:
  ``solve_ivp`` DOP853, rtol 1e-10, atol 1e-12, interval by interval between delay breakpoints),
  which is also the yardstick of the errors.
"""

from __future__ import annotations

import ctypes
import glob
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import smithpred as sp

ROOT = Path(__file__).resolve().parent.parent


@contextmanager
def _blas_threads(n: int | None):
    """Limit the OpenBLAS builds bundled with numpy and scipy to ``n`` threads (None: as is).

    The matrices here are at most 46 x 46, where threads only add synchronisation; on a loaded
    2-core machine that costs milliseconds per matrix exponential, for every method alike.
    """
    if n is None:
        yield
        return
    import numpy
    import scipy

    libs = []
    for pkg, names in ((numpy, ("scipy_openblas_set_num_threads64_",)),
                       (scipy, ("scipy_openblas_set_num_threads",))):
        folder = Path(pkg.__file__).resolve().parent.parent / f"{pkg.__name__}.libs"
        for path in glob.glob(str(folder / "libscipy_openblas*.so")):
            lib = ctypes.CDLL(path)
            for name in names:
                if hasattr(lib, name):
                    libs.append(getattr(lib, name))
    for fn in libs:
        fn(n)
    try:
        yield
    finally:
        for fn in libs:
            fn(0)  # 0: back to OpenBLAS's default


def _median_ms(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)) * 1e3


def _loop() -> sp.DelayLTI:
    arm = sp.FlexibleArm.thesis()
    design = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    controller = sp.SmithPredictor(design, 20.0, 0.2, modes_hat=arm, eps=1e-3)
    return sp.velocity_loop(arm, controller, sp.reference_filter(0.48))


def main() -> str:
    import control

    sys.path.insert(0, str(ROOT))
    from tests.simulate.reference import MethodOfSteps

    G = _loop()
    t = np.linspace(0.0, 20.0, 2001)
    runs = 25

    # (b) the method-of-steps reference, also the yardstick (fewer runs: tens of seconds each)
    ref_runs = []
    for _ in range(2):
        t0 = time.perf_counter()
        mos = MethodOfSteps(G, [1.0, 0.0], float(t[-1]), 0.2)
        ref_runs.append(time.perf_counter() - t0)
    ref = mos.outputs(t)[0]
    t_ref = float(np.median(ref_runs)) * 1e3
    u_peak = float(np.max(np.abs(ref[1])))

    def errors(y: np.ndarray) -> tuple[float, float]:
        return float(np.max(np.abs(y[0] - ref[0]))), float(np.max(np.abs(y[1] - ref[1]))) / u_peak

    sp.step_response(G, t)  # compile (or load the cached numba kernel)
    from smithpred.simulate import _discretise

    pade = {order: G.pade(order) for order in (8, 2)}
    U = np.vstack([np.ones_like(t), np.zeros_like(t)])
    e_ctrl = {order: errors(control.forced_response(Gp, t, U).outputs)
              for order, Gp in pade.items()}
    t_build = _median_ms(lambda: G.pade(8), 5)

    def cold(**kw):  # without the per-system cache: step choice and discretisation included
        saved = dict(_discretise._CACHE)
        _discretise._CACHE.clear()
        sp.step_response(G, t, **kw)
        _discretise._CACHE.clear()
        _discretise._CACHE.update(saved)  # the other methods keep their cached entries

    cases = [("smithpred, default accuracy (tol 1e-6)", lambda: sp.step_response(G, t), {}),
             ("smithpred, default accuracy, first call for this system", cold, {}),
             ("smithpred, tol 1e-9", lambda: sp.step_response(G, t, tol=1e-9), {"tol": 1e-9}),
             ("smithpred, tol 1e-6, numpy engine",
              lambda: sp.step_response(G, t, engine="numpy"), {"engine": "numpy"})]
    methods = [(label, fn) for label, fn, _ in cases] + [
        (f"control{order}", lambda Gp=Gp: control.forced_response(Gp, t, U))
        for order, Gp in pade.items()]
    timing = {}
    for threads in (None, 1):
        with _blas_threads(threads):
            samples = {label: [] for label, _ in methods}
            for i in range(runs):  # interleaved: the machine's load hits every method alike
                for label, fn in methods:
                    if "numpy" in label and i >= 3:
                        continue
                    t0 = time.perf_counter()
                    fn()
                    samples[label].append(time.perf_counter() - t0)
            for label, vals in samples.items():
                timing[label, threads] = float(np.median(vals)) * 1e3
    rows = []
    for label, _, kwargs in cases:
        r = sp.step_response(G, t, **kwargs)
        n = runs if "numpy" not in label else 3
        rows.append((label, timing[label, 1], timing[label, None], n, r.internal_step,
                     *errors(r.y)))
    t_ctrl, t_ctrl_mt = timing["control8", 1], timing["control8", None]
    t_p2, t_p2_mt = timing["control2", 1], timing["control2", None]

    ours_ms, ours_mt, ours_ey, ours_eu = rows[0][1], rows[0][2], rows[0][5], rows[0][6]
    first_ms = rows[1][1]
    e8 = e_ctrl[8]
    lines = [
        "## Exact-delay simulation (issues 3 and 14)",
        "",
        "Thesis velocity loop (design 2.3.3, a = 1, e = 2, f = 3, ω_d = 1.5, T̂d = 0.2, K̂ = 20, "
        "ε = 1e-3, H = 1/(1 + s/0.48), nominal arm; 14 states, two 0.2 s delays), unit step of r "
        "over 20 s on a 2001-point grid, all in one process. Time: median of the runs given, "
        "the methods interleaved run by run, with OpenBLAS limited to one thread and (in "
        "brackets) with its default threads; the machine has 2 cores shared with other jobs. "
        "Errors against the method-of-steps reference (b): velocity y "
        f"absolute, torque u relative to max|u| = {u_peak:.4g}; (b)'s own torque error is about "
        "5e-8 of max|u| (against rtol 1e-12 on 0-2 s), so smaller entries are bounded by it. "
        "Repeated calls for one system reuse its step choice and discretisation (a per-system "
        "cache); the 'first call' row clears that cache before every run.",
        "",
        "| method | time (ms) | runs | internal step (s) | max error y | max error u / max|u| |",
        "|---|---|---|---|---|---|",
    ]
    for label, ms, mt, n, h, ey, eu in rows:
        lines.append(f"| {label} | {ms:.2f} ({mt:.2f}) | {n} | {h:g} | {ey:.2e} | {eu:.2e} |")
    lines += [
        f"| (a) python-control forced_response, Padé(8) delays (30 states) | {t_ctrl:.2f} "
        f"({t_ctrl_mt:.2f}) | {runs} | grid | {e8[0]:.2e} | {e8[1]:.2e} |",
        f"| (a') python-control forced_response, Padé(2) delays (18 states) | {t_p2:.2f} "
        f"({t_p2_mt:.2f}) | {runs} | grid | {e_ctrl[2][0]:.2e} | {e_ctrl[2][1]:.2e} |",
        f"| (b) method of steps, solve_ivp DOP853 rtol 1e-10 ({mos.steps} steps) | {t_ref:.0f} | "
        f"{len(ref_runs)} | adaptive | reference | reference |",
        "",
        f"Building the Padé(8) model takes a further {t_build:.1f} ms (not counted in (a)).",
        "",
        "| goal | measured | met |",
        "|---|---|---|",
        f"| ≥ 5× faster than (a) | {t_ctrl / ours_ms:.1f}× (default BLAS threads: "
        f"{t_ctrl_mt / ours_mt:.1f}×; first call for the system: {t_ctrl / first_ms:.1f}×) | "
        f"{'yes' if t_ctrl / ours_ms >= 5 else 'no'} |",
        f"| against (a') Padé(2) | {t_p2 / ours_ms:.1f}× faster, error "
        f"{e_ctrl[2][1] / ours_eu:.0e}× larger than ours (u) | |",
        f"| ≥ 50× smaller error than (a) | y: {e8[0] / ours_ey:.0f}×, u: "
        f"{e8[1] / ours_eu:.0f}× | "
        f"{'yes' if min(e8[0] / ours_ey, e8[1] / ours_eu) >= 50 else 'no'} |",
        f"| ≥ 200× faster than (b) | {t_ref / ours_ms:.0f}× | "
        f"{'yes' if t_ref / ours_ms >= 200 else 'no'} |",
        f"| error ≤ 1e-6 (y absolute, u relative) | y {ours_ey:.1e}, u {ours_eu:.1e} | "
        f"{'yes' if max(ours_ey, ours_eu) <= 1e-6 else 'no'} |",
        "",
        "Where the time goes: the compiled loop marches 4000 steps of 5 ms, each a few dense "
        "products with one step vector (state, outputs, derivative data of the delayed "
        "signals); the step choice and the discretisation (block matrix exponentials) are "
        "computed once per system. Where the limit lies: the rational part is integrated "
        "exactly (exponential integrator), so the internal step is limited only by how well "
        "the delayed signals are interpolated over a step. They are Hermite polynomials of "
        "degree 9 built from exact one-sided derivatives of the delay inputs; degree 7 (one "
        "derivative less) would cut the work by ~17 % but puts the torque error at 2e-7 of "
        "max|u| at 5 ms, above the 1e-7 budget. At 10 ms the torque error grows to ~1e-5 "
        "even at degree 11, most likely because the plant output that feeds the delays carries "
        "a small trace of the ε = 1e-3 filter's −1000 1/s modes, which no polynomial follows "
        "over 10 ms; treating those modes exactly in the history would allow coarser steps "
        "and is not done. The numpy engine runs the same recursion without numba (CPython "
        "overhead per step), which is why the numba kernel is the default when the `fast` "
        "extra is installed.",
    ]
    text = "\n".join(lines)
    print(text)
    return text


if __name__ == "__main__":
    main()
