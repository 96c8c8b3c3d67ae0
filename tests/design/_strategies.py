"""Hypothesis strategies for random valid internal-model design problems."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st


@st.composite
def design_problem(draw, max_equations: int = 7):
    """Keyword arguments of a valid ``internal_model_design`` call (kept well conditioned)."""
    a = draw(st.floats(0.3, 4.0))
    Td_hat = draw(st.floats(0.02, 0.8))
    system_type = draw(st.integers(0, 2))
    n_sin = draw(st.integers(0, 2))
    omegas = sorted(draw(st.lists(st.floats(0.2, 6.0), min_size=n_sin, max_size=n_sin)))
    if n_sin == 2 and omegas[1] - omegas[0] < 0.3:
        omegas = [omegas[0], omegas[0] + 0.3 + (omegas[1] - omegas[0])]
    mults = draw(st.lists(st.integers(1, 2), min_size=n_sin, max_size=n_sin))
    r = system_type + 2 * sum(mults)
    if r > max_equations:
        mults = [1] * n_sin
        r = system_type + 2 * n_sin
    poles: list[complex] = []
    while len(poles) < r - 1:
        if r - 1 - len(poles) >= 2 and draw(st.booleans()):
            sigma, w = draw(st.floats(-5.0, -0.3)), draw(st.floats(0.2, 5.0))
            poles += [complex(sigma, w), complex(sigma, -w)]
        else:
            poles.append(complex(draw(st.floats(-6.0, -0.3)), 0.0))
    return {
        "Td_hat": Td_hat, "a": a, "system_type": system_type,
        "sinusoids": tuple(zip(omegas, mults, strict=True)), "free_poles": tuple(poles),
    }


def t0_reference(problem: dict, N: np.ndarray, s: np.ndarray, Td: float) -> np.ndarray:
    """T0 of docs/math/internal-model-design.md written out:
    ((a s + a²) D + s N)/((s + a)² D) · e^(−Td s)."""
    a = problem["a"]
    D = np.real(np.poly(problem["free_poles"])) if problem["free_poles"] else np.array([1.0])
    Ds, Ns = np.polyval(D, s), np.polyval(N, s)
    return ((a * s + a * a) * Ds + s * Ns) / ((s + a) ** 2 * Ds) * np.exp(-Td * s)


def pole_order_ratio(f, s0: complex, delta: float = 1e-3) -> float:
    """|f(s0 + δ/10)| / |f(s0 + δ)| along a diagonal direction: ≈ 10^m for a pole of order m."""
    u = delta * np.exp(1j * np.pi / 4)
    return float(abs(f(s0 + u / 10)) / abs(f(s0 + u)))
