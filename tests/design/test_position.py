"""Position control (thesis §2.6, §3.4): direct and indirect designs and the hierarchical loop.

References used here are written independently of smithpred.design.position: the Youla formula
(2.37) evaluated pointwise with numpy, the closed forms of T_p in 2.6.1/2.6.2, and a velocity
controller Cv assembled in the test from (2.3).
"""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smithpred as sp
from smithpred.analysis import is_stable
from smithpred.design import constant_ramp_rejection, constant_rejection
from smithpred.design.position import (
    PositionDesign,
    position_direct,
    position_indirect,
    position_loop,
)
from smithpred.errors import InvalidParameterError, InvalidSystemError
from smithpred.simulate import step_response

W = np.logspace(-3, 3, 241)
_ARM = sp.FlexibleArm.thesis()


def _cv(C0: control.TransferFunction, K_hat: float, Td_hat: float, inverse=None) -> sp.DelayLTI:
    """Cv of (2.3) built in the test: R̂ε^(-1)/K̂ · C0/(1 + C0 (1 − e^(−T̂d s))/s)."""
    fir = sp.tf([1.0], [1.0, 0.0]) * (1.0 - sp.delay(Td_hat))
    Cv = sp.feedback(sp.from_control(C0), fir) * (1.0 / K_hat)
    return Cv if inverse is None else sp.series(Cv, inverse)


def _integrator_plant(K: float, Td: float) -> sp.DelayLTI:
    return sp.tf([K], [1.0, 0.0]) * sp.delay(Td)


def _tp_direct(s, a, Td_hat, p, Td):
    # closed form of 2.6.1: (2ps + p²)((2a + a²T̂d)s + a²)/((s+a)²(s+p)²) e^(−Td s)
    return ((2 * p * s + p * p) * ((2 * a + a * a * Td_hat) * s + a * a)
            / ((s + a) ** 2 * (s + p) ** 2) * np.exp(-Td * s))


def _tp_indirect(s, a, Td_hat, p, Td):
    # closed form of 2.6.2: ((2p + p²T̂d)s + p²)((2a + a²T̂d)s + a²)/((s+p)²(s+a)²) e^(−Td s)
    return (((2 * p + p * p * Td_hat) * s + p * p) * ((2 * a + a * a * Td_hat) * s + a * a)
            / ((s + a) ** 2 * (s + p) ** 2) * np.exp(-Td * s))


def _tf_at(sys: control.TransferFunction, s: np.ndarray) -> np.ndarray:
    return np.polyval(sys.num[0][0], s) / np.polyval(sys.den[0][0], s)


# ---------------------------------------------------------------- thesis example, §3.4
def test_direct_thesis_example_c0p_from_formula():
    # §3.4: a = 1, T̂d = 0.2, p = 30. Denominator as printed: s³ + 62s² + 889s − 180.
    # Thesis numerator 132s² + 2940s + 900 does NOT follow from its own (2.39): the formula
    # gives (s+1)²(60s + 900) = 60s³ + 1020s² + 1860s + 900 (the printed one is T_p's numerator
    # (60s + 900)(2.2s + 1) = 132s² + 2040s + 900, with a typo 2940).
    D = position_direct(constant_rejection(1.0, 0.2), 30.0)
    num, den = D.C0p.num[0][0], D.C0p.den[0][0]
    np.testing.assert_allclose(den / den[0], [1.0, 62.0, 889.0, -180.0], rtol=1e-12)
    np.testing.assert_allclose(num / den[0], [60.0, 1020.0, 1860.0, 900.0], rtol=1e-12)
    np.testing.assert_allclose(D.Tp_numerator, [132.0, 2040.0, 900.0], rtol=1e-12)
    assert D.q == pytest.approx(30.0, rel=1e-12)
    np.testing.assert_allclose(np.sort(D.poles.real), [-30, -30, -1, -1], atol=1e-9)


def test_direct_matches_youla_formula_pointwise():
    # (2.37) with Np = P_p1/(s+p), Dp = s/(s+p), X = p, Y = (1 − Np X)/Dp, Q = p, evaluated
    # numerically (no polynomial algebra).
    a, Td, p = 1.0, 0.2, 30.0
    s = 1j * W + 0.05
    Pp1 = ((2 * a + a * a * Td) * s + a * a) / (s + a) ** 2
    Np, Dp = Pp1 / (s + p), s / (s + p)
    X = p
    Y = (1 - Np * X) / Dp
    ref = (X + Dp * p) / (Y - Np * p)
    D = position_direct(constant_rejection(a, Td), p)
    np.testing.assert_allclose(_tf_at(D.C0p, s), ref, rtol=1e-10)


def test_thesis_printed_numerator_does_not_place_the_poles():
    # Documenting the typo: with 132s² + 2940s + 900 the characteristic polynomial
    # s(s+1)² den + num·(2.2s + 1) has no roots at −1 or −30.
    den = [1.0, 62.0, 889.0, -180.0]
    char = np.polyadd(np.polymul(np.polymul([1.0, 0.0], [1.0, 2.0, 1.0]), den),
                      np.polymul([132.0, 2940.0, 900.0], [2.2, 1.0]))
    roots = np.roots(char)
    assert np.min(np.abs(roots + 30.0)) > 5.0
    assert np.min(np.abs(roots + 1.0)) > 0.3


def test_indirect_thesis_example():
    # §3.4: p = 5 gives C0p = (15s + 25)/(s − 5) (the 2.3.1 form with p, T̂d = 0.2).
    D = position_indirect(constant_rejection(1.0, 0.2), 5.0)
    num, den = D.C0p.num[0][0], D.C0p.den[0][0]
    np.testing.assert_allclose(num / den[0], [15.0, 25.0], rtol=1e-12)
    np.testing.assert_allclose(den / den[0], [1.0, -5.0], rtol=1e-12)
    assert D.q is None
    np.testing.assert_allclose(np.sort(D.poles.real), [-5, -5, -1, -1], atol=1e-9)


@pytest.mark.parametrize("make", [position_direct, position_indirect])
def test_interpolation_condition(make):
    # (2.40): C0p(0) = −1/T̂d.
    D = make(constant_rejection(1.0, 0.2), 7.0)
    c0 = D.C0p.num[0][0][-1] / D.C0p.den[0][0][-1]
    assert c0 == pytest.approx(-5.0, rel=1e-12)
    assert D.interpolation_residual() < 1e-12


def test_cp_pole_at_zero_direct_but_not_indirect():
    # Direct: Cp has a pole at s = 0 (|Cp(jω)|·ω → const). Indirect: (1 − P_p1 e^(−T̂d s))/s
    # vanishes at 0 because P_p1'(0) = T̂d, so Cp(0) = C0p(0) = −1/T̂d (finite).
    v = constant_rejection(1.0, 0.2)
    w = np.array([1e-4, 1e-5])
    direct = position_direct(v, 30.0).Cp.frequency_response(w)
    ratio = np.abs(direct) * w
    assert ratio[0] == pytest.approx(ratio[1], rel=1e-3) and ratio[0] > 1e-3
    indirect = position_indirect(v, 5.0).Cp.frequency_response(w)
    np.testing.assert_allclose(indirect, -5.0, rtol=1e-3)


# ---------------------------------------------------------------- nominal position loop
@pytest.mark.parametrize(("make", "p", "closed"), [(position_direct, 30.0, _tp_direct),
                                                   (position_indirect, 5.0, _tp_indirect)])
def test_nominal_position_loop_matches_closed_form(make, p, closed):
    a, Td, K = 1.0, 0.2, 20.0
    v = constant_rejection(a, Td)
    D = make(v, p)
    T = position_loop(_integrator_plant(K, Td), _cv(v.C0, K, Td), D)
    assert T.input_names == ("r_p", "d") and T.output_names == ("position", "velocity", "torque")
    got = T["position", "r_p"].frequency_response(W)
    ref = closed(1j * W, a, Td, p, Td)
    np.testing.assert_allclose(got, ref, rtol=1e-9)
    np.testing.assert_allclose(D.nominal_Tp().frequency_response(W), ref, rtol=1e-10)
    # velocity = s · position, and torque drives the plant K/s e^(−Td s): velocity = P·torque
    vel = T["velocity", "r_p"].frequency_response(W)
    np.testing.assert_allclose(vel, 1j * W * got, rtol=1e-9)
    tq = T["torque", "r_p"].frequency_response(W)
    np.testing.assert_allclose(vel, K / (1j * W) * np.exp(-1j * W * Td) * tq, rtol=1e-9)


def test_reference_filter_multiplies_tp():
    v = constant_rejection(1.0, 0.2)
    D = position_indirect(v, 5.0)
    H = sp.tf([1.0], [1.0, 1.0])  # thesis §3.4: cut-off 1 rad/s
    T = position_loop(_integrator_plant(20.0, 0.2), _cv(v.C0, 20.0, 0.2), D, H=H)
    got = T["position", "r_p"].frequency_response(W)
    ref = _tp_indirect(1j * W, 1.0, 0.2, 5.0, 0.2) / (1 + 1j * W)
    np.testing.assert_allclose(got, ref, rtol=1e-9)
    # H changes r_p → position only, not d → position
    T0 = position_loop(_integrator_plant(20.0, 0.2), _cv(v.C0, 20.0, 0.2), D)
    np.testing.assert_allclose(T["position", "d"].frequency_response(W),
                               T0["position", "d"].frequency_response(W), rtol=1e-9)


@settings(max_examples=15, deadline=None)
@given(a=st.floats(0.3, 4.0), p=st.floats(0.5, 40.0), Td=st.floats(0.05, 0.5),
       direct=st.booleans())
def test_nominal_tp_property(a, p, Td, direct):
    v = constant_rejection(a, Td)
    make, closed = (position_direct, _tp_direct) if direct else (position_indirect, _tp_indirect)
    D = make(v, p)
    T = position_loop(_integrator_plant(3.0, Td), _cv(v.C0, 3.0, Td), D)
    w = np.logspace(-2, 2, 25)
    np.testing.assert_allclose(T["position", "r_p"].frequency_response(w),
                               closed(1j * w, a, Td, p, Td), rtol=1e-8)
    np.testing.assert_allclose(np.sort_complex(D.poles),
                               np.sort_complex(np.array([-a, -a, -p, -p], complex)), atol=1e-5)


def test_flexible_arm_with_exact_modes_approaches_closed_form():
    # modes_hat = true modes: P·Cv = nominal · 1/(1 + εs)², so T_p → closed form as ε → 0.
    arm = sp.FlexibleArm.thesis()
    v = constant_rejection(1.0, 0.2)
    D = position_direct(v, 30.0)
    w = np.logspace(-3, 0, 31)
    ref = _tp_direct(1j * w, 1.0, 0.2, 30.0, 0.2)
    errors = []
    for eps in (1e-3, 1e-4):
        Cv = _cv(v.C0, arm.K, arm.Td, arm.approximate_inverse(eps))
        got = position_loop(arm, Cv, D)["position", "r_p"].frequency_response(w)
        errors.append(np.max(np.abs(got - ref) / np.abs(ref)))
    # deviation ≈ |1 − 1/(1 + jεω)²| ≈ 2εω at ω ≤ 1 (plus the loop's own sensitivity)
    assert errors[0] < 2e-3
    assert errors[1] == pytest.approx(errors[0] / 10, rel=0.05)  # O(ε) convergence


def test_with_the_package_smith_predictor():
    # sp.SmithPredictor (design developer's Cv) gives the same loop as the Cv written here.
    arm = _ARM
    v = constant_rejection(1.0, 0.2)
    D = position_direct(v, 30.0)
    ours = position_loop(arm, sp.SmithPredictor(v, 20.0, modes_hat=arm, eps=1e-3), D)
    ref = position_loop(arm, _cv(v.C0, 20.0, 0.2, arm.approximate_inverse(1e-3)), D)
    for out in ("position", "velocity", "torque"):
        for inp in ("r_p", "d"):
            expected = ref[out, inp].frequency_response(W)
            np.testing.assert_allclose(ours[out, inp].frequency_response(W), expected,
                                       rtol=1e-8, atol=1e-9 * np.max(np.abs(expected)))
    nominal = sp.position_loop(_integrator_plant(20.0, 0.2), sp.SmithPredictor(v, 20.0), D)
    np.testing.assert_allclose(nominal["position", "r_p"].frequency_response(W),
                               _tp_direct(1j * W, 1.0, 0.2, 30.0, 0.2), rtol=1e-9)


def test_position_loop_accepts_a_two_dof_controller():
    # A Matausek–Mićić velocity controller inside the position loop: nominal velocity loop
    # e^(−Ls)/(Tr s + 1) is not P_p1 e^(−Ls), so T_p is the generic closed loop
    # Cp·V/s/(1 + Cp·V/s) with V = y/r of the velocity loop (checked pointwise).
    v = constant_rejection(1.0, 0.2)
    D = position_indirect(v, 2.0)
    mm = sp.design.matausek_micic(20.0, 0.2, 0.5)
    T = position_loop(_integrator_plant(20.0, 0.2), mm, D)
    s = 1j * W
    V = np.exp(-0.2 * s) / (0.5 * s + 1)
    L = D.Cp.frequency_response(W) * V / s
    np.testing.assert_allclose(T["position", "r_p"].frequency_response(W), L / (1 + L),
                               rtol=1e-9)


# ---------------------------------------------------------------- generalisation
@pytest.mark.parametrize("make", [position_direct, position_indirect])
def test_generalised_to_design_2_3_2(make):
    # Not in the thesis: the outer plant is T0 = C0/(s + C0) of design 2.3.2 (a = 1.75, e = 0.75);
    # T_p = T0 · outer/(s+p)², outer = p(2s + p) (direct, q = p) or (2p + p²T̂d)s + p² (indirect).
    v = constant_ramp_rejection(1.75, 0.75, 0.2)
    p = 5.0
    D = make(v, p)
    s = 1j * W
    C0 = _tf_at(v.C0, s)
    outer = p * (2 * s + p) if make is position_direct else (2 * p + p * p * 0.2) * s + p * p
    ref = C0 / (s + C0) * outer / (s + p) ** 2 * np.exp(-0.2 * s)
    T = position_loop(_integrator_plant(20.0, 0.2), _cv(v.C0, 20.0, 0.2), D)
    np.testing.assert_allclose(T["position", "r_p"].frequency_response(W), ref, rtol=1e-8)
    np.testing.assert_allclose(np.sort(D.poles.real), [-5, -5, -1.75, -1.75, -0.75], atol=1e-9)
    assert D.interpolation_residual() < 1e-10


@pytest.mark.parametrize("make", [position_direct, position_indirect])
def test_generalised_to_design_2_3_3(make):
    # Not in the thesis: design 2.3.3 (a = 1, e = 2, f = 3, ω_d = 1.5; complex T0 poles).
    v = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    p = 4.0
    D = make(v, p)
    s = 1j * W
    C0 = _tf_at(v.C0, s)
    outer = p * (2 * s + p) if make is position_direct else (2 * p + p * p * 0.2) * s + p * p
    ref = C0 / (s + C0) * outer / (s + p) ** 2 * np.exp(-0.2 * s)
    T = position_loop(_integrator_plant(20.0, 0.2), _cv(v.C0, 20.0, 0.2), D)
    np.testing.assert_allclose(T["position", "r_p"].frequency_response(W), ref, rtol=1e-8)
    np.testing.assert_allclose(np.sort_complex(D.poles),
                               np.sort_complex(np.r_[v.closed_loop_poles, -p, -p]), atol=1e-9)


def test_design_arrays_are_read_only():
    D = position_direct(constant_rejection(1.0, 0.2), 30.0)
    for arr in (D.poles, D.Tp_numerator, D.Tp_denominator, D.outer_numerator):
        with pytest.raises(ValueError):
            arr[0] = 0.0


def test_different_position_delay_estimate_keeps_interpolation():
    v = constant_rejection(1.0, 0.2)
    D = position_direct(v, 10.0, Td_hat=0.25)
    assert D.q == pytest.approx(10.0 * (1 + 10.0 * 0.05), rel=1e-12)
    assert D.interpolation_residual() < 1e-12


# ---------------------------------------------------------------- thesis runs, Figs. 3.11–3.14
def _pade_step(T: sp.DelayLTI, t: np.ndarray) -> np.ndarray:
    """Unit step r_p → outputs, by a 6th-order Padé rational model (python-control)."""
    S = T.pade(6)
    return control.forced_response(S[:, 0], t, np.ones_like(t)).outputs


def test_nominal_step_matches_closed_form_step():
    # Independent reference: step of the rational closed form H·T_p (matrix exponential,
    # python-control), shifted by the exact delay Td = 0.2 s; simulated with exact delays.
    v = constant_rejection(1.0, 0.2)
    D = position_indirect(v, 5.0)
    H = sp.tf([1.0], [1.0, 1.0])
    T = position_loop(_integrator_plant(20.0, 0.2), _cv(v.C0, 20.0, 0.2), D, H=H)
    t = np.linspace(0.0, 15.0, 1501)
    y = step_response(T, t, input="r_p").output("position")
    rational = control.tf(D.Tp_numerator, D.Tp_denominator) * control.tf([1.0], [1.0, 1.0])
    ref = np.zeros_like(t)
    late = t >= 0.2 - 1e-12
    ref[late] = control.step_response(rational, T=t[late] - t[late][0]).outputs
    assert np.max(np.abs(y - ref)) < 1e-5
    # and the Padé(6) rational model agrees to its own accuracy
    assert np.max(np.abs(_pade_step(T, t)[0] - ref)) < 5e-3


_RUNS = {
    "nominal": _ARM,
    # Fig. 3.13: true Td 20% larger than T̂d
    "fig3_13_Td+20%": _ARM.with_parameters(Td=0.24),
    # Fig. 3.14: damping ratios −20%, frequencies +20% (all flexible-mode parameters)
    "fig3_14_modes": _ARM.with_parameters(
        omega_tilde1=115 * 1.2, zeta_tilde1=0.22 * 0.8, omega1=125 * 1.2, zeta1=0.06 * 0.8,
        omega0=95 * 1.2, zeta0=0.15 * 0.8),
}


@pytest.mark.parametrize("run", list(_RUNS))
@pytest.mark.parametrize(("make", "p"), [(position_direct, 30.0), (position_indirect, 5.0)])
def test_thesis_runs_track_the_step(run, make, p):
    # §3.4: velocity design 2.3.1 (a = 1), Cv with R̂ε^(-1) of the nominal arm (ε = 1e-3),
    # position reference filter ω_h = 1 rad/s; the thesis shows the runs track the step
    # (Figs. 3.11–3.14, no numbers given). Exact stability and exact-delay simulation.
    v = constant_rejection(1.0, 0.2)
    Cv = sp.SmithPredictor(v, 20.0, modes_hat=_ARM, eps=1e-3)
    T = position_loop(_RUNS[run], Cv, make(v, p), H=sp.design.reference_filter(1.0))
    assert is_stable(T)
    t = np.linspace(0.0, 20.0, 1001)
    r = step_response(T, t, input="r_p")
    pos, vel = r.output("position"), r.output("velocity")
    assert abs(pos[-1] - 1.0) < 1e-4
    assert np.max(np.abs(pos[t > 15] - 1.0)) < 3e-3
    assert 1.05 < np.max(pos) < 1.15  # overshoot about 8% (direct) / 10% (indirect)
    assert abs(vel[-1]) < 1e-4


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("make", [position_direct, position_indirect])
@pytest.mark.parametrize("p", [0.0, -1.0, float("nan"), float("inf"), "x"])
def test_bad_p(make, p):
    with pytest.raises(InvalidParameterError) as err:
        make(constant_rejection(1.0, 0.2), p)
    assert err.value.name == "p"


def test_bad_td_hat_and_design():
    v = constant_rejection(1.0, 0.2)
    with pytest.raises(InvalidParameterError):
        position_direct(v, 3.0, Td_hat=-0.1)
    with pytest.raises(InvalidSystemError):
        position_indirect(object(), 3.0)

    class Unstable:  # C0 = −3: C0/(s + C0) = −3/(s − 3) is unstable
        C0 = control.tf([-3.0], [1.0])
        Td_hat = 0.2

    with pytest.raises(InvalidParameterError):
        position_direct(Unstable(), 3.0)


def test_position_loop_bad_arguments():
    v = constant_rejection(1.0, 0.2)
    with pytest.raises(InvalidSystemError):
        position_loop(_integrator_plant(20, 0.2), _cv(v.C0, 20, 0.2), "not a design")
    with pytest.raises(InvalidSystemError):
        position_loop(_integrator_plant(20, 0.2), object(), position_direct(v, 3.0))
    assert isinstance(position_direct(v, 3.0), PositionDesign)
