"""Time-domain plant families and cold start (issue 14).

* ``family_step_responses`` over a ±20 % Monte Carlo family of the thesis arm (design 2.3.3,
  K̂ = 20, T̂d = 0.2, ε = 1e-3, H = 1/(1 + s/0.48); 20 s, 2001 points), serial and on a
  2-process pool, against what a user would otherwise write: ``step_response(velocity_loop(
  member, ...))`` plant by plant.
* Cold start, each in a fresh interpreter: ``import smithpred``, and the first
  ``step_response`` after it (numba's import and its cached kernel included); wall time and
  the process's CPU time (on a loaded machine the CPU time is the steadier figure).
"""

from __future__ import annotations

import resource
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from bench_simulate import _blas_threads

import smithpred as sp

COLD = """
import time
c, w = time.process_time, time.perf_counter
c0, w0 = c(), w()
import smithpred as sp
import numpy as np
c1, w1 = c(), w()
G = sp.feedback(sp.tf([2.0], [1.0, 0.0]) * sp.delay(0.3), 1.0)
c2, w2 = c(), w()
sp.step_response(G, np.linspace(0.0, 5.0, 501))
c3, w3 = c(), w()
print(w1 - w0, c1 - c0, w3 - w2, c3 - c2)
"""


def _cold(repeat: int = 5) -> np.ndarray:
    rows = []
    for _ in range(repeat):
        out = subprocess.run([sys.executable, "-c", COLD], capture_output=True, text=True,
                             check=True)
        rows.append([float(v) for v in out.stdout.split()])
    return np.median(np.array(rows), axis=0)


_WORKER_LIMIT = []


def _one_blas_thread() -> None:
    """Worker initialiser: OpenBLAS with one thread (see bench_simulate._blas_threads); the
    context is kept open for the worker's life."""
    limit = _blas_threads(1)
    limit.__enter__()
    _WORKER_LIMIT.append(limit)


def main() -> str:
    with _blas_threads(1):
        return _main()


def _main() -> str:
    arm = sp.FlexibleArm.thesis()
    d3 = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    cv = sp.SmithPredictor(d3, 20.0, 0.2, modes_hat=arm, eps=1e-3)
    H = sp.reference_filter(0.48)
    t = np.linspace(0.0, 20.0, 2001)
    n = 10_000
    fam = sp.monte_carlo(arm, 0.2, n=n, seed=0)
    sp.family_step_responses(cv, sp.monte_carlo(arm, 0.2, n=2, seed=1), t, H=H)  # warm up
    t0, c0 = time.perf_counter(), time.process_time()
    serial = sp.family_step_responses(cv, fam, t, H=H)
    t_serial, c_serial = time.perf_counter() - t0, time.process_time() - c0
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    with ProcessPoolExecutor(2, initializer=_one_blas_thread) as pool:
        sp.family_step_responses(cv, sp.monte_carlo(arm, 0.2, n=64, seed=1), t, H=H,
                                 executor=pool)  # start and warm the workers
        t0 = time.perf_counter()
        par = sp.family_step_responses(cv, fam, t, H=H, executor=pool)
        t_par = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    c_workers = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
    identical = bool(np.array_equal(serial.y, par.y))
    k = 50
    t0 = time.perf_counter()
    one = [sp.step_response(sp.velocity_loop(fam.member(i), cv, H), t).y for i in range(k)]
    t_one = (time.perf_counter() - t0) / k
    err = max(float(np.max(np.abs(one[i] - serial.y[i]))) for i in range(k))
    t0 = time.perf_counter()
    p = serial.percentiles([5, 50, 95])
    t_info = time.perf_counter() - t0
    cold = _cold()
    lines = [
        "## Plant families in the time domain and cold start (issue 14)",
        "",
        f"`family_step_responses` of design 2.3.3 over a ±20 % Monte Carlo family of the thesis "
        f"arm ({n} plants, seed 0; every plant delay off the grid, so the fractional-delay path), "
        "unit step of r, 20 s on 2001 points; one run each (the machine's 2 cores are shared "
        "with other jobs), OpenBLAS limited to one thread in every process (with its default "
        "threads on a loaded 2-core machine, scipy's matrix exponential of the 38 × 38 Van "
        "Loan blocks slows the set-up many-fold).",
        "",
        "| method | time (s) | plants/s | notes |",
        "|---|---|---|---|",
        f"| serial, one core | {t_serial:.2f} | {n / t_serial:.0f} | goal ≥ 2000 plants/s "
        f"({'met' if n / t_serial >= 2000 else 'not met'}); {c_serial:.1f} s of CPU: "
        f"{n / c_serial:.0f} plants per CPU-second |",
        f"| 2 processes (ProcessPoolExecutor) | {t_par:.2f} | {n / t_par:.0f} | "
        f"{t_serial / t_par:.2f}× serial; results {'identical' if identical else 'DIFFER'}; "
        f"workers' CPU {c_workers:.1f} s (start-up and a 64-plant warm-up included): "
        f"{n / c_workers:.0f} plants per CPU-second |",
        f"| plant by plant: step_response(velocity_loop(member)) | {t_one * n:.1f} (est.) | "
        f"{1 / t_one:.0f} | {k} plants timed; max difference to the family run {err:.1e} |",
        f"| percentiles of settling/rise/overshoot/peak/peak torque | {t_info:.2f} | | |",
        "",
        "Spread over the family (5th / 50th / 95th percentiles): settling time "
        + " / ".join(f"{v:.2f}" for v in p.settling_time) + " s, overshoot "
        + " / ".join(f"{v:.1f}" for v in p.overshoot_pct) + " %, peak torque "
        + " / ".join(f"{v:.4f}" for v in p.peak_torque) + ".",
        "",
        "Cold start, fresh interpreter each (median of 5): `import smithpred` "
        f"{cold[0]:.2f} s wall / {cold[1]:.2f} s CPU (goal ≤ 0.5 s); first `step_response` "
        f"{cold[2]:.2f} s wall / {cold[3]:.2f} s CPU, numba's import and the cached kernel's "
        "load included (goal ≤ 0.5 s). Nothing of scipy, python-control, matplotlib or numba "
        "is imported by `import smithpred`; numba is imported by the first simulation.",
    ]
    text = "\n".join(lines)
    print(text)
    return text


if __name__ == "__main__":
    main()
