"""The Padé-consistent design: C0 solved for the Padé predictor keeps ±jω poles exact (2.4)."""

import contextlib
import io
import math

import numpy as np
import pytest

import smithpred as sp
from smithpred.design.interpolation import _taylor_delay, condition_residuals
from smithpred.errors import InvalidParameterError, ModellingAssumptionWarning
from smithpred.lti import pade_coefficients

ARM = sp.FlexibleArm.thesis()
D233 = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)


def _cv(design):
    return sp.SmithPredictor(design, K_hat=20.0, modes_hat=ARM)


def _axis_residual(impl, omega):
    """|den(jω)| / Σ|c_k| ω^k of Cv1's denominator: 0 iff jω is a pole, scale-free."""
    den = np.asarray(impl.Cv1.den[0][0], float)
    return abs(np.polyval(den, 1j * omega)) / np.polyval(np.abs(den), omega)


def test_taylor_of_the_pade_approximant():
    num, den = pade_coefficients(0.2, 2)
    s0 = 1.5j
    t = _taylor_delay(0.2, s0, 3, pade_order=2)
    assert t[0] == pytest.approx(np.polyval(num, s0) / np.polyval(den, s0), abs=1e-15)
    h = 1e-4          # first derivative by a central difference of the closed form
    f = lambda s: np.polyval(num, s) / np.polyval(den, s)  # noqa: E731
    assert t[1] == pytest.approx((f(s0 + h) - f(s0 - h)) / (2 * h), abs=1e-7)
    # at 0 the (2, 2) approximant matches e^(-0.2 s) to order 4
    exact = [(-0.2) ** k / math.factorial(k) for k in range(5)]
    np.testing.assert_allclose(_taylor_delay(0.2, 0j, 4, 2).real, exact, atol=1e-15)


def test_the_thesis_pade_implementation_moves_the_pole_into_the_right_half_plane():
    impl = sp.design.pade_implementation(_cv(D233))
    assert 2e-6 < impl.sinusoid_poles[0].pole.real < 3e-6        # +2.6e-6 ± 1.5j, issue #12
    assert _axis_residual(impl, 1.5) > 1e-7


def test_pade_consistent_design_has_its_poles_exactly_on_the_axis_and_a_stable_loop():
    dp = sp.design.pade_consistent_design(D233, order=2)
    np.testing.assert_allclose(dp.closed_loop_poles, D233.closed_loop_poles)   # kept
    assert dp.verify().max_relative < 1e-13                                     # Padé conditions
    exact = condition_residuals(dp.Td_hat, np.asarray(dp.C0.num[0][0]),
                                np.asarray(dp.C0.den[0][0]), dp.conditions)
    assert exact.max_relative > 1e-9            # ... which differ from the exact-delay ones
    impl = sp.design.pade_implementation(_cv(dp))
    assert impl.order == 2 and impl.system_type == 1
    assert _axis_residual(impl, 1.5) < 1e-14
    assert abs(impl.sinusoid_poles[0].pole.real) < 1e-12
    assert "pole at j1.5 kept on the axis" in repr(impl) and "warning" not in repr(impl)
    loop = sp.velocity_loop(ARM, impl)          # rational controller, exact-delay arm
    assert sp.is_stable(loop)
    # the 1.5 rad/s load is rejected exactly (the thesis's Padé Cv1: 4.5e-5)
    assert abs(loop["y", "d"].frequency_response([1.5])[0]) < 1e-12
    original = sp.velocity_loop(ARM, sp.design.pade_implementation(_cv(D233)))
    assert abs(original["y", "d"].frequency_response([1.5])[0]) > 1e-6


def test_general_design_with_two_sinusoids_and_order_three():
    d = sp.design.internal_model_design(0.15, 0.8, 1, sinusoids=[(1.0, 1), (3.0, 1)],
                                        free_poles=[-1 + 1j, -1 - 1j, -1 + 2j, -1 - 2j])
    dp = sp.design.pade_consistent_design(d, order=3)
    impl = sp.design.pade_implementation(sp.SmithPredictor(dp, K_hat=12.0))
    assert impl.order == 3                      # the order the design was solved for
    for w in (1.0, 3.0):
        assert _axis_residual(impl, w) < 1e-13


def test_bad_arguments_and_order_mismatch():
    with pytest.raises(InvalidParameterError, match="order"):
        sp.design.pade_consistent_design(D233, order=0)
    with pytest.raises(InvalidParameterError, match="design"):
        sp.design.pade_consistent_design(sp.tf([1], [1, 1]))
    type3 = sp.design.internal_model_design(0.2, 1.0, system_type=3, free_poles=[-2, -3])
    with pytest.raises(InvalidParameterError, match="order >= 2"):
        sp.design.pade_consistent_design(type3, order=1)
    dp = sp.design.pade_consistent_design(D233, order=2)
    with pytest.warns(ModellingAssumptionWarning, match="Padé order 2"):
        sp.design.pade_implementation(_cv(dp), order=3)


def test_cli_design_says_so_and_offers_the_consistent_design(tmp_path):
    from smithpred.cli import main

    path = tmp_path / "arm.toml"
    assert main(["init", str(path)]) == 0
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["design", str(path)]) == 0
    text = out.getvalue()
    assert ("warning: the internal-model pole(s) at j1.5 moved into the right half-plane"
            in text)
    assert "Padé-consistent design: C0 re-solved" in text
    assert "internal-model poles on the axis" in text
