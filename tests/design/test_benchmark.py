"""The Matausek–Mićić benchmark controller (thesis Fig. 3.1, docs/math/benchmark.md).

References: closed forms y/r = e^(−Ls)/(Tr s + 1) and y/d = P/(1 + C_d P)(1 − e^(−Ls)/(Tr s + 1)),
the two-degree-of-freedom formulas Csp(1 + C_d Gm), C_d + Csp(1 + C_d Gm) evaluated with numpy,
and the Lambert-W roots of s + k e^(−Ls) = 0.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar
from scipy.special import lambertw

import smithpred as sp
from smithpred.analysis import is_stable, margins, stability_report
from smithpred.design.benchmark import (
    THESIS_BENCHMARK_TR,
    MatausekMicic,
    PDFilter,
    default_disturbance_gain,
    matausek_micic,
    pd_disturbance_controller,
    thesis_benchmark,
)
from smithpred.errors import (
    InvalidParameterError,
    InvalidSystemError,
    ModellingAssumptionWarning,
)
from smithpred.simulate import step_response

W = np.logspace(-3, 3, 241)


def _loop(controller: MatausekMicic, plant: sp.DelayLTI) -> sp.DelayLTI:
    """Closed loop written in the test: y = P (u + d), u = controller(r, y)."""
    P = sp.as_delay_lti(plant).with_names(("plant_in",), ("y_out",))
    add = sp.gain([[1.0, 1.0]], ("u_c", "d"), ("plant_sum",))
    C = controller.system.with_names(("r", "y_meas"), ("u",))
    return sp.connect([C, add, P], [("u", "u_c"), ("plant_sum", "plant_in"), ("y_out", "y_meas")],
                      inputs=("r", "d"), outputs=("y_out", "u"))


def _integrating(K: float, L: float) -> sp.DelayLTI:
    return sp.tf([K], [1.0, 0.0]) * sp.delay(L)


# ---------------------------------------------------------------- nominal responses
@pytest.mark.parametrize("Cd", [None, 0.05, PDFilter(0.08, 0.1, 0.01)])
def test_nominal_setpoint_response_is_first_order_plus_delay(Cd):
    K, L, Tr = 20.0, 0.2, 1.5
    mm = matausek_micic(K, L, Tr, disturbance_controller=Cd)
    T = _loop(mm, _integrating(K, L))
    s = 1j * W
    ref = np.exp(-L * s) / (Tr * s + 1)
    np.testing.assert_allclose(T["y_out", "r"].frequency_response(W), ref, rtol=1e-10)


def test_with_the_package_velocity_loop():
    # sp.velocity_loop builds u = reference_path·r − feedback_path·y from the two paths.
    K, L, Tr = 20.0, 0.2, 1.5
    loop = sp.velocity_loop(_integrating(K, L), matausek_micic(K, L, Tr))
    s = 1j * W
    np.testing.assert_allclose(loop["y", "r"].frequency_response(W),
                               np.exp(-L * s) / (Tr * s + 1), rtol=1e-9)
    K0 = 1.0 / (math.e * K * L)
    P = K * np.exp(-L * s) / s
    np.testing.assert_allclose(loop["y", "d"].frequency_response(W),
                               P / (1 + K0 * P) * (1 - np.exp(-L * s) / (Tr * s + 1)), rtol=1e-8)


@settings(max_examples=20, deadline=None)
@given(K=st.floats(0.5, 50.0), L=st.floats(0.01, 2.0), Tr=st.floats(0.1, 10.0))
def test_nominal_setpoint_property(K, L, Tr):
    mm = matausek_micic(K, L, Tr)
    w = np.logspace(-2, 2, 21)
    ref = np.exp(-L * 1j * w) / (Tr * 1j * w + 1)
    np.testing.assert_allclose(_loop(mm, _integrating(K, L))["y_out", "r"].frequency_response(w),
                               ref, rtol=1e-9)


def test_nominal_disturbance_response_closed_form():
    K, L, Tr = 20.0, 0.2, 2.0
    mm = matausek_micic(K, L, Tr)
    K0 = 1.0 / (math.e * K * L)
    s = 1j * W
    P = K * np.exp(-L * s) / s
    ref = P / (1 + K0 * P) * (1 - np.exp(-L * s) / (Tr * s + 1))
    Tyd = _loop(mm, _integrating(K, L))["y_out", "d"]
    np.testing.assert_allclose(Tyd.frequency_response(W), ref, rtol=1e-9)
    # y/d(0) = 0: the response vanishes like ω (ref ≈ (L + Tr)/K0 · jω as ω → 0)
    w = np.array([1e-6, 1e-7])
    low = np.abs(Tyd.frequency_response(w))
    np.testing.assert_allclose(low / w, (L + Tr) / K0, rtol=1e-4)


def test_two_degree_of_freedom_form():
    # u = Csp(1 + C_d Gm) r − (C_d + Csp(1 + C_d Gm)) y, Csp = Kr s/(s + Kr Kv (1 − e^(−Ls)))
    Kv, L, Tr = 20.0, 0.2, 3.0
    pd = PDFilter(0.1, 0.05, 0.005)
    mm = matausek_micic(Kv, L, Tr, disturbance_controller=pd)
    s = 1j * W
    Kr = 1.0 / (Kv * Tr)
    Gm = Kv * np.exp(-L * s) / s
    Cd = 0.1 * (1 + 0.05 * s) / (1 + 0.005 * s)
    Csp = Kr * s / (s + Kr * Kv * (1 - np.exp(-L * s)))
    np.testing.assert_allclose(mm.reference_path.frequency_response(W), Csp * (1 + Cd * Gm),
                               rtol=1e-9)
    np.testing.assert_allclose(mm.feedback_path.frequency_response(W),
                               Cd + Csp * (1 + Cd * Gm), rtol=1e-9)
    assert mm.Kr == pytest.approx(Kr)


def test_two_dof_form_gives_the_same_loop_for_a_mismatched_plant():
    # T_yr = P·ref/(1 + P·fb) for the true arm (K, Td, modes all different from the model).
    arm = sp.FlexibleArm.thesis()
    true = arm.with_parameters(K=24.0, Td=0.23, omega1=140.0)
    mm = thesis_benchmark()
    P = true.transfer_function().frequency_response(W)
    ref = P * mm.reference_path.frequency_response(W) / (
        1 + P * mm.feedback_path.frequency_response(W))
    T = _loop(mm, true.transfer_function())
    np.testing.assert_allclose(T["y_out", "r"].frequency_response(W), ref, rtol=1e-8)


# ---------------------------------------------------------------- default disturbance rule
def test_default_gain_gives_double_root_at_minus_one_over_L():
    Kv, L = 20.0, 0.2
    k = Kv * default_disturbance_gain(Kv, L)
    s0 = -1.0 / L
    f = s0 + k * np.exp(-L * s0)
    df = 1.0 - k * L * np.exp(-L * s0)
    assert abs(f) < 1e-12 and abs(df) < 1e-12
    assert default_disturbance_gain(20.0, 0.2) == pytest.approx(1 / (math.e * 4.0), rel=1e-15)


def test_default_gain_minimises_the_spectral_abscissa():
    # Rightmost root of s + k e^(−Ls) = 0 is W0(−kL)/L (principal Lambert W branch).
    L = 0.2
    kL = np.linspace(0.05, 1.2, 2301)
    abscissa = np.real(lambertw(-kL, 0)) / L
    assert np.all(abscissa >= -1.0 / L - 1e-9)  # nothing beats −1/L ...
    best = minimize_scalar(lambda x: np.real(lambertw(-x, 0)) / L, bounds=(0.05, 1.2),
                           method="bounded", options={"xatol": 1e-10})
    assert best.x == pytest.approx(1 / math.e, abs=1e-4)  # ... reached at kL = 1/e
    assert best.fun == pytest.approx(-1.0 / L, rel=1e-6)
    # and these are roots: check one complex case directly
    s = lambertw(-0.8, 0) / L
    assert abs(s + 0.8 / L * np.exp(-L * s)) < 1e-12


def test_error_loop_is_the_inner_characteristic_equation():
    # y/d = P/(1 + C_d P)(...): with the default C_d, 1 + C_d Gm vanishes at s = −1/L,
    # so |y/d| is large near s = −1/L + small: check 1 + K0 Gm(−1/L) = 0.
    Kv, L = 20.0, 0.2
    K0 = default_disturbance_gain(Kv, L)
    s0 = -1.0 / L
    assert abs(1 + K0 * Kv * np.exp(-L * s0) / s0) < 1e-12


def _argument_count(g, x0, x1, y0, y1, n=100_000):
    """Zeros of the entire function g inside a rectangle (argument principle, dense sampling)."""
    edges = [np.linspace(x0 + 1j * y0, x1 + 1j * y0, n), np.linspace(x1 + 1j * y0, x1 + 1j * y1, n),
             np.linspace(x1 + 1j * y1, x0 + 1j * y1, n), np.linspace(x0 + 1j * y1, x0 + 1j * y0, n)]
    v = g(np.concatenate(edges))
    return np.sum(np.diff(np.unwrap(np.angle(v)))) / (2 * np.pi)


def test_pd_rule_gives_a_triple_root_at_minus_two_over_L():
    # f(s) = s + k(1 + Td s) e^(−Ls), k = K̂ K0, without the filter: f = f' = f'' = 0 at −2/L.
    Kv, L = 20.0, 0.2
    pd = pd_disturbance_controller(Kv, L)
    k, Td = Kv * pd.K0, pd.Td
    assert Td == pytest.approx(L / 4) and pd.K0 == pytest.approx(4 / (math.e**2 * Kv * L))
    s0 = -2.0 / L
    e = np.exp(-L * s0)
    f = s0 + k * (1 + Td * s0) * e
    df = 1 + k * e * (Td - L * (1 + Td * s0))
    d2f = k * L * e * (L * (1 + Td * s0) - 2 * Td)
    assert max(abs(f), abs(df), abs(d2f)) < 1e-12
    # zeros of g = f·e^(Ls) (entire): three in a small box around −2/L, none to its right
    def g(s):
        return s * np.exp(L * s) + k * (1 + Td * s)

    assert _argument_count(g, s0 - 0.3, s0 + 0.3, -0.3, 0.3) == pytest.approx(3.0, abs=1e-6)
    assert abs(_argument_count(g, s0 + 0.3, 30.0, -3000.0, 3000.0, n=400_000)) < 1e-6


def test_pd_rule_rejects_loads_faster_than_the_proportional_rule():
    # The load response also carries the set-point mode e^(−t/Tr) (y/d contains
    # 1 − e^(−Ls)/(Tr s + 1)), with an amplitude ∝ 1/K0; simulate long enough for it to die.
    K, L, Tr = 20.0, 0.2, 2.0
    t = np.linspace(0.0, 30.0, 3001)
    iae = {}
    for name, cd in (("P", None), ("PD", pd_disturbance_controller(K, L, filter_ratio=0.1))):
        T = _loop(matausek_micic(K, L, Tr, disturbance_controller=cd), _integrating(K, L))
        y = step_response(T, t, input="d").output("y_out")
        assert abs(y[-1]) < 1e-4
        iae[name] = np.sum(np.abs(y)) * (t[1] - t[0])
    assert iae["PD"] < 0.8 * iae["P"]


# ---------------------------------------------------------------- step load, simulation
def test_step_load_is_rejected_in_simulation():
    K, L, Tr = 20.0, 0.2, 2.0
    T = _loop(matausek_micic(K, L, Tr), _integrating(K, L))
    assert is_stable(T)
    t = np.linspace(0.0, 30.0, 3001)
    r = step_response(T, t, input="d")  # exact delays
    y, u = r.output("y_out"), r.output("u")
    assert np.max(np.abs(y)) > 0.1  # the load does move the output ...
    assert abs(y[-1]) < 1e-4  # ... and is rejected: zero steady-state error
    assert u[-1] == pytest.approx(-1.0, abs=1e-4)  # the controller cancels the load torque
    # independent check with a Padé(6) rational model (away from the delay's edge at t = L,
    # where a Padé step response is poor)
    S = T.pade(6)
    y_pade = control.forced_response(S[0, 1], t, np.ones_like(t)).outputs
    assert np.max(np.abs(y - y_pade)[t > 1.0]) < 5e-3


def test_nominal_setpoint_step_is_delayed_first_order():
    # y(t) = 1 − e^(−(t − L)/Tr) for t ≥ L, exactly (exact-delay simulation)
    K, L, Tr = 20.0, 0.2, 2.0
    T = _loop(matausek_micic(K, L, Tr), _integrating(K, L))
    t = np.linspace(0.0, 10.0, 1001)
    y = step_response(T, t, input="r").output("y_out")
    ref = np.where(t >= L, 1.0 - np.exp(-(t - L) / Tr), 0.0)
    assert np.max(np.abs(y - ref)) < 1e-6


def test_thesis_tr_reproduces_the_settling_time():
    # Thesis §3.1: 2% settling time of the benchmark = 13.12 s. For e^(−Ls)/(Tr s + 1) it is
    # L + Tr ln 50; THESIS_BENCHMARK_TR is chosen so. Check with the thesis arm (R̂ε^(-1), ε = 1e-3).
    assert 0.2 + THESIS_BENCHMARK_TR * math.log(50.0) == pytest.approx(13.12, abs=1e-12)
    T = _loop(thesis_benchmark(), sp.FlexibleArm.thesis().transfer_function())
    assert is_stable(T)
    t = np.linspace(0.0, 20.0, 4001)
    y = step_response(T, t, input="r").output("y_out")
    outside = np.nonzero(np.abs(y - 1.0) > 0.02)[0]
    settling = t[outside[-1] + 1]
    assert settling == pytest.approx(13.12, abs=0.02)


def test_shared_realisation_has_no_hidden_axis_mode():
    # The block diagram realised once: no hidden root at s = 0 (two separate path blocks would
    # carry an extra copy of the model integrator, see the module docstring).
    T = _loop(thesis_benchmark(), sp.FlexibleArm.thesis().transfer_function())
    report = stability_report(T)
    assert report.stable and report.hidden_axis_roots == ()


def test_feedback_path_is_the_loop_gain_for_the_margins():
    # G = P · feedback_path: the margins of the thesis benchmark on the thesis arm; VM checked
    # against min |1 + G(jω)| on a dense grid computed here.
    arm = sp.FlexibleArm.thesis()
    mm = thesis_benchmark()
    G = sp.series(mm.feedback_path, arm.transfer_function())
    m = margins(G)
    assert m.stable
    w = np.logspace(-2, 3, 20001)
    vm = np.min(np.abs(1 + G.frequency_response(w)))
    assert m.vector_margin == pytest.approx(vm, rel=1e-4)
    assert 0.3 < m.vector_margin < 1.0


def test_thesis_benchmark_uses_pd_and_fails_a_combined_corner():
    # Thesis §3.3: the benchmark is unstable for combined ±20% perturbations. With the PD rule
    # this corner is unstable; with the proportional rule it is stable (exact verdicts).
    arm = sp.FlexibleArm.thesis()
    with pytest.warns(ModellingAssumptionWarning):  # ω̃1 = 92 < ω0 = 114 at this corner
        corner = arm.with_parameters(K=16.0, Td=0.16, omega_tilde1=92.0, zeta_tilde1=0.176,
                                     omega1=150.0, zeta1=0.048, omega0=114.0, zeta0=0.12)
    pd = thesis_benchmark()
    assert pd.Cd.frequency_response([0.0])[0] == pytest.approx(4 / (math.e**2 * 4.0))
    assert not is_stable(sp.velocity_loop(corner, pd))
    assert is_stable(sp.velocity_loop(corner, thesis_benchmark(disturbance_controller=None)))
    assert is_stable(sp.velocity_loop(arm, pd))


# ---------------------------------------------------------------- flexible arm, Fig. 3.1
def test_inverse_filter_precedes_the_plant():
    arm = sp.FlexibleArm.thesis()
    eps = 1e-3
    with_modes = matausek_micic(20.0, 0.2, 2.0, modes_hat=arm, eps=eps)
    plain = matausek_micic(20.0, 0.2, 2.0)
    inv = arm.approximate_inverse(eps).frequency_response(W)
    for name in ("reference_path", "feedback_path"):
        np.testing.assert_allclose(getattr(with_modes, name).frequency_response(W),
                                   inv * getattr(plain, name).frequency_response(W), rtol=1e-9)
    assert with_modes.modes_hat is arm and with_modes.eps == eps


def test_exact_modes_approach_the_nominal_response():
    # P·R̂ε^(-1) = Kv e^(−Ls)/s · 1/(1 + εs)² with exact modes, so y/r → e^(−Ls)/(Tr s + 1).
    arm = sp.FlexibleArm.thesis()
    w = np.logspace(-3, 0, 31)
    ref = np.exp(-0.2j * w) / (2.0j * w + 1)
    errors = []
    for eps in (1e-3, 1e-4):
        mm = matausek_micic(20.0, 0.2, 2.0, modes_hat=arm, eps=eps)
        got = _loop(mm, arm.transfer_function())["y_out", "r"].frequency_response(w)
        errors.append(np.max(np.abs(got - ref) / np.abs(ref)))
    assert errors[0] < 5e-3
    assert errors[1] == pytest.approx(errors[0] / 10, rel=0.1)


# ---------------------------------------------------------------- parameters and bad input
def test_disturbance_controller_forms():
    sys_cd = sp.tf([0.1, 0.3], [0.01, 1.0])
    mm = matausek_micic(20.0, 0.2, 2.0, disturbance_controller=control.tf([0.1, 0.3], [0.01, 1]))
    np.testing.assert_allclose(mm.Cd.frequency_response(W), sys_cd.frequency_response(W))
    assert float(matausek_micic(20.0, 0.2, 2.0, 0.07).Cd.dcgain()) == pytest.approx(0.07)
    assert float(matausek_micic(20.0, 0.2, 2.0).Cd.dcgain()) == pytest.approx(1 / (math.e * 4))


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"K_hat": 0.0}, "K_hat"), ({"K_hat": -2.0}, "K_hat"), ({"L": -0.1}, "L"),
    ({"Tr": 0.0}, "Tr"), ({"Tr": -1.0}, "Tr"), ({"Tr": float("nan")}, "Tr"),
    ({"L": 0.0}, "L"), ({"disturbance_controller": -0.1}, "disturbance_controller"),
    ({"disturbance_controller": np.eye(2)}, "disturbance_controller"),
    ({"disturbance_controller": True}, "disturbance_controller"),
    ({"eps": 0.0}, "eps"), ({"eps": "x"}, "eps"),
])
def test_bad_parameters(kwargs, name):
    args = {"K_hat": 20.0, "L": 0.2, "Tr": 2.0, **kwargs}
    with pytest.raises(InvalidParameterError) as err:
        matausek_micic(**args)
    assert err.value.name == name


def test_bad_types_and_pd():
    with pytest.raises(InvalidSystemError):
        matausek_micic(20.0, 0.2, 2.0, disturbance_controller="PD")
    with pytest.raises(InvalidSystemError):
        matausek_micic(20.0, 0.2, 2.0, modes_hat=(115, 0.22, 125, 0.06))
    with pytest.raises(InvalidParameterError) as err:
        PDFilter(0.1, Td=0.05)
    assert err.value.name == "Tf"
    with pytest.raises(InvalidParameterError):
        PDFilter(0.0)
    with pytest.raises(InvalidParameterError) as err:
        pd_disturbance_controller(20.0, 0.2, filter_ratio=0.0)
    assert err.value.name == "filter_ratio"
    with pytest.raises(InvalidParameterError) as err:
        matausek_micic(20.0, 0.2, 2.0, modes_hat=sp.FlexibleArm.thesis(), eps=0.1)
    assert err.value.name == "eps"
    # L = 0 is allowed with an explicit disturbance controller
    assert matausek_micic(20.0, 0.0, 2.0, disturbance_controller=0.5).L == 0.0
