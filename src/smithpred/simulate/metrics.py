"""Step-response metrics (like MATLAB's ``stepinfo``) and integral error criteria.

Samples are joined by straight lines: crossing times are interpolated between samples (never
snapped to the grid), the peak is refined by the parabola through the three samples around it,
and :func:`iae`, :func:`ise`, :func:`itae` are the exact integrals of the piecewise-linear error.
The thesis quotes 2 % settling times (§3.2.1), the default band.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import real_array, real_number
from ..errors import DimensionMismatchError, InvalidParameterError

__all__ = ["StepInfo", "step_info", "iae", "ise", "itae"]


@dataclass(frozen=True)
class StepInfo:
    """Characteristics of a step response (times in seconds).

    Attributes
    ----------
    settling_time : float
        Time after which ``|y - steady_state|`` stays within ``settling_band·|Δ|``,
        ``Δ = steady_state - y(0)``.
    rise_time : float
        Time from 10 % to 90 % of ``Δ`` (first crossings).
    overshoot_pct : float
        ``100·max(0, max(sign(Δ)(y - steady_state)))/|Δ|``.
    peak : float
        Largest ``|y|``.
    peak_time : float
        Time of the peak.
    steady_state : float
        The final value used (the last sample unless given).
    """

    settling_time: float
    rise_time: float
    overshoot_pct: float
    peak: float
    peak_time: float
    steady_state: float

    def __repr__(self) -> str:
        from .._summary import compact_repr

        return compact_repr(self)


def _signal(t: Any, y: Any, name: str = "y") -> tuple[np.ndarray, np.ndarray]:
    tt = real_array("t", t, what="a 1-D array of times")
    yy = real_array(name, y, what="a real array (the signal)")
    if tt.ndim != 1 or tt.size < 2:
        raise InvalidParameterError("t", t, "must be a 1-D array of at least 2 times")
    if yy.shape != tt.shape:
        raise DimensionMismatchError(f"{name} has shape {yy.shape}; t has shape {tt.shape}")
    if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(yy))):
        raise InvalidParameterError(name, "arrays with non-finite entries", "must be finite")
    if np.any(np.diff(tt) <= 0):
        raise InvalidParameterError("t", t, "must be strictly increasing")
    return tt, yy


def _first_crossing(t: np.ndarray, y: np.ndarray, level: float, sign: float) -> float:
    """First time ``sign·(y - level)`` reaches 0, linearly interpolated; nan if never."""
    e = sign * (y - level)
    idx = np.flatnonzero(e >= 0)
    if idx.size == 0:
        return float("nan")
    k = int(idx[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * (-e[k - 1]) / (e[k] - e[k - 1]))


def _refined_max(t: np.ndarray, a: np.ndarray) -> tuple[float, float]:
    """Largest value of ``a`` and its time, refined by the parabola through the neighbours."""
    k = int(np.argmax(a))
    if k == 0 or k == a.size - 1:
        return float(a[k]), float(t[k])
    t0, t1, t2 = t[k - 1:k + 2]
    y0, y1, y2 = a[k - 1:k + 2]
    coef = np.polyfit([t0 - t1, 0.0, t2 - t1], [y0, y1, y2], 2)
    if coef[0] >= 0:
        return float(a[k]), float(t[k])
    dt = -coef[1] / (2 * coef[0])
    return float(np.polyval(coef, dt)), float(t1 + dt)


def step_info(t: Any, y: Any, settling_band: float = 0.02,
              steady_state: float | None = None) -> StepInfo:
    """Settling time, rise time, overshoot and peak of a sampled step response.

    Parameters
    ----------
    t, y : array_like
        Increasing times and the response (1-D, same length).
    settling_band : float
        Relative band of the settling time, in (0, 1); 0.02 is the thesis's 2 % criterion.
    steady_state : float, optional
        Final value; the last sample by default.

    Returns
    -------
    StepInfo

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> t = np.linspace(0, 10, 1001)
    >>> info = sp.step_info(t, 1 - np.exp(-t), steady_state=1.0)
    >>> round(info.settling_time, 4), round(info.rise_time, 4)   # -ln 0.02, ln 9
    (3.912, 2.1972)
    """
    tt, yy = _signal(t, y)
    band = real_number("settling_band", settling_band)
    if not 0 < band < 1:
        raise InvalidParameterError("settling_band", settling_band, "must lie in (0, 1)")
    final = float(yy[-1]) if steady_state is None else real_number("steady_state", steady_state)
    if not np.isfinite(final):
        raise InvalidParameterError("steady_state", steady_state, "must be finite")
    delta = final - float(yy[0])
    if delta == 0:
        raise InvalidParameterError(
            "y", "a response with y[0] == steady_state", "the step must change the output"
        )
    sign = float(np.sign(delta))
    t10 = _first_crossing(tt, yy, yy[0] + 0.1 * delta, sign)
    t90 = _first_crossing(tt, yy, yy[0] + 0.9 * delta, sign)
    # settling: last exit from the band, interpolated on |y - final| = band·|Δ|
    err = np.abs(yy - final) - band * abs(delta)
    outside = np.flatnonzero(err > 0)
    if outside.size == 0:
        settling = float(tt[0])
    elif outside[-1] == yy.size - 1:
        settling = float("nan")
    else:
        k = int(outside[-1])
        settling = float(tt[k] + (tt[k + 1] - tt[k]) * err[k] / (err[k] - err[k + 1]))
    peak, peak_time = _refined_max(tt, np.abs(yy))
    top, _ = _refined_max(tt, sign * yy)
    overshoot = 100.0 * max(0.0, top - sign * final) / abs(delta)
    return StepInfo(settling_time=settling, rise_time=t90 - t10, overshoot_pct=overshoot,
                    peak=peak, peak_time=peak_time, steady_state=final)


def _pieces(t: np.ndarray, e: np.ndarray):
    """Split the piecewise-linear ``e`` at its zero crossings: (t0, t1, e0, e1) of equal sign."""
    t0, t1, e0, e1 = t[:-1], t[1:], e[:-1], e[1:]
    cross = (e0 * e1) < 0
    tc = t0[cross] + (t1[cross] - t0[cross]) * e0[cross] / (e0[cross] - e1[cross])
    keep = ~cross
    a0 = np.concatenate([t0[keep], t0[cross], tc])
    a1 = np.concatenate([t1[keep], tc, t1[cross]])
    b0 = np.concatenate([e0[keep], e0[cross], np.zeros(tc.size)])
    b1 = np.concatenate([e1[keep], np.zeros(tc.size), e1[cross]])
    return a0, a1, b0, b1


def iae(t: Any, e: Any) -> float:
    """Integral of the absolute error ``∫ |e| dt`` (exact for piecewise-linear ``e``)."""
    tt, ee = _signal(t, e, "e")
    a0, a1, b0, b1 = _pieces(tt, ee)
    return float(np.sum((a1 - a0) * np.abs(b0 + b1) / 2))


def ise(t: Any, e: Any) -> float:
    """Integral of the squared error ``∫ e² dt`` (exact for piecewise-linear ``e``)."""
    tt, ee = _signal(t, e, "e")
    h, a, b = np.diff(tt), ee[:-1], ee[1:]
    return float(np.sum(h * (a * a + a * b + b * b) / 3))


def itae(t: Any, e: Any) -> float:
    """Integral of time times absolute error ``∫ t |e| dt`` (exact for piecewise-linear ``e``)."""
    tt, ee = _signal(t, e, "e")
    a0, a1, b0, b1 = _pieces(tt, ee)
    # ∫ t (b0 + (b1 - b0)(t - a0)/h) dt over [a0, a1], with |·| since the sign is constant
    h = a1 - a0
    val = h * (b0 * (2 * a0 + a1) + b1 * (a0 + 2 * a1)) / 6
    return float(np.sum(np.abs(val)))
