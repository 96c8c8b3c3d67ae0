"""Margins of delay loops: closed forms, python-control on rational loops, brute force and
consistency with the exact stability verdicts on the thesis loops (3.3)."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import smithpred as sp

from .blocks import block_smith_loop_gain, integrator_delay


@given(K=st.floats(0.1, 20.0), L=st.floats(0.01, 1.0))
def test_integrator_delay_closed_forms(K, L):
    # closed forms for K e^(-Ls)/s: ω_c = K, PM = 90° - K L 180/π, phase crossover at π/(2L)
    # with GM = π/(2 K L), DM = PM/ω_c = (π/2 - K L)/K
    if K * L > np.pi / 2 - 0.05:
        K = (np.pi / 2 - 0.05) / L
    m = sp.margins(integrator_delay(K, L))
    assert m.crossover_frequency == pytest.approx(K, rel=1e-10)
    assert m.phase_margin_deg == pytest.approx(90.0 - np.degrees(K * L), abs=1e-8)
    assert m.gain_margin_upper == pytest.approx(np.pi / (2 * K * L), rel=1e-9)
    assert m.gain_margin_upper_frequency == pytest.approx(np.pi / (2 * L), rel=1e-10)
    assert m.gain_margin_lower is None
    assert m.delay_margin_s == pytest.approx((np.pi / 2 - K * L) / K, rel=1e-8)
    assert m.stable


RATIONAL_LOOPS = [
    ([4.0], [1.0, 3.0, 2.0, 0.0]),                 # 4/(s(s+1)(s+2)): GM 1.5 at √2
    ([50.0], [1.0, 9.0, 23.0, 15.0]),              # 50/((s+1)(s+3)(s+5))
    ([2.0, 1.0], [1.0, 1.5, 0.5, 0.0]),            # (2s+1)/(s(s+1)(s+0.5))
    ([6.0, 3.0], [1.0, 7.0, 14.0, 8.0, 0.0]),       # (6s+3)/(s(s+1)(s+2)(s+4))
]


@pytest.mark.parametrize(("num", "den"), RATIONAL_LOOPS)
def test_agrees_with_python_control_on_rational_loops(num, den):
    # independent reference: control.stability_margins (gm, pm, sm, wpc, wgc, wms)
    G = control.tf(num, den)
    gm, pm, sm, wpc, wgc, wms = control.stability_margins(G)
    m = sp.margins(G)
    assert m.vector_margin == pytest.approx(sm, rel=1e-6)
    assert m.vector_margin_frequency == pytest.approx(wms, rel=1e-4)
    assert m.phase_margin_deg == pytest.approx(pm, rel=1e-8)
    assert m.crossover_frequency == pytest.approx(wgc, rel=1e-8)
    if np.isfinite(gm):
        assert m.gain_margin_upper == pytest.approx(gm, rel=1e-8)
        assert m.gain_margin_upper_frequency == pytest.approx(wpc, rel=1e-8)
    else:
        assert m.gain_margin_upper is None


def _brute_force(G, lo, hi, n=60_000):
    w = np.geomspace(lo, hi, n)
    g = G.frequency_response(w)
    return w, g


@pytest.mark.parametrize("fixture", ["cv_232", "cv_233"])
def test_thesis_vector_margin_and_brute_force(fixture, request, arm):
    # thesis 3.3: "For the systems designed, VM is equal to 0.60"; checked against a dense grid
    G = sp.loop_gain(arm, request.getfixturevalue(fixture))
    m = sp.margins(G)
    assert round(m.vector_margin, 2) == 0.60
    w, g = _brute_force(G, 0.1, 100.0)
    dist = np.abs(1 + g)
    assert m.vector_margin <= dist.min() + 1e-12
    assert m.vector_margin == pytest.approx(dist.min(), abs=1e-6)
    # every gain crossover of the dense grid is found, with the exact phase margin
    mag = np.abs(g)
    cross = np.flatnonzero(np.diff(np.sign(mag - 1)) != 0)
    assert len(cross) == len(m.crossovers)
    for i, c in zip(cross, m.crossovers, strict=True):
        assert c.frequency == pytest.approx(w[i], rel=1e-4)
        assert c.phase_margin_deg == pytest.approx(np.degrees(np.angle(-g[i])), abs=0.01)
    assert m.stable


def test_type2_design_is_conditionally_stable(cv_232, arm):
    # 2.3.2: three integrators in P·Cv, a phase crossover near 0.71 rad/s with |G| > 1, so the
    # loop tolerates a gain decrease only down to gain_margin_lower; the verdicts on both sides
    # of both gain margins come from the exact stability test (independent of margins)
    G = sp.loop_gain(arm, cv_232)
    m = sp.margins(G)
    assert m.gain_margin_lower_frequency == pytest.approx(0.71, abs=0.01)
    assert 0 < m.gain_margin_lower < 1 < m.gain_margin_upper
    for k, stable in [(m.gain_margin_lower * 0.99, False), (m.gain_margin_lower * 1.01, True),
                      (m.gain_margin_upper * 0.99, True), (m.gain_margin_upper * 1.01, False)]:
        assert sp.is_stable(sp.feedback(k * G)) == stable


@pytest.mark.parametrize("which", ["blocks", "cv_233"])
def test_delay_margin_is_the_exact_boundary(which, request, arm):
    # an extra delay DM·(1 - 10^-3) keeps the loop stable, DM·(1 + 10^-3) does not
    if which == "blocks":
        P, Cv = block_smith_loop_gain()
        G = P * Cv
    else:
        G = sp.loop_gain(arm, request.getfixturevalue(which))
    dm = sp.margins(G).delay_margin_s
    assert sp.is_stable(sp.feedback(G * sp.delay(dm * (1 - 1e-3))))
    assert not sp.is_stable(sp.feedback(G * sp.delay(dm * (1 + 1e-3))))


def test_negative_phase_margin_and_unstable_loop():
    # K L = 2 > π/2: PM = 90° - 2·180/π < 0; the delay margin wraps to (PM + 2π)/ω_c
    m = sp.margins(integrator_delay(1.0, 2.0))
    assert m.phase_margin_deg == pytest.approx(90 - np.degrees(2.0), abs=1e-8)
    assert m.delay_margin_s == pytest.approx(np.mod(np.pi / 2 - 2.0, 2 * np.pi), rel=1e-8)
    assert not m.stable


def test_no_crossover_gives_infinite_delay_margin():
    G = sp.tf([0.5], [1.0, 1.0]) * sp.delay(0.1)
    m = sp.margins(G)
    assert m.crossovers == () and m.delay_margin_s == np.inf and m.phase_margin_deg is None
    w, g = _brute_force(G, 1e-2, 1e3)
    assert m.vector_margin <= np.min(np.abs(1 + g)) + 1e-12
    assert m.vector_margin == pytest.approx(np.min(np.abs(1 + g)), abs=1e-6)


def test_nyquist_data_is_exact():
    G = integrator_delay(2.0, 0.3)
    data = sp.nyquist_data(G)
    w = data.omega
    assert np.all(np.diff(w) > 0)
    np.testing.assert_allclose(data.response, 2.0 * np.exp(-0.3j * w) / (1j * w), rtol=1e-12)
    # adapted grid: the argument of G moves by less than 0.5 rad between points where |G| >= 1e-4
    big = np.abs(data.response[:-1]) >= 1e-4
    assert np.all(np.abs(np.angle(data.response[1:] / data.response[:-1]))[big] < 0.5)
    assert np.allclose(data.distance_to_critical, np.abs(1 + data.response))


def test_bad_input():
    with pytest.raises(sp.errors.DimensionMismatchError):
        sp.margins(sp.gain(np.eye(2)))
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.nyquist_data(integrator_delay(1.0, 1.0), omega=[-1.0])


@settings(max_examples=12)
@given(k=st.floats(0.3, 3.0), td=st.one_of(st.just(0.0), st.floats(1e-3, 0.3)))
def test_gain_and_delay_scaling_properties(k, td):
    # properties: margins(k·G) has gain margins divided by k and the same crossovers' phase
    # shifted only through |G| = 1/k; an extra delay td moves every PM by -ω_c·td
    P, Cv = block_smith_loop_gain()
    G = P * Cv
    base = sp.margins(G)
    scaled = sp.margins(k * G)
    assert scaled.gain_margin_upper == pytest.approx(base.gain_margin_upper / k, rel=1e-8)
    assert scaled.vector_margin <= 1.0
    delayed = sp.margins(G * sp.delay(td)) if td > 0 else base
    for c0, c1 in zip(base.crossovers, delayed.crossovers, strict=True):
        assert c1.frequency == pytest.approx(c0.frequency, rel=1e-9)
        expected = np.degrees(np.angle(np.exp(1j * (np.radians(c0.phase_margin_deg)
                                                      - c0.frequency * td))))
        assert c1.phase_margin_deg == pytest.approx(expected, abs=1e-7)


def test_several_crossovers_report_the_one_closest_to_minus_one():
    # a lightly damped resonance makes |G| cross 1 three times; the phase margin reported is the
    # crossover whose point on the unit circle is closest to -1 (smallest |PM|), the delay margin
    # the smallest over all crossovers; brute force on a dense grid finds the same crossovers
    w0, z = 10.0, 0.01
    G = sp.tf([3.0], [1.0, 0.1]) * sp.tf([w0 * w0], [1.0, 2 * z * w0, w0 * w0]) * sp.delay(0.05)
    m = sp.margins(G)
    assert len(m.crossovers) == 3
    closest = min(m.crossovers, key=lambda c: abs(c.phase_margin_deg))
    assert m.phase_margin_deg == closest.phase_margin_deg
    assert m.crossover_frequency == closest.frequency
    assert m.delay_margin_s == min(c.delay_margin_s for c in m.crossovers)
    w, g = _brute_force(G, 0.1, 100.0, n=200_000)
    idx = np.flatnonzero(np.diff(np.sign(np.abs(g) - 1)) != 0)
    np.testing.assert_allclose([c.frequency for c in m.crossovers], w[idx], rtol=1e-4)
