"""Bounded work of the simulator: refused before allocating (WorkLimitError), no MemoryError."""

from __future__ import annotations

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import InvalidParameterError, WorkLimitError


def lag(tau: float, pole: float = 1.0) -> sp.DelayLTI:
    return sp.tf([pole], [1.0, pole]) * sp.delay(tau)


def test_tiny_delay_names_the_delay_and_the_step():
    # Td_hat = 1e-12 forces h <= 1e-12 s: 1e12 steps over 1 s
    with pytest.raises(WorkLimitError) as info:
        sp.step_response(lag(1e-12), np.linspace(0.0, 1.0, 11))
    err = info.value
    assert err.name == "delay" and err.value == 1e-12 and err.unit == "internal steps"
    assert err.estimate == pytest.approx(1e12, rel=1e-9)
    assert err.limit == sp.Limits().max_simulation_steps
    assert "at most 1e-12 s" in str(err) and "the smallest delay τ = 1e-12 s" in str(err)


def test_huge_horizon_is_refused_not_run():
    # 1e300 s is refused by the validation layer (times bounded by 1e12 s) before any work
    with pytest.raises(InvalidParameterError, match="magnitude"):
        sp.step_response(lag(0.5), np.linspace(0.0, 1e300, 11))
    # a long horizon within that bound is refused by the work estimate, before allocating
    with pytest.raises(WorkLimitError) as info:
        sp.step_response(lag(0.5), np.linspace(0.0, 1e11, 11))
    assert info.value.estimate > 1e10  # (horizon 1e11 s) / (step <= the 0.5 s delay)
    assert "shorten the horizon" in str(info.value)


def test_fast_mode_names_the_mode():
    # a pole at -1e9 rad/s inside the delay loop needs steps of ~2e-8 s: ~5e8 steps over 10 s
    with pytest.raises(WorkLimitError) as info:
        sp.step_response(sp.feedback(lag(1.0, 1e9), 0.5), np.linspace(0.0, 10.0, 101))
    err = info.value
    assert err.name == "mode" and err.value == pytest.approx(1e9)
    assert 1e8 < err.estimate < 1e10 and "loosen tol" in str(err)


def test_short_horizon_with_tiny_output_step_runs():
    # horizon 1e-9 s, dt 1e-10 s: 10 steps; the 0.2 s delays never deliver within the run, so the
    # history holds only the run (this allocated 146 TiB before)
    arm = sp.FlexibleArm.thesis()
    design = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    loop = sp.velocity_loop(arm, sp.SmithPredictor(design, 20.0, 0.2, modes_hat=arm, eps=1e-3))
    r = sp.step_response(loop, np.linspace(0.0, 1e-9, 11))
    assert r.internal_step == pytest.approx(1e-10)
    np.testing.assert_array_equal(r.output("y"), 0.0)  # the plant delay has not passed
    assert np.all(np.isfinite(r.output("u")))


def test_limits_keyword_bounds_steps_and_memory():
    t = np.linspace(0.0, 10.0, 101)
    G = sp.tf([1.0], [1.0, 1.0])
    assert sp.step_response(G, t, limits=sp.Limits(max_simulation_steps=100)).y.size == 101
    with pytest.raises(WorkLimitError) as info:
        sp.step_response(G, t, limits=sp.Limits(max_simulation_steps=99))
    assert info.value.name == "t" and info.value.estimate == pytest.approx(100)
    with pytest.raises(WorkLimitError) as info:
        sp.simulate(lag(0.3), t, np.ones(101), max_step=1e-9)
    assert info.value.name == "max_step" and "raise max_step" in str(info.value)
    with pytest.raises(WorkLimitError) as info:
        sp.impulse_response(G, t, limits=sp.Limits(max_memory_bytes=1000))
    assert info.value.unit == "bytes" and info.value.limit == 1000
