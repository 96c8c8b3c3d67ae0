"""Internal-model velocity designs: docs/math/internal-model-design.md, thesis 2.3.1-2.3.4 and
their examples in 3.1/3.4."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import smithpred as sp
from smithpred.design import (
    constant_ramp_rejection,
    constant_ramp_sinusoid_rejection,
    constant_rejection,
    constant_sinusoid_rejection,
    internal_model_design,
)
from smithpred.errors import IllConditionedError, InvalidParameterError

from ._strategies import design_problem, pole_order_ratio, t0_reference

# ------------------------------------------------------------------ thesis examples


def coeffs(tf, which="num"):
    return np.asarray(getattr(tf, which)[0][0], float)


def test_2_3_1_example():
    # 3.4: a = 1, T̂d = 0.2 gives C0 = (2.2 s + 1)/(s − 0.2)
    d = constant_rejection(1.0, 0.2)
    np.testing.assert_allclose(coeffs(d.C0), [2.2, 1.0], atol=1e-13)
    np.testing.assert_allclose(coeffs(d.C0, "den"), [1.0, -0.2], atol=1e-13)
    assert d.coefficients["Q0"] == pytest.approx(1.2, abs=1e-13)
    np.testing.assert_allclose(d.closed_loop_poles, [-1.0, -1.0])
    np.testing.assert_allclose(d.T0_real_zeros, [-1 / 2.2], rtol=1e-12)


@given(st.floats(0.1, 10.0), st.floats(0.0, 2.0))
def test_2_3_1_closed_form(a, T):
    # (2.10)-(2.11): Q = a(1 + a T̂d), C0 = ((2a + a² T̂d) s + a²)/(s − a² T̂d)
    d = constant_rejection(a, T)
    np.testing.assert_allclose(coeffs(d.C0), [2 * a + a * a * T, a * a], rtol=1e-10)
    np.testing.assert_allclose(coeffs(d.C0, "den"), [1.0, -a * a * T], rtol=1e-10, atol=1e-12)


def test_2_3_2_example():
    # 3.1: a = 1.75, e = 0.75 give b = 3.68, c = 1.77 and
    # C0 = (5.433 s² + 6.147 s + 2.297)/(s² − 1.183 s − 0.4594) (printed to 4 digits)
    d = constant_ramp_rejection(1.75, 0.75, 0.2)
    assert d.coefficients["b"] == pytest.approx(3.683, abs=5e-4)
    assert d.coefficients["c"] == pytest.approx(1.772, abs=5e-4)
    np.testing.assert_allclose(coeffs(d.C0), [5.433, 6.147, 2.297], atol=5e-4)
    np.testing.assert_allclose(coeffs(d.C0, "den"), [1.0, -1.183, -0.4594], atol=5e-4)
    # 3.1: "T0 has no real zero", so H is chosen by hand (ω_h = 0.5)
    assert d.T0_real_zeros.size == 0
    np.testing.assert_allclose(d.T0_numerator, coeffs(d.C0), rtol=1e-14)


@given(st.floats(0.2, 5.0), st.floats(0.1, 5.0), st.floats(0.01, 1.0))
def test_2_3_2_thesis_formulas(a, e, T):
    # (2.16)-(2.19): Q(0) = a(1 + a T̂d), Q'(0) = 1 − (a − Q(0))(1.5a + 0.5 Q(0))/a²,
    # c = Q(0) e, b = Q'(0) e + c/e; C0 = ((a+b)s² + (a l1 + c)s + a l2)/(s² + (l1−b)s + l2 − c)
    d = constant_ramp_rejection(a, e, T)
    q0 = a * (1 + a * T)
    dq0 = 1 - (a - q0) * (1.5 * a + 0.5 * q0) / a**2
    c = q0 * e
    b = dq0 * e + c / e
    assert d.coefficients["c"] == pytest.approx(c, rel=1e-10)
    assert d.coefficients["b"] == pytest.approx(b, rel=1e-10)
    l1, l2 = a + e, a * e
    np.testing.assert_allclose(coeffs(d.C0), [a + b, a * l1 + c, a * l2], rtol=1e-10)
    np.testing.assert_allclose(coeffs(d.C0, "den"), [1.0, l1 - b, l2 - c], rtol=1e-9, atol=1e-10)


def q_at_jw(a, T, w):
    """(2.23): Q(jω) = (jω + a − a e^(−jωT̂d))(jω + a)/(jω e^(−jωT̂d))."""
    s, E = 1j * w, np.exp(-1j * w * T)
    return (s + a - a * E) * (s + a) / (s * E)


def test_2_3_3_example():
    # 3.1: a = 1, e = 2, f = 3, ω_d = 1.5 give
    # C0 = (5.117 s³ + 5.356 s² + 8.6 s + 3)/(s³ − 1.117 s² + 2.644 s − 0.6)
    d = constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    np.testing.assert_allclose(coeffs(d.C0), [5.117, 5.356, 8.6, 3.0], atol=5e-4)
    np.testing.assert_allclose(coeffs(d.C0, "den"), [1.0, -1.117, 2.644, -0.6], atol=5e-4)
    # The thesis prints T0 = (s + 0.48)(5.117 s² + 2.88 s + 7.217)/((s+1)²(s²+2s+3)). That product
    # is 5.117 s³ + 5.336 s² + 8.599 s + 3.464, not the T0 numerator (= C0's numerator, 2.3.3):
    # the constant term 3.464 ≠ 3 = a² f. Truth: (s + 0.41318)(5.11696 s² + 3.24147 s + 7.26067).
    thesis_product = np.polymul([1.0, 0.48], [5.117, 2.88, 7.217])
    assert abs(thesis_product[-1] - 3.0) > 0.4
    np.testing.assert_allclose(d.T0_numerator, coeffs(d.C0), rtol=1e-14)
    np.testing.assert_allclose(d.T0_numerator[-1], 3.0, rtol=1e-12)  # a² f
    np.testing.assert_allclose(d.T0_real_zeros, [-0.413185], atol=1e-6)
    quad = np.polydiv(d.T0_numerator, [1.0, -d.T0_real_zeros[0]])[0]
    np.testing.assert_allclose(quad, [5.11696, 3.24147, 7.26067], atol=1e-5)


@given(st.floats(0.2, 4.0), st.floats(0.2, 5.0), st.floats(0.2, 9.0), st.floats(0.2, 6.0),
       st.floats(0.01, 0.8))
def test_2_3_3_thesis_formulas(a, e, f, w, T):
    # (2.23)-(2.24) with the corrected grouping (jω + a − a e^(−jωT̂d))(jω + a) of (2.23):
    # d = f a (1 + a T̂d), b = (Re(Q(jω)(f − ω² + jωe)) − d)/(−ω²), c = Im(Q(jω)(f − ω² + jωe))/ω
    d = constant_sinusoid_rejection(a, e, f, w, T)
    z = q_at_jw(a, T, w) * (f - w * w + 1j * w * e)
    dd = f * a * (1 + a * T)
    scale = max(1.0, abs(z), dd)
    assert d.coefficients["d"] == pytest.approx(dd, rel=1e-9)
    assert abs(d.coefficients["b"] - (z.real - dd) / (-w * w)) <= 1e-9 * scale / w**2
    assert abs(d.coefficients["c"] - z.imag / w) <= 1e-9 * scale / w
    # (2.24): l1 = e + a, l2 = f + a e, l3 = a f
    b, c = d.coefficients["b"], d.coefficients["c"]
    l1, l2, l3 = e + a, f + a * e, a * f
    np.testing.assert_allclose(coeffs(d.C0), [a + b, l1 * a + c, l2 * a + dd, a * l3],
                               rtol=1e-8, atol=1e-9 * scale)


def test_2_3_4_thesis_structure():
    # (2.25)-(2.33), a = 1, e = 2, f = 3, n = 1, ω_d = 1.5 (our numbers; the thesis prints none).
    a, e, f, n, w, T = 1.0, 2.0, 3.0, 1.0, 1.5, 0.2
    d = constant_ramp_sinusoid_rejection(a, e, f, n, w, T)
    b, m, c, dd = (d.coefficients[k] for k in ("b", "m", "c", "d"))
    q0 = a * (1 + a * T)
    dq0 = 1 - (a - q0) * (1.5 * a + 0.5 * q0) / a**2
    Qw = q_at_jw(a, T, w)
    K1 = n * f * q0
    K2 = dq0 * n * f + q0 * (f + e * n)
    assert m * dd == pytest.approx(K1, rel=1e-10)        # md = K1 from (2.25)
    assert m * c + dd == pytest.approx(K2, rel=1e-10)    # mc + d = K2 from (2.26)
    # (2.27) split into real/imaginary parts. With Dq(jω) = (fn − (e+n)ω²) + j((f+en)ω − ω³):
    re_D, im_D = f * n - (e + n) * w**2, (f + e * n) * w - w**3
    K3 = Qw.real * im_D + Qw.imag * re_D
    K4 = Qw.real * re_D - Qw.imag * im_D
    assert -b * w**3 + K2 * w == pytest.approx(K3, rel=1e-10)            # (2.28)
    assert -m * b * w**2 + K1 - c * w**2 == pytest.approx(K4, rel=1e-10)  # (2.29), "c ω²"
    # The thesis prints K3 = Re Q (−ω + fω + enω) + Im Q (−nω² − ω²e) (and K4 alike): the ω³ and
    # the f n terms are missing, so its K3 misses (2.28) by far:
    K3_thesis = Qw.real * (-w + f * w + e * n * w) + Qw.imag * (-n * w**2 - w**2 * e)
    assert abs(K3_thesis - K3) > 1.0
    # the cubic (2.30) in m holds with the corrected K's
    assert b * m**3 + (K4 - K1) / w**2 * m**2 + K2 * m - K1 == pytest.approx(0.0, abs=1e-9 * K1)
    # (2.33): N_T = a(s+a)(s²+es+f)(s+n) + s(bs²+cs+d)(s+m) is T0's numerator
    NT = np.polyadd(np.polymul([a, a * a], np.polymul([1, e, f], [1, n])),
                    np.polymul([1, 0], np.polymul([b, c, dd], [1, m])))
    np.testing.assert_allclose(d.T0_numerator, NT, rtol=1e-10)
    # (2.31): the s³ coefficient of C0's denominator is l1 − b with l1 = a + e + n; the thesis's
    # l1 = a(n + e + 1) coincides only because a = 1 here
    assert coeffs(d.C0, "den")[1] == pytest.approx(a + e + n - b, rel=1e-10)


def test_2_3_4_cv_has_double_pole_at_zero_and_poles_at_jwd():
    d = constant_ramp_sinusoid_rejection(1.0, 2.0, 3.0, 1.0, 1.5, 0.2)
    cv = sp.SmithPredictor(d, 20.0).Cv
    assert pole_order_ratio(cv.evaluate, 0.0) == pytest.approx(100.0, rel=0.05)
    assert pole_order_ratio(cv.evaluate, 1.5j) == pytest.approx(10.0, rel=0.05)
    assert pole_order_ratio(cv.evaluate, -1.5j) == pytest.approx(10.0, rel=0.05)


# ------------------------------------------------------------------ general design: properties


@given(design_problem())
def test_every_condition_holds(problem):
    d = internal_model_design(**problem)
    res = d.verify()
    assert len(res.conditions) == problem["system_type"] + sum(m for _, m in problem["sinusoids"])
    assert res.max_relative <= 1e-9
    np.testing.assert_allclose(
        np.sort_complex(d.closed_loop_poles),
        np.sort_complex(np.r_[-problem["a"], -problem["a"], problem["free_poles"]]), atol=1e-12,
    )


@given(design_problem(max_equations=5))
def test_cv_has_the_internal_model_poles(problem):
    # |Cv| is unbounded at every disturbance root, with the right order: |Cv(s0 + δ)| ~ δ^(−m).
    # The ratio |Cv(s0 + δ/10)|/|Cv(s0 + δ)| is 10^m up to an O(δ) Laurent correction; a factor
    # of 2 either way still tells m from m ± 1. Near s = 0 the realised FIR (1/s)(1 − e^(−T̂d s))
    # loses relative accuracy like eps/(|s| T̂d), which a double pole amplifies: δ = 1e-2 there.
    d = internal_model_design(**problem)
    cv = sp.SmithPredictor(d, 3.0).Cv
    roots = [(0.0, problem["system_type"], 1e-2)] if problem["system_type"] else []
    roots += [(1j * w, m, 3e-3) for w, m in problem["sinusoids"]]
    for s0, m, delta in roots:
        ratio = pole_order_ratio(cv.evaluate, s0, delta)
        assert 10.0**m / 2 < ratio < 2 * 10.0**m, (s0, m, ratio)


@given(design_problem(max_equations=5))
def test_nominal_closed_loop_is_T0(problem):
    # plant known exactly (K/s e^(−Td s), no flexible modes, modes_hat=None): y/r = T0
    # (docs/math/internal-model-design.md)
    K, T = 3.0, problem["Td_hat"]
    d = internal_model_design(**problem)
    loop = sp.velocity_loop(sp.tf([K], [1, 0]) * sp.delay(T), sp.SmithPredictor(d, K))
    w = np.array([0.013, 0.17, 0.71, 1.93, 4.4, 13.0])
    ref = t0_reference(problem, coeffs(d.Q), 1j * w, T)
    np.testing.assert_allclose(loop["y", "r"].frequency_response(w), ref, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(d.nominal_T0().frequency_response(w), ref, rtol=1e-8, atol=1e-10)


@given(st.floats(0.2, 4.0), st.floats(0.2, 5.0), st.floats(0.2, 9.0), st.floats(0.2, 5.0),
       st.floats(0.2, 6.0), st.floats(0.01, 0.8))
def test_presets_equal_general_design(a, e, f, n, w, T):
    cases = [
        (constant_rejection(a, T), {"system_type": 1}),
        (constant_ramp_rejection(a, e, T), {"system_type": 2, "free_poles": [-e]}),
        (constant_sinusoid_rejection(a, e, f, w, T),
         {"system_type": 1, "sinusoids": [(w, 1)], "free_poles": np.roots([1, e, f])}),
        (constant_ramp_sinusoid_rejection(a, e, f, n, w, T),
         {"system_type": 2, "sinusoids": [(w, 1)],
          "free_poles": np.r_[np.roots([1, e, f]), -n]}),
    ]
    for preset, kwargs in cases:
        general = internal_model_design(T, a, **kwargs)
        scale = np.max(np.abs(coeffs(general.C0)))
        np.testing.assert_allclose(coeffs(preset.C0), coeffs(general.C0), rtol=1e-8,
                                   atol=1e-10 * scale)
        np.testing.assert_allclose(coeffs(preset.C0, "den"), coeffs(general.C0, "den"),
                                   rtol=1e-8, atol=1e-10 * scale)
        assert preset.verify().max_relative <= 1e-9


def test_type_zero_without_sinusoids_is_proportional():
    # r = 0: Q = 0, C0 = a (2.8) (kept unreduced as (a s + a²)/(s + a)), T0 = a/(s + a)
    d = internal_model_design(0.2, 2.0, system_type=0)
    s = np.array([0.3j, 2j, 7.0])
    np.testing.assert_allclose(d.C0(s), 2.0, rtol=1e-14)
    np.testing.assert_allclose(d.nominal_T0(0.0).evaluate(s), 2.0 / (s + 2.0), rtol=1e-13)


def test_several_sinusoids_with_multiplicity():
    d = internal_model_design(0.3, 1.0, 1, sinusoids=[(0.8, 2), (2.5, 1)],
                              free_poles=[-1, -2, -3, -1 + 1j, -1 - 1j, -4])
    assert d.verify().max_relative < 1e-12
    cv = sp.SmithPredictor(d, 1.0).Cv
    assert pole_order_ratio(cv.evaluate, 0.8j, 1e-4) == pytest.approx(100.0, rel=0.05)
    assert pole_order_ratio(cv.evaluate, 2.5j, 1e-4) == pytest.approx(10.0, rel=0.05)


# ------------------------------------------------------------------ bad input


@pytest.mark.parametrize(
    ("kwargs", "name", "hint"),
    [
        ({"a": 0.0}, "a", "> 0"),
        ({"a": -1.0}, "a", "> 0"),
        ({"Td_hat": -0.1}, "Td_hat", ">= 0"),
        ({"system_type": -1}, "system_type", ">= 0"),
        ({"system_type": 1.5}, "system_type", "integer"),
        ({"sinusoids": [(0.0, 1)], "free_poles": [-1, -2]}, "omega", "> 0"),
        ({"sinusoids": [(-1.0, 1)], "free_poles": [-1, -2]}, "omega", "> 0"),
        ({"sinusoids": [(1.0, 0)]}, "multiplicity", ">= 1"),
        ({"sinusoids": [1.5]}, "sinusoids", "pair"),
        ({"sinusoids": [(1.0, 1), (1.0, 1)], "free_poles": [-1] * 4}, "omega",
         "raise its multiplicity"),
        ({"system_type": 2, "free_poles": [0.5]}, "free_poles", "left half-plane"),
        ({"system_type": 2, "free_poles": []}, "free_poles", "exactly 1 free pole"),
        ({"system_type": 1, "free_poles": [-1.0]}, "free_poles", "exactly 0 free pole"),
        ({"sinusoids": [(1.0, 1)], "free_poles": [-1 + 1j, -2 - 1j]}, "free_poles",
         "conjugation"),
        ({"sinusoids": [(1.0, 1)], "free_poles": [-1 + 1j, -1 + 1j]}, "free_poles",
         "conjugation"),
    ],
)
def test_bad_input(kwargs, name, hint):
    args = {"Td_hat": 0.2, "a": 1.0, "system_type": 1, **kwargs}
    with pytest.raises(InvalidParameterError, match=name) as info:
        internal_model_design(**args)
    assert hint in str(info.value)


def test_ill_conditioned_solve():
    # two sinusoids 1e-12 apart: cond grows like 1/Δω (2.5e3 at Δω = 1e-3; 2.5e12 here)
    with pytest.raises(IllConditionedError, match="spread the sinusoid frequencies"):
        internal_model_design(0.2, 1.0, 1, sinusoids=[(1.0, 1), (1.0 + 1e-12, 1)],
                              free_poles=[-1, -2, -3, -4])


@pytest.mark.parametrize("name", ["e", "f", "n"])
def test_bad_preset_parameters(name):
    args = {"a": 1.0, "e": 2.0, "f": 3.0, "n": 1.0, "omega_d": 1.5, "Td_hat": 0.2, name: -1.0}
    with pytest.raises(InvalidParameterError, match=f"^{name} = "):
        constant_ramp_sinusoid_rejection(**args)
