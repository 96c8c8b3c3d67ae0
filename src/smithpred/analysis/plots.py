"""One-line plots of exact frequency responses: Bode, Nyquist (with margins), vector-margin maps.

Every function draws with matplotlib (imported on first use, so ``import smithpred`` stays light)
and returns the ``matplotlib.figure.Figure``; pass ``ax``/``axes`` to draw into existing axes.
The responses are exact (delays included); the default frequency grid is
:func:`.nyquist.loop_frequency_grid`, on which the argument of ``G`` moves by less than 0.5 rad
between neighbouring points, so the Bode phase is unwrapped safely.

The Nyquist curve of a loop gain with poles on the imaginary axis (an integrator, the internal
model's ±jω_d) runs through infinity. Where ``|G| > R`` (``R = max_magnitude``) the curve is
drawn dashed at the compressed radius ``R (2 − R/|G|)`` (so infinity lies on the circle of radius
``2R``), and each passage through infinity is closed by a dotted arc on that circle, clockwise by
π per order of the pole, as the Nyquist contour indented around the pole to the right goes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._checks import real_array
from ..errors import InvalidParameterError
from ..lti import as_delay_lti
from .margins import Margins
from .margins import margins as _margins
from .nyquist import _scales, loop_frequency_grid, siso

__all__ = ["bode_plot", "nyquist_plot", "vector_margin_map_plot"]


def _pyplot():
    import matplotlib.pyplot as plt

    return plt


def _grid(sys, omega: Any, bode: bool = False) -> np.ndarray:
    if omega is None:
        w = loop_frequency_grid(sys)
        if bode:  # three decades below the slowest scale; beyond 30/τ the delay's phase line
            w = w[w >= min(1e-3 * float(np.min(_scales(sys))), w[-1] / 10.0)]
            if sys.ndelays:
                w = w[w <= max(30.0 / float(np.min(sys.tau)), 10.0 * w[0])]
        return w
    w = real_array("omega", omega, ndim=1)
    if w.size < 2 or np.any(w <= 0):
        raise InvalidParameterError("omega", omega, "at least 2 finite frequencies > 0 (rad/s)")
    return np.sort(w)


def _margins_of(sys, margins: Any) -> Margins | None:
    if margins is None or margins is False:
        return None
    if margins is True:
        return _margins(sys)
    if isinstance(margins, Margins):
        return margins
    raise InvalidParameterError("margins", margins, "None, True or a Margins result")


def bode_plot(sys: Any, omega: Any = None, *, margins: Any = None, axes: Any = None,
              label: str | None = None):
    """Bode plot (magnitude in dB, phase in degrees) of a system with exact delays.

    Parameters
    ----------
    sys : DelayLTI or system-like
        E.g. a loop gain :func:`smithpred.loop_gain`; a MIMO system gets a (magnitude, phase)
        pair of rows per output and a column per input, each entry on its own grid.
    omega : array_like, optional
        Frequencies (rad/s, > 0); by default :func:`.nyquist.loop_frequency_grid`.
    margins : bool or Margins, optional
        ``True`` computes :func:`smithpred.margins` of ``sys`` and marks the gain margins, the
        phase margin and the vector-margin frequency; a ``Margins`` is drawn as given.
    axes : pair of matplotlib Axes, optional
        (magnitude, phase) axes to draw into; a new figure otherwise.
    label : str, optional
        Legend label of the curve.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import smithpred as sp
    >>> fig = sp.bode_plot(2.0 * sp.delay(0.3) * sp.tf([1], [1, 0]), margins=True)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['magnitude [dB]', 'phase [deg]']
    """
    full = as_delay_lti(sys)
    if not full.is_siso:
        if margins not in (None, False) or axes is not None:
            raise InvalidParameterError("margins/axes", (margins, axes),
                                        "only for SISO systems (plot G[i, j] for one entry)")
        return _bode_mimo(full, omega, label)
    g = siso(full, "sys")
    w, mag_db, phase = _bode_data(g, omega)
    plt = _pyplot()
    if axes is None:
        fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.5))
    else:
        ax_m, ax_p = axes
        fig = ax_m.figure
    ax_m.semilogx(w, mag_db, label=label)
    ax_p.semilogx(w, phase, label=label)
    ax_m.set_ylabel("magnitude [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [rad/s]")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    m = _margins_of(g, margins)
    if m is not None:
        _bode_margins(ax_m, ax_p, g, m, phase, w)
    if label is not None or m is not None:
        ax_m.legend(loc="best", fontsize="small")
    return fig


def _bode_data(g, omega: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    w = _grid(g, omega, bode=True)
    resp = g.frequency_response(w)
    with np.errstate(divide="ignore"):
        mag_db = 20.0 * np.log10(np.abs(resp))
    phase = np.degrees(np.unwrap(np.angle(resp)))
    phase -= 360.0 * np.ceil(phase[0] / 360.0) if phase[0] > 0 else 0.0  # start in (−360°, 0°]
    return w, mag_db, phase


def _bode_mimo(sys, omega: Any, label: str | None):
    """One (magnitude, phase) pair of rows per output, one column per input."""
    ny, nu = sys.shape
    ins = sys.input_names or tuple(f"u{j}" for j in range(nu))
    outs = sys.output_names or tuple(f"y{i}" for i in range(ny))
    plt = _pyplot()
    fig, axs = plt.subplots(2 * ny, nu, sharex=True, squeeze=False,
                            figsize=(3.6 * nu + 1.5, 2.2 * 2 * ny + 0.8))
    for i in range(ny):
        for j in range(nu):
            w, mag_db, phase = _bode_data(sys[i, j], omega)
            ax_m, ax_p = axs[2 * i, j], axs[2 * i + 1, j]
            ax_m.semilogx(w, mag_db, label=label)
            ax_p.semilogx(w, phase, label=label)
            for ax in (ax_m, ax_p):
                ax.grid(True, which="both", alpha=0.3)
            if i == 0:
                ax_m.set_title(f"from {ins[j]}")
            if j == 0:
                ax_m.set_ylabel(f"{outs[i]}: |·| [dB]")
                ax_p.set_ylabel(f"{outs[i]}: phase [deg]")
    for ax in axs[-1]:
        ax.set_xlabel("frequency [rad/s]")
    fig.tight_layout()
    return fig


def _bode_margins(ax_m, ax_p, g, m: Margins, phase: np.ndarray, w: np.ndarray) -> None:
    ax_m.axhline(0.0, color="0.4", lw=0.8, ls=":")
    for which, color in (("upper", "C3"), ("lower", "C4")):
        k = getattr(m, f"gain_margin_{which}")
        if k is None:
            continue
        wp = getattr(m, f"gain_margin_{which}_frequency")
        db = -20.0 * np.log10(k)
        ax_m.vlines(wp, db, 0.0, color=color, lw=1.5,
                    label=f"GM {which} {k:.3g} ({20 * np.log10(k):.3g} dB) at {wp:.3g} rad/s")
        ax_m.plot([wp], [db], "o", color=color, ms=4)
    if m.phase_margin_deg is not None:
        wc = m.crossover_frequency
        ph = float(np.interp(wc, w, phase))
        critical = ph - m.phase_margin_deg            # the −180° (mod 360°) line at ω_c
        ax_p.axhline(critical, color="0.4", lw=0.8, ls=":")
        ax_p.vlines(wc, critical, ph, color="C2", lw=1.5)
        ax_p.plot([wc], [ph], "o", color="C2", ms=4)
        ax_m.plot([wc], [0.0], "o", color="C2", ms=4,
                  label=f"PM {m.phase_margin_deg:.3g}° at {wc:.3g} rad/s, "
                        f"DM {m.delay_margin_s:.3g} s")
    ax_m.axvline(m.vector_margin_frequency, color="C1", lw=0.8, ls="--",
                 label=f"VM {m.vector_margin:.3g} at {m.vector_margin_frequency:.3g} rad/s")
    ax_p.axvline(m.vector_margin_frequency, color="C1", lw=0.8, ls="--")


def _compress(resp: np.ndarray, R: float) -> tuple[np.ndarray, np.ndarray]:
    """Points with ``|G| > R`` moved to the radius ``R (2 − R/|G|)``; mask of those points."""
    mag = np.abs(resp)
    big = mag > R
    out = resp.copy()
    with np.errstate(invalid="ignore", divide="ignore"):
        out[big] = resp[big] / mag[big] * R * (2.0 - R / mag[big])
    out[~np.isfinite(mag)] = np.nan
    return out, big


def _segments(values: np.ndarray, mask: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges ``[i, j]`` (inclusive, overlapping by one point) of runs where mask holds."""
    runs, i, n = [], 0, mask.size
    while i < n:
        if not mask[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and mask[j + 1]:
            j += 1
        runs.append((max(i - 1, 0), min(j + 1, n - 1)))
        i = j + 1
    return runs


def _arc(ax, a0: float, a1: float, radius: float, color) -> None:
    """Dotted arc on the circle at infinity from angle a0 clockwise to a1."""
    sweep = (a0 - a1) % (2.0 * np.pi)
    if sweep < 1e-3:
        sweep = 2.0 * np.pi if abs(a0 - a1) > 1e-3 else 0.0
    t = a0 - np.linspace(0.0, sweep, 60)
    ax.plot(radius * np.cos(t), radius * np.sin(t), ":", color=color, lw=1.0)


def _through_infinity(resp: np.ndarray, R: float) -> list[tuple[int, int]]:
    """Neighbouring points outside ``R`` whose argument jumps by more than π/2: the curve
    passes through infinity between them (a pole on the axis)."""
    big = np.abs(resp) > R
    jump = np.abs(np.angle(resp[1:] / resp[:-1])) > np.pi / 2
    idx = np.flatnonzero(big[:-1] & big[1:] & jump)
    return [(int(i), int(i) + 1) for i in idx]


def nyquist_plot(L: Any, omega: Any = None, *, margins: Any = None, max_magnitude: float = 2.5,
                 markers: Any = None, ax: Any = None, label: str | None = None):
    """Nyquist plot of a SISO loop gain with exact delays, its margins and the circles.

    Positive frequencies are drawn solid (negative ones, the mirror image, thin); arrows show the
    direction of increasing ω and dots mark frequencies (one per decade by default). The unit
    circle, the critical point −1 and, with ``margins``, the vector-margin circle
    ``|1 + G| = VM`` and the gain/phase-crossover points are labelled. Branches through infinity
    are drawn compressed (see the module docstring).

    Parameters
    ----------
    L : DelayLTI or system-like
        SISO loop gain (e.g. :func:`smithpred.loop_gain`).
    omega : array_like, optional
        Frequencies (rad/s, > 0); by default :func:`.nyquist.loop_frequency_grid`.
    margins : bool or Margins, optional
        ``True`` computes :func:`smithpred.margins` of ``L``.
    max_magnitude : float
        ``R``: the curve is exact inside ``|G| <= R`` and compressed outside.
    markers : array_like, optional
        Frequencies (rad/s) to mark; default: the decades in the grid's range.
    ax : matplotlib Axes, optional
    label : str, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import smithpred as sp
    >>> fig = sp.nyquist_plot(20 * sp.delay(0.05) * sp.tf([1], [1, 0]), margins=True)
    >>> fig.axes[0].get_xlabel()
    'Re G(jω)'
    """
    g = siso(L, "L")
    R = float(max_magnitude)
    if not np.isfinite(R) or R <= 1.0:
        raise InvalidParameterError("max_magnitude", max_magnitude, "must be finite and > 1")
    w = _grid(g, omega)
    resp = g.frequency_response(w)
    shown, big = _compress(resp, R)
    plt = _pyplot()
    created = ax is None
    if created:
        fig, ax = plt.subplots(figsize=(9.5, 6.0))
    else:
        fig = ax.figure
    breaks = _through_infinity(resp, R)
    pieces, start = [], 0
    for i, j in breaks:
        pieces.append((start, i))
        start = j
    pieces.append((start, w.size - 1))
    (line,) = ax.plot([], [], "-", lw=1.6, label=label or "G(jω), ω > 0")
    color = line.get_color()
    for a, b in pieces:
        seg = slice(a, b + 1)
        inner = np.where(big[seg], np.nan, shown[seg])
        ax.plot(inner.real, inner.imag, "-", color=color, lw=1.6)
        ax.plot(shown[seg].real, -shown[seg].imag, "-", color=color, lw=0.6, alpha=0.6)
        for p, q in _segments(shown[seg], big[seg]):
            part = shown[seg][p:q + 1]
            ax.plot(part.real, part.imag, "--", color=color, lw=1.2)
            ax.plot(part.real, -part.imag, "--", color=color, lw=0.6, alpha=0.6)
    for i, j in breaks:
        a0, a1 = np.angle(resp[i]), np.angle(resp[j])
        _arc(ax, a0, a1, 2.0 * R, color)
        _arc(ax, -a1, -a0, 2.0 * R, color)
    if big.any():
        ax.plot([], [], "--", color=color, lw=1.2,
                label=f"|G| > {R:g}, compressed (∞ at radius {2 * R:g})")
    if np.abs(resp[0]) > R and np.isinf(g.evaluate(0.0)):   # integrators: the arc 0- to 0+
        _arc(ax, -np.angle(resp[0]), np.angle(resp[0]), 2.0 * R, color)
    _arrows(ax, w, shown, big, color)
    _markers(ax, g, w, markers, R, color)
    _circles(ax, R)
    m = _margins_of(g, margins)
    if m is not None:
        _nyquist_margins(ax, g, m)
    ax.set_xlabel("Re G(jω)")
    ax.set_ylabel("Im G(jω)")
    ax.set_aspect("equal", adjustable="box")
    lim = 2.05 * R if big.any() else 1.1 * max(1.0, float(np.nanmax(np.abs(shown))))
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small")
    if created:
        fig.tight_layout()
    return fig


def _arrows(ax, w, shown, big, color) -> None:
    """Arrows in the direction of increasing ω at a few points of the exact part."""
    ok = np.flatnonzero(~big[:-1] & ~big[1:] & np.isfinite(shown[:-1]) & np.isfinite(shown[1:]))
    if ok.size == 0:
        return
    length = np.abs(np.diff(shown))
    arc = np.concatenate([[0.0], np.cumsum(np.where(np.isfinite(length), length, 0.0))])
    targets = np.linspace(arc[ok[0]], arc[ok[-1]], 6)[1:-1]
    for t in targets:
        i = ok[np.argmin(np.abs(arc[ok] - t))]
        a, b = shown[i], shown[i + 1]
        if abs(b - a) == 0:
            continue
        ax.annotate("", xy=(b.real, b.imag), xytext=(a.real, a.imag),
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=1.2, mutation_scale=14))


def _markers(ax, g, w, markers, R, color) -> None:
    if markers is None:
        lo, hi = np.ceil(np.log10(w[0])), np.floor(np.log10(w[-1]))
        freqs = 10.0 ** np.arange(lo, hi + 1)
    else:
        freqs = np.atleast_1d(np.asarray(markers, dtype=float))
    if freqs.size == 0:
        return
    vals = g.frequency_response(freqs)
    keep = (np.abs(vals) <= R) & (np.abs(vals) >= 0.1)   # legible: not in the final spiral
    ax.plot(vals[keep].real, vals[keep].imag, "o", color=color, ms=3.5)
    for f, v in zip(freqs[keep], vals[keep], strict=True):
        ax.annotate(f"{f:g} rad/s", (v.real, v.imag), textcoords="offset points", xytext=(4, 4),
                    fontsize="x-small", color=color)


def _circles(ax, R: float) -> None:
    t = np.linspace(0.0, 2.0 * np.pi, 361)
    ax.plot(np.cos(t), np.sin(t), ":", color="0.45", lw=0.9, label="unit circle |G| = 1")
    ax.plot([-1.0], [0.0], "+", color="C3", ms=10, mew=2, label="critical point −1")


def _nyquist_margins(ax, g, m: Margins) -> None:
    t = np.linspace(0.0, 2.0 * np.pi, 361)
    vm = m.vector_margin
    ax.plot(-1.0 + vm * np.cos(t), vm * np.sin(t), "--", color="C1", lw=1.0,
            label=f"|1 + G| = VM = {vm:.3g} (at {m.vector_margin_frequency:.3g} rad/s)")
    p = complex(g.evaluate(1j * m.vector_margin_frequency))
    ax.plot([-1.0, p.real], [0.0, p.imag], "-", color="C1", lw=0.8)
    if m.crossover_frequency is not None:
        c = complex(g.evaluate(1j * m.crossover_frequency))
        ax.plot([c.real], [c.imag], "s", color="C2", ms=5,
                label=f"PM {m.phase_margin_deg:.3g}° at {m.crossover_frequency:.3g} rad/s")
    for which in ("upper", "lower"):
        k = getattr(m, f"gain_margin_{which}")
        if k is not None:
            ax.plot([-1.0 / k], [0.0], "D", color="C3" if which == "upper" else "C4", ms=5,
                    label=f"GM {which} {k:.3g} at "
                          f"{getattr(m, f'gain_margin_{which}_frequency'):.3g} rad/s")


def vector_margin_map_plot(vm_map: Any, ax: Any = None, nominal: Any = None):
    """The vector-margin map of Fig. 3.7: VM over true (K, Td), the unstable region blank, the
    exact stability boundary drawn.

    Parameters
    ----------
    vm_map : VectorMarginMap
    ax : matplotlib Axes, optional
    nominal : (K, Td), optional
        The model's gain and delay, marked with a cross.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.5, 5.0))
    else:
        fig = ax.figure
    td, k = np.asarray(vm_map.Td), np.asarray(vm_map.K)
    data = vm_map.vm_where_stable
    if td.size > 1 and k.size > 1:
        mesh = ax.pcolormesh(td, k, data, shading="nearest", cmap="viridis", vmin=0.0,
                             vmax=max(1e-12, float(np.nanmax(data)) if np.isfinite(data).any()
                                      else 1.0))
        fig.colorbar(mesh, ax=ax, label="vector margin min |1 + L(jω)|")
        if vm_map.stable.any() and not vm_map.stable.all():
            ax.contour(td, k, vm_map.stable.astype(float), levels=[0.5], colors="C3",
                       linewidths=1.5)
            ax.plot([], [], color="C3", label="stability boundary (exact)")
    else:
        sc = ax.scatter(np.tile(td, k.size), np.repeat(k, td.size), c=data.ravel(),
                        cmap="viridis", vmin=0.0)
        fig.colorbar(sc, ax=ax, label="vector margin min |1 + L(jω)|")
    if nominal is not None:
        ax.plot([nominal[1]], [nominal[0]], "x", color="m", ms=9, mew=2, label="model (K̂, T̂d)")
    ax.set_xlabel("true delay Td [s]")
    ax.set_ylabel("true gain K")
    ax.set_title(f"vector margin; {int(vm_map.stable.sum())}/{vm_map.stable.size} points stable")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize="small")
    return fig
