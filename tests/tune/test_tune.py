"""Tests of smithpred.tune: constraints re-checked with the library's exact functions, not the
optimiser's fast path; typed errors for bad input. Small budgets throughout."""

import math

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import InfeasibleTuningError, InvalidParameterError, InvalidSystemError
from smithpred.tune.evaluate import TIME
from smithpred.tune.frequency import fast_margins, loop_response

ARM = sp.FlexibleArm.thesis()
BOUNDS = {"a": (0.5, 3.0), "e": (0.2, 6.0), "f": (0.5, 10.0)}
THESIS_IAE = 28.695  # ∫|y| of the thesis's 2.3.3 (a=1, e=2, f=3) for a unit load step, below


def _load_iae(controller) -> float:
    y = sp.step_response(sp.velocity_loop(ARM, controller), TIME, input="d").output("y")
    return sp.iae(TIME, y)


@pytest.fixture(scope="module")
def tuned():
    return sp.tune(ARM, "constant_sinusoid", fixed={"omega_d": 1.5}, bounds=BOUNDS,
                   constraints={"vector_margin": 0.599, "delay_margin_s": 0.2, "robust": True},
                   family=sp.corners(ARM, 0.2), maxiter=2, popsize=4)


def test_thesis_reference_value():
    d = sp.design.constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    assert _load_iae(sp.SmithPredictor(d, 20.0, modes_hat=ARM)) == pytest.approx(THESIS_IAE,
                                                                                  abs=1e-3)


def test_constraints_hold_independently(tuned):
    cv = tuned.controller
    m = sp.margins(sp.loop_gain(ARM, cv))  # exact margins, recomputed here
    assert m.stable
    assert m.vector_margin >= 0.599 and m.delay_margin_s >= 0.2
    rs = sp.robust_stability(cv, ARM, sp.corners(ARM, 0.2), curves=False)
    assert rs.all_stable and len(rs.stable) == 256
    assert all(c.met for c in tuned.constraints)
    assert [c.name for c in tuned.constraints] == ["vector_margin", "delay_margin_s", "robust"]
    # the objective is the simulated load-step IAE of the returned controller
    assert _load_iae(cv) == pytest.approx(tuned.objective_value, rel=1e-9)
    assert tuned.objective_value < THESIS_IAE
    # the design meets its interpolation conditions (rejects constants and 1.5 rad/s)
    assert tuned.design.verify().max_relative < 1e-8
    p = tuned.parameters
    assert tuned.design.free_poles.size == 2 and p["omega_d"] == 1.5
    assert all(BOUNDS[k][0] <= p[k] <= BOUNDS[k][1] for k in BOUNDS)


def test_history_and_pareto(tuned):
    assert tuned.evaluations == len(tuned.history) >= 4 * 3 * 3
    verified = [e for e in tuned.history if e.verified is not None]
    assert 0 < len(verified) < tuned.evaluations  # expensive checks only where they matter
    front = tuned.pareto
    assert np.all(np.diff(front.objective) >= 0) and np.all(np.diff(front.vector_margin) > 0)
    # nothing in the history dominates a front point
    for o, v in zip(front.objective, front.vector_margin, strict=True):
        assert not any(e.objective < o and e.vector_margin > v for e in tuned.history
                       if math.isfinite(e.objective))


def test_fast_margins_match_library():
    for a, e, f in [(1.0, 2.0, 3.0), (2.1, 0.25, 2.4), (0.7, 5.0, 8.0)]:
        d = sp.design.constant_sinusoid_rejection(a, e, f, 1.5, 0.2)
        cv = sp.SmithPredictor(d, 20.0, modes_hat=ARM)
        fm = fast_margins(loop_response(ARM, d.C0, 20.0, 0.2, ARM, 1e-3))
        m = sp.margins(sp.loop_gain(ARM, cv))
        assert fm.vector_margin == pytest.approx(m.vector_margin, rel=1e-8)
        assert fm.delay_margin_s == pytest.approx(m.delay_margin_s, rel=1e-8)
        gm = math.inf if m.gain_margin_upper is None else m.gain_margin_upper
        assert fm.gain_margin_upper == pytest.approx(gm, rel=1e-8)
        # |Cv S| peak: no point of a dense independent grid exceeds it
        w = np.geomspace(1e-2, 1e4, 20001)
        G = sp.loop_gain(ARM, cv).frequency_response(w)
        dense = np.max(np.abs(cv.Cv.frequency_response(w) / (1 + G)))
        assert dense <= fm.noise_to_torque * (1 + 1e-9)
        assert fm.noise_to_torque <= dense * 1.01


def test_deterministic_and_constant_kind():
    kw = dict(bounds={"a": (0.5, 2.0)}, constraints={"vector_margin": 0.6}, maxiter=1, popsize=2)
    r1 = sp.tune(ARM, "constant", **kw)
    r2 = sp.tune(ARM, "constant", **kw)
    assert r1.parameters["a"] == r2.parameters["a"]
    assert r1.objective_value == r2.objective_value
    assert r1.margins.vector_margin >= 0.6


def test_infeasible_names_binding_constraint():
    with pytest.raises(InfeasibleTuningError) as info:
        sp.tune(ARM, "constant", bounds={"a": (0.5, 2.0)},
                constraints={"vector_margin": 0.98, "delay_margin_s": 0.1}, maxiter=1, popsize=3)
    assert info.value.constraint == "vector_margin" and info.value.bound == 0.98
    assert info.value.value < 0.98


def test_general_kind_and_setpoint_objective():
    r = sp.tune(ARM, "general", fixed={"system_type": 1, "sinusoids": [(1.5, 1)]},
                objective="setpoint_settling", bounds={"a": (0.5, 2.0), "sigma1": (0.5, 3.0),
                                                       "omega1": (0.0, 2.0),
                                                       "omega_h": (0.2, 3.0)},
                constraints={"vector_margin": 0.5}, maxiter=1, popsize=2)
    assert set(r.parameters) == {"a", "sigma1", "omega1", "omega_h", "omega_d"}
    assert r.omega_h == r.parameters["omega_h"]
    H = sp.reference_filter(r.omega_h)
    y = sp.step_response(sp.velocity_loop(ARM, r.controller, H), TIME, input="r").output("y")
    assert sp.step_info(TIME, y, steady_state=1.0).settling_time == pytest.approx(
        r.objective_value, rel=1e-9)
    assert np.all(r.design.free_poles.real < 0)


@pytest.mark.parametrize("kwargs, match", [
    (dict(kind="constant", bounds={"a": (2.0, 1.0)}), "empty"),
    (dict(kind="constant", bounds={"a": (0.0, 1.0)}), "right of the imaginary axis"),
    (dict(kind="general", fixed={"sinusoids": [(1.5, 1)]}, bounds={"sigma1": (-1.0, 1.0)}),
     "right of the imaginary axis"),
    (dict(kind="constant", bounds={"e": (1.0, 2.0)}), "not a free parameter"),
    (dict(kind="constant", objective="fastest"), "objective"),
    (dict(kind="constant", constraints={"phase_margin": 40}), "known constraints"),
    (dict(kind="constant", constraints={"vector_margin": -1}), "vector_margin"),
    (dict(kind="constant", constraints={"robust": True}), "needs a plant family"),
    (dict(kind="constant", constraints={"robust": "yes"}), "True or False"),
    (dict(kind="constant_sinusoid"), "omega_d"),
    (dict(kind="pid"), "known kinds"),
    (dict(kind="constant", fixed={"a": 1.0}), "nothing to tune"),
    (dict(kind="constant", maxiter=-1), "maxiter"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        sp.tune(ARM, **kwargs)


def test_family_of_wrong_plant_type():
    two = sp.FlexibleArm(20.0, 0.2, 95.0, 0.15, modes=[(115.0, 0.22, 125.0, 0.06),
                                                         (300.0, 0.1, 350.0, 0.05)])
    with pytest.raises(InvalidParameterError, match="plant's type"):
        sp.tune(ARM, "constant", constraints={"robust": True}, family=sp.corners(two, 0.1))
    with pytest.raises(InvalidSystemError):
        sp.tune(ARM, "constant", constraints={"robust": True}, family=[ARM])
    with pytest.raises(InvalidSystemError):
        sp.tune(sp.tf([1], [1, 0]), "constant")


def test_sine_objective_and_torque_constraints():
    r = sp.tune(ARM, "constant_sinusoid", fixed={"omega_d": 1.5}, bounds=BOUNDS,
                objective="load_sine_iae",
                constraints={"noise_to_torque": 60.0, "peak_torque": 40.0}, maxiter=0,
                popsize=2)
    cv = r.controller
    loop = sp.velocity_loop(ARM, cv)
    u = np.zeros((2, TIME.size))
    u[1] = np.sin(1.5 * TIME)
    y = sp.simulate(loop, TIME, u).output("y")
    assert sp.iae(TIME, y) == pytest.approx(r.objective_value, rel=1e-9)
    checks = {c.name: c for c in r.constraints}
    torque = sp.step_response(loop, TIME, input="r").output("u")
    assert checks["peak_torque"].value == pytest.approx(np.max(np.abs(torque)), rel=1e-12)
    assert np.max(np.abs(torque)) <= 40.0
    w = np.geomspace(1e-2, 1e4, 20001)
    G = sp.loop_gain(ARM, cv).frequency_response(w)
    dense = np.max(np.abs(cv.Cv.frequency_response(w) / (1 + G)))
    assert dense <= checks["noise_to_torque"].value * (1 + 1e-9) <= 60.0 * (1 + 1e-9)


def test_result_pickles_for_process_pools_and_saving(tuned):
    import pickle

    back = pickle.loads(pickle.dumps(tuned))
    assert dict(back.parameters) == dict(tuned.parameters)
    assert back.objective_value == tuned.objective_value
    assert dict(back.design.coefficients) == dict(tuned.design.coefficients)
    w = np.array([0.5, 2.0, 7.0])
    G = [sp.loop_gain(ARM, r.controller).frequency_response(w) for r in (tuned, back)]
    np.testing.assert_array_equal(G[0], G[1])
    with pytest.raises(TypeError):
        back.parameters["a"] = 0.0
