"""Values of a DelayLTI at points where its rational part has a pole (e.g. ``s = 0``).

The LFT formula ``P11 + P12 Δ (I − P22 Δ)⁻¹ P21`` needs ``(sI − A)⁻¹``, which does not exist at an
eigenvalue ``λ`` of ``A``. The system's transfer matrix may still be finite there: a pole of the
rational part can cancel in the closure (the integrator of ``20/s·e^(−0.2s)`` in unity feedback,
the moving integral ``(1 − e^(−Ts))/s``, the internal model of a Smith predictor). Each entry
``G_ij`` is analytic or has a pole at ``λ``, so its Laurent series on a small circle
``s = λ + r·e^(2πik/N)`` is sampled exactly (away from the eigenvalue) and its discrete Fourier
coefficients separate the parts:

- coefficient 0 is ``G_ij(λ) + O(r^N)`` (mean-value property) when the entry is analytic;
- a pole of order m <= 8 shows as the negative-index coefficient ``c_(−m)/r^m`` far above
  rounding (N = 32 points, so the analytic part aliases into those indices only as
  ``O(r^24)``): the entry is ``inf`` (its modulus truly diverges).

The radius starts at 1 % of the distance to the nearest other scale (another eigenvalue of ``A``,
the inverse of the largest delay) and is divided by 4 until two successive radii see no pole and
agree (to 1e-9 relative). A characteristic root near ``λ`` that is not an eigenvalue of ``A``
(a slow closed-loop pole) shows as a pole only while it lies inside the circle; an entry that
still has a pole at radius ``1e-7·(1 + |λ|)`` is ``inf``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .system import DelayLTI

__all__ = ["near_eigenvalues", "limit_values"]

#: A point closer than this (relative to ``1 + |λ|``) to an eigenvalue ``λ`` of ``A`` is a pole
#: of the rational part: the direct formula is not used there.
NEAR = 1e-9

_N = 32
_ORDERS = 8  # poles up to this order are looked for (coefficients −1..−8)
_POLE = 1e-6
_AGREE = 1e-9
_R_MIN = 1e-7


def near_eigenvalues(eig: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Boolean mask of the points within ``NEAR·(1 + |λ|)`` of some eigenvalue ``λ``."""
    near = np.zeros(pts.shape, dtype=bool)
    for lam in eig:  # one pass per eigenvalue: memory O(len(pts))
        near |= np.abs(pts - lam) <= NEAR * (1.0 + abs(lam))
    return near


def _circle(sys: DelayLTI, s0: complex, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Coefficient 0 and the pole flags of every entry on the circle of radius ``r``."""
    z = s0 + r * np.exp(2j * np.pi * np.arange(_N) / _N)
    v = sys._evaluate_direct(z)  # (N, ny, nu)
    coef = np.fft.fft(v, axis=0) / _N
    size = np.max(np.abs(v), axis=0)
    negative = np.max(np.abs(coef[_N - _ORDERS:]), axis=0)
    return coef[0], negative > _POLE * np.maximum(size, np.finfo(float).tiny)


def limit_values(sys: DelayLTI, eig: np.ndarray, s0: complex) -> np.ndarray:
    """``G(s0)`` as ``(ny, nu)``: the limit where it exists, ``inf`` where an entry diverges."""
    other = eig[np.abs(eig - s0) > NEAR * (1.0 + np.abs(eig))]
    scales = [float(np.min(np.abs(other - s0)))] if other.size else []
    if sys.ndelays:
        scales.append(1.0 / float(np.max(sys.tau)))
    r = 0.01 * min(scales) if scales else 0.01 * (1.0 + abs(s0))
    r_min = _R_MIN * (1.0 + abs(s0))
    prev_value, prev_pole = _circle(sys, s0, r)
    out = np.full(prev_value.shape, np.nan, dtype=complex)
    settled = np.zeros(prev_value.shape, dtype=bool)
    while r > r_min and not settled.all():
        r /= 4.0
        value, pole = _circle(sys, s0, r)
        agree = np.abs(value - prev_value) <= _AGREE * np.maximum(np.abs(value), 1.0)
        now = ~settled & ~pole & ~prev_pole & agree
        out[now] = value[now]
        settled |= now
        prev_value, prev_pole = value, pole
    # an entry still flagged at the smallest radius has a pole at s0 (a root near s0 that is
    # not one would have left the circle)
    out[~settled & prev_pole] = np.inf
    rest = ~settled & ~prev_pole
    out[rest] = prev_value[rest]
    return out
