"""Closed-form frequency responses of the tuned loop and its refined margins and peaks.

For a :class:`~smithpred.SmithPredictor` ``Cv`` of (2.3) on a :class:`~smithpred.FlexibleArm`
``P`` of (2.2), every factor has a closed form at ``s = jω``:

    P(s) = K/s · R0(s) · e^(−Td s),
    Cv(s) = 1/(K̂ R̂0(s) (1 + εs)²) · C0(s)/(1 + C0(s)(1 − e^(−T̂d s))/s),

so the loop gain ``L = P·Cv`` is evaluated without building a state space (the inner block uses
``−expm1(−T̂d s)/s``, accurate at low frequency). Margins follow the definitions of
:mod:`smithpred.analysis.margins`: crossovers bracketed on a fixed logarithmic grid and refined by
regula falsi on the continuous function (all brackets at once), the vector margin and the peak
of ``|Cv·S|`` by zooming into every grid local extremum within 10 % of the grid's best (a lightly
damped mode gives several close extrema, and the best one moves between them as parameters
change). These are the optimiser's fast path; the returned design is re-checked with
:func:`smithpred.margins` and :func:`smithpred.is_stable`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.families import arm_response
from ..analysis.margins import _illinois
from ..errors import InvalidSystemError
from ..plant import FlexibleArm

__all__ = ["LoopResponse", "FastMargins", "fast_margins", "loop_response"]

#: The fixed grid of the fast path (rad/s).
GRID = np.geomspace(1e-3, 1e4, 4000)


@dataclass(frozen=True, eq=False)
class LoopResponse:
    """Closed-form ``P(jω)`` and ``Cv(jω)`` as functions of ω (arrays in, arrays out)."""

    names: tuple[str, ...]
    plant_values: np.ndarray
    model_values: np.ndarray
    c0_num: np.ndarray
    c0_den: np.ndarray
    K_hat: float
    Td_hat: float
    eps: float

    def P(self, w: np.ndarray) -> np.ndarray:
        """``P(jω)``."""
        return arm_response(self.names, self.plant_values, 1j * np.asarray(w, dtype=float))[0]

    def Cv(self, w: np.ndarray) -> np.ndarray:
        """``Cv(jω)`` of (2.3)."""
        s = 1j * np.asarray(w, dtype=float)
        r0 = arm_response(self.names, self.model_values, s)[0] * s
        c0 = np.polyval(self.c0_num, s) / np.polyval(self.c0_den, s)
        inner = -np.expm1(-self.Td_hat * s) / s
        return c0 / (1.0 + c0 * inner) / (self.K_hat * r0 * (1.0 + self.eps * s) ** 2)

    def L(self, w: np.ndarray) -> np.ndarray:
        """Loop gain ``L(jω) = P(jω) Cv(jω)``."""
        return self.P(w) * self.Cv(w)


def loop_response(plant: FlexibleArm, C0, K_hat: float, Td_hat: float, modes_hat: FlexibleArm,
                  eps: float) -> LoopResponse:
    """The closed-form loop of ``SmithPredictor(C0, K_hat, Td_hat, modes_hat, eps)`` on
    ``plant``."""
    p, q = plant.parameters(), modes_hat.parameters()
    q.update(K=1.0, Td=0.0)
    if tuple(p) != tuple(q):
        raise InvalidSystemError("modes_hat must have the plant's flexible modes")
    return LoopResponse(tuple(p), np.array([list(p.values())]), np.array([list(q.values())]),
                        np.asarray(C0.num[0][0], float), np.asarray(C0.den[0][0], float),
                        float(K_hat), float(Td_hat), float(eps))


@dataclass(frozen=True)
class FastMargins:
    """Refined margins and peaks of the closed-form loop (definitions of :func:`smithpred.margins`).

    Attributes
    ----------
    vector_margin : float
        ``min_ω |1 + L(jω)|``.
    delay_margin_s : float
        ``min_c (PM_c mod 2π)/ω_c``; inf without crossover.
    gain_margin_upper : float
        Smallest phase-crossover gain factor above 1; inf when there is none.
    noise_to_torque : float
        ``max_ω |Cv/(1 + L)|``.
    """

    vector_margin: float
    delay_margin_s: float
    gain_margin_upper: float
    noise_to_torque: float


def _local_minima(v: np.ndarray, rel: float = 0.1, most: int = 4) -> np.ndarray:
    """The (at most ``most``) smallest interior grid local minima of ``v`` within ``rel`` of the
    smallest value, and the argmin."""
    best = float(np.min(v))
    i = np.flatnonzero((v[1:-1] <= v[:-2]) & (v[1:-1] <= v[2:])) + 1
    i = i[v[i] <= best + rel * abs(best)]
    i = i[np.argsort(v[i])[:most]]
    return np.unique(np.r_[i, int(np.argmin(v))])


def _refined_min(f, w: np.ndarray, v: np.ndarray, rounds: int = 5, points: int = 33) -> float:
    """``min f`` refined around every candidate grid minimum of ``v = f(w)``: all brackets zoomed
    at once, ``rounds`` times by a factor (points − 1)/2 each (to ~1e-9 relative in ω)."""
    i = _local_minima(v)
    lo = np.log(w[np.maximum(i - 1, 0)])
    hi = np.log(w[np.minimum(i + 1, w.size - 1)])
    best = float(np.min(v))
    t = np.linspace(0.0, 1.0, points)
    for _ in range(rounds):
        x = lo[:, None] + (hi - lo)[:, None] * t[None, :]
        fx = f(np.exp(x).ravel()).reshape(x.shape)
        k = np.argmin(fx, axis=1)
        best = min(best, float(np.min(fx)))
        step = (hi - lo) / (points - 1)
        centre = x[np.arange(x.shape[0]), k]
        lo, hi = centre - step, centre + step
    return best


def _brackets(v: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.isfinite(v[:-1]) & np.isfinite(v[1:])
                          & (np.signbit(v[:-1]) != np.signbit(v[1:])))


def _roots(f, w: np.ndarray, v: np.ndarray, i: np.ndarray | None = None) -> np.ndarray:
    i = _brackets(v) if i is None else i
    return _illinois(f, w[i], w[i + 1])


def fast_margins(loop: LoopResponse, w: np.ndarray = GRID) -> FastMargins:
    """Margins and the ``|Cv S|`` peak of ``loop``, refined from the grid ``w``."""
    L = loop.L(w)
    vm = _refined_min(lambda x: np.abs(1.0 + loop.L(x)), w, np.abs(1.0 + L))
    wc = _roots(lambda x: np.log(np.abs(loop.L(x))), w, np.log(np.abs(L)))
    dm = math.inf
    if wc.size:
        pm = np.angle(-loop.L(wc))
        dm = float(np.min(np.mod(pm, 2 * np.pi) / wc))
    # phase crossovers with Re L < 0 and |L| < 1; only the largest |L| can give the smallest factor
    i = _brackets(L.imag)
    i = i[(np.minimum(L.real[i], L.real[i + 1]) < 0) & (np.minimum(np.abs(L[i]), np.abs(L[i + 1]))
                                                       < 1)]
    i = i[np.argsort(-np.abs(L[i]))[:4]]
    wp = _roots(lambda x: loop.L(x).imag, w, L.imag, i)
    gm = math.inf
    if wp.size:
        lp = loop.L(wp)
        k = 1.0 / np.abs(lp[lp.real < 0])
        k = k[k > 1]
        gm = float(np.min(k)) if k.size else math.inf
    cs = lambda x: -np.abs(loop.Cv(x) / (1.0 + loop.L(x)))  # noqa: E731
    nt = -_refined_min(cs, w, cs(w))
    return FastMargins(vm, dm, gm, nt)
