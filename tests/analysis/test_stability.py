"""Exact stability verdicts (argument principle on χ) against closed forms, eigenvalues,
Padé models and simulation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.special import lambertw

import smithpred as sp
from smithpred.analysis import stability_report
from smithpred.analysis.charfun import characteristic_matrix, check_retarded
from smithpred.errors import UnsupportedOperationError
from smithpred.simulate import step_response

from .blocks import block_smith_loop_gain, integrator_delay


def lambert_rhp_count(K: float, L: float) -> int:
    """Roots of s + K e^(-L s) = 0 are s = W_k(-K L)/L (all branches); count Re > 0.
    Only branches |k| <= K L/(2π) + 2 can reach the right half plane."""
    kmax = int(K * L / (2 * np.pi)) + 3
    roots = [lambertw(-K * L, k) / L for k in range(-kmax, kmax + 1)]
    return sum(1 for r in roots if r.real > 0)


@given(K=st.floats(0.05, 50.0), L=st.floats(0.01, 2.0))
def test_integrator_delay_loop_closed_form(K, L):
    # closed form: K e^(-Ls)/s in unity feedback is stable iff K L < π/2
    assume(abs(K * L - np.pi / 2) > 1e-3)
    report = stability_report(sp.feedback(integrator_delay(K, L)))
    assert report.stable == (K * L < np.pi / 2)
    assert report.rhp_roots == lambert_rhp_count(K, L)


@pytest.mark.parametrize(("K", "L", "expected"), [(1.0, 5.0, 2), (10.0, 1.0, 4), (30.0, 1.0, 10)])
def test_integrator_delay_many_unstable_roots(K, L, expected):
    # K L = 5, 10, 30: roots cross at K L = π/2 + 2πk, two at a time
    assert lambert_rhp_count(K, L) == expected
    assert stability_report(sp.feedback(integrator_delay(K, L))).rhp_roots == expected


@given(st.lists(st.floats(-5.0, 5.0).filter(lambda x: abs(x) > 1e-2), min_size=1, max_size=5),
       st.floats(0.1, 10.0))
def test_rational_count_equals_eigenvalues(real_parts, k):
    # independent reference: eigenvalues of a rational system (no delays), distinct real poles
    den = np.poly(real_parts)
    sys = sp.tf([k], den)
    report = stability_report(sys)
    assert report.rhp_roots == sum(1 for p in real_parts if p > 0)
    assert report.stable == all(p < 0 for p in real_parts)


def test_imaginary_axis_poles_are_not_stable():
    # 1/s and 1/(s^2 + 4): poles on the axis (marginal), counted as axis poles, not hidden
    r1 = stability_report(sp.tf([1.0], [1.0, 0.0]))
    assert not r1.stable and r1.axis_poles == (0j,) and r1.rhp_roots == 0
    r2 = stability_report(sp.tf([1.0], [1.0, 0.0, 4.0]) * sp.delay(0.1))
    assert not r2.stable
    assert sorted(np.imag(r2.axis_poles)) == pytest.approx([-2.0, 2.0], abs=1e-6)


def test_hidden_root_of_the_fir_realisation_is_not_counted():
    # docs/math/smith-predictor.md: (1/s)(1 - e^(-0.2 s)) inside the 2.3.1 loop gives χ(0) = 0,
    # no pole at 0
    P, Cv = block_smith_loop_gain()
    report = stability_report(sp.feedback(P * Cv))
    assert report.stable
    assert report.hidden_axis_roots == (0j,)
    assert report.axis_poles == ()


def test_hidden_unstable_mode_is_counted():
    # a right-half-plane mode that no input reaches is still an internal instability
    unstable_hidden = sp.append(sp.tf([1.0], [1.0, 1.0]), sp.tf([1.0], [1.0, -1.0]))[0, 0]
    report = stability_report(unstable_hidden)
    assert report.rhp_roots == 1 and not report.stable


def test_neutral_loop_is_refused():
    # a delay loop with no dynamics: w(t) = 0.5 w(t - 1) + ...
    loop = sp.feedback(sp.gain(1.0), 0.5 * sp.delay(1.0), sign=1.0)
    with pytest.raises(UnsupportedOperationError):
        sp.is_stable(loop)


@pytest.mark.parametrize(("K", "Td", "expected"),
                         [(20.0, 0.2, True), (40.0, 0.2, True), (20.0, 0.7, True),
                          (20.0, 0.9, False), (80.0, 0.2, True), (110.0, 0.2, False),
                          (60.0, 0.5, False)])
def test_mismatched_smith_loop_against_simulation(K, Td, expected):
    # independent check: the step response of the 2.3.1 loop (K̂ = 20, T̂d = 0.2) with the true
    # plant K/s e^(-Td s) diverges exactly when the verdict is "unstable" (the nominal loop has
    # delay margin 0.63 s and upper gain margin 5.0, so Td = 0.9 and K = 110 are beyond them)
    P, Cv = block_smith_loop_gain(K, Td)
    loop = sp.feedback(P * Cv)
    assert sp.is_stable(loop) == expected
    t = np.linspace(0.0, 60.0, 3001)
    y = step_response(loop, t).y
    late = np.max(np.abs(y[t > 45.0]))
    if expected:
        assert late == pytest.approx(1.0, abs=0.05)
    else:
        assert late > 50.0


@pytest.mark.parametrize(("K", "Td"), [(20.0, 0.2), (40.0, 0.3), (60.0, 0.45), (10.0, 0.05),
                                       (50.0, 0.25)])
def test_flexible_loop_against_pade_model(K, Td, cv_233, arm):
    # independent reference: eigenvalues of the order-8 Padé model of the same loop (its own
    # hidden eigenvalue at 0, from (1/s)(1 - Padé), is discarded as well)
    loop = sp.velocity_loop(arm.with_parameters(K=K, Td=Td), cv_233)
    eig = np.linalg.eigvals(loop.pade(8).A)
    eig = eig[np.abs(eig) > 1e-6]
    assert sp.is_stable(loop) == bool(np.all(eig.real < 0))


@given(seed=st.integers(0, 10_000))
def test_verdict_is_invariant_under_state_transformations(seed):
    # property: a similarity transform x -> T x of the realisation changes neither the
    # characteristic roots nor the verdict (nor the hidden root at 0)
    P, Cv = block_smith_loop_gain(K=float(10 + seed % 50), Td=0.1 + (seed % 7) / 10)
    loop = sp.feedback(P * Cv)
    rng = np.random.default_rng(seed)
    T = rng.normal(size=(loop.nstates, loop.nstates)) + 3 * np.eye(loop.nstates)
    Ti = np.linalg.inv(T)
    moved = sp.DelayLTI(A=T @ loop.A @ Ti, B1=T @ loop.B1, B2=T @ loop.B2, C1=loop.C1 @ Ti,
                        C2=loop.C2 @ Ti, D11=loop.D11, D12=loop.D12, D21=loop.D21, D22=loop.D22,
                        tau=loop.tau, distributed=loop.distributed)
    a, b = stability_report(loop), stability_report(moved)
    assert (a.stable, a.rhp_roots, len(a.hidden_axis_roots)) == (
        b.stable, b.rhp_roots, len(b.hidden_axis_roots))


@pytest.mark.parametrize(("K", "Td"), [(20.0, 0.2), (40.0, 0.3), (10.0, 0.05)])
def test_exact_window_has_no_hidden_root_and_the_same_verdict(K, Td):
    # the 2.3.1 loop with the exact moving integral (a distributed channel) against the same
    # loop from the blocks (1/s)(1 − e^(−0.2 s)): same verdict and right-half-plane count, and
    # no root at 0 to set apart; χ of the lowered realisation is s·χ
    P, Cv_blocks = block_smith_loop_gain(K=K, Td=Td)
    exact = sp.feedback(P * sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0).Cv)
    blocks = sp.feedback(P * Cv_blocks)
    a, b = stability_report(exact), stability_report(blocks)
    assert (a.stable, a.rhp_roots, a.axis_poles) == (b.stable, b.rhp_roots, b.axis_poles)
    assert a.hidden_axis_roots == () and b.hidden_axis_roots == (0j,)
    s = np.array([0.3 + 0.7j, 2j, -0.5 + 3j])
    chi = np.linalg.det(characteristic_matrix(exact, s))
    chi_low = np.linalg.det(characteristic_matrix(sp.lti.lower_distributed(exact), s))
    np.testing.assert_allclose(chi_low, s * chi, rtol=1e-10)
    assert abs(np.linalg.det(characteristic_matrix(exact, np.zeros(1)))[0]) > 1e-3


def test_feedthrough_cycle_through_a_window_is_not_neutral():
    # C0 with a feedthrough around M gives a D22 self-loop on the distributed channel: M → 0 at
    # infinity, so the realisation is retarded; the same cycle through a point delay is neutral
    C0 = sp.tf([2.2, 1.0], [1.0, -0.2])
    check_retarded(sp.feedback(C0, sp.moving_integral(0.2)))
    with pytest.raises(UnsupportedOperationError, match="neutral"):
        check_retarded(sp.feedback(C0, sp.delay(0.2)))
