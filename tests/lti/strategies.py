"""Hypothesis strategies for random stable rational and delay systems."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

import smithpred as sp

real_pole = st.floats(-8.0, -0.2)
coef = st.floats(-3.0, 3.0).filter(lambda x: abs(x) > 1e-2)


@st.composite
def stable_tf(draw, max_order: int = 3):
    """(num, den) of a random proper stable SISO transfer function."""
    n = draw(st.integers(1, max_order))
    poles = np.array(draw(st.lists(real_pole, min_size=n, max_size=n)))
    den = np.poly(poles)
    m = draw(st.integers(0, n))
    num = np.array(draw(st.lists(coef, min_size=m + 1, max_size=m + 1)))
    return num, den


@st.composite
def delay_system(draw):
    """A SISO DelayLTI with 0-2 delays, together with a callable giving its exact value at s."""
    num, den = draw(stable_tf())
    tau = draw(st.floats(0.01, 1.0))
    kind = draw(st.sampled_from(["rational", "delayed", "sum"]))
    g = sp.tf(num, den)

    def rational(s):
        return np.polyval(num, s) / np.polyval(den, s)

    if kind == "rational":
        return g, rational
    if kind == "delayed":
        return g * sp.delay(tau), lambda s: rational(s) * np.exp(-tau * s)
    return g + sp.delay(tau), lambda s: rational(s) + np.exp(-tau * s)
