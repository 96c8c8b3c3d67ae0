"""Margins print an allmargin-style summary; analysis results print short field summaries."""

import numpy as np

import smithpred as sp


def test_margins_summary_of_an_integrator_with_delay():
    # K e^(-Ls)/s, K = 2, L = 0.3: crossover K, PM = 90° - K L 180/π, GM = π/(2 K L)
    m = sp.margins(2.0 * sp.delay(0.3) * sp.tf([1], [1, 0]))
    lines = str(m).splitlines()
    assert lines[1:7] == [
        "  stable (exact)      True",
        "  gain margin, lower  none",
        "  gain margin, upper  2.618 (8.36 dB) at 5.236 rad/s",
        "  phase margin        55.62 deg at 2 rad/s",
        "  delay margin        0.4854 s",
        "  vector margin       0.5639 at 4.006 rad/s",
    ]
    assert len(repr(m)) < 300 and len(m.phase_crossovers) > 3


def test_thesis_loop_margins_repr_is_short():
    d = sp.design.constant_sinusoid_rejection(a=1.0, e=2.0, f=3.0, omega_d=1.5, Td_hat=0.2)
    arm = sp.FlexibleArm.thesis()
    m = sp.margins(sp.loop_gain(arm, sp.SmithPredictor(d, 20.0, modes_hat=arm)))
    assert len(repr(m)) < 300          # was 18 KB (229 phase crossovers), issue #12
    assert len(m.phase_crossovers) > 100


def test_result_reprs_summarise_arrays():
    cv = sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0)
    vm = sp.vector_margin_map(cv, sp.tf([1], [1, 0]), K=np.linspace(5, 60, 12), Td=[0.0, 0.2])
    text = repr(vm)
    assert text.startswith("VectorMarginMap(K=<12 array, 5 .. 60>, Td=[0, 0.2], vm=<12x2 array")
    assert f"stable=<12x2 array, {int(vm.stable.sum())} True>" in text
