"""Tests of smithpred.plant: the flexible arm (2.2) and the thesis plant (3.1)-(3.2)."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import smithpred as sp
from smithpred.errors import InvalidParameterError, ModellingAssumptionWarning
from smithpred.plant import FlexibleArm, FlexibleMode

W = np.array([0.0, 0.3, 1.0, 10.0, 60.0, 95.0, 110.0, 115.0, 125.0, 140.0, 500.0])


def r0_reference(arm: FlexibleArm, s: np.ndarray) -> np.ndarray:
    """R0 of (2.2) written directly from the formula, factor by factor (independent reference)."""
    out = 1.0 / ((s / arm.omega0) ** 2 + 2 * arm.zeta0 * s / arm.omega0 + 1)
    for wt, zt, w, z in arm.modes:
        out = out * ((s / wt) ** 2 + 2 * zt * s / wt + 1) / ((s / w) ** 2 + 2 * z * s / w + 1)
    return out


def test_thesis_plant_parameters():
    # (3.1)-(3.2): K = 20, Td = 0.2, ω̃1 = 115, ζ̃1 = 0.22, ω1 = 125, ζ1 = 0.06, ω0 = 95, ζ0 = 0.15
    arm = FlexibleArm.thesis()
    assert arm.parameters() == {
        "K": 20.0, "Td": 0.2, "omega_tilde1": 115.0, "zeta_tilde1": 0.22, "omega1": 125.0,
        "zeta1": 0.06, "omega0": 95.0, "zeta0": 0.15,
    }
    assert arm.modes == (FlexibleMode(115.0, 0.22, 125.0, 0.06),)
    assert arm.omega_max == 125.0


def test_r0_and_plant_match_the_formula():
    arm = FlexibleArm.thesis()
    s = 1j * W
    assert arm.R0.is_rational and arm.R0.nstates == 4
    np.testing.assert_allclose(arm.R0.evaluate(s), r0_reference(arm, s), rtol=1e-12, atol=1e-14)
    assert abs(arm.R0.evaluate(0.0) - 1.0) < 1e-14  # unit DC gain
    P = arm.transfer_function()
    assert P.delays == (0.2,)
    assert P.input_names == ("torque",) and P.output_names == ("velocity",)
    sp_ = s[1:]
    ref = 20.0 / sp_ * np.exp(-0.2 * sp_) * r0_reference(arm, sp_)
    np.testing.assert_allclose(P.evaluate(sp_), ref, rtol=1e-12)


def test_approximate_inverse():
    arm = FlexibleArm.thesis()
    eps = 1e-3
    s = 1j * W
    inv = arm.approximate_inverse(eps)
    # R̂ε^(-1) = R0^(-1)/(1+εs)² (2.3): biproper, so finite at high frequency
    np.testing.assert_allclose(inv.evaluate(s), 1.0 / (r0_reference(arm, s) * (1 + eps * s) ** 2),
                               rtol=1e-11)
    assert np.all(np.real(inv.poles_rational()) < 0)


@pytest.mark.parametrize("eps", [0.0, -1e-3, 1.0 / 125.0, 0.1, float("nan")])
def test_eps_out_of_range(eps):
    with pytest.raises(InvalidParameterError, match="eps"):
        FlexibleArm.thesis().approximate_inverse(eps)


@pytest.mark.parametrize(
    ("changes", "name"),
    [({"K": 0.0}, "K"), ({"K": -1.0}, "K"), ({"Td": -0.1}, "Td"), ({"omega0": 0.0}, "omega0"),
     ({"zeta0": 1.0}, "zeta0"), ({"zeta0": 0.0}, "zeta0"),
     ({"K": float("inf")}, "K")],
)
def test_invalid_scalars(changes, name):
    with pytest.raises(InvalidParameterError, match=name):
        dataclasses.replace(FlexibleArm.thesis(), **changes)


@pytest.mark.parametrize(
    ("mode", "name"),
    [((0.0, 0.2, 125.0, 0.06), "omega_tilde1"), ((115.0, 1.2, 125.0, 0.06), "zeta_tilde1"),
     ((115.0, 0.2, -1.0, 0.06), "omega1"), ((115.0, 0.2, 125.0, 0.0), "zeta1"),
     ((115.0, 0.2, 125.0), "modes"), ("abc", "modes")],
)
def test_invalid_modes(mode, name):
    with pytest.raises(InvalidParameterError, match=name):
        FlexibleArm(20.0, 0.2, 95.0, 0.15, modes=(mode,))


def test_ordering_violation_warns_but_works():
    # the thesis's own +20% family: ω̃1 = 138 > ω1 = 125 (3.3)
    with pytest.warns(ModellingAssumptionWarning, match="omega_tilde1"):
        arm = FlexibleArm.thesis().with_parameters(omega_tilde1=138.0)
    assert arm.modes[0].omega_tilde == 138.0
    with pytest.warns(ModellingAssumptionWarning):
        FlexibleArm(20.0, 0.2, 120.0, 0.15, modes=((115.0, 0.22, 125.0, 0.06),))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FlexibleArm.thesis()


def test_with_parameters_and_replace():
    arm = FlexibleArm.thesis()
    b = arm.with_parameters(K=24.0, zeta1=0.048)
    assert b.K == 24.0 and b.modes[0].zeta == 0.048 and b.Td == 0.2
    assert dataclasses.replace(arm, Td=0.24).Td == 0.24
    assert arm.with_parameters() == arm
    with pytest.raises(InvalidParameterError, match="omega2"):
        arm.with_parameters(omega2=1.0)


def test_no_modes_and_zero_delay():
    arm = FlexibleArm(K=2.0, Td=0.0, omega0=10.0, zeta0=0.5)
    s = np.array([0.5j, 3j])
    np.testing.assert_allclose(arm.transfer_function().evaluate(s),
                               2.0 / s * 100 / (s**2 + 10 * s + 100), rtol=1e-12)
    assert arm.transfer_function().is_rational


@given(st.floats(0.5, 50), st.floats(0.05, 0.95), st.floats(1.05, 3), st.floats(0.05, 0.95),
       st.floats(1.05, 3), st.floats(0.05, 0.95), st.floats(0.2, 0.9))
def test_random_arms_match_formula(w0, z0, r1, zt, r2, z, frac):
    arm = FlexibleArm(K=3.0, Td=0.1, omega0=w0, zeta0=z0,
                      modes=((w0 * r1, zt, w0 * r1 * r2, z),))
    s = 1j * w0 * np.array([0.01, 0.5, 1.0, r1, r1 * r2, 10.0])
    np.testing.assert_allclose(arm.R0.evaluate(s), r0_reference(arm, s), rtol=1e-10)
    eps = frac / arm.omega_max
    np.testing.assert_allclose(arm.approximate_inverse(eps).evaluate(s) * arm.R0.evaluate(s),
                               1.0 / (1 + eps * s) ** 2, rtol=1e-9)


def test_describe_mentions_every_parameter():
    text = FlexibleArm.thesis().describe()
    for token in ("K      = 20", "Td     = 0.2", "omega0 = 95", "zeta0 = 0.15",
                  "omega_tilde1 = 115", "zeta_tilde1 = 0.22", "omega1 = 125", "zeta1 = 0.06"):
        assert token in text


def test_top_level_export():
    assert sp.FlexibleArm is FlexibleArm
