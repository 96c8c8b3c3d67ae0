"""Shared loops for the analysis tests: blocks, thesis designs (2.3.1-2.3.3) and the plant (3.1)."""

from __future__ import annotations

import pytest

import smithpred as sp


@pytest.fixture(scope="session")
def arm() -> sp.FlexibleArm:
    return sp.FlexibleArm.thesis()


@pytest.fixture(scope="session")
def design_232():
    """2.3.2 as in 3.1: a = 1.75, e = 0.75, T̂d = 0.2."""
    return sp.design.constant_ramp_rejection(a=1.75, e=0.75, Td_hat=0.2)


@pytest.fixture(scope="session")
def design_233():
    """2.3.3 as in 3.1: a = 1, e = 2, f = 3, ω_d = 1.5, T̂d = 0.2."""
    return sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)


@pytest.fixture(scope="session")
def cv_232(design_232, arm):
    return sp.SmithPredictor(design_232, 20.0, modes_hat=arm)


@pytest.fixture(scope="session")
def cv_233(design_233, arm):
    return sp.SmithPredictor(design_233, 20.0, modes_hat=arm)
