"""Gain, phase, delay and vector margins of SISO loops with delays (thesis 3.3,
``docs/math/margins.md``).

For the loop gain ``G = P·Cv`` (3.3):

- gain crossovers ``|G(jω_c)| = 1``: the phase margin at each is ``PM = arg(−G(jω_c))`` in
  ``(−π, π]``, taken from the exact complex value (no unwrapping);
- delay margin: an extra delay ``Δ`` puts a closed-loop root on the imaginary axis exactly when
  ``e^(−jωΔ) G(jω) = −1``, i.e. at a gain crossover with ``ω_c Δ ≡ PM (mod 2π)``. So
  ``DM = min_c (PM_c mod 2π)/ω_c`` (3.3's ``DM = PM/ω_c`` for a single crossover with
  ``PM > 0``); a crossover with ``PM ≤ 0`` contributes ``(PM + 2π)/ω_c``. ``inf`` when there is
  no crossover. Meaningful as a margin only when the loop is stable (``Margins.stable``);
- phase crossovers ``Im G(jω_p) = 0`` with ``Re G < 0``: the loop gain may be multiplied by
  ``k = 1/|G(jω_p)|`` before ``−1`` is reached there. Conditionally stable loops (the type-2
  design 2.3.2 has a phase crossover near 0.7 rad/s where ``|G| > 1``) have a gain interval:
  ``gain_margin_lower`` is the largest such ``k < 1`` and ``gain_margin_upper`` the smallest
  ``k > 1`` (None where there is none);
- vector margin ``VM = min_ω |1 + G(jω)|`` (3.4), ``= 1/M_s``.

Crossovers are bracketed on :func:`.nyquist.loop_frequency_grid` and refined on ``log|G(jω)|``
and ``Im G(jω)`` (all brackets at once, Illinois regula falsi); the VM by bounded minimisation
around the grid minimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..lti import feedback
from .nyquist import loop_frequency_grid, siso
from .stability import is_stable

__all__ = ["GainCrossover", "Margins", "PhaseCrossover", "margins", "margins_of_response"]


@dataclass(frozen=True)
class GainCrossover:
    """A gain crossover ``|G(jω)| = 1`` with its phase margin and delay margin."""

    frequency: float
    phase_margin_deg: float
    delay_margin_s: float


@dataclass(frozen=True)
class PhaseCrossover:
    """A phase crossover (``G(jω)`` real and negative) and the gain factor ``1/|G|`` there."""

    frequency: float
    gain_factor: float


@dataclass(frozen=True)
class Margins:
    """Stability margins of a SISO loop gain (see the module docstring for the definitions).

    Attributes
    ----------
    gain_margin_lower, gain_margin_upper : float or None
        Largest phase-crossover gain factor below 1 and smallest above 1.
    gain_margin_lower_frequency, gain_margin_upper_frequency : float or None
        Their frequencies (rad/s).
    phase_margin_deg : float or None
        The phase margin (degrees, in (−180, 180]) of the gain crossover closest to ``−1``, i.e.
        with the smallest ``|PM|``; every crossover's is in ``crossovers``.
    crossover_frequency : float or None
        Its gain crossover frequency (rad/s).
    crossovers : tuple of GainCrossover
        Every gain crossover found, by increasing frequency.
    phase_crossovers : tuple of PhaseCrossover
        Every phase crossover found, by increasing frequency.
    delay_margin_s : float
        ``min_c (PM_c mod 2π)/ω_c`` in seconds; ``inf`` without crossover.
    vector_margin : float
        ``min_ω |1 + G(jω)|``.
    vector_margin_frequency : float
        Where it is attained (rad/s).
    stable : bool
        Exact stability of the unity-feedback loop ``G/(1 + G)`` (:func:`is_stable`).
    """

    gain_margin_lower: float | None
    gain_margin_lower_frequency: float | None
    gain_margin_upper: float | None
    gain_margin_upper_frequency: float | None
    phase_margin_deg: float | None
    crossover_frequency: float | None
    crossovers: tuple[GainCrossover, ...]
    phase_crossovers: tuple[PhaseCrossover, ...]
    delay_margin_s: float
    vector_margin: float
    vector_margin_frequency: float
    stable: bool

    def _gm(self, which: str) -> str:
        k = getattr(self, f"gain_margin_{which}")
        if k is None:
            return "none"
        w = getattr(self, f"gain_margin_{which}_frequency")
        return f"{k:.4g} ({20 * math.log10(k):.3g} dB) at {w:.4g} rad/s"

    def _pm(self) -> str:
        if self.phase_margin_deg is None:
            return "none (no gain crossover)"
        return f"{self.phase_margin_deg:.4g} deg at {self.crossover_frequency:.4g} rad/s"

    def __repr__(self) -> str:
        return (f"Margins(stable={self.stable}, GM lower {self._gm('lower')}, GM upper "
                f"{self._gm('upper')}, PM {self._pm()}, DM {self.delay_margin_s:.4g} s, VM "
                f"{self.vector_margin:.4g} at {self.vector_margin_frequency:.4g} rad/s; "
                f"{_count(len(self.crossovers), 'gain crossover')}, "
                f"{_count(len(self.phase_crossovers), 'phase crossover')})")

    def __str__(self) -> str:
        """An ``allmargin``-style summary; every crossover is in the attributes."""
        rows = [
            ("stable (exact)", str(self.stable)),
            ("gain margin, lower", self._gm("lower")),
            ("gain margin, upper", self._gm("upper")),
            ("phase margin", self._pm()),
            ("delay margin", f"{self.delay_margin_s:.4g} s"),
            ("vector margin", f"{self.vector_margin:.4g} at {self.vector_margin_frequency:.4g} "
                              "rad/s"),
        ]
        lines = ["Margins"] + [f"  {k:<20}{v}" for k, v in rows]
        lines.append(f"  ({_count(len(self.crossovers), 'gain crossover')} in .crossovers, "
                     f"{_count(len(self.phase_crossovers), 'phase crossover')} in "
                     ".phase_crossovers)")
        return "\n".join(lines)


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _brackets(values: np.ndarray) -> np.ndarray:
    """Intervals where the sign bit changes (an exact zero at a grid point counts once)."""
    finite = np.isfinite(values[:-1]) & np.isfinite(values[1:])
    neg = np.signbit(values)
    return np.flatnonzero(finite & (neg[:-1] != neg[1:]))


def _illinois(f, a: np.ndarray, b: np.ndarray, iterations: int = 100) -> np.ndarray:
    """Roots of ``f`` in the brackets ``[a_k, b_k]`` (sign change), all at once: the Illinois
    variant of regula falsi, to a relative width of ``4·eps`` (superlinear, never leaves the
    bracket)."""
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    if a.size == 0:
        return a
    fa, fb = f(a), f(b)
    for _ in range(iterations):
        active = np.abs(b - a) > 4 * np.finfo(float).eps * np.abs(b)
        if not active.any():
            break
        with np.errstate(invalid="ignore", divide="ignore"):
            c = b - fb * (b - a) / (fb - fa)
        bad = ~np.isfinite(c) | (c <= np.minimum(a, b)) | (c >= np.maximum(a, b))
        c = np.where(bad, 0.5 * (a + b), c)
        c = np.where(active, c, b)
        fc = f(c)
        flip = fc * fb < 0
        a, fa = np.where(flip, b, a), np.where(flip, fb, 0.5 * fa)
        b, fb = c, fc
        done = fc == 0
        a, fa = np.where(done, c, a), np.where(done, fc, fa)
    return b


def margins(G: Any, omega_min: float | None = None, omega_max: float | None = None) -> Margins:
    """Gain, phase, delay and vector margins of a SISO loop gain with delays.

    Parameters
    ----------
    G : DelayLTI or system-like
        SISO loop gain (for a two-degree-of-freedom controller, the plant times its feedback
        path, :func:`smithpred.loop_gain`).
    omega_min, omega_max : float, optional
        Search range (rad/s); by default from the system's own scales.

    Returns
    -------
    Margins

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> m = sp.margins(2.0 * sp.delay(0.3) * sp.tf([1], [1, 0]))   # K e^(-Ls)/s
    >>> round(m.crossover_frequency, 9), round(m.phase_margin_deg, 6)   # K, 90° - K L 180/π
    (2.0, 55.622532)
    >>> round(m.gain_margin_upper, 9) == round(np.pi / (2 * 2.0 * 0.3), 9)
    True
    """
    sys = siso(G)
    w = loop_frequency_grid(sys, omega_min, omega_max)
    return margins_of_response(sys.frequency_response, w, stable=is_stable(feedback(sys)))


def margins_of_response(response, w: np.ndarray, *, stable: bool,
                        real_at_end: bool = False) -> Margins:
    """The margins of a loop gain given by its frequency response (the machinery of
    :func:`margins`, for loop gains that are not DelayLTIs, e.g. a sampled-data loop).

    Parameters
    ----------
    response : callable
        ``response(omega_array) -> complex array``, the loop gain at those frequencies (rad/s).
    w : numpy.ndarray
        Increasing grid fine enough to bracket every crossover.
    stable : bool
        The loop's exact stability verdict (reported as ``Margins.stable``).
    real_at_end : bool
        The loop gain is real at ``w[-1]`` (the Nyquist frequency ``π/Ts`` of a sampled loop,
        ``z = −1``): a negative value there is a phase crossover, where the phase reaches
        −180° without the imaginary part changing sign (it touches zero at the end).
    """
    w = np.asarray(w, float)
    g = response(w)
    if real_at_end:
        g[-1] = complex(g[-1].real, 0.0)
    with np.errstate(divide="ignore"):
        logmag = np.log(np.abs(g))
    i = _brackets(logmag)
    wc = _illinois(lambda x: np.log(np.abs(response(x))), w[i], w[i + 1])
    pm = np.angle(-response(wc)) if wc.size else np.zeros(0)
    crossings = [GainCrossover(float(x), math.degrees(p), float(np.mod(p, 2 * np.pi) / x))
                 for x, p in zip(wc, pm, strict=True)]
    i = _brackets(g.imag)
    if real_at_end:
        i = i[i + 1 < w.size - 1]   # the end point is added below, not found by a bracket
    i = i[(g.real[i] < 0) | (g.real[i + 1] < 0)]
    wp = _illinois(lambda x: response(x).imag, w[i], w[i + 1])
    values = response(wp) if wp.size else np.zeros(0, dtype=complex)
    if real_at_end and g.real[-1] < 0:
        wp, values = np.append(wp, w[-1]), np.append(values, g[-1])
    keep = (values.real < 0) & (np.abs(values.imag) <= 1e-6 * np.abs(values))
    phase = [PhaseCrossover(float(x), float(1.0 / abs(v)))
             for x, v in zip(wp[keep], values[keep], strict=True)]
    below = [p for p in phase if p.gain_factor < 1]
    above = [p for p in phase if p.gain_factor > 1]
    lower = max(below, key=lambda p: p.gain_factor) if below else None
    upper = min(above, key=lambda p: p.gain_factor) if above else None
    worst = min(crossings, key=lambda c: abs(c.phase_margin_deg)) if crossings else None
    vm, wvm = _vector_margin(response, w, g)
    return Margins(
        gain_margin_lower=lower.gain_factor if lower else None,
        gain_margin_lower_frequency=lower.frequency if lower else None,
        gain_margin_upper=upper.gain_factor if upper else None,
        gain_margin_upper_frequency=upper.frequency if upper else None,
        phase_margin_deg=worst.phase_margin_deg if worst else None,
        crossover_frequency=worst.frequency if worst else None,
        crossovers=tuple(crossings),
        phase_crossovers=tuple(phase),
        delay_margin_s=min((c.delay_margin_s for c in crossings), default=math.inf),
        vector_margin=vm,
        vector_margin_frequency=wvm,
        stable=stable,
    )


def _vector_margin(response, w: np.ndarray, g: np.ndarray) -> tuple[float, float]:
    from scipy.optimize import minimize_scalar  # lazily: keeps import smithpred fast

    dist = np.abs(1.0 + g)
    i = int(np.nanargmin(dist))
    lo, hi = math.log(w[max(i - 1, 0)]), math.log(w[min(i + 1, w.size - 1)])
    if hi <= lo:
        return float(dist[i]), float(w[i])
    res = minimize_scalar(lambda x: abs(1.0 + complex(response(np.array([math.exp(x)]))[0])),
                          bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-12})
    if res.fun < dist[i]:
        return float(res.fun), float(math.exp(res.x))
    return float(dist[i]), float(w[i])
