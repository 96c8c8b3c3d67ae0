"""The reference filter H(s) = 1/(1 + s/ω_h) of 2.5."""

from __future__ import annotations

import numpy as np
import pytest

from smithpred.design import (
    constant_ramp_rejection,
    constant_rejection,
    constant_sinusoid_rejection,
    default_cutoff,
    internal_model_design,
    reference_filter,
)
from smithpred.errors import InvalidParameterError


def test_filter_formula():
    s = np.array([0.0, 0.3j, 2j, 50j])
    np.testing.assert_allclose(reference_filter(0.5).evaluate(s), 1 / (1 + s / 0.5), rtol=1e-14)


def test_default_cutoff_cancels_fastest_real_zero():
    # 2.3.1 (a = 1): T0 zero at −1/2.2 (2.11)
    assert default_cutoff(constant_rejection(1.0, 0.2)) == pytest.approx(1 / 2.2, rel=1e-12)
    # 2.3.3 example of 3.1: the thesis says the zero is at −0.48 and picks ω_h = 0.48; T0's real
    # zero is at −0.41318 (the thesis's factorised T0 is inconsistent with its own C0)
    d = constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    assert default_cutoff(d) == pytest.approx(0.413185, abs=1e-6)
    H = reference_filter(design=d)
    assert abs(H.evaluate(-0.413185 + 0j)) > 1e5  # pole of H on T0's zero


def test_fastest_of_several_zeros():
    # two negative real T0 zeros: the most negative one sets ω_h
    d = internal_model_design(0.2, 3.0, 2, free_poles=[-0.1])
    assert d.T0_real_zeros.size == 2 and np.all(d.T0_real_zeros < 0)
    assert default_cutoff(d) == pytest.approx(-d.T0_real_zeros.min(), rel=1e-12)
    np.testing.assert_allclose(np.polyval(d.T0_numerator, d.T0_real_zeros), 0.0, atol=1e-9)
    # positive (non-minimum-phase) zeros are never cancelled: only the negative one counts
    d = internal_model_design(0.2, 2.0, 1, sinusoids=[(3.0, 1)], free_poles=[-0.2, -0.3])
    negative = d.T0_real_zeros[d.T0_real_zeros < 0]
    assert negative.size == 1 and np.sum(d.T0_real_zeros > 0) == 2
    assert default_cutoff(d) == pytest.approx(-negative[0], rel=1e-12)


def test_no_real_zero_needs_omega_h():
    # 3.1: T0 of the 2.3.2 example has no real zero; the thesis takes ω_h = 0.5 by hand
    d = constant_ramp_rejection(1.75, 0.75, 0.2)
    with pytest.raises(InvalidParameterError, match="give omega_h"):
        reference_filter(design=d)


@pytest.mark.parametrize("omega_h", [0.0, -1.0, float("inf"), "fast"])
def test_bad_omega_h(omega_h):
    with pytest.raises(InvalidParameterError, match="omega_h"):
        reference_filter(omega_h)


def test_one_of_omega_h_or_design():
    with pytest.raises(InvalidParameterError, match="omega_h"):
        reference_filter()
    with pytest.raises(InvalidParameterError, match="not both"):
        reference_filter(1.0, constant_rejection(1.0, 0.2))
