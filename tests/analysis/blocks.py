"""Loops built from blocks for the analysis tests (closed forms and the thesis 2.3.1 loop)."""

from __future__ import annotations

import smithpred as sp


def integrator_delay(K: float, L: float) -> sp.DelayLTI:
    """``K e^(-L s)/s`` (the closed-form test loop)."""
    return K * sp.delay(L) * sp.tf([1.0], [1.0, 0.0])


def block_smith_loop_gain(K: float = 20.0, Td: float = 0.2):
    """Thesis 2.3.1 loop from blocks: C0 = (2.2 s + 1)/(s − 0.2) (a = 1, T̂d = 0.2, K̂ = 20),
    Cv = (1/20) feedback(C0, (1/s)(1 − e^(−0.2 s))), true plant K/s e^(−Td s)."""
    s_inv = sp.tf([1.0], [1.0, 0.0])
    C0 = sp.tf([2.2, 1.0], [1.0, -0.2])
    Cv = (1.0 / 20.0) * sp.feedback(C0, s_inv * (1.0 - sp.delay(0.2)))
    P = K * s_inv * sp.delay(Td)
    return P, Cv
