"""Tests of smithpred.simulate.metrics against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smithpred as sp
from smithpred.errors import DimensionMismatchError, InvalidParameterError


def second_order_step(t, wn, z):
    wd = wn * np.sqrt(1 - z * z)
    return 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))


@pytest.mark.parametrize("n", [101, 1001, 20001])
def test_first_order_closed_forms(n):
    # y = 1 - e^(-t/τ): 2 % settling at -τ ln 0.02, 10-90 % rise τ ln 9, no overshoot.
    tau = 0.7
    t = np.linspace(0.0, 10.0, n)
    info = sp.step_info(t, 1 - np.exp(-t / tau), steady_state=1.0)
    h = t[1]
    # linear interpolation between samples: error O(h²) (not snapped to the grid, O(h))
    assert info.settling_time == pytest.approx(-tau * np.log(0.02), abs=0.3 * h * h + 1e-12)
    assert info.rise_time == pytest.approx(tau * np.log(9.0), abs=0.6 * h * h + 1e-12)
    assert info.overshoot_pct == 0.0
    assert info.peak == pytest.approx(1 - np.exp(-10 / tau))
    assert info.peak_time == 10.0
    assert info.steady_state == 1.0


@pytest.mark.parametrize("z", [0.1, 0.3, 0.6])
def test_second_order_overshoot_and_peak_time(z):
    # overshoot exp(-πζ/√(1-ζ²)), peak time π/ω_d (Ogata, Modern Control Engineering §5-3)
    wn = 2.0
    t = np.linspace(0.0, 30.0, 3001)
    info = sp.step_info(t, second_order_step(t, wn, z), steady_state=1.0)
    overshoot = 100 * np.exp(-np.pi * z / np.sqrt(1 - z * z))
    assert info.overshoot_pct == pytest.approx(overshoot, abs=1e-4)
    assert info.peak_time == pytest.approx(np.pi / (wn * np.sqrt(1 - z * z)), abs=1e-4)
    assert info.peak == pytest.approx(1 + overshoot / 100, abs=1e-6)


def test_settling_time_of_underdamped_response_against_a_root_find():
    from scipy.optimize import brentq

    wn, z = 2.0, 0.3
    t = np.linspace(0.0, 30.0, 3001)
    y = second_order_step(t, wn, z)
    info = sp.step_info(t, y, steady_state=1.0)
    # last exit from the band: the root of |y - 1| - 0.02 bracketed around the estimate
    f = lambda s: abs(second_order_step(s, wn, z) - 1) - 0.02  # noqa: E731
    k = int(np.flatnonzero(np.abs(y - 1) > 0.02)[-1])
    exact = brentq(f, t[k], t[k + 1])
    assert info.settling_time == pytest.approx(exact, abs=1e-4)


def test_negative_step_and_offset_start():
    t = np.linspace(0.0, 10.0, 1001)
    y = 3.0 - 2.0 * second_order_step(t, 2.0, 0.3)  # from 3 down to 1, undershooting below 1
    info = sp.step_info(t, y, steady_state=1.0)
    assert info.overshoot_pct == pytest.approx(100 * np.exp(-np.pi * 0.3 / np.sqrt(0.91)),
                                               abs=1e-3)
    assert info.peak == pytest.approx(3.0)  # largest |y|, at t = 0
    assert info.peak_time == 0.0


def test_default_steady_state_is_last_sample():
    t = np.linspace(0.0, 5.0, 51)
    assert sp.step_info(t, 1 - np.exp(-t)).steady_state == pytest.approx(1 - np.exp(-5.0))


def test_unsettled_response_gives_nan():
    t = np.linspace(0.0, 1.0, 11)
    info = sp.step_info(t, t, steady_state=2.0)
    assert np.isnan(info.settling_time)


def test_integral_criteria_closed_forms():
    # e = t - 1 on [0, 2] (piecewise linear, exact): IAE 1, ISE 2/3, ITAE 1
    t = np.linspace(0.0, 2.0, 4)  # samples 0, 2/3, 4/3, 2: the zero crossing falls between
    e = t - 1
    assert sp.iae(t, e) == pytest.approx(1.0, abs=1e-14)
    assert sp.ise(t, e) == pytest.approx(2 / 3, abs=1e-14)
    assert sp.itae(t, e) == pytest.approx(1.0, abs=1e-14)
    # e = e^-t on [0, T]: 1 - e^-T, (1 - e^-2T)/2, 1 - (T + 1) e^-T (to O(h²))
    t = np.linspace(0.0, 5.0, 5001)
    e = np.exp(-t)
    assert sp.iae(t, e) == pytest.approx(1 - np.exp(-5), abs=1e-7)
    assert sp.ise(t, e) == pytest.approx((1 - np.exp(-10)) / 2, abs=1e-7)
    assert sp.itae(t, e) == pytest.approx(1 - 6 * np.exp(-5), abs=1e-7)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=2, max_size=30), st.floats(0.1, 3.0))
def test_integral_criteria_properties(values, scale):
    t = np.linspace(0.0, 1.0, len(values))
    e = np.array(values)
    assert sp.iae(t, e) >= abs(np.trapezoid(e, t)) - 1e-12
    assert sp.iae(t, scale * e) == pytest.approx(scale * sp.iae(t, e), rel=1e-12, abs=1e-12)
    assert sp.ise(t, e) >= 0
    assert sp.itae(t, e) <= sp.iae(t, e) + 1e-12  # t <= 1


def test_metrics_bad_input():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(InvalidParameterError, match="settling_band"):
        sp.step_info(t, t, settling_band=1.5)
    with pytest.raises(DimensionMismatchError):
        sp.step_info(t, t[:-1])
    with pytest.raises(InvalidParameterError, match="finite"):
        sp.step_info(t, np.full(11, np.nan))
    with pytest.raises(InvalidParameterError, match="change the output"):
        sp.step_info(t, np.ones(11))
    with pytest.raises(InvalidParameterError, match="increasing"):
        sp.iae(t[::-1], t)
    with pytest.raises(InvalidParameterError, match="steady_state"):
        sp.step_info(t, t, steady_state=np.inf)
