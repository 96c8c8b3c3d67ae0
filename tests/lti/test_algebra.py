"""Series, parallel, scaling, indexing, stacking and connect — exact, with delays."""

import numpy as np
import pytest
from hypothesis import given

import smithpred as sp
from smithpred.errors import (
    DimensionMismatchError,
    InvalidParameterError,
    UnsupportedOperationError,
)

from .strategies import delay_system

S = 1j * np.logspace(-2, 2, 30)


def _close(a, b):
    return np.allclose(a, b, rtol=1e-9, atol=1e-12)


@given(delay_system(), delay_system(), delay_system())
def test_series_is_associative(a, b, c):
    (ga, fa), (gb, fb), (gc, fc) = a, b, c
    left = (ga * gb) * gc
    right = ga * (gb * gc)
    ref = fa(S) * fb(S) * fc(S)
    assert _close(left.evaluate(S), ref)
    assert _close(right.evaluate(S), ref)


@given(delay_system(), delay_system(), delay_system())
def test_series_distributes_over_parallel(a, b, c):
    (ga, fa), (gb, fb), (gc, fc) = a, b, c
    ref = fa(S) * (fb(S) + fc(S))
    assert _close((ga * (gb + gc)).evaluate(S), ref)
    assert _close((ga * gb + ga * gc).evaluate(S), ref)


@given(delay_system(), delay_system())
def test_subtraction_negation_and_scalars(a, b):
    (ga, fa), (gb, fb) = a, b
    assert _close((ga - gb).evaluate(S), fa(S) - fb(S))
    assert _close((-ga).evaluate(S), -fa(S))
    assert _close((2.5 * ga + 1.0).evaluate(S), 2.5 * fa(S) + 1.0)
    assert _close((1.0 - ga).evaluate(S), 1.0 - fa(S))
    assert _close((ga / 4.0).evaluate(S), fa(S) / 4.0)


def test_mimo_indexing_stacking_and_names():
    g1 = sp.tf([1.0], [1.0, 1.0])
    g2 = sp.delay(0.2)
    g3 = sp.tf([2.0, 1.0], [1.0, 4.0])
    row = sp.hstack([g1, g2])
    M = sp.vstack([row, sp.hstack([g3, 1.0])]).with_names(["r", "d"], ["y", "u"])
    assert M.shape == (2, 2)
    s = 1j * np.array([0.3, 3.0])
    full = M.evaluate(s)
    assert np.allclose(full[0, 1], np.exp(-0.2 * s))
    assert np.allclose(M[1, 0].evaluate(s), (2 * s + 1) / (s + 4))
    assert np.allclose(M["y", "d"].evaluate(s), np.exp(-0.2 * s))
    col = M[:, 0]
    assert col.shape == (2, 1) and col.input_names == ("r",) and col.output_names == ("y", "u")
    assert np.allclose(col.evaluate(s)[:, 0], full[:, 0])
    with pytest.raises(InvalidParameterError):
        M["x", "r"]
    with pytest.raises(InvalidParameterError):
        M[5, 0]
    with pytest.raises(InvalidParameterError):
        M[0]


def test_mimo_series_and_scalar_broadcast():
    M = sp.vstack([sp.hstack([sp.tf([1.0], [1.0, 1.0]), 0.0]), sp.hstack([0.0, sp.delay(0.1)])])
    s = np.array([0.5j])
    assert np.allclose((3.0 * M).evaluate(s)[:, :, 0], 3.0 * M.evaluate(s)[:, :, 0])
    P = M * M
    assert np.allclose(P.evaluate(s)[:, :, 0], M.evaluate(s)[:, :, 0] @ M.evaluate(s)[:, :, 0])
    with pytest.raises(DimensionMismatchError):
        sp.hstack([M, sp.tf([1.0], [1.0, 1.0])])
    with pytest.raises(DimensionMismatchError):
        sp.tf([1.0], [1.0, 1.0]) * sp.hstack([M, M])


def test_connect_builds_named_loop_with_delay():
    P = (20.0 * sp.tf([1.0], [1.0, 0.0]) * sp.delay(0.2)).with_names(["u"], ["y"])
    C = sp.gain(0.05, ["e"], ["u"])
    E = sp.gain([[1.0, -1.0]], ["r", "ym"], ["e"])
    T = sp.connect([P, C, E], [("y", "ym")], inputs=["r"], outputs=["y", "u"])
    s = 1j * np.logspace(-1, 1, 9)
    L = np.exp(-0.2 * s) / s
    assert np.allclose(T["y", "r"].evaluate(s), L / (1 + L), rtol=1e-12)
    assert np.allclose(T["u", "r"].evaluate(s), 0.05 / (1 + L), rtol=1e-12)
    # listing a same-name connection explicitly does not count it twice
    T2 = sp.connect([P, C, E], [("y", "ym"), ("u", "u")], inputs=["r"], outputs=["y", "u"])
    assert np.allclose(T2["y", "r"].evaluate(s), L / (1 + L), rtol=1e-12)


def test_inverting_a_delay_system_is_refused_with_advice():
    with pytest.raises(UnsupportedOperationError, match="feedback"):
        1.0 / sp.delay(0.2)
    with pytest.raises(UnsupportedOperationError, match="feedback"):
        sp.invert(sp.tf([1.0], [1.0, 1.0]) + sp.delay(0.1))
    with pytest.raises(UnsupportedOperationError):
        sp.invert(sp.tf([1.0], [1.0, 1.0]))  # strictly proper: improper inverse
    assert isinstance(UnsupportedOperationError("x"), TypeError)


def test_rational_inverse_and_division():
    g = sp.tf([1.0, 2.0], [1.0, 5.0])
    s = 1j * np.array([0.1, 1.0, 10.0])
    assert np.allclose((1.0 / g).evaluate(s), (s + 5) / (s + 2))
    assert np.allclose((sp.delay(0.3) / g).evaluate(s), np.exp(-0.3 * s) * (s + 5) / (s + 2))


def test_power():
    g = sp.tf([1.0], [1.0, 1.0])
    s = np.array([2.0j])
    assert np.allclose((g**3).evaluate(s), 1 / (s + 1) ** 3)
    assert np.allclose((g**0).evaluate(s), 1.0)
