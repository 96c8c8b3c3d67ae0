"""dcgain/evaluate at poles of the rational part, poles/zeros, tf('s'), conversions, to_frd."""

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smithpred as sp
from smithpred.design.smith import moving_integral
from smithpred.errors import InvalidParameterError, UnsupportedOperationError

G = sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2)


def test_integrating_plant_has_infinite_dc_gain_and_its_loop_unity():
    assert G.dcgain() == np.inf
    assert np.isinf(G.evaluate(0.0))
    # T(0) = 20 e^0 / (0 + 20 e^0) = 1 (closed form of 20 e^(-0.2s) / (s + 20 e^(-0.2s)))
    assert sp.feedback(G).dcgain() == pytest.approx(1.0, abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(k=st.floats(0.001, 50.0), L=st.floats(0.01, 2.0), a=st.floats(0.1, 10.0))
def test_unity_feedback_of_any_integrating_loop_has_unit_dc_gain(k, L, a):
    loop = sp.tf([k * a], [1.0, a, 0.0]) * sp.delay(L)      # k a / (s (s + a)) e^(-Ls)
    assert sp.feedback(loop).dcgain() == pytest.approx(1.0, abs=1e-9)
    # sensitivity 1/(1 + L) -> s (s + a) / (s (s + a) + k a) -> 0
    assert sp.feedback(1.0, loop).dcgain() == pytest.approx(0.0, abs=1e-9)


def test_moving_integral_dc_gain_is_its_window():
    # (1 - e^(-Ts))/s -> T at s = 0
    for T in (0.05, 0.3, 2.0):
        assert moving_integral(T).dcgain() == pytest.approx(T, rel=1e-10)


def test_velocity_loop_static_gains():
    d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    loop = sp.velocity_loop(G, sp.SmithPredictor(d, 20.0))
    # type 1: y/r -> 1, y/d -> 0; u/r -> 0 (integrating plant), u/d -> -1 (u cancels the load)
    np.testing.assert_allclose(loop.dcgain(), [[1.0, 0.0], [0.0, -1.0]], atol=1e-9)
    # the limit agrees with the response just next to 0
    near = loop.evaluate(1e-7)
    np.testing.assert_allclose(loop.evaluate(0.0), near, atol=1e-5)


def test_pole_of_the_delay_closure_is_infinite():
    # Cv = C0 / (1 + C0 Ĝ (1 - e^(-T̂d s))/s ...) has its internal-model pole at 0 (type 1)
    cv = sp.SmithPredictor(sp.design.constant_rejection(a=1.0, Td_hat=0.2), 20.0)
    assert cv.Cv.dcgain() == np.inf


def test_mixed_finite_and_infinite_entries():
    both = sp.hstack([G, sp.feedback(G)])
    np.testing.assert_allclose(both.dcgain(), [[np.inf, 1.0]], atol=1e-12)


def test_pole_on_the_imaginary_axis():
    osc = sp.tf([1.0], [1.0, 0.0, 4.0])
    assert np.isinf(osc.evaluate(2j))
    assert osc.evaluate(1j) == pytest.approx(1.0 / 3.0, abs=1e-14)


def test_poles_and_zeros_of_rational_systems():
    sys = sp.tf([1.0, 3.0], [1.0, 3.0, 2.0])
    np.testing.assert_allclose(np.sort(sys.poles().real), [-2.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(sys.zeros(), [-3.0], atol=1e-12)


def test_poles_of_delay_systems_point_to_rightmost_roots():
    for method in (G.poles, G.zeros):
        with pytest.raises(UnsupportedOperationError, match="rightmost_roots"):
            method()


def test_laplace_variable_and_conversions():
    s = sp.tf("s")
    plant = 20 / s * sp.delay(0.2)
    assert isinstance(plant, sp.DelayLTI)
    w = np.array([0.5, 3.0])
    np.testing.assert_allclose(plant.frequency_response(w), G.frequency_response(w), rtol=1e-14)
    lag = control.tf([2.0], [1.0, 4.0])
    np.testing.assert_allclose(sp.tf(lag).frequency_response(w), 2.0 / (1j * w + 4.0))
    np.testing.assert_allclose(sp.ss(control.ss(lag)).frequency_response(w), 2.0 / (1j * w + 4))
    assert sp.tf(G) is G
    with pytest.raises(InvalidParameterError, match="'z'"):
        sp.tf("z")
    with pytest.raises(InvalidParameterError, match="den"):
        sp.tf([1.0])
    with pytest.raises(InvalidParameterError, match="C"):
        sp.ss(-1.0, 1.0)


def test_to_frd_holds_the_exact_response():
    w = np.logspace(-1, 2, 40)
    frd = sp.feedback(G).to_frd(w)
    assert isinstance(frd, control.FrequencyResponseData)
    np.testing.assert_allclose(frd.eval(w), sp.feedback(G).frequency_response(w), rtol=1e-14)
    mimo = sp.hstack([G, G]).with_names(["a", "b"], ["y"])
    frd2 = mimo.to_frd(w)
    assert frd2.ninputs == 2 and frd2.input_labels == ["a", "b"]


def test_namespace_does_not_leak_imported_names():
    assert not hasattr(sp, "PackageNotFoundError")
    assert not hasattr(sp, "version")


def test_signal_names_survive_the_round_trip_through_python_control():
    named = sp.tf([2.0], [1.0, 4.0]).with_names(["r"], ["y"])
    back = sp.ss(named.to_control())
    assert back.input_names == ("r",) and back.output_names == ("y",)
    assert sp.tf(control.tf([1.0], [1.0, 1.0])).input_names is None   # defaults u[0], y[0]
    assert sp.tf(named.to_tf()).output_names == ("y",)
