"""Feedback connections against closed forms, including delays inside the loop."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import smithpred as sp
from smithpred.errors import IllPosedLoopError

from .strategies import stable_tf

W = np.logspace(-3, 3, 400)
S = 1j * W


@pytest.mark.parametrize(("K", "L"), [(1.0, 0.5), (20.0, 0.2), (3.0, 0.01)])
def test_feedback_of_integrator_with_delay(K, L):
    # closed form: K e^(-jwL) / (jw + K e^(-jwL))
    T = sp.feedback(K * sp.delay(L) * sp.tf([1.0], [1.0, 0.0]), 1.0)
    ref = K * np.exp(-S * L) / (S + K * np.exp(-S * L))
    assert np.max(np.abs(T.frequency_response(W) - ref) / np.abs(ref)) < 1e-12


def test_smith_predictor_identity_thesis_231():
    # 2.3.1, a = 1, T̂d = 0.2: C0 = (2.2 s + 1)/(s - 0.2); nominal loop = C0/(s + C0) e^(-0.2 s)
    C0 = sp.tf([2.2, 1.0], [1.0, -0.2])
    integ = sp.tf([1.0], [1.0, 0.0])
    plant = 20.0 * integ * sp.delay(0.2)
    controller = (1.0 / 20.0) * sp.feedback(C0, integ * (1.0 - sp.delay(0.2)))
    closed = sp.feedback(plant * controller, 1.0)
    c0 = (2.2 * S + 1.0) / (S - 0.2)
    ref = c0 / (S + c0) * np.exp(-0.2 * S)
    assert np.max(np.abs(closed.frequency_response(W) - ref) / np.abs(ref)) < 1e-10


def test_positive_feedback_sign():
    g = sp.tf([1.0], [1.0, 3.0])
    T = sp.feedback(g, 2.0, sign=+1.0)
    gs = 1.0 / (S + 3.0)
    assert np.allclose(T.frequency_response(W), gs / (1 - 2.0 * gs), rtol=1e-12)


def test_delay_in_the_feedback_path():
    g = sp.tf([2.0], [1.0, 1.0])
    T = sp.feedback(g, sp.delay(0.3) * sp.tf([1.0], [0.1, 1.0]))
    gs, hs = 2.0 / (S + 1.0), np.exp(-0.3 * S) / (0.1 * S + 1.0)
    assert np.allclose(T.frequency_response(W), gs / (1 + gs * hs), rtol=1e-11)


def test_feedback_around_a_pure_delay_has_feedthrough_in_the_delay_loop():
    T = sp.feedback(sp.delay(0.5), 0.5)
    assert T.D22[0, 0] == pytest.approx(-0.5)
    ref = np.exp(-0.5 * S) / (1 + 0.5 * np.exp(-0.5 * S))
    assert np.allclose(T.frequency_response(W), ref, rtol=1e-13)


def test_algebraic_loop_is_refused():
    with pytest.raises(IllPosedLoopError):
        sp.feedback(sp.gain(1.0), 1.0, sign=+1.0)


@given(stable_tf(), stable_tf(), st.floats(-2.0, 2.0))
def test_feedback_matches_closed_form_on_random_rational_systems(g, h, k):
    (ng, dg), (nh, dh) = g, h
    s = 1j * np.logspace(-2, 2, 25)
    gs = np.polyval(ng, s) / np.polyval(dg, s)
    hs = k * np.polyval(nh, s) / np.polyval(dh, s)
    ref_den = 1 + gs * hs
    if np.min(np.abs(ref_den)) < 1e-3 or abs(1 + ng[0] / dg[0] * k * nh[0] / dh[0]
                                             * (len(ng) == len(dg)) * (len(nh) == len(dh))) < 1e-3:
        return  # (nearly) singular loop: the closed form itself is ill-defined
    T = sp.feedback(sp.tf(ng, dg), k * sp.tf(nh, dh))
    got = T.evaluate(s)
    ref = gs / ref_den
    assert np.allclose(got, ref, rtol=1e-8, atol=1e-10)
