"""numba is the default engine; without it the numpy engine is used with a one-time warning."""

import warnings

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import PerformanceWarning, UnsupportedOperationError
from smithpred.simulate import _kernel, core

G = sp.tf([1.0], [1.0, 0.0]) * sp.delay(0.5)
T = np.linspace(0.0, 2.0, 5)


def test_numba_is_installed_with_the_package():
    assert _kernel.HAVE_NUMBA


def test_fallback_warns_once_and_gives_the_same_result(monkeypatch):
    monkeypatch.setattr(_kernel, "HAVE_NUMBA", False)
    core._warn_numpy_fallback.cache_clear()
    with pytest.warns(PerformanceWarning, match="numba cannot be imported"):
        r = sp.simulate(G, T, np.ones(5))
    np.testing.assert_allclose(r.y, [0.0, 0.0, 0.5, 1.0, 1.5], atol=1e-12)  # (t - 0.5)+
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sp.simulate(G, T, np.ones(5))                  # no second warning
    with pytest.raises(UnsupportedOperationError, match="numba"):
        sp.simulate(G, T, engine="numba")
    core._warn_numpy_fallback.cache_clear()
