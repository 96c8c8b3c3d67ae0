"""Identification experiments: the periodic multisine and the nonparametric frequency response.

Multisine
---------
:func:`multisine` returns ``u(t) = A·√(2/L)·Σ_k cos(k ω_f t + φ_k)`` sampled at ``t = n·Ts`` over
``duration``, with Schroeder phases ``φ_k = −π k(k − 1)/L`` (k counted from 1 over the ``L``
excited lines; they keep the crest factor near √2 rather than the √(2L) of equal phases) and
the ``seed`` rotating the whole phase pattern. The record holds an integer number ``M`` of
periods ``T = N·Ts`` (the largest ``M`` with ``2π/T ≤ ω_min``), so the fundamental is
``ω_f = 2π/T ≤ ω_min`` and the excited lines are the harmonics ``k ω_f`` in
``[ω_min, ω_max]`` — the band at the resolution ``ω_f`` (``ω_max`` below the Nyquist frequency
``π/Ts``). The lowest line lies between ``ω_min`` and ``ω_min + ω_f``: the output power of an
integrating plant is dominated by it, so ``ω_min`` sets the signal-to-noise ratio near the modes
as much as the amplitude does. Each line has amplitude ``A·√(2/L)``, so the
RMS value of ``u`` is ``A`` (``amplitude``).

Nonparametric estimate
----------------------
:func:`frequency_response_from_data` estimates ``G(jω) = Y(jω)/U(jω)`` from samples:

- periodic input (``periods = M ≥ 3``): the first period is dropped (transient); a linear
  drift ``b·t`` of ``y`` (an integrating plant with a constant torque offset) is estimated from
  the mean period-to-period increment, ``b = mean(y(t + T) − y(t))/T``, and removed; then the DFT
  of each remaining period gives ``Y_p(k)``, and on the excited lines (``|U(k)| > 10⁻⁶ max|U|``)
  ``G_k = mean_p Y_p(k)/mean_p U_p(k)``, with the standard deviation of that mean from the sample
  variance over the ``M − 1`` periods (noise on ``y``; ``u`` is taken as known), and the
  coherence ``γ² = |mean_p Y_p|²/mean_p |Y_p|²``;
- otherwise (``periods=None``): Welch averaging, ``G = S_uy/S_uu`` (the H1 estimate) with
  ``γ² = |S_uy|²/(S_uu S_yy)`` from :func:`scipy.signal.csd` and :func:`scipy.signal.welch`
  (Hann windows, 50 % overlap, linear detrend per segment), and the usual first-order standard
  deviation ``|G|·√((1 − γ²)/(2 n_d γ²))`` for ``n_d`` averaged segments; only the lines where
  the input's spectrum is within 40 dB of its peak are kept (below that, the window's leakage
  of the strong lines, not the plant, sets the ratio).

Both return a :class:`FrequencyResponseData` whose ``std`` feeds the weights of
:func:`smithpred.identify_frequency_response` (``weights = 1/std``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import positive as _positive
from ..errors import DimensionMismatchError, InvalidParameterError
from ..limits import DEFAULT_LIMITS, Limits, check_work

__all__ = ["FrequencyResponseData", "Multisine", "frequency_response_from_data", "multisine",
           "uniform_time"]


@dataclass(frozen=True, eq=False)
class Multisine:
    """A periodic multisine experiment (see the module docstring).

    Attributes
    ----------
    t : numpy.ndarray
        Sample times ``n·Ts`` from 0 (s).
    u : numpy.ndarray
        The input samples.
    omega : numpy.ndarray
        The excited frequencies ``k ω_f`` (rad/s).
    period_s : float
        The period ``T = N·Ts`` (s).
    periods : int
        Number of whole periods in the record.
    Ts : float
        Sample time (s).
    line_amplitude : float
        Amplitude of each cosine (``A·√(2/L)``).
    phases : numpy.ndarray
        The phase of each line (rad).
    """

    t: np.ndarray
    u: np.ndarray
    omega: np.ndarray
    period_s: float
    periods: int
    Ts: float
    line_amplitude: float
    phases: np.ndarray

    def __call__(self, t: Any) -> np.ndarray:
        """The continuous-time signal at the times ``t`` (s).

        Simulating with this callable (and an internal step well below ``Ts``) applies the
        multisine itself, so the sampled output holds ``P(jω)`` at the lines exactly; the
        samples ``u`` taken as linear in between (the default of :func:`smithpred.simulate`)
        would multiply each line by ``sinc²(ωTs/2)`` (3 % at 125 rad/s with Ts = 5 ms). An
        actuator that holds each sample (zero-order hold) adds ``e^(−jωTs/2)·sinc(ωTs/2)``,
        which a fit takes into its delay.
        """
        tt = np.asarray(t, dtype=float)
        arg = np.multiply.outer(tt, self.omega) + self.phases
        return self.line_amplitude * np.sum(np.cos(arg), axis=-1)


@dataclass(frozen=True, eq=False)
class FrequencyResponseData:
    """A nonparametric frequency-response estimate.

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies (rad/s), increasing.
    response : numpy.ndarray
        Complex estimates ``G(jω)``.
    std : numpy.ndarray
        Standard deviation of each complex estimate (``E|Ĝ − G|²``, square root).
    coherence : numpy.ndarray
        Squared coherence ``γ²`` in [0, 1].
    method : str
        ``"periodic"`` or ``"welch"``.
    """

    omega: np.ndarray
    response: np.ndarray
    std: np.ndarray
    coherence: np.ndarray
    method: str


def _count(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InvalidParameterError(name, value, f"must be an integer >= {minimum}")
    return int(value)


def multisine(omega_min: float, omega_max: float, duration: float, Ts: float, *,
              amplitude: float = 1.0, seed: int = 0, limits: Limits | None = None) -> Multisine:
    """A periodic Schroeder-phased multisine exciting ``[omega_min, omega_max]`` (module docstring).

    Parameters
    ----------
    omega_min, omega_max : float
        Band of the excited lines (rad/s), ``0 < omega_min < omega_max < π/Ts``; their spacing
        (the fundamental) is at most ``omega_min``.
    duration : float
        Record length (s); holds at least one period ``2π/omega_min``.
    Ts : float
        Sample time (s).
    amplitude : float
        RMS value of the signal.
    seed : int
        Rotates the Schroeder phase pattern (``numpy.random.default_rng(seed)``).
    limits : Limits, optional
        Bounds the number of samples (``max_simulation_steps``).

    Returns
    -------
    Multisine

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> ms = sp.multisine(1.0, 50.0, 20.0, 0.01)
    >>> ms.periods, round(ms.period_s, 6), round(float(np.sqrt(np.mean(ms.u**2))), 6)
    (3, 6.66, 1.0)
    >>> bool(np.allclose(ms.u[:666], ms.u[666:1332]))   # periodic
    True
    """
    ts = _positive("Ts", Ts)
    lo = _positive("omega_min", omega_min)
    hi = _positive("omega_max", omega_max)
    if hi <= lo:
        raise InvalidParameterError("omega_max", omega_max, f"must exceed omega_min = {lo:g}")
    if hi >= math.pi / ts:
        raise InvalidParameterError(
            "omega_max", omega_max,
            f"must be below the Nyquist frequency pi/Ts = {math.pi / ts:.6g}")
    dur = _positive("duration", duration)
    amp = _positive("amplitude", amplitude)
    lim = DEFAULT_LIMITS if limits is None else limits
    check_work("duration", duration, dur / ts, lim.max_simulation_steps, "samples",
               "shorten the record or increase Ts")
    periods = math.floor(dur * lo / (2 * math.pi) * (1 + 1e-12))
    if periods < 1:
        raise InvalidParameterError(
            "duration", duration, f"must hold one period 2*pi/omega_min = {2 * math.pi / lo:.6g} s"
        )
    n_per = math.floor(dur / periods / ts * (1 + 1e-12))
    T = n_per * ts
    wf = 2 * math.pi / T
    k = np.arange(math.ceil(lo / wf * (1 - 1e-12)), math.floor(hi / wf * (1 + 1e-12)) + 1)
    if k.size < 1:
        raise InvalidParameterError("omega_max", omega_max, "no harmonic lies in the band")
    L = k.size
    j = np.arange(1, L + 1)
    rng = np.random.default_rng(seed)
    phase = -np.pi * j * (j - 1) / L + rng.uniform(0, 2 * np.pi)
    n = np.arange(n_per * periods)
    t = n * ts
    u = np.zeros(n.size)
    tp = t[:n_per]
    a = amp * math.sqrt(2 / L)
    omega = k * wf
    u[:] = np.tile(a * np.sum(np.cos(np.outer(tp, omega) + phase[None, :]), axis=1), periods)
    for arr in (t, u, omega, phase):
        arr.setflags(write=False)
    return Multisine(t=t, u=u, omega=omega, period_s=T, periods=periods, Ts=ts,
                     line_amplitude=a, phases=phase)


def uniform_time(t: Any, n: int | None = None) -> tuple[np.ndarray, float]:
    """``t`` as a finite, increasing, uniformly spaced 1-D array and its spacing; typed errors.

    Raises
    ------
    InvalidParameterError
        Not 1-D, fewer than 2 points, non-finite, not increasing, or not uniform (to 10⁻⁶ of
        the spacing).
    DimensionMismatchError
        When ``n`` is given and ``len(t) != n``.
    """
    try:
        arr = np.array(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError("t", t, "must be a 1-D array of times") from exc
    if arr.ndim != 1 or arr.size < 2:
        raise InvalidParameterError("t", t, "must be a 1-D array of at least 2 times")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError("t", "array with non-finite entries", "times must be finite")
    d = np.diff(arr)
    if np.any(d <= 0):
        i = int(np.argmax(d <= 0))
        raise InvalidParameterError(
            "t", f"t[{i}] = {arr[i]!r}, t[{i + 1}] = {arr[i + 1]!r}", "times must be increasing"
        )
    dt = (arr[-1] - arr[0]) / (arr.size - 1)
    dev = float(np.max(np.abs(d - dt)))
    if dev > 1e-6 * dt:
        raise InvalidParameterError(
            "t", f"spacings from {d.min():.6g} to {d.max():.6g} s",
            "samples must be uniformly spaced (resample the record first)",
        )
    if n is not None and arr.size != n:
        raise DimensionMismatchError(f"t has {arr.size} samples but the signals have {n}")
    return arr, float(dt)


def signal(name: str, value: Any) -> np.ndarray:
    """A finite 1-D float array, else a typed error naming ``name``."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(name, value, "must be a 1-D array of real numbers") from exc
    if arr.ndim != 1:
        raise InvalidParameterError(name, f"array of shape {arr.shape}", "must be 1-D")
    if not np.all(np.isfinite(arr)):
        i = int(np.argmax(~np.isfinite(arr)))
        raise InvalidParameterError(name, f"{name}[{i}] = {arr[i]!r}", "must be finite (no NaN)")
    return arr


def _signals(t: Any, u: Any, y: Any) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
    uu, yy = signal("u", u), signal("y", y)
    if uu.size != yy.size:
        raise DimensionMismatchError(f"u has {uu.size} samples but y has {yy.size}")
    tt, dt = uniform_time(t, uu.size)
    if np.ptp(uu) == 0:
        raise InvalidParameterError("u", "a constant signal", "the input must excite the plant")
    return tt, dt, uu, yy


def frequency_response_from_data(t: Any, u: Any, y: Any, *, periods: int | None = None,
                                 segments: int = 8) -> FrequencyResponseData:
    """Nonparametric frequency response ``y/u`` with coherence (see the module docstring).

    Parameters
    ----------
    t, u, y : array_like
        Uniformly spaced times, input and output samples (same length).
    periods : int, optional
        Number of whole periods of a periodic input in the record (``Multisine.periods``),
        at least 3; ``None`` for Welch averaging.
    segments : int
        Welch only: number of segments (before the 50 % overlap), at least 2.

    Returns
    -------
    FrequencyResponseData

    Raises
    ------
    InvalidParameterError
        Bad times or signals (NaN, non-uniform), a constant input, fewer than 3 periods, a
        record that is not a whole number of periods, or a periodic input without excited lines.
    DimensionMismatchError
        Mismatched lengths.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> ms = sp.multisine(1.0, 20.0, 40.0, 0.01)
    >>> G = sp.tf([2.0], [1.0, 2.0])
    >>> y = sp.simulate(G, ms.t, ms.u).y
    >>> frd = sp.frequency_response_from_data(ms.t, ms.u, y, periods=ms.periods)
    >>> err = np.abs(frd.response - G.frequency_response(frd.omega))
    >>> bool(np.max(err) < 1e-3), frd.method
    (True, 'periodic')
    """
    tt, dt, uu, yy = _signals(t, u, y)
    if periods is None:
        return _welch(dt, uu, yy, _count("segments", segments, 2))
    m = _count("periods", periods, 3)
    if uu.size % m:
        raise InvalidParameterError(
            "periods", periods, f"the record of {uu.size} samples is not a whole number of periods"
        )
    n = uu.size // m
    T = n * dt
    Yr = yy.reshape(m, n)
    b = float(np.mean(Yr[2:] - Yr[1:-1])) / T
    yd = (yy - b * (tt - tt[0])).reshape(m, n)[1:]
    Ur = uu.reshape(m, n)[1:]
    U = np.fft.rfft(Ur, axis=1)
    Y = np.fft.rfft(yd, axis=1)
    Um = U.mean(axis=0)
    mag = np.abs(Um)
    lines = np.flatnonzero(mag > 1e-6 * mag.max())
    lines = lines[lines > 0]
    if lines.size == 0:
        raise InvalidParameterError("u", "no excited line", "the input must excite the plant")
    Ym = Y[:, lines].mean(axis=0)
    G = Ym / Um[lines]
    var_mean = np.sum(np.abs(Y[:, lines] - Ym) ** 2, axis=0) / ((m - 1) * (m - 2))
    std = np.sqrt(var_mean) / mag[lines]
    power = np.mean(np.abs(Y[:, lines]) ** 2, axis=0)
    coh = np.where(power > 0, np.abs(Ym) ** 2 / np.where(power > 0, power, 1.0), 0.0)
    omega = 2 * np.pi * lines / T
    return _frd(omega, G, std, np.clip(coh, 0.0, 1.0), "periodic")


def _welch(dt: float, u: np.ndarray, y: np.ndarray, segments: int) -> FrequencyResponseData:
    from scipy.signal import csd, welch

    nper = u.size // segments
    if nper < 8:
        raise InvalidParameterError("segments", segments, f"too many for {u.size} samples")
    fs = 1.0 / dt
    kw = {"fs": fs, "nperseg": nper, "detrend": "linear", "window": "hann"}
    f, Suu = welch(u, **kw)
    _, Syy = welch(y, **kw)
    _, Suy = csd(u, y, **kw)
    keep = (f > 0) & (Suu >= 1e-4 * Suu.max())
    G = Suy[keep] / Suu[keep]
    coh = np.abs(Suy[keep]) ** 2 / (Suu[keep] * np.where(Syy[keep] > 0, Syy[keep], np.inf))
    coh = np.clip(np.nan_to_num(coh), 0.0, 1.0)
    n_d = max(1, 2 * segments - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        std = np.abs(G) * np.sqrt((1 - coh) / (2 * n_d * coh))
    std = np.where(np.isfinite(std), std, np.inf)
    return _frd(2 * np.pi * f[keep], G, std, coh, "welch")


def _frd(omega, G, std, coh, method: str) -> FrequencyResponseData:
    for arr in (omega, G, std, coh):
        arr.setflags(write=False)
    return FrequencyResponseData(omega=omega, response=G, std=std, coherence=coh, method=method)
