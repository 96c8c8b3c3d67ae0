"""Exact-delay fits to frequency-response data (smithpred.identify.frequency, .model)."""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import DimensionMismatchError, InvalidParameterError, PoorFitWarning
from smithpred.identify.model import ArmModel

from .conftest import TWO_MODES, arm_with, clean_record, noisy

#: The goals of issue 16 (relative errors), per parameter kind.
GOALS = {"K": 0.02, "Td": 0.02, "omega": 0.01, "zeta": 0.20}


def _goal(name: str) -> float:
    return GOALS["zeta" if name.startswith("zeta") else "omega" if name.startswith("omega")
                 else name]


def test_log_jacobian_matches_finite_differences():
    model = ArmModel(2)
    x = model.x_of(TWO_MODES)
    s = 1j * np.geomspace(1.0, 500.0, 30)
    _, J = model.log_response(x, s)
    for j in range(model.size):
        dx = np.zeros(model.size)
        dx[j] = 1e-6
        fd = (model.log_response(x + dx, s)[0] - model.log_response(x - dx, s)[0]) / 2e-6
        assert np.allclose(J[:, j], fd, rtol=1e-6, atol=1e-7)
    # the physical Jacobian: parameters in the order of FlexibleArm.parameters()
    Jp = model.physical_jacobian(x, s)
    base = TWO_MODES.parameters()
    for j, name in enumerate(model.names()):
        step = 1e-6 * base[name]
        up = TWO_MODES.with_parameters(**{name: base[name] + step}).transfer_function()
        dn = TWO_MODES.with_parameters(**{name: base[name] - step}).transfer_function()
        fd = np.log(up.evaluate(s) / dn.evaluate(s)) / (2 * step)
        assert np.allclose(Jp[:, j], fd, rtol=1e-5, atol=1e-8), name


@pytest.mark.parametrize("n_modes", [0, 1, 2])
def test_noise_free_data_give_the_arm_back(n_modes):
    arm = sp.FlexibleArm(K=5.0, Td=0.05, omega0=40.0, zeta0=0.3) if n_modes == 0 \
        else arm_with(n_modes)
    w = np.geomspace(1.0, 400.0, 300)
    fit = sp.identify_frequency_response(w, arm.transfer_function().frequency_response(w),
                                         n_modes=n_modes, starts=3)
    for name, value in arm.parameters().items():
        assert fit.arm.parameters()[name] == pytest.approx(value, rel=1e-6), name
    assert fit.quality == "good" and fit.notes == ()
    assert fit.fit_percent > 99.9999


@pytest.mark.parametrize("n_modes", [1, 2])
def test_goals_at_20_db_from_60_s_of_multisine(n_modes):
    """Issue 16's goals on one seeded record (the 50-record coverage is benchmarks/)."""
    ms, y = clean_record(n_modes)
    frd = sp.frequency_response_from_data(ms.t, ms.u, noisy(y, seed=11), periods=ms.periods)
    fit = sp.identify_frequency_response(frd.omega, frd.response, n_modes=n_modes,
                                         weights=1 / frd.std, starts=4)
    truth = arm_with(n_modes).parameters()
    got = fit.arm.parameters()
    for name, value in truth.items():
        assert abs(got[name] / value - 1) <= _goal(name), name
    assert fit.quality == "good"
    # weights 1/std: the residual scale is the noise's (1 within sampling error)
    assert 0.8 < fit.noise_scale < 1.25
    ci = fit.ci(0.999)
    assert all(ci[name].contains(value) for name, value in truth.items())
    assert all(fit.std[name] > 0 for name in truth)


def test_intervals_widen_with_level_and_match_the_t_quantile():
    arm = sp.FlexibleArm.thesis()
    w = np.geomspace(2.0, 300.0, 120)
    rng = np.random.default_rng(5)
    H = arm.transfer_function().frequency_response(w) * (1 + 0.01 * (
        rng.standard_normal(w.size) + 1j * rng.standard_normal(w.size)))
    fit = sp.identify_frequency_response(w, H, n_modes=1, starts=2)
    from scipy.stats import t as student

    q = student.ppf(0.975, fit.dof)
    iv = fit.ci(0.95)["Td"]
    assert (iv.upper - iv.lower) / 2 == pytest.approx(q * fit.std["Td"], rel=1e-12)
    assert fit.ci(0.99)["Td"].upper > iv.upper
    assert fit.dof == 2 * w.size - 8
    with pytest.raises(InvalidParameterError, match="level"):
        fit.ci(1.5)


def test_uncertainty_weight_is_stable_and_bounds_the_missing_mode():
    ms, y = clean_record(2)
    frd = sp.frequency_response_from_data(ms.t, ms.u, noisy(y, seed=2), periods=ms.periods)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PoorFitWarning)
        right = sp.identify_frequency_response(frd.omega, frd.response, n_modes=2,
                                               weights=1 / frd.std, starts=2)
        short = sp.identify_frequency_response(frd.omega, frd.response, n_modes=1,
                                               weights=1 / frd.std, starts=2)
    for fit in (right, short):
        W = fit.uncertainty_weight
        assert isinstance(W, control.TransferFunction)
        assert np.all(np.real(W.poles()) < 0) and np.all(np.real(W.zeros()) < 0)
    wgrid = np.geomspace(*right.omega_band, 200)
    # the right model: a truth within its intervals is bounded by |W| over the band
    true = TWO_MODES.transfer_function().frequency_response(wgrid)
    model = right.arm.transfer_function().frequency_response(wgrid)
    magW = np.abs(right.uncertainty_weight(1j * wgrid))
    assert np.mean(np.abs(true / model - 1) <= magW) > 0.95
    # the one-mode model misses the pair at 210/240 rad/s: |W| is large there, small below
    magS = np.abs(short.uncertainty_weight(1j * np.array([240.0])))
    assert magS[0] > 0.5 > 5 * np.max(magW[wgrid < 50])


@pytest.mark.parametrize(("omega", "response", "kw", "error", "match"), [
    (np.r_[1.0, 3.0, 2.0] , np.ones(3), {}, InvalidParameterError, "increasing"),
    (np.geomspace(1, 10, 20), np.ones(19), {}, DimensionMismatchError, "19"),
    (np.geomspace(1, 10, 20), np.r_[np.ones(19), np.nan], {}, InvalidParameterError, "NaN"),
    (np.geomspace(1, 10, 10), np.ones(10), {}, InvalidParameterError, "at least 16"),
    (np.geomspace(1, 10, 20), np.ones(20), {"weights": np.ones(3)}, DimensionMismatchError,
     "weights"),
    (np.geomspace(1, 10, 20), np.ones(20), {"coherence": np.full(20, 2.0)},
     InvalidParameterError, "coherence"),
    (np.geomspace(1, 10, 20), np.ones(20), {"n_modes": -1}, InvalidParameterError, "n_modes"),
])
def test_bad_frequency_data_raise_typed_errors(omega, response, kw, error, match):
    kw = {"n_modes": 1, **kw} if "n_modes" not in kw else kw
    with pytest.raises(error, match=match):
        sp.identify_frequency_response(omega, response, **kw)


def test_data_the_model_cannot_explain_are_flagged_poor():
    rng = np.random.default_rng(0)
    w = np.geomspace(1.0, 300.0, 100)
    H = rng.standard_normal(w.size) + 1j * rng.standard_normal(w.size)
    with pytest.warns(PoorFitWarning):
        fit = sp.identify_frequency_response(w, H, n_modes=1, starts=2)
    assert fit.quality == "poor" and fit.notes


def test_welch_estimate_with_coherence_weights():
    """A random (non-periodic) input: Welch H1 estimate, weights from the coherence."""
    arm = sp.FlexibleArm.thesis()
    rng = np.random.default_rng(2)
    t = np.arange(20000) * 0.002
    u = rng.standard_normal(t.size)
    y = np.asarray(sp.simulate(arm.transfer_function(), t, u).y)
    frd = sp.frequency_response_from_data(t, u, y + 0.01 * np.std(y) * rng.standard_normal(
        y.size))
    band = (frd.omega > 3) & (frd.omega < 300)
    fit = sp.identify_frequency_response(frd.omega[band], frd.response[band], n_modes=1,
                                         coherence=frd.coherence[band], starts=3)
    got = fit.arm.parameters()
    for name, value in arm.parameters().items():
        assert abs(got[name] / value - 1) <= _goal(name), name
