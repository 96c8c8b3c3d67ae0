"""Multisine and nonparametric frequency response (smithpred.identify.experiment)."""

from __future__ import annotations

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import DimensionMismatchError, InvalidParameterError

G1 = sp.tf([2.0], [1.0, 2.0])


def test_multisine_lines_rms_and_period():
    ms = sp.multisine(1.0, 40.0, 30.0, 0.01, amplitude=2.5, seed=3)
    n = round(ms.period_s / ms.Ts)
    assert ms.periods * n == ms.u.size
    assert np.allclose(ms.u[:n], ms.u[n:2 * n])
    assert np.sqrt(np.mean(ms.u**2)) == pytest.approx(2.5, rel=1e-12)
    # the DFT of one period is non-zero exactly on the harmonics in [omega_min, omega_max]
    U = np.abs(np.fft.rfft(ms.u[:n]))
    k = np.flatnonzero(U > 1e-9 * U.max())
    assert np.allclose(2 * np.pi * k / ms.period_s, ms.omega)
    assert ms.omega[0] >= 1.0 and ms.omega[-1] <= 40.0
    assert 2 * np.pi / ms.period_s <= 1.0
    assert np.allclose(U[k], U[k][0])                      # flat amplitude spectrum
    # Schroeder phases: crest factor far below the sqrt(2 L) of equal phases
    assert np.max(np.abs(ms.u)) / 2.5 < 2.5 < np.sqrt(2 * ms.omega.size)
    assert np.allclose(ms(ms.t[:50]), ms.u[:50], atol=1e-12)


def test_multisine_rejects_bad_band_and_short_record():
    with pytest.raises(InvalidParameterError, match="Nyquist"):
        sp.multisine(1.0, 400.0, 10.0, 0.01)
    with pytest.raises(InvalidParameterError, match="omega_max"):
        sp.multisine(5.0, 2.0, 10.0, 0.01)
    with pytest.raises(InvalidParameterError, match="one period"):
        sp.multisine(0.1, 2.0, 10.0, 0.01)
    with pytest.raises(sp.errors.WorkLimitError):
        sp.multisine(1.0, 2.0, 1e4, 1e-4, limits=sp.Limits(max_simulation_steps=1000))


def test_periodic_estimate_is_exact_without_noise_despite_offset_and_drift():
    ms = sp.multisine(1.0, 30.0, 40.0, 0.01)
    y = sp.simulate(G1 * sp.tf([1.0], [1.0, 0.0]) * sp.delay(0.1), ms.t, ms, max_step=0.001).y
    y = y + 3.0 + 0.7 * ms.t          # an output offset and a drift (constant torque offset)
    frd = sp.frequency_response_from_data(ms.t, ms.u, y, periods=ms.periods)
    exact = (G1 * sp.tf([1.0], [1.0, 0.0]) * sp.delay(0.1)).frequency_response(frd.omega)
    assert frd.method == "periodic"
    assert np.allclose(frd.omega, ms.omega)
    # simulate takes the input linear between internal steps h = 1 ms: each line is scaled by
    # the triangle kernel's sinc²(ωh/2) (to (ωh)²/12 = 8e-5 at 30 rad/s); with it, exact to the
    # simulator's tolerance (1e-6)
    h = 0.001
    assert np.max(np.abs(frd.response / exact - np.sinc(frd.omega * h / 2 / np.pi) ** 2)) < 2e-6
    assert np.all(frd.coherence > 1 - 1e-9)


def test_periodic_std_matches_the_actual_error():
    ms = sp.multisine(1.0, 80.0, 60.0, 0.005)
    h = 0.0005
    y = np.asarray(sp.simulate(G1, ms.t, ms, max_step=h).y)
    exact = G1.frequency_response(ms.omega) * np.sinc(ms.omega * h / 2 / np.pi) ** 2
    z = []
    for seed in range(6):
        noise = 0.05 * np.random.default_rng(seed).standard_normal(y.size)
        frd = sp.frequency_response_from_data(ms.t, ms.u, y + noise, periods=ms.periods)
        z.append(np.abs(frd.response - exact) ** 2 / frd.std**2)
    # std² estimates E|Ĝ - G|² from M - 1 periods (2(M - 2) real degrees of freedom), so the
    # normalised squared error has mean nu/(nu - 2) (an F(2, nu) variable)
    nu = 2 * (ms.periods - 2)
    assert np.mean(z) == pytest.approx(nu / (nu - 2), abs=0.2)


def test_welch_estimate_with_random_input():
    rng = np.random.default_rng(0)
    t = np.arange(20000) * 0.01
    u = rng.standard_normal(t.size)
    y = np.asarray(sp.simulate(G1, t, u).y) + 0.01 * rng.standard_normal(t.size)
    frd = sp.frequency_response_from_data(t, u, y, segments=16)
    band = (frd.omega > 0.5) & (frd.omega < 10.0)
    exact = G1.frequency_response(frd.omega[band])
    assert frd.method == "welch"
    assert np.median(np.abs(frd.response[band] / exact - 1)) < 0.05
    assert np.all(frd.coherence[band] > 0.9)


@pytest.mark.parametrize(("t", "u", "y", "error", "match"), [
    (np.r_[0.0, 0.1, 0.1, 0.3], np.ones(4), np.ones(4), InvalidParameterError, "increasing"),
    (np.r_[0.0, 0.1, 0.25, 0.3], np.r_[0, 1, 0, 1.0], np.ones(4), InvalidParameterError,
     "uniformly"),
    (np.arange(4.0), np.r_[0, 1, np.nan, 1], np.ones(4), InvalidParameterError, "NaN"),
    (np.arange(4.0), np.r_[0, 1, 0, 1.0], np.ones(3), DimensionMismatchError, "3"),
    (np.arange(5.0), np.r_[0, 1, 0, 1.0], np.ones(4), DimensionMismatchError, "5"),
    (np.arange(4.0), np.ones(4), np.ones(4), InvalidParameterError, "excite"),
])
def test_bad_records_raise_typed_errors(t, u, y, error, match):
    with pytest.raises(error, match=match):
        sp.frequency_response_from_data(t, u, y)


def test_periodic_needs_three_whole_periods():
    ms = sp.multisine(1.0, 10.0, 20.0, 0.01)
    with pytest.raises(InvalidParameterError, match="periods"):
        sp.frequency_response_from_data(ms.t, ms.u, ms.u, periods=2)
    with pytest.raises(InvalidParameterError, match="whole number"):
        sp.frequency_response_from_data(ms.t[:-1], ms.u[:-1], ms.u[:-1], periods=3)
