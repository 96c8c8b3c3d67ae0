"""The validation layer ``smithpred._checks``: the same rules for every number and array."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import smithpred as sp
from smithpred._checks import (
    MAX_PHYSICAL,
    complex_array,
    count,
    grid,
    integer,
    limits_of,
    positive,
    real_array,
    real_number,
)
from smithpred.errors import InvalidParameterError, WorkLimitError


@pytest.mark.parametrize("value", [True, np.bool_(False), "1.5", b"1", 1j, np.complex128(2.0),
                                   [1.0], np.array([1.0]), None, {"a": 1}, float("nan"),
                                   float("inf"), 10**400, -(10**400)])
def test_real_number_refuses_what_is_not_a_finite_real(value):
    with pytest.raises(InvalidParameterError) as info:
        real_number("K", value)
    assert info.value.name == "K"
    assert str(info.value).startswith("K = ")


def test_a_huge_integer_is_shown_shortened():
    with pytest.raises(InvalidParameterError, match=r"K = 1000\.\.\.: .*too large for a float"):
        real_number("K", 10**400)


@given(st.floats(allow_nan=False, allow_infinity=False) | st.integers(-(10**300), 10**300))
def test_real_number_returns_the_float_of_any_finite_real(x):
    assert real_number("x", x) == float(x)
    assert real_number("x", np.float64(float(x))) == float(x)


def test_magnitude_and_sign_bounds():
    assert positive("a", 2) == 2.0
    with pytest.raises(InvalidParameterError, match="magnitude <= 1e"):
        positive("a", 1e300, max_abs=MAX_PHYSICAL)
    with pytest.raises(InvalidParameterError, match="> 0"):
        positive("a", -1.0)


@pytest.mark.parametrize("value", [2.0, True, "3", 1j, None])
def test_integer_refuses_floats_booleans_and_strings(value):
    with pytest.raises(InvalidParameterError, match="must be an integer"):
        integer("order", value, minimum=0)


def test_integer_range():
    assert integer("order", np.int64(3), minimum=1, maximum=20) == 3
    with pytest.raises(InvalidParameterError, match=r"order = 1000\.\.\.: must be an integer in"):
        integer("order", 10**400, minimum=1, maximum=20)


def test_arrays_keep_their_dimensions_and_refuse_complex_and_booleans():
    assert real_array("t", [0, 1]).dtype == float
    for bad, match in [([1j, 2], "complex"), ([True], "booleans"), ("ab", "string"),
                       ([[1, 2], [3]], "rectangular"), ([1, np.nan], "finite"),
                       ([1, 10**400], "too large")]:
        with pytest.raises(InvalidParameterError, match=match):
            real_array("t", bad)
    with pytest.raises(InvalidParameterError, match=r"must be a 1-D array \(got 2-D"):
        real_array("t", np.ones((3, 1)), ndim=1)
    with pytest.raises(InvalidParameterError, match=r"shape \(2, any\)"):
        real_array("B", np.ones((3, 1)), shape=(2, None))
    z = complex_array("s", [1j, 2.0])
    assert z.dtype == complex and z[1] == 2.0


def test_grids_and_counts_are_bounded_by_limits():
    tight = sp.Limits(max_grid_points=10, max_family_size=4)
    assert grid("omega", [1.0, 2.0], limits=tight).tolist() == [1.0, 2.0]
    with pytest.raises(WorkLimitError, match="max_grid_points"):
        grid("omega", np.linspace(1, 2, 11), limits=tight)
    with pytest.raises(InvalidParameterError, match="> 0"):
        grid("omega", [0.0, 1.0])
    with pytest.raises(WorkLimitError) as info:
        count("corners", 2.0**36, "max_family_size", "plants", tight)
    assert info.value.estimate == 2.0**36 and info.value.limit == 4
    with pytest.raises(InvalidParameterError, match="smithpred.Limits"):
        limits_of({"max_grid_points": 10})


def test_the_issue_examples_of_the_api_are_typed():
    G = sp.tf([1], [1, 1])
    t = np.linspace(0, 1, 5)
    cases = [
        (lambda: sp.simulate(G, t, 1j * np.ones(5)), "u"),
        (lambda: sp.feedback(G, 1.0, sign=1j), "sign"),
        (lambda: sp.simulate(G, t, 1e308 * np.ones(5)), "u"),
        (lambda: G.evaluate([1j, np.nan]), "s"),
        (lambda: G.evaluate(np.ones((2, 2))), "s"),
        (lambda: G.frequency_response(["a"]), "omega"),
        (lambda: sp.tf([True], [1, 1]), "num"),
        (lambda: sp.delay(10**400), "tau"),
        (lambda: sp.FlexibleArm(K=10**400, Td=0.2, omega0=95, zeta0=0.15), "K"),
        (lambda: sp.design.constant_rejection(1e308, 0.2), "a"),
        (lambda: sp.design.constant_sinusoid_rejection(1.0, 2, 3, 1e308, 0.2), "omega_d"),
        (lambda: sp.design.internal_model_design(0.2, 1.0, 2, free_poles=(-1e300,)),
         "free_poles"),
    ]
    # at a pole the response diverges: evaluate says so with inf, never a LinAlgError
    assert G.evaluate(-1.0) == complex(np.inf, 0.0)
    for call, name in cases:
        with pytest.raises(InvalidParameterError) as info:
            call()
        assert info.value.name == name


def test_work_limits_of_the_issue_are_refused_before_allocating():
    arm8 = sp.FlexibleArm(K=20, Td=0.2, omega0=95, zeta0=0.15,
                          modes=tuple((115.0 + i, 0.2, 125.0 + i, 0.06) for i in range(8)))
    with pytest.raises(WorkLimitError) as info:
        sp.corners(arm8, rel=0.1)
    assert info.value.estimate == 2.0**36
    with pytest.raises(WorkLimitError, match="Padé order"):
        (sp.tf([1], [1, 1]) * sp.delay(0.1)).pade(10**6)
    with pytest.raises(WorkLimitError, match="interpolation conditions"):
        sp.design.internal_model_design(0.2, 1.0, 1, sinusoids=[(1.5, 30)],
                                        free_poles=[-1.0] * 60)
    cv = sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0)
    with pytest.raises(WorkLimitError, match="K x Td"):
        sp.vector_margin_map(cv, sp.tf([1], [1, 0]), K=np.linspace(1, 2, 10**4),
                             Td=np.linspace(0, 1, 10**4))


def test_ss_names_the_matrix_and_why_its_shape_is_wrong():
    with pytest.raises(sp.errors.DimensionMismatchError,
                       match=r"B must have shape \(1, 2\) \(A has 1 state\(s\), D has 1 "
                             r"output\(s\) and 2 input\(s\)\)"):
        sp.ss(-1.0, 1.0, 1.0, [[1.0, 2.0]])
    with pytest.raises(InvalidParameterError) as info:
        sp.ss(-1.0, 1.0, 1.0, np.ones((1, 1, 1)))
    assert info.value.name == "D"
