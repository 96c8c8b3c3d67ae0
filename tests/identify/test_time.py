"""Output-error fits to time records, open and closed loop (smithpred.identify.time)."""

from __future__ import annotations

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import DimensionMismatchError, InvalidParameterError, InvalidSystemError

from .conftest import TS, noisy
from .test_frequency import _goal

ARM = sp.FlexibleArm.thesis()


def _check_goals(fit: sp.Identification) -> None:
    got = fit.arm.parameters()
    for name, value in ARM.parameters().items():
        assert abs(got[name] / value - 1) <= _goal(name), name
    assert fit.quality == "good"


def test_open_loop_record_with_offset_and_drift():
    ms = sp.multisine(5.0, 250.0, 15.0, TS)          # a short record keeps the test fast
    y = np.asarray(sp.simulate(ARM.transfer_function(), ms.t, ms.u).y)
    y = noisy(y, seed=4) + 2.0 + 0.3 * ms.t          # initial velocity and a torque offset
    fit = sp.identify_time_response(ms.t, ms.u, y, n_modes=1, periods=ms.periods, starts=2)
    _check_goals(fit)
    assert fit.residuals.shape == y.shape
    # the residual is the noise: its RMS is the added noise's (SNR 20 dB of the clean signal)
    clean = np.asarray(sp.simulate(ARM.transfer_function(), ms.t, ms.u).y)
    assert np.std(fit.residuals) == pytest.approx(np.sqrt(np.mean(clean**2)) / 10, rel=0.05)
    ci = fit.ci(0.999)
    assert all(ci[n].contains(v) for n, v in ARM.parameters().items())


def test_closed_loop_record_with_the_known_smith_predictor():
    d = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    cv = sp.SmithPredictor(d, K_hat=20.0, modes_hat=ARM)
    H = sp.reference_filter(100.0)   # a filter that leaves the modes excited
    ms = sp.multisine(5.0, 250.0, 12.0, TS)
    y = np.asarray(sp.simulate(sp.velocity_loop(ARM, cv, H)["y", "r"], ms.t, ms.u).y)
    fit = sp.identify_time_response(ms.t, ms.u, noisy(y, seed=1), n_modes=1, loop=(cv, H),
                                    periods=ms.periods, starts=2)
    _check_goals(fit)


def test_too_little_excitation_is_refused():
    t = np.arange(5000) * TS
    u = np.sin(3.0 * t)
    y = np.asarray(sp.simulate(ARM.transfer_function(), t, u).y)
    with pytest.raises(InvalidParameterError, match="too little excitation"):
        sp.identify_time_response(t, u, y, n_modes=1)


@pytest.mark.parametrize(("t", "u", "y", "error"), [
    (np.r_[0.0, 0.1, 0.2, 0.2], np.r_[0, 1, 0, 1.0], np.ones(4), InvalidParameterError),
    (np.r_[0.0, 0.1, 0.3, 0.4], np.r_[0, 1, 0, 1.0], np.ones(4), InvalidParameterError),
    (np.arange(4.0), np.r_[0, 1, 0, 1.0], np.r_[0, np.nan, 0, 1.0], InvalidParameterError),
    (np.arange(4.0), np.r_[0, 1, 0, 1.0], np.ones(5), DimensionMismatchError),
])
def test_bad_records_raise_typed_errors(t, u, y, error):
    with pytest.raises(error):
        sp.identify_time_response(t, u, y, n_modes=1)


def test_a_loop_that_is_not_a_controller_is_refused():
    ms = sp.multisine(5.0, 50.0, 5.0, 0.01)
    with pytest.raises(InvalidSystemError):
        sp.identify_time_response(ms.t, ms.u, ms.u, n_modes=0, loop=("not a controller", None))
