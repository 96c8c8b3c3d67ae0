"""family_step_responses against one-by-one step_response of the same loops (thesis 3.3)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import InvalidParameterError, WorkLimitError

T = np.linspace(0.0, 20.0, 2001)
H = sp.reference_filter(0.48)


@pytest.fixture(scope="module")
def family(arm):
    # ±20 % on all 8 parameters: plant delays 0.16-0.24 s, off the 5 ms grid (fractional path)
    return sp.monte_carlo(arm, 0.2, n=5, seed=7)


@pytest.fixture(scope="module")
def responses(cv_233, family):
    return sp.family_step_responses(cv_233, family, T, H=H)


@pytest.mark.parametrize("input_name", ["r", "d"])
def test_members_match_step_response_of_their_loop(cv_233, family, responses, input_name):
    fam = responses if input_name == "r" else sp.family_step_responses(
        cv_233, family, T, H=H, input="d")
    assert fam.y.shape == (5, 2, T.size) and fam.output_names == ("y", "u")
    for i in (0, 3, 4):
        ref = sp.step_response(sp.velocity_loop(family.member(i), cv_233, H), T, input=input_name)
        assert fam.internal_steps[i] == ref.internal_step
        # 1e-11 of each output's peak: the realisations differ only by rounding (and by where
        # the lowered window integrator sits in the state vector)
        for k in range(2):
            scale = max(1.0, float(np.max(np.abs(ref.y[k]))))
            np.testing.assert_allclose(fam.y[i, k], ref.y[k], rtol=0, atol=1e-11 * scale)


def test_arms_rigid_plant_and_executor_give_identical_results(cv_233, family, responses):
    arms = family.plants()[:3]
    seq = sp.family_step_responses(cv_233, arms, T, H=H)
    np.testing.assert_array_equal(seq.y, responses.y[:3])
    calls = []
    with ThreadPoolExecutor(2) as pool:
        par = sp.family_step_responses(cv_233, family, T, H=H, executor=pool,
                                       progress=lambda done, total: calls.append((done, total)))
    np.testing.assert_array_equal(par.y, responses.y)
    assert calls[-1] == (5, 5)


def test_step_info_and_percentiles(responses):
    info = responses.step_info()
    for i in range(5):
        one = sp.step_info(T, responses.y[i, 0])
        assert info.settling_time[i] == one.settling_time
        assert info.overshoot_pct[i] == one.overshoot_pct and info.peak[i] == one.peak
        assert info.peak_torque[i] == np.max(np.abs(responses.y[i, 1]))
    # the nominal loop settles in 5.25 s (3.2.1); ±20 % spreads it
    assert np.min(info.settling_time) < 5.3 < np.max(info.settling_time)
    p = responses.percentiles([0, 50, 100])
    np.testing.assert_allclose(p.peak_torque, np.percentile(info.peak_torque, [0, 50, 100]))
    assert p.settling_time[0] == np.min(info.settling_time)
    assert set(p.as_dict()) == {"settling_time", "rise_time", "overshoot_pct", "peak",
                                "peak_torque"}


def test_bad_arguments_and_limits(cv_233, family, arm):
    with pytest.raises(InvalidParameterError, match="input"):
        sp.family_step_responses(cv_233, family, T, input="x")
    with pytest.raises(InvalidParameterError, match="plants"):
        sp.family_step_responses(cv_233, [], T)
    with pytest.raises(InvalidParameterError, match=r"plants\[1\]"):
        sp.family_step_responses(cv_233, [arm, "arm"], T)
    with pytest.raises(InvalidParameterError, match="q"):
        sp.family_step_responses(cv_233, [arm], T[:101]).percentiles([101])
    with pytest.raises(WorkLimitError) as info:
        sp.family_step_responses(cv_233, family, T, limits=sp.Limits(max_family_size=4))
    assert info.value.name == "plants" and info.value.estimate == 5
    with pytest.raises(WorkLimitError) as info:
        sp.family_step_responses(cv_233, family, T, limits=sp.Limits(max_simulation_steps=3000))
    assert info.value.unit == "internal steps"


def test_whole_and_fractional_plant_delays_in_one_batch(cv_233, arm):
    # Td = 0.2 and K changed: the plant delay on the 5 ms grid; Td = 0.2123: between steps
    arms = [arm, arm.with_parameters(Td=0.2123), arm.with_parameters(K=25.0)]
    t = np.linspace(0.0, 10.0, 1001)
    fam = sp.family_step_responses(cv_233, arms, t)
    for i, a in enumerate(arms):
        ref = sp.step_response(sp.velocity_loop(a, cv_233), t)
        np.testing.assert_allclose(fam.y[i], ref.y, rtol=0, atol=1e-12)
