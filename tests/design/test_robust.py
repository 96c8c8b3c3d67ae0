"""Tests of the convex robust Q design (design/robust.py) and the uncertainty weight
(analysis/weight.py): interpolation conditions, optimality against a brute-force sample of the
feasible set, the bound of W on grids it was not fitted on, typed errors."""

import numpy as np
import pytest

import smithpred as sp
from smithpred.design.robust import SOLVER_GRID, _affine, _condition_matrix
from smithpred.errors import InvalidParameterError, InvalidSystemError

ARM = sp.FlexibleArm.thesis()
OAAT = sp.one_at_a_time(ARM, 0.2)
TIME = np.linspace(0.0, 30.0, 3001)


@pytest.fixture(scope="module")
def W():
    return sp.uncertainty_weight(ARM, OAAT, order=6)


@pytest.fixture(scope="module")
def robust(W):
    return sp.design.robust_internal_model_design(0.2, 2.0, 1, [(1.5, 1)], weight=W,
                                                  performance_weight=sp.tf([0.33], [1, 0]),
                                                  order=7)


def test_weight_bounds_envelope_off_its_grids(W):
    rng = np.random.default_rng(1)
    w = np.sort(10 ** rng.uniform(-3, 5, 8000))
    # independent path: each member's DelayLTI, Δm = P/P0 - 1 (3.5)
    dm = np.max([sp.multiplicative_uncertainty(ARM, p).magnitude(w) for p in OAAT.plants()],
                axis=0)
    assert np.all(np.abs(W(1j * w)) >= dm)
    corners = sp.corners(ARM, 0.2)
    Wc = sp.uncertainty_weight(ARM, corners, order=4)
    env = sp.analysis.weight.uncertainty_envelope(ARM, corners, w)
    assert np.all(np.abs(Wc(1j * w)) >= env)
    for Wf in (W, Wc):
        assert np.all(np.real(Wf.poles()) < 0) and np.all(np.real(Wf.zeros()) < 0)
    # tight where it matters: K ± 20 % alone gives 0.2 at low frequency
    assert abs(W(1e-2j)) == pytest.approx(0.2, rel=0.05)


def test_interpolation_conditions_exact(robust):
    assert robust.name == "robust" and robust.verify().max_relative < 1e-10
    T0 = robust.nominal_T0()
    # type 1 and rejection of 1.5 rad/s: S0 = 1 - T0 vanishes at 0 and at j1.5
    assert T0.evaluate(1e-9j) == pytest.approx(1.0, abs=1e-8)
    assert T0.evaluate(1.5j) == pytest.approx(1.0, abs=1e-9)
    assert abs(1 - T0.evaluate(1.6j)) > 1e-2
    assert np.all(robust.closed_loop_poles.real < 0)


def test_gamma_recomputed_independently(robust, W):
    w = np.geomspace(1e-3, 1e4, 40000)
    T0 = robust.nominal_T0().frequency_response(w)
    gT = np.max(np.abs(W(1j * w)) * np.abs(T0))
    gS = np.max(0.33 / w * np.abs(1 - T0))
    assert max(gT, gS) == pytest.approx(robust.coefficients["gamma"], rel=1e-3)
    assert robust.coefficients["gamma"] >= robust.coefficients["gamma_grid"] * (1 - 1e-9)


def test_optimal_against_brute_force(W):
    d = sp.design.robust_internal_model_design(0.2, 1.0, 1, [(1.5, 1)], weight=W, order=4)
    D = np.poly(np.full(4, -1.0))
    M, rhs = _condition_matrix(1.0, 0.2, D, d.conditions, 5)
    A, B = _affine(1.0, 0.2, D, SOLVER_GRID, 5)
    wt = np.abs(W(1j * SOLVER_GRID))
    n_opt = np.asarray(d.Q.num[0][0], float)[::-1]
    n_opt = np.r_[n_opt, np.zeros(5 - n_opt.size)]
    assert np.allclose(M @ n_opt, rhs, atol=1e-9 * np.max(np.abs(rhs)))
    null = np.linalg.svd(M)[2][M.shape[0]:].T
    g_opt = np.max(wt * np.abs(A + B @ n_opt))
    rng = np.random.default_rng(0)
    scale = np.linalg.norm(n_opt)
    for z in rng.normal(size=(3000, null.shape[1])) * np.geomspace(1e-4, 1, 3000)[:, None]:
        n = n_opt + null @ z * scale
        assert np.max(wt * np.abs(A + B @ n)) >= g_opt * (1 - 1e-6)


def test_goal_peak_and_load_iae(robust):
    cv = sp.SmithPredictor(robust, 20.0, modes_hat=ARM)
    peak = sp.robust_stability(cv, ARM, OAAT, curves=False).peak.max()
    y = sp.step_response(sp.velocity_loop(ARM, cv), TIME, input="d").output("y")
    assert peak <= 0.25  # thesis designs: 0.31
    assert sp.iae(TIME, y) <= 1.5 * 28.695  # 28.695: thesis 2.3.3 (tests/tune)


@pytest.mark.parametrize("kwargs, match", [
    (dict(weight=np.inf), "weight"),
    (dict(weight="W"), "weight"),
    (dict(weight=sp.tf([1], [1, 1]) * sp.delay(0.1)), "rational"),
    (dict(weight=sp.tf([1], [1, 1]), performance_weight=np.nan), "performance_weight"),
    (dict(weight=sp.tf([1], [1, 1]), order=1), "order"),
    (dict(weight=sp.tf([1], [1, 1]), order=True), "order"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        sp.design.robust_internal_model_design(0.2, 1.0, 1, [(1.5, 1)], **kwargs)


def test_weight_bad_input():
    two = sp.FlexibleArm(20.0, 0.2, 95.0, 0.15, modes=[(115.0, 0.22, 125.0, 0.06),
                                                         (300.0, 0.1, 350.0, 0.05)])
    with pytest.raises(InvalidParameterError, match="nominal plant's type"):
        sp.uncertainty_weight(ARM, sp.one_at_a_time(two, 0.1))
    with pytest.raises(InvalidSystemError):
        sp.uncertainty_weight(ARM, [ARM])
    with pytest.raises(InvalidParameterError, match="order"):
        sp.uncertainty_weight(ARM, OAAT, order=0)
