"""The Smith predictor Cv (2.3), (2.34) and the velocity loop of Fig. 2.2."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control
import numpy as np
import pytest

import smithpred as sp
from smithpred.design import (
    SmithPredictor,
    constant_rejection,
    constant_sinusoid_rejection,
    moving_integral,
    velocity_loop,
)
from smithpred.errors import InvalidParameterError, InvalidSystemError, ModellingAssumptionWarning
from smithpred.lti import lower_distributed

S = np.array([0.07j, 0.4j, 1.1j, 3.3j, 9j, 60j, 118j, 300j]) + 0.01
ARM = sp.FlexibleArm.thesis()


def c0_of(design):
    n, d = design.C0.num[0][0], design.C0.den[0][0]
    return lambda s: np.polyval(n, s) / np.polyval(d, s)


def r0_of(arm, s):
    out = 1.0 / ((s / arm.omega0) ** 2 + 2 * arm.zeta0 * s / arm.omega0 + 1)
    for wt, zt, w, z in arm.modes:
        out = out * ((s / wt) ** 2 + 2 * zt * s / wt + 1) / ((s / w) ** 2 + 2 * z * s / w + 1)
    return out


def cv1_reference(C0, K, T, s):
    """(2.34): Cv1 = (1/K̂) C0/(1 + C0 (1 − e^(−T̂d s))/s)."""
    return C0(s) / (1 + C0(s) * (1 - np.exp(-T * s)) / s) / K


def test_moving_integral():
    # (1 − e^(−T s))/s: entire, value T at 0; an exact distributed delay (no states, no hidden
    # root); lowered for the simulator it is an integrator and a delay (hidden root at 0)
    fir = moving_integral(0.2)
    np.testing.assert_allclose(fir.evaluate(S), (1 - np.exp(-0.2 * S)) / S, rtol=1e-12)
    assert abs(fir.evaluate(1e-3) + np.expm1(-2e-4) / 1e-3) < 1e-16
    assert fir.nstates == 0 and fir.distributed == (True,)
    assert np.min(np.abs(lower_distributed(fir).poles_rational())) == 0.0
    assert moving_integral(0.0).evaluate(1j) == 0
    with pytest.raises(InvalidParameterError, match="T = "):
        moving_integral(-1.0)


def test_cv_matches_2_3_with_flexible_inverse():
    d = constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    eps = 2e-3
    c = SmithPredictor(d, 20.0, modes_hat=ARM, eps=eps)
    C0 = c0_of(d)
    ref1 = cv1_reference(C0, 20.0, 0.2, S)
    np.testing.assert_allclose(c.Cv1.evaluate(S), ref1, rtol=1e-10)
    # (2.3): Cv = R̂ε^(-1) Cv1 with R̂ε^(-1) = R̂0^(-1)/(1 + εs)²
    ref = ref1 / (r0_of(ARM, S) * (1 + eps * S) ** 2)
    np.testing.assert_allclose(c.Cv.evaluate(S), ref, rtol=1e-10)
    assert c.reference_path is c.feedback_path is c.Cv
    assert c.design is d and c.C0 is d.C0 and c.Td_hat == 0.2 and c.K_hat == 20.0


def test_cv_from_c0_directly():
    C0 = control.tf([2.2, 1.0], [1.0, -0.2])
    c = SmithPredictor(C0, 20.0, 0.2)
    assert c.design is None
    ref = cv1_reference(lambda s: (2.2 * s + 1) / (s - 0.2), 20.0, 0.2, S)
    np.testing.assert_allclose(c.Cv.evaluate(S), ref, rtol=1e-10)
    same = SmithPredictor(sp.tf([2.2, 1.0], [1.0, -0.2]), 20.0, 0.2)
    np.testing.assert_allclose(same.Cv.evaluate(S), ref, rtol=1e-10)


def test_nominal_loop_2_3_3_and_disturbance_rejection():
    d = constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    P = sp.tf([20.0], [1, 0]) * sp.delay(0.2)
    c = SmithPredictor(d, 20.0)
    loop = velocity_loop(P, c)
    assert loop.input_names == ("r", "d") and loop.output_names == ("y", "u")
    C0 = c0_of(d)
    T0 = C0(S) / (S + C0(S)) * np.exp(-0.2 * S)  # docs/math/smith-predictor.md, nominal case
    np.testing.assert_allclose(loop["y", "r"].evaluate(S), T0, rtol=1e-10)
    Ps, Cv = 20.0 / S * np.exp(-0.2 * S), cv1_reference(C0, 20.0, 0.2, S)
    # 3.2.2: T_yd = P/(1 + P Cv); u/r = Cv/(1 + P Cv); u/d = −P Cv/(1 + P Cv)
    np.testing.assert_allclose(loop["y", "d"].evaluate(S), Ps / (1 + Ps * Cv), rtol=1e-10)
    np.testing.assert_allclose(loop["u", "r"].evaluate(S), Cv / (1 + Ps * Cv), rtol=1e-10)
    np.testing.assert_allclose(loop["u", "d"].evaluate(S), -Ps * Cv / (1 + Ps * Cv), rtol=1e-10)
    # constant and 1.5 rad/s disturbances are rejected: T_yd vanishes at 0 and ±1.5j
    assert abs(loop["y", "d"].evaluate(1e-6)) < 1e-4
    assert abs(loop["y", "d"].evaluate(1.5j)) < 1e-10
    # one copy of Cv in the loop: plant (1) + C0 (3) states, the FIR a distributed channel
    # (lowered for simulation it adds its integrator)
    assert loop.nstates == 4 and loop.distributed == (False, True)
    assert lower_distributed(loop).nstates == 5


def test_reference_filter_only_changes_r_to_y():
    d = constant_rejection(1.0, 0.2)
    P = sp.tf([20.0], [1, 0]) * sp.delay(0.2)
    H = sp.reference_filter(2.0)
    plain, filtered = velocity_loop(P, SmithPredictor(d, 20.0)), velocity_loop(
        P, SmithPredictor(d, 20.0), H=H)
    np.testing.assert_allclose(filtered["y", "r"].evaluate(S),
                               plain["y", "r"].evaluate(S) / (1 + S / 2.0), rtol=1e-12)
    np.testing.assert_allclose(filtered["y", "d"].evaluate(S), plain["y", "d"].evaluate(S),
                               rtol=1e-12)


def test_flexible_arm_loop_tends_to_T0_as_eps_vanishes():
    # modes_hat = the true arm, K̂ = K, T̂d = Td: y/r = T0·H + O(ε) at low frequency
    # (docs/math/smith-predictor.md)
    d = constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    w = np.array([0.05, 0.3, 1.0, 2.0, 5.0])
    H = sp.reference_filter(design=d)
    T0H = d.nominal_T0().frequency_response(w) * H.frequency_response(w)
    errors = []
    for eps in (1e-3, 1e-4, 1e-5):
        loop = velocity_loop(ARM, SmithPredictor(d, 20.0, modes_hat=ARM, eps=eps), H=H)
        errors.append(np.max(np.abs(loop["y", "r"].frequency_response(w) - T0H)))
    assert errors[0] < 0.05 and errors[2] < 1e-3
    assert errors[1] < errors[0] / 5 and errors[2] < errors[1] / 5  # first order in ε


@dataclass(frozen=True)
class TwoDof:
    reference_path: object
    feedback_path: object


def test_two_degree_of_freedom_controller():
    # u = R r − F y with R ≠ F: y/r = P R/(1 + P F), y/d = P/(1 + P F)
    R, F = sp.tf([2.0], [1.0, 2.0]), sp.tf([3.0, 1.0], [1.0, 4.0]) * sp.delay(0.05)
    P = sp.tf([1.0], [1, 0]) * sp.delay(0.1)
    loop = velocity_loop(P, TwoDof(R, F))
    Ps, Rs, Fs = np.exp(-0.1 * S) / S, 2 / (S + 2), (3 * S + 1) / (S + 4) * np.exp(-0.05 * S)
    np.testing.assert_allclose(loop["y", "r"].evaluate(S), Ps * Rs / (1 + Ps * Fs), rtol=1e-11)
    np.testing.assert_allclose(loop["y", "d"].evaluate(S), Ps / (1 + Ps * Fs), rtol=1e-11)
    np.testing.assert_allclose(loop["u", "r"].evaluate(S), Rs / (1 + Ps * Fs), rtol=1e-11)


def test_shared_realisation_is_used():
    # a controller's .system (inputs r, y) is used as one block: no duplicated states
    c = SmithPredictor(constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2), 20.0)
    assert c.system.input_names == ("r", "y") and c.system.output_names == ("u",)
    np.testing.assert_allclose(c.system[0, 0].evaluate(S), c.Cv.evaluate(S), rtol=1e-12)
    np.testing.assert_allclose(c.system[0, 1].evaluate(S), -c.Cv.evaluate(S), rtol=1e-12)
    P = sp.tf([20.0], [1, 0]) * sp.delay(0.2)
    assert velocity_loop(P, c).nstates == P.nstates + c.Cv.nstates
    mm = sp.design.matausek_micic(20.0, 0.2, 2.0)  # two-degree-of-freedom, with .system
    loop = velocity_loop(P, mm)
    assert loop.nstates == P.nstates + mm.system.nstates
    # docs/math/benchmark.md: nominally y/r = e^(−L s)/(Tr s + 1)
    np.testing.assert_allclose(loop["y", "r"].evaluate(S), np.exp(-0.2 * S) / (2.0 * S + 1),
                               rtol=1e-10)
    # a 1-DOF object whose two paths are the same object is realised once as well
    one = TwoDof(c.Cv, c.Cv)
    assert velocity_loop(P, one).nstates == P.nstates + c.Cv.nstates


def test_bad_smith_predictor_input():
    d = constant_rejection(1.0, 0.2)
    with pytest.raises(InvalidParameterError, match="K_hat"):
        SmithPredictor(d, 0.0)
    with pytest.raises(InvalidParameterError, match="Td_hat"):
        SmithPredictor(control.tf([1.0], [1.0, 1.0]), 20.0)
    with pytest.raises(InvalidParameterError, match="Td_hat"):
        SmithPredictor(d, 20.0, -0.2)
    with pytest.raises(InvalidParameterError, match="Td_hat"):
        SmithPredictor(d, 20.0, "0.2s")
    with pytest.raises(InvalidParameterError, match="K_hat"):
        SmithPredictor(d, "big")
    with pytest.raises(InvalidSystemError, match="design_or_C0"):
        SmithPredictor("C0", 20.0, 0.2)
    with pytest.raises(InvalidSystemError, match="modes_hat"):
        SmithPredictor(d, 20.0, modes_hat=(95.0, 0.15))
    with pytest.raises(InvalidParameterError, match="eps"):
        SmithPredictor(d, 20.0, modes_hat=ARM, eps=0.01)
    with pytest.warns(ModellingAssumptionWarning, match="no longer hold"):
        SmithPredictor(d, 20.0, 0.28)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SmithPredictor(d, 20.0, 0.2)


def test_bad_loop_input():
    d = constant_rejection(1.0, 0.2)
    c = SmithPredictor(d, 20.0)
    with pytest.raises(InvalidSystemError, match="reference_path"):
        velocity_loop(ARM, object())
    with pytest.raises(InvalidSystemError, match="SISO"):
        velocity_loop(np.eye(2), c)
    with pytest.raises(InvalidSystemError, match="SISO"):
        velocity_loop(ARM, c, H=np.eye(2))
    with pytest.raises(InvalidSystemError, match="inputs"):
        velocity_loop(ARM, TwoDofSystem(sp.gain(1.0)))


@dataclass(frozen=True)
class TwoDofSystem:
    system: object


def test_velocity_loop_takes_a_plain_siso_controller_acting_on_the_error():
    # a bare Cv (no controller attributes) closes the same loop as the SmithPredictor object
    c = SmithPredictor(constant_rejection(1.0, 0.2), 20.0)
    w = np.logspace(-2, 2, 40)
    from_object = velocity_loop(ARM, c).frequency_response(w)
    from_system = velocity_loop(ARM, c.Cv).frequency_response(w)
    np.testing.assert_allclose(from_system, from_object, rtol=1e-10, atol=1e-14)
    with pytest.raises(InvalidSystemError, match="SISO"):
        velocity_loop(ARM, np.eye(2))
