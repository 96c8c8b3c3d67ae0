"""Printing of DelayLTI: transfer functions with their delays, sizes and names otherwise."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import smithpred as sp
from smithpred.lti.display import _siso_parts, polynomial_text

G = sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2)


def test_siso_delay_system_prints_its_transfer_function_and_delay():
    assert repr(G) == "DelayLTI(20 / s · e^(-0.2s))"
    assert str(G).splitlines() == [
        "DelayLTI: SISO, 1 state, delays [0.2] s (exact, LFT form)",
        "  G(s) = 20 / s · e^(-0.2s)",
    ]
    assert G._repr_latex_() == "$G(s) = \\frac{20}{s} e^{-0.2 s}$"


def test_unity_feedback_loop_prints_over_a_common_denominator():
    assert repr(sp.feedback(G)) == "DelayLTI((20 / s · e^(-0.2s)) / (1 + 20 / s · e^(-0.2s)))"


def test_cancelled_states_do_not_show():
    # (s + 2)/((s + 1)(s + 2)) e^(-0.1s) + 0.5: the (s + 2) pair cancels in the display
    sys = sp.tf([1.0, 2.0], [1.0, 3.0, 2.0]) * sp.delay(0.1) + 0.5
    assert repr(sys) == "DelayLTI(0.5 + 1 / (s + 1) · e^(-0.1s))"


def test_rational_and_pure_delay():
    assert repr(sp.tf([2.2, 1.0], [1.0, -0.2])) == "DelayLTI((2.2 s + 1) / (s - 0.2))"
    assert repr(sp.delay(0.3)) == "DelayLTI(e^(-0.3s))"
    assert repr(sp.gain(-2.0)) == "DelayLTI(-2)"


def test_mimo_prints_sizes_names_and_delays():
    d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    loop = sp.velocity_loop(G, sp.SmithPredictor(d, 20.0))
    text = repr(loop)
    assert text.startswith("DelayLTI(2x2, ") and "inputs r, d, outputs y, u" in text
    assert text == ("DelayLTI(2x2, 2 states, delays [0.2, 0.2] s (moving integrals: [0.2]), "
                    "inputs r, d, outputs y, u)")
    assert loop._repr_latex_() is None
    assert "Δ = diag(e^(-0.2s)" in str(loop)


def test_long_forms_stay_short_in_repr():
    cv = sp.SmithPredictor(sp.design.constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2), 20.0,
                           modes_hat=sp.FlexibleArm.thesis())
    assert len(repr(cv.Cv)) < 200


def test_polynomial_text():
    assert polynomial_text([1.0, -1.117, 0.0, -0.6]) == "s^3 - 1.117 s^2 - 0.6"
    assert polynomial_text([-2.0, 1.0]) == "-2 s + 1"
    assert polynomial_text([0.0]) == "0"


@settings(max_examples=20, deadline=None)
@given(k=st.floats(0.1, 10.0), p=st.floats(0.1, 5.0), tau=st.floats(0.01, 1.0),
       c=st.one_of(st.just(0.0), st.floats(0.01, 2.0), st.floats(-2.0, -0.01)))
def test_single_delay_closed_form_equals_the_system(k, p, tau, c):
    # G = c + feedback(k/(s + p) e^(-tau s), 1/(s + 1)): all four LFT blocks non-zero
    g = c + sp.feedback(sp.tf([k], [1.0, p]) * sp.delay(tau), sp.tf([1.0], [1.0, 1.0]))
    (n11, d11), (nm, dm), (n22, d22) = _siso_parts(g)
    s = np.array([0.3 + 0.7j, 2.0j, -0.1 + 3.0j])
    e = np.exp(-tau * s)
    closed = (np.polyval(n11, s) / np.polyval(d11, s) + np.polyval(nm, s) / np.polyval(dm, s)
              * e) / (1.0 - np.polyval(n22, s) / np.polyval(d22, s) * e)
    np.testing.assert_allclose(closed, g.evaluate(s), rtol=1e-7)   # display cancels at 1e-8
