"""discretise: the re-solved discrete design, the sections, the reference step, bad input."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smithpred as sp
from smithpred.digital.sampled import _controller_matrices
from smithpred.errors import InvalidParameterError, InvalidSystemError


@pytest.mark.parametrize("Ts", [0.001, 0.003, 0.02])
@pytest.mark.parametrize("preset", ["2.3.2", "2.3.3", "2.3.4"])
def test_discrete_design_meets_its_conditions_to_rounding(thesis, preset, Ts):
    design = {
        "2.3.2": lambda: sp.design.constant_ramp_rejection(a=1.75, e=0.75, Td_hat=0.2),
        "2.3.3": lambda: thesis["design"],
        "2.3.4": lambda: sp.design.constant_ramp_sinusoid_rejection(
            a=1, e=2, f=3, n=1, omega_d=1.5, Td_hat=0.2),
    }[preset]()
    dc = sp.discretise(sp.SmithPredictor(design, 20.0, modes_hat=thesis["arm"]), Ts)
    res = dc.condition_residuals()  # recomputed from the realised sections, not the solve
    assert res.size == design.system_type + 1 + sum(m for _, m in design.sinusoids)
    assert np.max(res) < 1e-12
    # the model loop's poles are the continuous ones mapped by z = e^(p Ts): roots of δ d̃ + ñ
    char = np.polyadd(np.r_[dc.c0.denominator, 0.0], dc.c0.numerator)
    got = np.sort_complex(np.roots(char))
    p = np.r_[-design.a, -design.a, design.free_poles]
    want = np.sort_complex(np.expm1(p * Ts) / Ts)
    assert np.max(np.abs(got - want)) < 1e-4  # repeated roots: eps^(1/3) accuracy


def test_internal_model_poles_on_the_unit_circle(dc_1ms):
    # Cv_d has poles at z = 1 and e^(±j 1.5 Ts): its gain blows up like 1/|z − z0|
    Ts = dc_1ms.Ts
    for w0 in (0.0, 1.5):
        g = [abs(dc_1ms.feedback_response(np.exp(1j * (w0 + h) * Ts))[()]) for h in (1e-4, 1e-6)]
        assert 90 < g[1] / g[0] < 110


def test_low_frequency_response_matches_the_continuous_controller(thesis, dc_1ms):
    w = np.array([0.05, 0.5, 1.0, 5.0, 20.0])
    ratio = dc_1ms.feedback_response(np.exp(1j * w * dc_1ms.Ts)) / thesis[
        "cv"].Cv.frequency_response(w)
    assert np.max(np.abs(ratio - 1)) < 0.01


def test_reference_step_equals_the_state_space_model(dc_1ms):
    # an independent path: the z-domain state space assembled from the sections (used for
    # stability) driven by the same inputs; the window sum is exact there
    A, Br, By, C, Dr, Dy = _controller_matrices(dc_1ms)
    rng = np.random.default_rng(1)
    r, y = rng.standard_normal(600), rng.standard_normal(600)
    dc_1ms.reset()
    u = np.array([dc_1ms.step(a, b) for a, b in zip(r, y, strict=True)])
    x = np.zeros(A.shape[0])
    ref = np.zeros(600)
    for k in range(600):
        ref[k] = C @ x + Dr * r[k] + Dy * y[k]
        x = A @ x + Br * r[k] + By * y[k]
    assert np.max(np.abs(u - ref)) < 1e-10 * np.max(np.abs(ref))
    dc_1ms.reset()
    again = np.array([dc_1ms.step(a, b) for a, b in zip(r[:50], y[:50], strict=True)])
    assert np.array_equal(again, u[:50])
    dc_1ms.reset()


def test_window_sum_does_not_drift_under_a_biased_input(dc_1ms):
    from smithpred.digital.controller import _new_state, _step

    s = _new_state(dc_1ms)
    rng = np.random.default_rng(2)
    for _ in range(20_000):
        _step(s, 1.0, 0.3 + 1e-3 * rng.standard_normal())
    window = [v for i, v in enumerate(s["buf"]) if i != s["pos"]]
    exact = math.fsum(window)
    bound = 3 * dc_1ms.N**2 * np.finfo(float).eps * max(abs(v) for v in window)
    assert abs(s["sum"] - exact) <= bound


def test_fractional_window_is_reported_and_strict_refuses(thesis):
    dc = sp.discretise(thesis["cv"], 0.003)
    assert dc.N == 66 and abs(dc.f - 2 / 3) < 1e-12
    w = np.max(np.abs(thesis["design"].closed_loop_poles)) * 0.003
    assert 0 < dc.fractional_delay_error <= dc.f * (1 - dc.f) * w**2 / 2 * 1.0001
    assert sp.discretise(thesis["cv"], 0.001).fractional_delay_error == 0.0
    with pytest.raises(InvalidParameterError, match="Ts"):
        sp.discretise(thesis["cv"], 0.003, strict=True)
    assert sp.discretise(thesis["cv"], 0.004, strict=True).f == 0.0


def test_coefficients_are_plain_json(dc_1ms):
    data = json.loads(json.dumps(dc_1ms.coefficients))
    assert data["window"]["N"] == 200 and data["Ts"] == 0.001
    assert np.array_equal(np.array(data["sections"]["c0"]), dc_1ms.c0_sections)
    assert len(data["sections"]["inverse"]) == 2  # R̂ε^(-1): two second-order sections


def test_computation_delay_grows_the_window(thesis):
    dc = sp.discretise(thesis["cv"], 0.001, computation_delay=2)
    assert dc.N == 202
    assert np.max(dc.condition_residuals()) < 1e-12
    assert sp.sampled_loop(thesis["arm"], dc).is_stable


@pytest.mark.parametrize("Ts", [0.0, -1e-3, math.nan, math.inf, 0.2, 0.5, "x"])
def test_bad_sample_times(thesis, Ts):
    with pytest.raises(InvalidParameterError, match="Ts"):
        sp.discretise(thesis["cv"], Ts)


def test_bad_options(thesis):
    with pytest.raises(InvalidParameterError, match="method"):
        sp.discretise(thesis["cv"], 0.001, method="euler")
    for c in (-1, 1.5, True):
        with pytest.raises(InvalidParameterError, match="computation_delay"):
            sp.discretise(thesis["cv"], 0.001, computation_delay=c)
    with pytest.raises(InvalidSystemError, match="H"):
        sp.discretise(thesis["cv"], 0.001, H=sp.delay(0.1))


def test_controllers_without_a_delay_model_are_refused(thesis):
    d = thesis["design"]
    from smithpred.design.implementation import pade_implementation

    for bad in (sp.tf([1], [1, 1]), sp.SmithPredictor(d.C0, 20.0, Td_hat=0.2),
                pade_implementation(thesis["cv"])):
        with pytest.raises(InvalidSystemError, match="controller"):
            sp.discretise(bad, 0.001)


@settings(max_examples=15)
@given(Ts=st.floats(min_value=5e-4, max_value=0.05), c=st.integers(min_value=0, max_value=3))
def test_conditions_hold_for_any_sample_time_and_computation_delay(thesis, Ts, c):
    dc = sp.discretise(thesis["cv"], Ts, computation_delay=c)
    assert 0 <= dc.f < 1 and abs((dc.N + dc.f) * Ts - (0.2 + c * Ts)) < 1e-12
    assert np.max(dc.condition_residuals()) < 1e-11
    # the window's response at z = 1 is its length T_w (a moving integral of a constant)
    assert abs(dc.window_response(np.array([1.0 + 0j]))[0] - (dc.N + dc.f) * Ts) < 1e-12
