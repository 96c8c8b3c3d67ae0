"""Designs and controllers print short summaries (what is rejected, C0, poles), not fields."""

import smithpred as sp

D233 = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)


def test_velocity_design_summary():
    # C0 of 3.1 (the thesis's 2.3.3 controller), poles -1, -1 and the roots of s^2 + 2 s + 3
    assert repr(D233).splitlines() == [
        "VelocityDesign 2.3.3 (a = 1, T̂d = 0.2 s): rejects constants (type 1), sinusoids at "
        "1.5 rad/s",
        "  C0(s) = (5.117 s^3 + 5.356 s^2 + 8.6 s + 3) / (s^3 - 1.117 s^2 + 2.644 s - 0.6)",
        "  closed-loop poles: -1 (x2), -1 ± 1.414j; real zeros of T0: -0.4132",
    ]


def test_smith_predictor_summary_is_short():
    cv = sp.SmithPredictor(D233, K_hat=20.0, modes_hat=sp.FlexibleArm.thesis())
    text = repr(cv)
    assert len(text) < 400
    assert text.startswith("SmithPredictor Cv (2.3): K̂ = 20, T̂d = 0.2 s")
    assert "rejects constants (type 1), sinusoids at 1.5 rad/s" in text


def test_pade_implementation_says_when_poles_leave_the_axis_to_the_right():
    impl = sp.design.pade_implementation(sp.SmithPredictor(D233, K_hat=20.0))
    text = repr(impl)
    assert impl.sinusoid_poles[0].pole.real > 0    # 2.3.3: +2.6e-6 ± 1.5j (issue #12)
    assert "pole at j1.5 moved to 2.56e-06 + 1.5j" in text
    assert "right half-plane" in text and "warning" in text


def test_pade_implementation_of_a_type_one_design_has_no_warning():
    impl = sp.design.pade_implementation(
        sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0))
    assert "warning" not in repr(impl)


def test_position_and_benchmark_summaries():
    pd = sp.design.position_direct(sp.design.constant_rejection(1.0, 0.2), 0.5)
    assert repr(pd).splitlines()[-1] == "  poles of Tp: -0.5 (x2), -1 (x2)"
    assert repr(sp.design.thesis_benchmark()).startswith("MatausekMicic (Fig. 3.1): K̂ = 20")
