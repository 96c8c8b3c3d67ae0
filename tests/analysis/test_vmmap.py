"""The vector-margin map (Fig. 3.7) against closed forms, margins() and exact verdicts."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import smithpred as sp

from .blocks import block_smith_loop_gain


def test_integrator_delay_map_closed_form():
    # controller 1, plant K/s e^(-Td s): stable iff K Td < π/2 (closed form); VM equals the
    # margins() value of the same loop
    unit = SimpleNamespace(feedback_path=sp.gain(1.0), reference_path=sp.gain(1.0))
    K = np.linspace(0.5, 10.0, 41)
    Td = np.linspace(0.0, 1.0, 37)
    m = sp.vector_margin_map(unit, sp.tf([1.0], [1.0, 0.0]), K=K, Td=Td)
    assert m.vm.shape == m.stable.shape == (41, 37)
    product = K[:, None] * Td[None, :]
    clear = np.abs(product - np.pi / 2) > 1e-9
    np.testing.assert_array_equal(m.stable[clear], (product < np.pi / 2)[clear])
    for i, j in [(3, 5), (20, 10), (40, 2)]:
        ref = sp.margins(K[i] * sp.delay(Td[j]) * sp.tf([1.0], [1.0, 0.0])).vector_margin
        assert m.vm[i, j] == pytest.approx(ref, abs=1e-9)


def test_block_smith_loop_map_against_exact_verdicts():
    # 2.3.1 from blocks (K̂ = 20, T̂d = 0.2); every point checked with the independent test on
    # the closed-loop realisation (argument principle on χ, hidden root at 0 excluded)
    _, Cv = block_smith_loop_gain()
    ctrl = SimpleNamespace(feedback_path=Cv, reference_path=Cv)
    K = np.array([5.0, 20.0, 60.0, 99.0, 101.0, 140.0])
    Td = np.array([0.0, 0.2, 0.5, 0.8, 0.9])
    m = sp.vector_margin_map(ctrl, sp.tf([1.0], [1.0, 0.0]), K=K, Td=Td)
    for i, k in enumerate(K):
        for j, td in enumerate(Td):
            P, _ = block_smith_loop_gain(k, td)
            assert m.stable[i, j] == sp.is_stable(sp.feedback(P * Cv)), (k, td)
            if td > 0:
                ref = sp.margins(P * Cv).vector_margin
                assert m.vm[i, j] == pytest.approx(ref, abs=1e-7)


def test_thesis_map_fig_3_7(cv_233, arm):
    # Fig. 3.7 (2.3.3, K̂ = 20, T̂d = 0.2): VM = 0.60 at the nominal point (3.3), and the thesis
    # reads VM = 0.794 at K/K̂ = 0.7, Td - T̂d = -0.08 (K = 14, Td = 0.12)
    K = np.array([14.0, 20.0])
    Td = np.array([0.12, 0.2])
    m = sp.vector_margin_map(cv_233, arm, K=K, Td=Td)
    assert round(m.vm[1, 1], 2) == 0.60
    assert m.vm[1, 1] == pytest.approx(sp.margins(sp.loop_gain(arm, cv_233)).vector_margin,
                                       abs=1e-9)
    assert round(m.vm[0, 0], 3) == 0.794
    assert m.stable.all()


def test_thesis_map_edges_are_the_margins(cv_233, arm):
    # moving from the nominal point along K (Td = 0.2) and along Td (K = 20), the stability
    # boundary is reached at the gain and delay margins of the nominal loop (3.3); random
    # points agree with the exact verdict on the closed-loop realisation
    mg = sp.margins(sp.loop_gain(arm, cv_233))
    k_edge, td_edge = 20.0 * mg.gain_margin_upper, 0.2 + mg.delay_margin_s
    K = np.array([1.0, 20.0, k_edge * 0.999, k_edge * 1.001, 60.0])
    Td = np.array([0.0, 0.2, td_edge * 0.999, td_edge * 1.001, 0.55])
    m = sp.vector_margin_map(cv_233, arm, K=K, Td=Td)
    assert m.stable[2, 1] and not m.stable[3, 1]
    assert m.stable[1, 2] and not m.stable[1, 3]
    rng = np.random.default_rng(3)
    Kr, Tr = rng.uniform(1, 60, 6), rng.uniform(0, 0.55, 6)
    mr = sp.vector_margin_map(cv_233, arm, K=Kr, Td=Tr)
    for i in range(6):
        j = int(rng.integers(6))
        ref = sp.is_stable(sp.velocity_loop(arm.with_parameters(K=Kr[i], Td=Tr[j]), cv_233))
        assert mr.stable[i, j] == ref
    assert np.isnan(mr.vm_where_stable[~mr.stable]).all()


def test_bad_grids(cv_233, arm):
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.vector_margin_map(cv_233, arm, K=[0.0, 1.0], Td=[0.2])
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.vector_margin_map(cv_233, arm, K=[1.0], Td=[-0.1])
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.vector_margin_map(cv_233, arm, K=[], Td=[0.1])
