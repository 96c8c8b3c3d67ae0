"""Tests of smithpred.simulate.core against closed forms (method of steps by hand)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import polynomial as P

import smithpred as sp
from smithpred.errors import (
    DimensionMismatchError,
    InvalidParameterError,
    UnsupportedOperationError,
)
from smithpred.simulate import _kernel


def integrator_loop_exact(K: float, L: float, t: np.ndarray) -> np.ndarray:
    """Unit step of feedback(K e^(-Ls)/s) (delay before the integrator), by the method of steps.

    y'(t) = K (1 - y(t - L)) (t - L), so y(t) = v(t - L) with v' = K (1 - v(t - L)), v = 0 on
    t <= 0: on [(k-1)L, kL] v is the polynomial p_k(s), s = t - (k-1)L, p_1 = K s and
    p_k = p_{k-1}(L) + ∫_0^s K (1 - p_{k-1}(σ)) dσ (closed form, exact rational arithmetic aside).
    """
    pieces = [np.array([0.0])]
    for k in range(1, int(t[-1] / L) + 3):
        p = P.polyint(P.polysub([K], K * pieces[k - 1]))
        p[0] = P.polyval(L, pieces[k - 1]) if k > 1 else 0.0
        pieces.append(p)
    out = np.zeros_like(t)
    for n, tt in enumerate(t - L):
        if tt > 0:
            k = int(tt // L)
            out[n] = P.polyval(tt - k * L, pieces[k + 1])
    return out


@pytest.mark.parametrize(("K", "L"), [(1.3, 0.7), (0.5, 1.0), (2.0, 0.2)])
def test_delayed_integrator_loop_matches_method_of_steps(K, L):
    t = np.linspace(0.0, 8.0, 801)
    G = sp.feedback(sp.tf([K], [1.0, 0.0]) * sp.delay(L))
    r = sp.step_response(G, t)
    np.testing.assert_allclose(r.y, integrator_loop_exact(K, L, t), rtol=0, atol=1e-9)


def test_delayed_integrator_loop_off_grid_delay():
    # 0.7123 s is no multiple of any step dt/m with m <= 4 m0: the fractional-delay path.
    K, L = 1.3, 0.7123
    t = np.linspace(0.0, 5.0, 501)
    r = sp.step_response(sp.feedback(sp.tf([K], [1.0, 0.0]) * sp.delay(L)), t, max_step=1e-3)
    assert r.internal_step == pytest.approx(1e-3)
    np.testing.assert_allclose(r.y, integrator_loop_exact(K, L, t), rtol=0, atol=1e-7)


def test_output_grid_does_not_change_the_accuracy():
    # a resonant mode (95 rad/s) inside a delayed loop; tight run as the yardstick
    G = sp.feedback(sp.tf([2.0], [1.0, 0.0]) * sp.tf([95.0**2], [1.0, 28.5, 95.0**2])
                    * sp.delay(0.2))
    tight = sp.step_response(G, np.linspace(0.0, 6.0, 6001), tol=1e-14)
    for tol in (1e-6, 1e-10):
        # the same accuracy (about tol per unit step) on a 1 ms and on a 200 ms output grid
        fine = sp.step_response(G, np.linspace(0.0, 6.0, 6001), tol=tol)
        coarse = sp.step_response(G, np.linspace(0.0, 6.0, 31), tol=tol)
        assert coarse.internal_step < 0.2 / 4  # from the system and the delay, not the grid
        np.testing.assert_allclose(fine.y, tight.y, rtol=0, atol=tol)
        np.testing.assert_allclose(coarse.y, tight.y[::200], rtol=0, atol=tol)


def test_rational_second_order_step_closed_form():
    wn, z = 3.0, 0.3
    t = np.linspace(0.0, 6.0, 61)
    r = sp.step_response(sp.tf([wn**2], [1.0, 2 * z * wn, wn**2]), t)
    wd = wn * np.sqrt(1 - z * z)
    exact = 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    np.testing.assert_allclose(r.y, exact, rtol=0, atol=1e-13)


def test_piecewise_linear_input_is_exact():
    # 1/(s+1) driven by the ramp u = t: y = t - 1 + e^-t; delayed by 0.3 s at the output.
    t = np.linspace(0.0, 3.0, 31)
    r = sp.simulate(sp.delay(0.3) * sp.tf([1.0], [1.0, 1.0]), t, t)
    s = np.clip(t - 0.3, 0.0, None)
    np.testing.assert_allclose(r.y, s - 1 + np.exp(-s), rtol=0, atol=1e-13)
    np.testing.assert_array_equal(r.u, t)


def test_callable_input_matches_samples():
    G = sp.tf([1.0], [1.0, 0.5]) * sp.delay(0.25)
    t = np.linspace(0.0, 2.0, 21)
    a = sp.simulate(G, t, lambda s: 2.0 * s)
    b = sp.simulate(G, t, 2.0 * t)
    np.testing.assert_allclose(a.y, b.y, rtol=0, atol=1e-14)


def test_scalar_only_and_vectorised_callables_agree():
    # a callable that only takes scalars (math.sin, an if) is called point by point, a vectorised
    # one once; both give the sampled input's response
    import math

    G = sp.tf([1.0], [1.0, 0.5]) * sp.delay(0.25)
    t = np.linspace(0.0, 3.0, 31)
    scalar_only = sp.simulate(G, t, lambda s: math.sin(2.0 * s) if s > 0.5 else 0.0)
    vectorised = sp.simulate(G, t, lambda s: np.where(s > 0.5, np.sin(2.0 * s), 0.0))
    np.testing.assert_allclose(scalar_only.y, vectorised.y, rtol=0, atol=1e-14)
    two = sp.hstack([G, sp.tf([2.0], [1.0, 1.0])])
    stacked = sp.simulate(two, t, lambda s: np.vstack([np.ones_like(s), 0.5 * s]))
    arrays = sp.simulate(two, t, np.vstack([np.ones_like(t), 0.5 * t]))
    np.testing.assert_allclose(stacked.y, arrays.y, rtol=0, atol=1e-12)


def test_pure_delay_step_jumps_at_the_delay():
    t = np.linspace(0.0, 2.0, 9)
    r = sp.step_response(sp.delay(0.5), t)
    np.testing.assert_array_equal(r.y, (t >= 0.5).astype(float))  # right limit at 0.5


def test_delay_in_positive_feedback_is_a_staircase():
    # y = e^(-s) (u + y): y(t) = floor(t) for a unit step (D22 = 1, the delay feeds itself).
    t = np.linspace(0.0, 4.5, 10)
    r = sp.step_response(sp.feedback(sp.delay(1.0), 1.0, sign=1.0), t)
    np.testing.assert_allclose(r.y, np.floor(t), rtol=0, atol=1e-13)


def test_impulse_response_of_delayed_first_order():
    t = np.linspace(0.0, 3.0, 31)
    r = sp.impulse_response(sp.delay(0.4) * sp.tf([2.0], [1.0, 1.5]), t)
    exact = np.where(t >= 0.4, 2.0 * np.exp(-1.5 * (t - 0.4)), 0.0)
    np.testing.assert_allclose(r.y[t != 0.4], exact[t != 0.4], rtol=0, atol=1e-13)


def test_impulse_response_refuses_direct_impulses():
    with pytest.raises(UnsupportedOperationError, match="Dirac"):
        sp.impulse_response(sp.tf([1.0], [1.0, 1.0]) * sp.delay(0.4), [0.0, 1.0])


def test_mimo_shapes_names_and_input_selection():
    G = sp.append(sp.tf([1.0], [1.0, 1.0]), sp.delay(0.5) * sp.tf([1.0], [1.0, 2.0]))
    G = G.with_names(["a", "b"], ["ya", "yb"])
    t = np.linspace(0.0, 2.0, 21)
    r = sp.step_response(G, t, input="b")
    assert r.y.shape == (2, 21) and r.u.shape == (2, 21)
    np.testing.assert_array_equal(r.output("ya"), 0.0)
    s = np.clip(t - 0.5, 0, None)
    np.testing.assert_allclose(r.output(1), (1 - np.exp(-2 * s)) / 2, rtol=0, atol=1e-13)


@pytest.mark.skipif(not _kernel.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("tau", [0.3, 0.3123])  # on the grid, and the fractional-delay path
def test_numba_and_numpy_engines_agree(tau):
    G = sp.feedback(sp.tf([2.0], [1.0, 0.0]) * sp.tf([1.0, 3.0], [1.0, 1.0, 9.0])
                    * sp.delay(tau), sp.delay(0.1) * 0.5)
    t = np.linspace(0.0, 3.0, 31)
    a = sp.step_response(G, t, engine="numba", max_step=0.01)
    b = sp.step_response(G, t, engine="numpy", max_step=0.01)
    assert a.internal_step == b.internal_step
    np.testing.assert_allclose(a.y, b.y, rtol=0, atol=1e-12)
    assert np.max(np.abs(a.y)) > 0.1


@settings(max_examples=15, deadline=None)
@given(
    pole=st.floats(0.2, 5.0),
    tau=st.floats(0.05, 1.0),
    a=st.floats(-2.0, 2.0),
    b=st.floats(-2.0, 2.0),
)
def test_superposition_property(pole, tau, a, b):
    G = sp.feedback(sp.tf([1.0], [1.0, pole]) * sp.delay(tau), 0.5)
    t = np.linspace(0.0, 3.0, 31)
    u1, u2 = np.sin(t), np.ones_like(t)
    y1 = sp.simulate(G, t, u1).y
    y2 = sp.simulate(G, t, u2).y
    y = sp.simulate(G, t, a * u1 + b * u2).y
    np.testing.assert_allclose(y, a * y1 + b * y2, rtol=0, atol=1e-10 * (1 + abs(a) + abs(b)))


# ---------------------------------------------------------------------------- bad input
G1 = sp.tf([1.0], [1.0, 1.0]) * sp.delay(0.2)


@pytest.mark.parametrize(
    ("t", "match"),
    [
        ([0.0, 0.1, 0.3], "uniformly spaced"),
        ([0.1, 0.2, 0.3], "start at 0"),
        ([0.0], "at least 2"),
        ([[0.0, 0.1]], "1-D"),
        ([0.0, np.nan, 0.2], "finite"),
        ([0.0, -0.1, -0.2], "increasing"),
        (["a", "b"], "array of times"),
    ],
)
def test_bad_time_grid(t, match):
    with pytest.raises(InvalidParameterError, match=match) as info:
        sp.step_response(G1, t)
    assert info.value.name == "t"


def test_bad_inputs():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(DimensionMismatchError, match=r"shape \(1, 11\)"):
        sp.simulate(G1, t, np.ones(10))
    with pytest.raises(InvalidParameterError, match="finite"):
        sp.simulate(G1, t, np.full(11, np.inf))
    with pytest.raises(InvalidParameterError, match="finite"):
        sp.simulate(G1, t, lambda s: np.nan)
    with pytest.raises(DimensionMismatchError, match="callable"):
        sp.simulate(G1, t, lambda s: [1.0, 2.0])
    with pytest.raises(InvalidParameterError, match="tol"):
        sp.simulate(G1, t, tol=0.0)
    with pytest.raises(InvalidParameterError, match="max_step"):
        sp.simulate(G1, t, max_step=np.nan)
    with pytest.raises(InvalidParameterError, match="engine"):
        sp.simulate(G1, t, engine="fortran")
    with pytest.raises(InvalidParameterError, match="input"):
        sp.step_response(G1, t, input=3)
    with pytest.raises(InvalidParameterError, match="input"):
        sp.step_response(G1, t, input="nope")
    with pytest.raises(InvalidParameterError, match="key"):
        sp.step_response(G1, t).output("nope")
