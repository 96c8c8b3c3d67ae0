"""stability_level: the bisection's answer checked with robust_stability directly."""

import pytest

import smithpred as sp
from smithpred.errors import InvalidParameterError

ARM = sp.FlexibleArm.thesis()


def test_level_brackets_the_first_failure():
    cv = sp.SmithPredictor(sp.design.constant_sinusoid_rejection(1, 2, 3, 1.5, 0.2), 20.0,
                           modes_hat=ARM)
    lvl = sp.stability_level(cv, ARM, tol=0.05)
    assert 0.2 < lvl.small_gain <= lvl.exact < 0.9  # ±20 % holds (Fig. 3.10)
    at = sp.robust_stability(cv, ARM, sp.one_at_a_time(ARM, lvl.exact), curves=False)
    above = sp.robust_stability(cv, ARM, sp.one_at_a_time(ARM, lvl.exact + 0.05),
                                curves=False)
    assert at.all_stable and not above.all_stable
    sg = sp.robust_stability(cv, ARM, sp.one_at_a_time(ARM, lvl.small_gain), curves=False)
    assert sg.robustly_stable


@pytest.mark.parametrize("kwargs", [dict(family="box"), dict(rho_max=1.0), dict(tol=0)])
def test_bad_input(kwargs):
    cv = sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0, modes_hat=ARM)
    with pytest.raises(InvalidParameterError):
        sp.stability_level(cv, ARM, **kwargs)
