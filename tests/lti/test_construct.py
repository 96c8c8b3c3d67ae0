"""Construction of DelayLTI systems: tf, ss, gain, delay, python-control conversion, bad input."""

import control
import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import (
    DimensionMismatchError,
    InvalidParameterError,
    InvalidSystemError,
)

W = np.logspace(-3, 3, 301)


@pytest.mark.parametrize("tau", [1e-3, 0.2, 0.55, 3.0])
def test_delay_frequency_response_is_exact(tau):
    # closed form: e^(-j w tau)
    g = sp.delay(tau).frequency_response(W)
    assert np.max(np.abs(g - np.exp(-1j * W * tau))) <= 1e-14


def test_delay_zero_is_unit_gain():
    d = sp.delay(0.0)
    assert d.is_rational and d.evaluate(3.0 + 1j) == 1.0


def test_tf_matches_polynomial_ratio():
    num, den = [2.2, 1.0], [1.0, -0.2]
    s = 1j * W
    ref = np.polyval(num, s) / np.polyval(den, s)
    g = sp.tf(num, den).frequency_response(W)
    assert np.max(np.abs(g - ref) / np.abs(ref)) < 1e-13


def test_high_order_tf_is_realised_accurately():
    # R0^(-1)-like biproper 4th-order section: zeros/poles spread over two decades
    zeros = np.array([-14.25 + 94.0j, -14.25 - 94.0j, -7.5 + 124.8j, -7.5 - 124.8j])
    poles = np.array([-25.3 + 112.9j, -25.3 - 112.9j, -1000.0, -1000.0])
    num, den = np.real(np.poly(zeros)), np.real(np.poly(poles))
    s = 1j * W
    ref = np.polyval(num, s) / np.polyval(den, s)
    g = sp.tf(num, den).frequency_response(W)
    assert np.max(np.abs(g - ref) / np.abs(ref)) < 1e-10


def test_ss_scalars_and_matrices():
    g = sp.ss(-2.0, 1.0, 3.0, 0.5)
    assert g.evaluate(0.0) == pytest.approx(1.5 + 0.5)
    A = [[0.0, 1.0], [-2.0, -3.0]]
    B = [[0.0], [1.0]]
    C = [[1.0, 0.0]]
    h = sp.ss(A, B, C, 0.0)
    s = 0.5 + 2j
    assert h.evaluate(s) == pytest.approx(1.0 / (s**2 + 3 * s + 2))


def test_mimo_tf_and_shapes():
    g = sp.tf([[[1.0], [1.0, 0.0]], [[2.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]],
                                                    [[1.0, 3.0], [1.0]]])
    assert g.shape == (2, 2)
    s = 1j * np.array([0.5, 2.0])
    r = g.evaluate(s)
    assert r.shape == (2, 2, 2)
    assert np.allclose(r[0, 1], s / (s + 2))
    assert np.allclose(r[1, 0], 2 / (s + 3))
    assert np.allclose(r[1, 1], 1.0)


def test_from_control_transfer_function_and_state_space():
    tf = control.tf([1.0, 2.0], [1.0, 3.0, 5.0])
    w = np.array([0.1, 1.0, 10.0])
    ref = control.frequency_response(tf, w).complex
    assert np.allclose(sp.DelayLTI.from_control(tf).frequency_response(w), ref, rtol=1e-13)
    ss = control.ss(tf)
    assert np.allclose(sp.from_control(ss).frequency_response(w), ref, rtol=1e-12)
    # python-control objects are accepted wherever a system is
    g = sp.feedback(tf, 1.0)
    s = 1j * w
    base = (s + 2) / (s**2 + 3 * s + 5)
    assert np.allclose(g.frequency_response(w), base / (1 + base), rtol=1e-12)


def test_from_control_mimo_transfer_function():
    tf = control.tf([[[1.0], [2.0]]], [[[1.0, 1.0], [1.0, 4.0]]])
    g = sp.from_control(tf)
    assert g.shape == (1, 2)
    assert np.allclose(g.evaluate(1.0), [[0.5, 0.4]])


def test_rational_part_and_to_control():
    g = sp.tf([1.0], [1.0, 1.0]) * sp.delay(0.3)
    p = g.rational_part()
    assert isinstance(p, control.StateSpace)
    assert (p.noutputs, p.ninputs) == (2, 2)
    assert sp.tf([1.0], [1.0, 1.0]).to_control().nstates == 1


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: sp.tf([1.0, np.nan], [1.0, 1.0]), "num"),
        (lambda: sp.tf([1.0], [1.0, np.inf]), "den"),
        (lambda: sp.tf([1.0, 0.0, 0.0], [1.0, 1.0]), "num"),
        (lambda: sp.tf([1.0], [0.0]), "den"),
        (lambda: sp.delay(-0.1), "tau"),
        (lambda: sp.delay(float("nan")), "tau"),
        (lambda: sp.delay("soon"), "tau"),
        (lambda: sp.ss([[np.nan]], [[1.0]], [[1.0]], [[0.0]]), "A"),
    ],
)
def test_bad_values_raise_typed_errors_naming_the_parameter(call, name):
    with pytest.raises(InvalidParameterError) as info:
        call()
    assert info.value.name == name
    assert name in str(info.value)
    assert isinstance(info.value, ValueError)


def test_improper_message_says_what_is_allowed():
    with pytest.raises(InvalidParameterError, match="improper"):
        sp.tf([1.0, 0.0], [1.0])


def test_dimension_mismatch():
    with pytest.raises(DimensionMismatchError):
        sp.ss([[0.0, 1.0], [0.0, 0.0]], [[1.0]], [[1.0, 0.0]], [[0.0]])
    with pytest.raises(DimensionMismatchError):
        sp.ss([[0.0, 1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(DimensionMismatchError):
        sp.tf([1.0], [1.0, 1.0]).with_names(["a", "b"], None)


def test_not_a_system_is_a_type_error():
    with pytest.raises(InvalidSystemError) as info:
        sp.feedback("plant", 1.0)
    assert isinstance(info.value, TypeError)


def test_discrete_time_python_control_is_refused():
    with pytest.raises(InvalidSystemError, match="continuous"):
        sp.from_control(control.tf([1.0], [1.0, -0.5], 0.1))


def test_matrices_are_private_copies_unless_they_are_another_systems():
    # a read-only matrix owning its data (another DelayLTI's) is shared; anything the caller
    # can still change (a writeable array, or a read-only view of one) is copied
    base = np.array([[-1.0, 2.0], [0.0, -3.0]])
    view = base.view()
    view.setflags(write=False)
    for given in (base, view):
        G = sp.ss(given, np.ones((2, 1)), np.ones((1, 2)), 0.0)
        base[0, 1] = 7.0
        assert G.A[0, 1] == 2.0 and not G.A.flags.writeable
        base[0, 1] = 2.0
    import dataclasses

    assert dataclasses.replace(G, output_names=("y",)).A is G.A
    with pytest.raises(sp.errors.InvalidParameterError, match="finite"):
        sp.ss(np.array([[np.nan]]), [[1.0]], [[1.0]], 0.0)
