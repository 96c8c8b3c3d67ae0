"""Padé approximation: coefficients, realisation, and convergence on the thesis loop."""

import control
import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import InvalidParameterError
from smithpred.lti import pade_coefficients


@pytest.mark.parametrize(
    ("n", "den"),
    [
        # (n, n) Padé of e^(-tau s), denominator in ascending powers of (tau s):
        (1, [1, 1 / 2]),
        (2, [1, 1 / 2, 1 / 12]),
        (3, [1, 1 / 2, 1 / 10, 1 / 120]),
        (4, [1, 1 / 2, 3 / 28, 1 / 84, 1 / 1680]),
    ],
)
def test_pade_coefficients_are_the_classical_ones(n, den):
    tau = 0.2
    num_c, den_c = pade_coefficients(tau, n)
    expected_den = np.array(den) * tau ** np.arange(n + 1)
    expected_num = expected_den * (-1.0) ** np.arange(n + 1)
    assert np.allclose(den_c[::-1], expected_den, rtol=1e-14)
    assert np.allclose(num_c[::-1], expected_num, rtol=1e-14)


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_pade_of_delay_matches_python_control(n):
    tau = 0.2
    w = np.logspace(-2, 2, 50)
    ours = control.frequency_response(sp.delay(tau).pade(n), w).complex
    num, den = control.pade(tau, n)
    ref = control.frequency_response(control.tf(num, den), w).complex
    assert np.allclose(ours, ref, rtol=1e-9, atol=1e-12)
    assert sp.delay(tau).pade(n).nstates == n


def _thesis_loop():
    C0 = sp.tf([2.2, 1.0], [1.0, -0.2])
    integ = sp.tf([1.0], [1.0, 0.0])
    plant = 20.0 * integ * sp.delay(0.2)
    controller = (1.0 / 20.0) * sp.feedback(C0, integ * (1.0 - sp.delay(0.2)))
    return sp.feedback(plant * controller, 1.0)


def test_pade_thesis_loop_is_finite_and_converges():
    T = _thesis_loop()
    w = np.logspace(-3, np.log10(30.0), 300)
    exact = T.frequency_response(w)
    errors = []
    for n in range(1, 11):
        approx = control.frequency_response(T.pade(n), w).complex
        assert np.all(np.isfinite(approx))
        errors.append(np.max(np.abs(approx - exact)))
    assert all(b < a for a, b in zip(errors[2:], errors[3:], strict=False))
    assert errors[-1] < 1e-9  # Padé(10) on |w| <= 30 rad/s
    assert errors[0] > 1e-2


def test_per_delay_orders():
    g = sp.delay(0.1) * sp.tf([1.0], [1.0, 1.0]) + sp.delay(0.3)
    p = g.pade([2, 4])
    assert p.nstates == 1 + 2 + 4
    with pytest.raises(InvalidParameterError):
        g.pade([2])
    with pytest.raises(InvalidParameterError):
        g.pade(-1)


def test_rational_system_pade_is_itself():
    g = sp.tf([1.0, 3.0], [1.0, 2.0, 5.0])
    w = np.array([0.1, 1.0])
    assert np.allclose(control.frequency_response(g.pade(3), w).complex, g.frequency_response(w))
