"""Youla parametrisation of 1/s, (2.5)-(2.8)."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from smithpred.design import c0_from_q, youla_factors
from smithpred.errors import InvalidParameterError, InvalidSystemError

S = 1j * np.array([0.05, 0.3, 1.0, 4.0, 30.0]) + 0.1


@given(st.floats(0.05, 50.0))
def test_bezout_identity(a):
    f = youla_factors(a)
    assert f.bezout_residual() < 1e-12
    # (2.6)-(2.7): Np = 1/(s+a), Dp = s/(s+a), X = a, Y = 1
    np.testing.assert_allclose(f.Np(S), 1 / (S + a), rtol=1e-13)
    np.testing.assert_allclose(f.Dp(S), S / (S + a), rtol=1e-13)
    assert f.X(S[0]) == pytest.approx(a) and f.Y(S[0]) == pytest.approx(1.0)


@given(st.floats(0.1, 10.0), st.floats(-5, 5), st.floats(-5, 5), st.floats(0.2, 6.0))
def test_c0_places_the_loop_poles(a, n1, n0, p):
    # (2.8) and docs/math/internal-model-design.md: s + C0 = (s + a)²/(s + a − Q), so
    # 1/(1 + C0/s) has poles −a, −a, −p
    Q = control.tf([n1, n0], [1.0, p])
    C0 = c0_from_q(a, Q)
    q = (n1 * S + n0) / (S + p)
    np.testing.assert_allclose(C0(S), (a * S + a * a + S * q) / (S + a - q), rtol=1e-10)
    np.testing.assert_allclose(S + C0(S), (S + a) ** 2 / (S + a - q), rtol=1e-10)


def test_c0_of_constant_q_is_2_3_1():
    # 2.3.1: Q = a(1 + a T̂d) gives C0 = ((2a + a² T̂d) s + a²)/(s − a² T̂d); a = 1, T̂d = 0.2 (3.4)
    C0 = c0_from_q(1.0, 1.2)
    np.testing.assert_allclose(C0.num[0][0], [2.2, 1.0], atol=1e-14)
    np.testing.assert_allclose(C0.den[0][0], [1.0, -0.2], atol=1e-14)


@pytest.mark.parametrize("a", [0.0, -1.0, float("nan"), "x"])
def test_bad_a(a):
    with pytest.raises(InvalidParameterError, match="a = "):
        youla_factors(a)


def test_bad_q():
    with pytest.raises(InvalidParameterError, match="stable"):
        c0_from_q(1.0, control.tf([1.0], [1.0, -1.0]))
    with pytest.raises(InvalidParameterError, match="proper"):
        c0_from_q(1.0, control.tf([1.0, 0.0, 0.0], [1.0, 1.0]))
    with pytest.raises(InvalidSystemError):
        c0_from_q(1.0, "Q")
