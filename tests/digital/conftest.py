"""The thesis loop 2.3.3 (Section 3.1) with H, K̂ = 20, T̂d = 0.2 s, ε = 1e-3, sampled at 1 ms."""

import pytest

import smithpred as sp


@pytest.fixture(scope="session")
def thesis():
    d = sp.design.constant_sinusoid_rejection(a=1, e=2, f=3, omega_d=1.5, Td_hat=0.2)
    arm = sp.FlexibleArm.thesis()
    cv = sp.SmithPredictor(d, K_hat=20.0, modes_hat=arm, eps=1e-3)
    H = sp.reference_filter(design=d)
    return {"design": d, "arm": arm, "cv": cv, "H": H}


@pytest.fixture(scope="session")
def dc_1ms(thesis):
    return sp.discretise(thesis["cv"], 0.001, H=thesis["H"])


@pytest.fixture(scope="session")
def loop_1ms(thesis, dc_1ms):
    return sp.sampled_loop(thesis["arm"], dc_1ms)
