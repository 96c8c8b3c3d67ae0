"""sampled_loop: the issue's numbers on the thesis loop 2.3.3 at Ts = 1 ms, exactness, errors."""

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import InvalidSystemError


def test_step_response_within_2e3_of_the_continuous_exact_delay_loop(thesis, loop_1ms):
    t = np.linspace(0.0, 20.0, 2001)
    ref = sp.step_response(sp.velocity_loop(thesis["arm"], thesis["cv"], thesis["H"]), t,
                           tol=1e-9).y[0]
    y = loop_1ms.simulate(t, r=1.0).output("y")
    dev = np.max(np.abs(y - ref))
    assert dev < 2e-3
    assert dev > 1e-6  # sampling does change something (the test can fail both ways)


def test_vector_margin_within_5_percent_of_the_continuous_one(thesis, loop_1ms):
    cont = sp.margins(sp.loop_gain(thesis["arm"], thesis["cv"]))
    assert abs(cont.vector_margin - 0.599) < 1e-3
    m = loop_1ms.margins()
    assert m.stable
    assert abs(m.vector_margin / cont.vector_margin - 1) < 0.05
    assert abs(m.phase_margin_deg - cont.phase_margin_deg) < 1.0
    assert abs(m.gain_margin_upper / cont.gain_margin_upper - 1) < 0.05
    # the VM is the distance to −1 of the sampled loop gain at that frequency
    g = loop_1ms.loop_gain_response(np.array([m.vector_margin_frequency]))[0]
    assert abs(abs(1 + g) - m.vector_margin) < 1e-12
    w = np.linspace(0.01, np.pi / 1e-3 * 0.999, 20001)
    assert np.min(np.abs(1 + loop_1ms.loop_gain_response(w))) >= m.vector_margin - 1e-9


@pytest.mark.parametrize("Ts", [0.015, 0.016])
def test_margins_reach_the_nyquist_edge(thesis, Ts):
    """At 15 ms the loop gain is real and negative at z = −1 (ω = π/Ts) and nearest to −1
    there: the VM and the upper gain margin sit at the edge (a dense grid is the reference)."""
    loop = sp.sampled_loop(thesis["arm"], sp.discretise(thesis["cv"], Ts, H=thesis["H"]))
    m = loop.margins()
    nyq = np.pi / Ts
    w = np.linspace(1e-3, nyq, 200_001)
    g = loop.loop_gain_response(w)
    edge = loop.loop_gain_response(np.array([nyq]))[0]
    assert abs(edge.imag) < 1e-12 and edge.real < 0
    assert abs(m.vector_margin - np.min(np.abs(1 + g))) < 1e-9
    factors = [p.gain_factor for p in m.phase_crossovers]
    assert any(abs(f - 1 / abs(edge.real)) < 1e-12 for f in factors)
    above = 1 / np.abs(g.real[(g.real < -1e-3) & (np.abs(g.imag) < 1e-3 * np.abs(g))])
    assert m.gain_margin_upper == pytest.approx(min(above[above > 1]), rel=1e-3)
    if Ts == 0.015:
        assert m.vector_margin_frequency == nyq
        assert m.gain_margin_upper_frequency == nyq
        assert m.vector_margin == pytest.approx(1 + edge.real, abs=1e-12)   # 0.543


def test_sinusoidal_load_is_rejected_exactly_at_the_samples(loop_1ms):
    t = np.arange(0, 50_001) * 1e-3
    y = loop_1ms.simulate(t, d=lambda x: np.sin(1.5 * x)).output("y")
    assert np.max(np.abs(y[t >= 40])) <= 1e-6
    assert np.max(np.abs(y[t < 10])) > 1e-2  # the load did act


def test_spectral_radius_below_one(thesis, loop_1ms):
    assert loop_1ms.spectral_radius < 1 and loop_1ms.is_stable
    # the slowest mode: the reference filter's pole −ω_h (0.413 rad/s) sampled, e^(−ω_h Ts)
    omega_h = -float(np.linalg.eigvals(thesis["H"].A)[0])
    assert abs(omega_h - 0.41318) < 1e-4
    assert abs(loop_1ms.spectral_radius - np.exp(-omega_h * 1e-3)) < 1e-9


def test_zoh_inverse_filter_destabilises_the_thesis_loop(thesis):
    dc = sp.discretise(thesis["cv"], 0.001, H=thesis["H"], method="zoh")
    loop = sp.sampled_loop(thesis["arm"], dc)
    assert not loop.is_stable and loop.spectral_radius > 1.0005


def test_intersample_response_is_exact_with_a_fractional_plant_delay():
    # rigid plant K/s e^(−Td s), Td = 0.2004 s (not a multiple of Ts): y(t) = K ∫ u(σ − Td) dσ
    # with u held, integrated here independently in closed form on a finer grid
    d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    dc = sp.discretise(sp.SmithPredictor(d, 20.0), 0.01)
    plant = sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2004)
    t = np.arange(0, 301) * 1e-3 * 7 / 3  # not aligned with the samples
    resp = sp.sampled_loop(plant, dc).simulate(t, r=1.0)
    u_k = resp.output("u")  # u held: the value at t is u[floor(t/Ts)]
    K = int(np.floor(t[-1] / 0.01)) + 1
    uk = np.zeros(K)
    for j, tj in enumerate(t):
        uk[min(int(np.floor(tj / 0.01 + 1e-9)), K - 1)] = u_k[j]
    edges = np.arange(K + 1) * 0.01 + 0.2004

    def y_exact(x):
        overlap = np.clip(np.minimum(edges[1:], x) - edges[:-1], 0, 0.01)
        return 20.0 * np.sum(uk * overlap)

    ref = np.array([y_exact(x) for x in t])
    assert np.max(np.abs(resp.output("y") - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref)))


def test_bad_plants_and_controllers(dc_1ms, thesis):
    with pytest.raises(InvalidSystemError):
        sp.sampled_loop(thesis["arm"], thesis["cv"])
    with pytest.raises(InvalidSystemError):
        sp.sampled_loop(sp.tf([1.0, 0.0], [1.0, 1.0]), dc_1ms)  # feedthrough
    with pytest.raises(InvalidSystemError):
        sp.sampled_loop(sp.feedback(sp.tf([1.0], [1.0, 0.0]) * sp.delay(0.1)), dc_1ms)


def test_work_is_bounded(thesis, dc_1ms):
    tight = sp.Limits(max_memory_bytes=10_000)
    with pytest.raises(sp.errors.WorkLimitError):
        _ = sp.sampled_loop(thesis["arm"], dc_1ms, limits=tight).is_stable
    with pytest.raises(sp.errors.WorkLimitError):
        sp.sampled_loop(thesis["arm"], dc_1ms, limits=sp.Limits(max_simulation_steps=10)
                        ).simulate(np.linspace(0, 1, 11))


def test_nominal_sampled_loop_is_the_delay_free_discrete_design_times_z_minus_n():
    # rigid plant = model: y/r at the samples is z^(−N)·ñ(δ)/Ã(δ) exactly (the predictor removes
    # the delay from the loop), with Ã = δ d̃ + ñ, the re-solved discrete design
    d = sp.design.constant_sinusoid_rejection(a=1, e=2, f=3, omega_d=1.5, Td_hat=0.2)
    dc = sp.discretise(sp.SmithPredictor(d, 20.0), 0.01)
    loop = sp.sampled_loop(sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2), dc)
    w = np.array([0.05, 0.7, 3.0, 40.0, 250.0])
    z = np.exp(1j * w * dc.Ts)
    L = loop.loop_gain_response(w)
    delta = (z - 1) / dc.Ts
    num, den = dc.c0.numerator, dc.c0.denominator
    char = np.polyadd(np.polymul([1.0, 0.0], den), num)
    want = z ** (-dc.N) * np.polyval(num, delta) / np.polyval(char, delta)
    assert np.max(np.abs(L / (1 + L) - want)) < 1e-10
