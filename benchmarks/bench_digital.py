"""The exported C controller: ns per step and bytes of state (double and float), against the
Python reference; window-sum drift and float coefficient sensitivity against the naive forms."""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import smithpred as sp
from smithpred.digital.controller import _new_state, _step
from smithpred.digital.sections import sections_state_space

FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"]


def _compiled(dc, precision: str, tmp: Path) -> dict[str, float]:
    ex = sp.digital.export_c(dc, tmp / precision, precision=precision, n_vectors=10)
    exe = tmp / precision / "t"
    subprocess.run([shutil.which("cc") or "gcc", *FLAGS, "-o", str(exe),
                    *map(str, ex.sources), "-lm"], check=True)
    best = {}
    for _ in range(3):
        out = subprocess.run([str(exe), "bench", "20000000"], capture_output=True, text=True,
                             check=True).stdout
        vals = {k: float(v) for k, v in re.findall(r"(\w+)=([0-9.]+)", out)}
        if not best or vals["ns_per_step"] < best["ns_per_step"]:
            best = vals
    return best


def _drift(N: int, steps: int, dtype) -> tuple[float, float]:
    """Relative error of the window sum after ``steps`` biased noisy samples: the naive form
    (an integrator minus the integrator delayed by N, S = I[k] − I[k−N]) against the running sum
    restarted exactly every N steps (which, after its last restart, depends only on the last
    2N samples, so those are all it needs to be run on)."""
    rng = np.random.default_rng(0)
    v = (0.3 + 1e-3 * rng.standard_normal(steps)).astype(dtype)
    integ = np.cumsum(v, dtype=dtype)  # sequential rounding, as a recursion would
    naive = integ[-1] - integ[-1 - N]
    tail = v[-2 * N - (steps % N):]
    restart = fresh = dtype(0)
    count = 0
    for k in range(tail.size):
        old = tail[k - N] if k >= N else dtype(0)
        fresh = fresh + tail[k]
        count += 1
        if count == N:
            restart, fresh, count = fresh, dtype(0), 0
        else:
            restart = restart + tail[k] - old
    exact = float(np.sum(v[-N:].astype(np.longdouble)))
    return abs(float(naive) - exact) / exact, abs(float(restart) - exact) / exact


def _float_poles(dc) -> tuple[float, float]:
    """Worst relative pole error of R̂ε^(-1)·C0 in float32: direct-form z polynomial vs the
    δ-operator sections (relative to each pole's distance from z = 1, i.e. in s)."""
    Ts = dc.Ts
    sos = np.vstack([dc.inverse_sections, dc.c0_sections])
    A = sections_state_space(sos, Ts)[0]
    z = np.linalg.eigvals(A)
    den = np.poly(z).real
    zf = np.roots(den.astype(np.float32).astype(float))
    direct = max(np.min(np.abs(zf - p)) / abs(p - 1) for p in z)
    worst = 0.0
    for _b0, _b1, b2, a1, a2 in sos:
        if a2 == 0 and b2 == 0:
            continue
        exact = np.roots([1.0, a1, a2])
        rounded = np.roots(np.array([1.0, a1, a2], np.float32).astype(float))
        worst = max(worst, max(np.min(np.abs(rounded - p)) / abs(p) for p in exact))
    return float(direct), float(worst)


def main() -> str:
    arm = sp.FlexibleArm.thesis()
    d = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    cv = sp.SmithPredictor(d, 20.0, modes_hat=arm)
    dc = sp.discretise(cv, 0.001, H=sp.reference_filter(design=d))
    with tempfile.TemporaryDirectory() as tmp:
        res = {p: _compiled(dc, p, Path(tmp)) for p in ("double", "float")}
    state = _new_state(dc)
    n = 20_000
    t0 = time.perf_counter()
    for k in range(n):
        _step(state, 1.0, 1e-3 * (k % 97))
    py_ns = (time.perf_counter() - t0) / n * 1e9
    drift = {name: _drift(dc.N, 2_000_000, t) for name, t in (("double", np.float64),
                                                                ("float", np.float32))}
    direct, delta = _float_poles(dc)
    text = "\n".join([
        "## Digital controller (C export)",
        "",
        "Design 2.3.3 with H, thesis arm, Ts = 1 ms (window N = 200). `cc -O2`, best of 3 runs "
        "of 2·10^7 steps; the Python reference is `DiscreteController.step`.",
        "",
        "| implementation | ns per step | state (bytes) |",
        "|---|---|---|",
        f"| C, double | {res['double']['ns_per_step']:.1f} | "
        f"{res['double']['state_bytes']:.0f} |",
        f"| C, float | {res['float']['ns_per_step']:.1f} | {res['float']['state_bytes']:.0f} |",
        f"| Python reference | {py_ns:.0f} | |",
        "",
        "Window sum after 2·10^6 samples of a biased noisy input, relative error: naive form "
        f"(integrator minus delayed integrator) {drift['double'][0]:.1e} in double, "
        f"{drift['float'][0]:.1e} in float; running sum restarted exactly every N steps (even "
        "without the compensation the controller adds) "
        f"{drift['double'][1]:.1e} in double, {drift['float'][1]:.1e} in float.",
        "",
        f"Float32 coefficients, worst relative pole error of R̂ε^(-1)·C0: one direct-form "
        f"z polynomial {direct:.2e}, δ-operator sections {delta:.2e} (the float export "
        "keeps only R̂ε^(-1)'s coefficients in float; C0's and H's are double-float pairs).",
        "",
    ])
    print(text)
    return text


if __name__ == "__main__":
    main()
