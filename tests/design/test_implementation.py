"""Padé implementation of Cv1 (2.34), the static-gain compensation K1p and Table 2.1 (2.4)."""

from __future__ import annotations

import numpy as np
import pytest

import smithpred as sp
from smithpred.design import (
    SmithPredictor,
    constant_ramp_rejection,
    constant_ramp_sinusoid_rejection,
    constant_rejection,
    constant_sinusoid_rejection,
    internal_model_design,
    pade_implementation,
    table_2_1,
)
from smithpred.errors import InvalidParameterError, InvalidSystemError

S = np.array([0.05j, 0.4j, 1.1j, 3.3j, 9j, 40j]) + 0.02
PRESETS = {
    "2.3.1": lambda: constant_rejection(1.0, 0.2),
    "2.3.2": lambda: constant_ramp_rejection(1.75, 0.75, 0.2),
    "2.3.3": lambda: constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2),
    "2.3.4": lambda: constant_ramp_sinusoid_rejection(1.0, 2.0, 3.0, 1.0, 1.5, 0.2),
}


def pade2(T, s):
    """(2.4): e^(−Ts) ≈ (1 − Ts/2 + T²s²/12)/(1 + Ts/2 + T²s²/12)."""
    return (1 - T * s / 2 + T**2 * s**2 / 12) / (1 + T * s / 2 + T**2 * s**2 / 12)


def c0_of(design):
    n, d = design.C0.num[0][0], design.C0.den[0][0]
    return lambda s: np.polyval(n, s) / np.polyval(d, s)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_pade_cv1_matches_formula(name):
    d = PRESETS[name]()
    impl = pade_implementation(SmithPredictor(d, 20.0), order=2)
    C0 = c0_of(d)
    ref = C0(S) / (1 + C0(S) * (1 - pade2(0.2, S)) / S) / 20.0
    np.testing.assert_allclose(impl.Cv1(S), ref, rtol=1e-9)
    # K1p = 1 exactly: type m0 with m0 + 1 <= 2n = 4 (module docstring)
    assert impl.K1p == pytest.approx(1.0, abs=1e-12)
    # the type is kept exactly: the m0 lowest denominator coefficients are exact zeros
    den = np.asarray(impl.Cv1.den[0][0])
    assert impl.system_type == d.system_type
    assert np.all(den[len(den) - d.system_type:] == 0) and den[len(den) - d.system_type - 1] != 0
    # close to the exact Cv1 at low frequency (Padé error O((T s)^5))
    exact = SmithPredictor(d, 20.0).Cv1.evaluate(S[:2])
    np.testing.assert_allclose(impl.Cv1(S[:2]), exact, rtol=1e-4)


def test_full_cv_includes_the_flexible_inverse():
    d = PRESETS["2.3.3"]()
    arm = sp.FlexibleArm.thesis()
    c = SmithPredictor(d, 20.0, modes_hat=arm, eps=1e-3)
    impl = pade_implementation(c)
    np.testing.assert_allclose(
        sp.from_control(impl.Cv).evaluate(S), impl.Cv1(S) * c.inverse.evaluate(S), rtol=1e-9
    )


def test_sinusoid_poles_move_slightly():
    # 2.3.3 (3.1 example): the ±1.5j poles of Cv are only approximately kept by Padé(n)
    c = SmithPredictor(PRESETS["2.3.3"](), 20.0)
    shifts = [pade_implementation(c, order=n).sinusoid_poles[0] for n in (1, 2, 3)]
    assert all(sh.omega == 1.5 for sh in shifts)
    assert shifts[0].shift > shifts[1].shift > shifts[2].shift > 0
    # Padé(2): the pole lands 2.6e-6 rad/s from 1.5j, just right of the imaginary axis
    assert 1e-6 < shifts[1].shift < 5e-6 and shifts[1].relative_shift < 4e-6
    assert 0 < shifts[1].pole.real < 5e-6


def test_k1p_for_type_2_with_first_order_pade():
    # n = 1 keeps the double pole at 0 (m0 = 2 <= 2n) but not its residue (m0 + 1 > 2n): K1p ≠ 1.
    d = PRESETS["2.3.2"]()
    c = SmithPredictor(d, 20.0)
    impl = pade_implementation(c, order=1)
    raw = pade_implementation(c, order=1, compensate=False)
    assert abs(impl.K1p - 1) > 1e-4 and impl.K1p == raw.K1p and not raw.compensated
    # reference: the residue lim s² Cv1(s) of the exact Cv1, read off at small s
    s = 1e-3
    exact = (s**2 * c.Cv1.evaluate(s)).real
    assert impl.low_frequency_gain == pytest.approx(exact, rel=1e-2)
    assert (s**2 * impl.Cv1(s)).real == pytest.approx(exact, rel=1e-2)
    assert (s**2 * raw.Cv1(s)).real * impl.K1p == pytest.approx(exact, rel=1e-2)
    assert impl.system_type == 2


def test_type_0_dc_gain_is_kept():
    # type 0 (only a sinusoid): finite DC gain C0(0)/(K̂ (1 + C0(0) T̂d)), kept by every n >= 1
    d = internal_model_design(0.2, 1.0, 0, sinusoids=[(2.0, 1)], free_poles=[-1.0])
    C0 = c0_of(d)
    dc = C0(0.0) / (1 + C0(0.0) * 0.2) / 3.0
    impl = pade_implementation(SmithPredictor(d, 3.0), order=1)
    assert impl.system_type == 0 and impl.K1p == pytest.approx(1.0, abs=1e-12)
    assert impl.low_frequency_gain == pytest.approx(dc, rel=1e-12)
    assert impl.Cv1(0.0).real == pytest.approx(dc, rel=1e-12)


def test_order_too_low_for_the_type():
    d = internal_model_design(0.2, 1.0, 3, free_poles=[-1.0, -2.0])
    with pytest.raises(InvalidParameterError, match="order >= 2"):
        pade_implementation(SmithPredictor(d, 1.0), order=1)
    assert pade_implementation(SmithPredictor(d, 1.0), order=2).system_type == 3


@pytest.mark.parametrize("order", [0, -1, 1.5, True])
def test_bad_order(order):
    with pytest.raises(InvalidParameterError, match="order"):
        pade_implementation(SmithPredictor(PRESETS["2.3.1"](), 20.0), order=order)


def test_needs_a_smith_predictor():
    with pytest.raises(InvalidSystemError, match="SmithPredictor"):
        pade_implementation(PRESETS["2.3.1"]())


def test_table_2_1():
    t = table_2_1()
    assert [r.design for r in t.rows] == ["2.3.1", "2.3.2", "2.3.3", "2.3.4"]
    assert (t.order, t.K_hat, t.Td_hat) == (2, 20.0, 0.2)
    for row in t.rows:
        impl = pade_implementation(SmithPredictor(PRESETS[row.design](), 20.0))
        np.testing.assert_allclose(row.numerator, impl.Cv1.num[0][0], rtol=1e-12)
        np.testing.assert_allclose(row.denominator, impl.Cv1.den[0][0], rtol=1e-12)
        assert row.K1p == pytest.approx(1.0, abs=1e-12)
        # degree = deg C0 + n; the type shows as trailing zeros of the denominator
        assert len(row.denominator) == len(PRESETS[row.design]().C0.den[0][0]) + 2
    assert t.rows[0].system_type == 1 and t.rows[3].system_type == 2
    text = t.to_markdown()
    assert "| 2.3.3 |" in text and "omega_d = 1.5" in text


def test_pade_implementation_is_a_controller_for_the_loop_and_the_analysis():
    # The rational Cv closes the same loop as the block built by hand from impl.Cv:
    # y/r = P Cv/(1 + P Cv) and y/d = P/(1 + P Cv), evaluated independently below.
    arm = sp.FlexibleArm.thesis()
    cv = SmithPredictor(constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2), 20.0,
                        modes_hat=arm, eps=1e-3)
    impl = pade_implementation(cv, order=2)
    loop = sp.velocity_loop(arm, impl)
    w = np.logspace(-2, 2, 60)
    P = arm.transfer_function().frequency_response(w)
    C = sp.from_control(impl.Cv).frequency_response(w)
    assert np.allclose(loop["y", "r"].frequency_response(w), P * C / (1 + P * C), rtol=1e-9)
    assert np.allclose(loop["y", "d"].frequency_response(w), P / (1 + P * C), rtol=1e-9)
    G = sp.loop_gain(arm, impl)
    assert np.allclose(G.frequency_response(w), P * C, rtol=1e-9)
    assert sp.is_stable(loop)
