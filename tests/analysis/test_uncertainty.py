"""Plant families, multiplicative uncertainty (3.5) and robust stability (3.6), Fig. 3.10."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import ModellingAssumptionWarning

W = np.geomspace(1e-2, 1e3, 300)


def test_families_shapes_labels_and_box(arm):
    names = tuple(arm.parameters())
    nominal = np.array(list(arm.parameters().values()))
    one = sp.one_at_a_time(arm)
    assert len(one) == 16 and one.names == names
    # row 2j is parameter j at -20%, row 2j+1 at +20%, the others nominal
    for j in range(8):
        for row, factor in ((2 * j, 0.8), (2 * j + 1, 1.2)):
            expected = nominal.copy()
            expected[j] *= factor
            np.testing.assert_allclose(one.values[row], expected)
    corners = sp.corners(arm)
    assert len(corners) == 256
    assert len({tuple(r) for r in corners.values}) == 256
    np.testing.assert_allclose(np.abs(corners.values / nominal - 1), 0.2)
    mc = sp.monte_carlo(arm, rel=0.2, n=500, seed=7)
    assert len(mc) == 500
    assert np.all(np.abs(mc.values / nominal - 1) <= 0.2)
    np.testing.assert_array_equal(mc.values, sp.monte_carlo(arm, 0.2, 500, seed=7).values)
    assert not np.array_equal(mc.values, sp.monte_carlo(arm, 0.2, 500, seed=8).values)


def test_members_are_plants_without_the_expected_warning(arm):
    # ±20% breaks ω̃1 < ω1 (115·1.2 > 125): expected, so not shown
    one = sp.one_at_a_time(arm)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModellingAssumptionWarning)
        plants = one.plants()
    assert plants[5].parameters()["omega_tilde1"] == pytest.approx(138.0)
    assert plants[0].parameters()["K"] == pytest.approx(16.0)


def test_arm_response_matches_the_plant(arm):
    # the vectorised closed form against FlexibleArm.transfer_function() (state space)
    fam = sp.monte_carlo(arm, 0.2, 5, seed=1)
    values = sp.arm_response(fam.names, fam.values, 1j * W)
    for i, plant in enumerate(fam.plants()):
        np.testing.assert_allclose(values[i], plant.transfer_function().frequency_response(W),
                                   rtol=1e-9)
    pair = sp.arm_response(fam.names, fam.values, 1j * W[:5], pairwise=True)
    np.testing.assert_allclose(pair, values[np.arange(5), np.arange(5)], rtol=1e-12)


def test_multiplicative_uncertainty_closed_forms(arm):
    # Δm = P/P0 - 1: a gain error K/K0 - 1; a delay error e^(-jωΔ) - 1, |Δm| = 2|sin(ωΔ/2)|
    dm = sp.multiplicative_uncertainty(arm, arm.with_parameters(K=16.0))
    np.testing.assert_allclose(dm.frequency_response(W), -0.2, atol=1e-12)
    dm = sp.multiplicative_uncertainty(arm, arm.with_parameters(Td=0.24))
    np.testing.assert_allclose(dm.magnitude(W), 2 * np.abs(np.sin(W * 0.04 / 2)), atol=1e-12)
    dm = sp.multiplicative_uncertainty(arm, arm.with_parameters(Td=0.16))   # non-causal Δm
    np.testing.assert_allclose(dm.frequency_response(W), np.exp(0.04j * W) - 1, atol=1e-12)


@pytest.mark.parametrize("fixture", ["cv_232", "cv_233"])
def test_proposed_designs_are_robustly_stable(fixture, request, arm):
    # Fig. 3.10: every |Δm| of the ±20% family stays below 1/|T0| for the proposed controllers
    cv = request.getfixturevalue(fixture)
    res = sp.robust_stability(cv, arm, sp.one_at_a_time(arm), omega=W)
    assert res.robustly_stable and res.all_stable
    T0 = sp.complementary_sensitivity(arm, cv).frequency_response(W)
    np.testing.assert_allclose(res.bound, 1 / np.abs(T0), rtol=1e-12)
    fam = sp.one_at_a_time(arm)
    for i in (0, 3, 9, 15):
        dm = sp.multiplicative_uncertainty(arm, fam.member(i)).magnitude(W)
        np.testing.assert_allclose(res.delta[i], dm, rtol=1e-8, atol=1e-12)
        assert res.peak[i] == pytest.approx(np.max(dm * np.abs(T0)), rel=1e-8)


def test_benchmark_is_unstable_for_combined_perturbations(arm):
    # 3.3: "the benchmark controller of [17] shows an unstable response for combined
    # perturbations"; each exact verdict checked on the member's own closed loop
    mm = sp.design.thesis_benchmark()
    fam = sp.corners(arm)
    res = sp.robust_stability(mm, arm, fam, omega=W)
    assert not res.all_stable and not res.robustly_stable
    assert sp.robust_stability(mm, arm, sp.one_at_a_time(arm), omega=W).all_stable
    unstable = np.flatnonzero(~res.stable)
    picks = np.concatenate([unstable[:4], np.flatnonzero(res.stable)[:4]])
    for i in picks:
        assert res.stable[i] == sp.is_stable(sp.velocity_loop(fam.member(int(i)), mm))
    # (3.6) is only sufficient: it may fail for stable members, never hold for unstable ones
    assert not np.any(res.small_gain & ~res.stable)


def test_exact_verdicts_agree_on_a_wide_box(arm, cv_233):
    # ±60% Monte Carlo: some members unstable; compare with the closed-loop realisation test
    fam = sp.monte_carlo(arm, rel=0.6, n=24, seed=11)
    res = sp.robust_stability(cv_233, arm, fam, omega=W)
    assert 0 < res.stable.sum() < len(fam)
    for i in range(len(fam)):
        assert res.stable[i] == sp.is_stable(sp.velocity_loop(fam.member(i), cv_233))


def test_sequence_of_arms_and_bad_input(arm, cv_233):
    plants = [arm.with_parameters(K=22.0), arm.with_parameters(Td=0.25)]
    res = sp.robust_stability(cv_233, arm, plants, omega=W)
    assert res.labels == ("member 0", "member 1") and res.all_stable
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.one_at_a_time(arm, rel=1.5)
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.monte_carlo(arm, n=0)
    with pytest.raises(sp.errors.InvalidSystemError):
        sp.corners(sp.tf([1.0], [1.0, 0.0]))
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.corners(arm.with_parameters(zeta_tilde1=0.9), rel=0.2)   # 0.9·1.2 leaves (0, 1)


def test_per_parameter_variations(arm):
    # rel as a mapping: only the named parameters vary (missing names and 0 held at nominal)
    rel = {"K": 0.5, "Td": 0.1, "zeta0": 0.0}
    nominal = np.array(list(arm.parameters().values()))
    one = sp.one_at_a_time(arm, rel)
    assert one.labels == ("K -50%", "K +50%", "Td -10%", "Td +10%")
    corner = sp.corners(arm, rel)
    assert len(corner) == 4 and corner.labels == ("--", "-+", "+-", "++")
    np.testing.assert_allclose(corner.values[:, 2:], np.broadcast_to(nominal[2:], (4, 6)))
    np.testing.assert_allclose(corner.values[3, :2], [30.0, 0.22])
    mc = sp.monte_carlo(arm, rel, n=50, seed=0)
    ratio = mc.values / nominal - 1
    assert np.all(np.abs(ratio[:, 0]) <= 0.5) and np.all(np.abs(ratio[:, 1]) <= 0.1)
    np.testing.assert_array_equal(ratio[:, 2:], 0.0)
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.corners(arm, {"Kp": 0.1})
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.corners(arm, {"K": 0.0})
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.corners(arm, {"K": 1.0})
