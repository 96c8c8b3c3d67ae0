"""Distributed delays: the moving integral M_T(s) = (1 − e^(−Ts))/s as a DelayLTI channel."""

from __future__ import annotations

import control
import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smithpred as sp
from smithpred.errors import DimensionMismatchError, InvalidParameterError
from smithpred.lti import lower_distributed, pade_delay, pade_moving_integral
from smithpred.lti.system import moving_integral_derivative, moving_integral_response

mp.mp.dps = 40


def _mp_moving_integral(s: complex, tau: float) -> complex:
    z = mp.mpc(s.real, s.imag)
    return complex((1 - mp.exp(-z * tau)) / z)


@pytest.mark.parametrize("s", [1e-12j, 1e-8 + 1e-8j, 1e-5j, 3e-3 - 2e-3j, 0.9j / 0.2, 4.9 / 0.2,
                               1.1j / 0.2, 7.0 + 40j, -3.0 + 2j, 2e3j])
def test_evaluation_has_full_relative_accuracy(s):
    # against 40-digit mpmath: a few ulps near s = 0 and on both sides of the switch |s τ| = 1
    # between the Taylor series and the closed form; far out, e^(−sτ) has condition |sτ|
    ref = _mp_moving_integral(s, 0.2)
    got = complex(moving_integral_response(np.array([s]), np.array([0.2]))[0])
    assert abs(got - ref) <= 4e-16 * max(1.0, abs(0.2 * s)) * abs(ref)


@pytest.mark.parametrize("s", [0j, 1e-9j, 3e-3 - 2e-3j, 0.95j / 0.2, 1.05j / 0.2, 7.0 + 40j,
                               -3.0 + 2j])
def test_derivative_has_full_relative_accuracy(s):
    # M_τ'(s) (Newton's method on χ uses it) against mpmath's derivative of the closed form
    tau = 0.2
    z = mp.mpc(s.real, s.imag)
    with mp.workdps(50):
        ref = complex(mp.diff(lambda x: (1 - mp.exp(-x * tau)) / x if x != 0 else mp.mpf(tau),
                              z if s != 0 else mp.mpf("1e-30")))
    got = complex(moving_integral_derivative(np.array([s]), np.array([tau]))[0])
    assert abs(got - ref) <= 8e-16 * max(1.0, abs(tau * s)) ** 2 * abs(ref)


def test_element_and_validation():
    M = sp.moving_integral(0.3)
    assert (M.nstates, M.ndelays, M.distributed, M.has_distributed) == (0, 1, (True,), True)
    assert M.evaluate(0.0) == pytest.approx(0.3, rel=1e-15)
    assert repr(M) == "DelayLTI((1 - e^(-0.3s))/s)"
    assert sp.moving_integral(0.0).evaluate(2j) == 0
    assert sp.delay(0.3).distributed == (False,)
    with pytest.raises(InvalidParameterError, match="T"):
        sp.moving_integral(-1.0)
    with pytest.raises(DimensionMismatchError, match="distributed"):
        sp.DelayLTI(A=M.A, B1=M.B1, B2=M.B2, C1=M.C1, C2=M.C2, D11=M.D11, D12=M.D12,
                    D21=M.D21, D22=M.D22, tau=M.tau, distributed=(True, False))
    with pytest.raises(InvalidParameterError, match="distributed"):
        sp.DelayLTI(A=M.A, B1=M.B1, B2=M.B2, C1=M.C1, C2=M.C2, D11=M.D11, D12=M.D12,
                    D21=M.D21, D22=M.D22, tau=M.tau, distributed=(1,))


def test_algebra_carries_the_flags():
    # M in series, in feedback and inverted-around: the flags follow their channels and the
    # transfer functions are the closed forms
    s = np.array([0.4j, 1.0 + 2j, 10j])
    M = (1 - np.exp(-0.2 * s)) / s
    G = sp.tf([1.0], [1.0, 1.0]) * sp.delay(0.1)
    L = sp.feedback(sp.tf([2.0, 1.0], [1.0, 3.0]), sp.moving_integral(0.2)) * G
    assert L.distributed.count(True) == 1 and L.distributed.count(False) == 1
    C = (2 * s + 1) / (s + 3)
    ref = C / (1 + C * M) * np.exp(-0.1 * s) / (s + 1)
    np.testing.assert_allclose(L.evaluate(s), ref, rtol=1e-13)
    both = sp.append(sp.delay(0.5), sp.moving_integral(0.2), sp.delay(0.1))
    assert both.distributed == (False, True, False)
    assert both[1, 1].distributed == (False, True, False)


def _horner(coefficients, z):
    acc = mp.mpc(0)
    for c in coefficients:
        acc = acc * z + c
    return acc


def test_type_2_cv_near_zero_against_mpmath():
    # the 2.3.2 (type-2) Cv1 = C0/(1 + C0 M)/K̂ at 1e-5 rad/s: (1/s)(1 − e^(−T̂d s)) lost 13 %
    # (eps/(|s| T̂d) in M, amplified by the double zero of 1 + C0 M); the exact element leaves
    # only the cancellation in 1 + C0 M itself (~eps/|s T̂d|², here about 1e-7)
    d = sp.design.constant_ramp_rejection(1.75, 0.75, 0.2)
    num = [mp.mpf(float(x)) for x in d.C0.num[0][0]]
    den = [mp.mpf(float(x)) for x in d.C0.den[0][0]]
    cv = sp.SmithPredictor(d, 20.0)
    for w, tol in ((1e-5, 1e-6), (1e-3, 1e-9), (1.0, 1e-14)):
        z = mp.mpc(0, w)
        c0 = _horner(num, z) / _horner(den, z)
        ref = complex(c0 / (1 + c0 * (1 - mp.exp(-z / 5)) / z) / 20)
        assert abs(cv.Cv1.evaluate(1j * w) - ref) <= tol * abs(ref)


@pytest.mark.parametrize("order", [1, 2, 3, 6])
def test_pade_cancels_the_factor_s(order):
    # (1 − Padé_n(e^(−τ s)))/s: n states, value τ at 0 (no pole there), equal to the
    # uncancelled form away from 0
    P = pade_moving_integral(0.25, order)
    assert P.nstates == order
    assert np.min(np.abs(P.poles_rational())) > 1.0
    assert P.evaluate(0.0) == pytest.approx(0.25, rel=1e-14)
    s = np.array([0.7j, 3.0 + 5j, 30j])
    ref = (1 - pade_delay(0.25, order).evaluate(s)) / s
    np.testing.assert_allclose(P.evaluate(s), ref, rtol=1e-12)
    assert pade_moving_integral(0.25, 0).evaluate(1j) == 0


def test_pade_of_a_system_with_distributed_channels_converges():
    L = sp.feedback(sp.tf([2.0, 1.0], [1.0, 3.0]), sp.moving_integral(0.2)) * sp.delay(0.1)
    s = np.array([0.5j, 2j, 5j])
    errors = [np.max(np.abs(np.atleast_1d(control.evalfr(L.pade(n), s[0])) - L.evaluate(s[0])))
              for n in (1, 2, 4)]
    assert errors[2] < errors[1] < errors[0] and errors[2] < 1e-6


def _random_mixed(seed: int) -> sp.DelayLTI:
    rng = np.random.default_rng(seed)
    n, nu, ny, nw = 3, 2, 2, 3
    A = rng.normal(size=(n, n)) - 3 * np.eye(n)
    flags = tuple(bool(f) for f in rng.integers(0, 2, nw))
    D22 = 0.3 * rng.normal(size=(nw, nw)) * np.array(flags)[None, :]  # cycles via windows only
    return sp.DelayLTI(A=A, B1=rng.normal(size=(n, nu)), B2=rng.normal(size=(n, nw)),
                       C1=rng.normal(size=(ny, n)), C2=rng.normal(size=(nw, n)),
                       D11=rng.normal(size=(ny, nu)), D12=rng.normal(size=(ny, nw)),
                       D21=rng.normal(size=(nw, nu)), D22=D22,
                       tau=rng.uniform(0.05, 1.0, nw), distributed=flags)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_lowering_keeps_the_transfer_matrix(seed):
    # property: the integrator + point-delay realisation has the same transfer matrix, one
    # more state per distributed channel and only point delays
    sys = _random_mixed(seed)
    low = lower_distributed(sys)
    assert not low.has_distributed and low.nstates == sys.nstates + sum(sys.distributed)
    s = np.array([0.3j, 1.0 + 2j, 7j])
    np.testing.assert_allclose(low.evaluate(s), sys.evaluate(s), rtol=1e-9, atol=1e-12)


def test_simulated_window_integral_is_exact_from_rest():
    # y(t) = ∫_{t−T}^t u for u = 1 + t: y = t + t²/2 for t < T, T + T(2t − T)/2 after
    T = 0.3
    t = np.linspace(0.0, 1.0, 101)
    r = sp.simulate(sp.moving_integral(T), t, 1.0 + t)
    ref = np.where(t < T, t + t**2 / 2, T + T * (2 * t - T) / 2)
    np.testing.assert_allclose(r.y, ref, atol=1e-12)
