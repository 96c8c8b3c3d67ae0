"""Nyquist data of a SISO loop gain with delays, on a grid adapted to the exact response.

The grid spans the system's own frequency scales (the moduli of the eigenvalues of its rational
part and the inverse delays) and is bisected until the argument of both ``G(jω)`` and
``1 + G(jω)`` moves by less than 0.5 rad between neighbouring points wherever ``|G| ≥ 10^-4``.
Crossovers and margins (:mod:`.margins`) are bracketed on this grid and refined on the exact
response; no phase is ever unwrapped from a fixed grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import MAX_PHYSICAL, grid, limits_of, positive
from ..errors import DimensionMismatchError, InvalidParameterError
from ..limits import Limits, check_work
from ..lti import DelayLTI, as_delay_lti
from .contour import Piece, sample_path

__all__ = ["NyquistData", "loop_frequency_grid", "nyquist_data"]

#: Below this loop-gain modulus the argument of G is not resolved (gain margins > 10^4 ignored).
GAIN_FLOOR = 1e-4


@dataclass(frozen=True)
class NyquistData:
    """Exact frequency response of a loop gain on a grid of positive frequencies.

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies in rad/s, increasing.
    response : numpy.ndarray
        ``G(jω)`` (complex).
    """

    omega: np.ndarray
    response: np.ndarray

    def __repr__(self) -> str:
        from .._summary import compact_repr

        return compact_repr(self)

    @property
    def real(self) -> np.ndarray:
        """``Re G(jω)``."""
        return self.response.real

    @property
    def imag(self) -> np.ndarray:
        """``Im G(jω)``."""
        return self.response.imag

    @property
    def magnitude(self) -> np.ndarray:
        """``|G(jω)|``."""
        return np.abs(self.response)

    @property
    def distance_to_critical(self) -> np.ndarray:
        """``|1 + G(jω)|`` (its minimum is the vector margin)."""
        return np.abs(1.0 + self.response)


def siso(system: Any, name: str = "G") -> DelayLTI:
    """The argument as a SISO DelayLTI, or a typed error."""
    sys = as_delay_lti(system)
    if not sys.is_siso:
        raise DimensionMismatchError(f"{name} must be SISO; got shape {sys.shape}")
    return sys


def _scales(sys: DelayLTI) -> np.ndarray:
    lam = np.abs(np.linalg.eigvals(sys.A)) if sys.nstates else np.zeros(0)
    scales = np.concatenate([lam[lam > 1e-9], 1.0 / sys.tau])
    return scales if scales.size else np.ones(1)


def _extend_low(sys: DelayLTI, lo: float) -> float:
    """Lower ``lo`` by decades while ``|G|`` below it still changes and is below ``10^4`` (an
    integrator's crossover ``ω = K`` is not a scale of the realisation)."""
    for _ in range(12):
        g = np.abs(sys.frequency_response([lo, lo / 10]))
        if g[0] >= 1e4 or abs(np.log10(g[1] / g[0])) < 1e-3:
            break
        lo /= 10
    return lo


def loop_frequency_grid(G: Any, omega_min: float | None = None,
                        omega_max: float | None = None, *,
                        limits: Limits | None = None) -> np.ndarray:
    """Adapted frequency grid for a SISO loop gain (see the module docstring)."""
    sys = siso(G)
    scales = _scales(sys)
    lo = 1e-3 * float(np.min(scales)) if omega_min is None else positive(
        "omega_min", omega_min, max_abs=MAX_PHYSICAL)
    hi = 1e2 * float(np.max(scales)) if omega_max is None else positive(
        "omega_max", omega_max, max_abs=MAX_PHYSICAL)
    if not (0 < lo < hi and np.isfinite(hi)):
        raise InvalidParameterError("omega range", (lo, hi), "need 0 < omega_min < omega_max")
    if omega_min is None:
        lo = _extend_low(sys, lo)
    if omega_max is None and sys.ndelays:
        coarse = np.geomspace(lo, hi, 2000)
        big = np.flatnonzero(np.abs(sys.frequency_response(coarse)) >= GAIN_FLOOR)
        if big.size:
            hi = min(hi, 2.0 * float(coarse[big[-1]]))
    max_step = 0.5 / float(np.sum(sys.tau)) if sys.ndelays else np.inf
    check_work("omega_max" if omega_max is not None else "the loop's frequency range",
               f"{hi:.3g} rad/s", (hi - lo) / max_step + 40 * np.log10(hi / lo),
               limits_of(limits).max_grid_points, "grid points",
               "lower omega_max (the grid resolves the delays' phase)")

    def func(s: np.ndarray) -> np.ndarray:
        g = sys.evaluate(s)
        return np.vstack([g, 1.0 + g])

    def active(v: np.ndarray) -> np.ndarray:
        big = np.abs(v[0]) >= GAIN_FLOOR
        return np.vstack([big, big])

    samples = sample_path([Piece("axis", lo, hi)], func, max_step=max_step, active=active,
                          max_passes=30)
    return samples.s.imag


def nyquist_data(G: Any, omega: Any = None) -> NyquistData:
    """Nyquist data ``G(jω)`` of a SISO loop gain, exact at every frequency.

    Parameters
    ----------
    G : DelayLTI or system-like
        SISO loop gain, e.g. :func:`smithpred.loop_gain`.
    omega : array_like, optional
        Frequencies (rad/s, > 0); by default :func:`loop_frequency_grid`.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> data = sp.nyquist_data(2.0 * sp.delay(0.1) * sp.tf([1], [1, 0]), omega=[2.0])
    >>> bool(np.isclose(data.response[0], -1j * np.exp(-0.2j)))
    True
    """
    sys = siso(G)
    if omega is None:
        w = loop_frequency_grid(sys)
    else:
        w = grid("omega", omega)
    w.setflags(write=False)
    g = sys.frequency_response(w)
    g.setflags(write=False)
    return NyquistData(w, g)
