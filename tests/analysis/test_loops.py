"""Loop gain, disturbance transfer and complementary sensitivity against (3.3), 3.2.2."""

from __future__ import annotations

import control
import numpy as np
import pytest

import smithpred as sp

W = np.geomspace(1e-2, 300.0, 500)
S = 1j * W


def _c0(design, s):
    num, den = control.tfdata(design.C0)
    return np.polyval(np.ravel(num[0][0]), s) / np.polyval(np.ravel(den[0][0]), s)


@pytest.mark.parametrize(("K", "Td"), [(20.0, 0.2), (35.0, 0.33)])
def test_loop_gain_is_3_3(K, Td, design_233, arm, cv_233):
    # (3.3): G = (K/K̂) R0 R̂ε^(-1) C0 e^(-Td s)/(s + C0 (1 - e^(-T̂d s))), with
    # R̂ε^(-1) = R̂0^(-1)/(1 + εs)^2 and R0 from (3.2), all evaluated independently here
    true = arm.with_parameters(K=K, Td=Td, omega1=130.0, zeta0=0.2)
    G = sp.loop_gain(true, cv_233).frequency_response(W)

    def quad(w, z):
        return (S / w) ** 2 + 2 * z * S / w + 1

    R0 = quad(115, 0.22) / (quad(130, 0.06) * quad(95, 0.2))
    R0_hat = quad(115, 0.22) / (quad(125, 0.06) * quad(95, 0.15))
    c0 = _c0(design_233, S)
    ref = (K / 20.0) * R0 / R0_hat / (1 + 1e-3 * S) ** 2 * c0 * np.exp(-Td * S) / (
        S + c0 * (1 - np.exp(-0.2 * S)))
    np.testing.assert_allclose(G, ref, rtol=1e-9)


def test_disturbance_transfer_is_P_over_1_plus_PCv(arm, cv_232):
    # 3.2.2: T_yd = P0/(1 + P0 Cv); also the (y, d) entry of the velocity loop
    P = arm.transfer_function().frequency_response(W)
    Cv = cv_232.Cv.frequency_response(W)
    Tyd = sp.disturbance_transfer(arm, cv_232)
    np.testing.assert_allclose(Tyd.frequency_response(W), P / (1 + P * Cv), rtol=1e-9)
    np.testing.assert_allclose(
        sp.velocity_loop(arm, cv_232)["y", "d"].frequency_response(W), P / (1 + P * Cv),
        rtol=1e-9)
    np.testing.assert_allclose(sp.disturbance_magnitude(arm, cv_232, W), np.abs(P / (1 + P * Cv)),
                               rtol=1e-9)


def test_disturbance_rejection_properties(arm, cv_232, cv_233):
    # 3.2.2 / Fig. 3.4: 2.3.3 suppresses the 1.5 rad/s sinusoid completely; at low frequency
    # |T_yd| ~ ω^2 for the type-2 design 2.3.2 and ~ ω for the type-1 design 2.3.3
    assert sp.disturbance_magnitude(arm, cv_233, [1.5])[0] < 1e-9
    lo = sp.disturbance_magnitude(arm, cv_232, [1e-3, 1e-2])
    assert np.log10(lo[1] / lo[0]) == pytest.approx(2.0, abs=0.01)
    lo = sp.disturbance_magnitude(arm, cv_233, [1e-3, 1e-2])
    assert np.log10(lo[1] / lo[0]) == pytest.approx(1.0, abs=0.01)


def test_nominal_complementary_sensitivity(design_232):
    # nominal rigid plant: T0 = C0/(s + C0) e^(-Td s) (docs/math/smith-predictor.md)
    plant = sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2)
    T = sp.complementary_sensitivity(plant, sp.SmithPredictor(design_232, 20.0))
    c0 = _c0(design_232, S)
    np.testing.assert_allclose(T.frequency_response(W), c0 / (S + c0) * np.exp(-0.2 * S),
                               rtol=1e-8)


def test_bad_controller_and_plant():
    with pytest.raises(sp.errors.InvalidSystemError):
        sp.loop_gain(sp.tf([1.0], [1.0, 0.0]), object())
    with pytest.raises(sp.errors.InvalidSystemError):
        sp.loop_gain(sp.gain(np.eye(2)), sp.SmithPredictor(
            sp.design.constant_rejection(1.0, 0.2), 20.0))
