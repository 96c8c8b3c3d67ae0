"""Vectorised Nyquist counts for families of loop gains sharing one indented path.

For a loop gain ``L(s)`` with ``P`` open-loop characteristic roots in the open right half plane,
the closed loop ``1/(1 + k L)`` has ``Z(k) = P + N(k)`` roots there, ``N(k)`` the clockwise
encirclements of ``−1/k`` by the Nyquist curve (the D contour indented to the right around the
open-loop imaginary-axis roots). ``N`` is counted by crossings of the ray from ``−1/k`` to the
left: each crossing of the negative real axis at ``x < 0`` contributes ``sign(dIm L/dω)`` for
every ``k > 1/|x|``. By conjugate symmetry the lower half of the contour repeats the crossings of
the upper half with the same sign; the path's start ``s = r`` on the real axis is shared by both
halves and counts once. Crossings at ``|x| < 1/k_max`` never matter, so the path may end where
``k_max |L| < 1/20``.

This turns a whole column of gains into one sort: the verdicts for every ``k`` of a grid follow
from the crossing gains ``1/|x_i|`` and their signs (the D-subdivision boundaries of the
``(k, ·)`` plane), exactly, once the crossings are located on the exact response.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..lti import DelayLTI
from .contour import sample_path, upper_path
from .stability import stability_report

__all__ = ["LoopPath", "crossing_table", "loop_path", "unstable_counts"]

#: The path ends where k_max·|L| drops below this (no crossing beyond can matter).
TAIL_GAIN = 0.05


@dataclass(frozen=True)
class LoopPath:
    """An indented Nyquist path sampled for a loop gain (upper half, from ``s = r``).

    Attributes
    ----------
    s : numpy.ndarray
        Complex points in path order.
    on_axis : numpy.ndarray
        True where the point is on the imaginary axis (not on an indentation arc).
    rhp_poles : int
        Open-loop characteristic roots in the open right half plane (``P``).
    radius : float
        Indentation radius.
    """

    s: np.ndarray
    on_axis: np.ndarray
    rhp_poles: int
    radius: float


def loop_path(open_loop: DelayLTI, k_max: float, extra_delay: float = 0.0,
              max_angle: float = 0.25) -> LoopPath:
    """Sample the indented path for ``k·e^(−sΔ)·open_loop(s)``, ``k ≤ k_max``, ``Δ ≤ extra_delay``.

    The argument of ``open_loop`` moves by less than ``max_angle`` between neighbouring points
    wherever ``k_max |L| ≥ 1/20``, and axis steps are at most ``max_angle/extra_delay``, so the
    argument of every member moves by less than ``2·max_angle`` there.
    """
    report = stability_report(open_loop)
    radius = report.radius
    indent = sorted({abs(r.imag) for r in report.axis_poles + report.hidden_axis_roots
                     if abs(r.imag) > 2 * radius})
    lam = np.abs(np.linalg.eigvals(open_loop.A)) if open_loop.nstates else np.zeros(1)
    hi = 100.0 * max(float(np.max(lam, initial=1.0)), *(1.0 / open_loop.tau), 1.0)
    probe = np.geomspace(radius * 10, hi, 4000)
    big = np.flatnonzero(k_max * np.abs(open_loop.frequency_response(probe)) >= TAIL_GAIN)
    omega_max = 2.0 * float(probe[big[-1]]) if big.size else 10.0 * radius
    max_step = max_angle / extra_delay if extra_delay > 0 else np.inf
    if open_loop.ndelays:
        max_step = min(max_step, max_angle / float(np.sum(open_loop.tau)))
    pieces = upper_path(radius, omega_max, indent)

    def active(v: np.ndarray) -> np.ndarray:
        return k_max * np.abs(v) >= TAIL_GAIN

    samples = sample_path(pieces, open_loop.evaluate, max_angle=max_angle, max_step=max_step,
                          active=active)
    return LoopPath(samples.s, samples.s.real == 0.0, report.rhp_roots, radius)


def crossing_table(values: np.ndarray, path: LoopPath,
                   refine: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                   k_range: tuple[float, float] = (0.0, np.inf), iterations: int = 4
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Crossings of the negative real axis by each row of ``values`` (loop gains on the path).

    Parameters
    ----------
    values : numpy.ndarray
        ``(m, len(path.s))`` loop-gain values, one curve per row.
    path : LoopPath
    refine : callable, optional
        ``refine(rows, omega)`` evaluates the exact loop gain of the given rows at frequencies
        (vectorised over pairs); crossings on the axis are then located by ``iterations`` steps of
        regula falsi on ``Im L`` instead of linear interpolation.
    k_range : (float, float)
        The gains of interest; only crossings whose interpolated gain ``1/|x|`` lies within a
        factor of 2 of this range are refined (the others count for all or none of them).

    Returns
    -------
    rows, gains, weights : numpy.ndarray
        For every crossing: its row, the gain ``1/|x|`` from which it counts, and its weight
        (``±2``, or ``±1`` at the path's real start point).
    """
    im, re = values.imag.copy(), values.real
    im[:, 0] = 0.0   # s = r is real: L(r) is real, its rounding-level imaginary part is noise
    neg = np.signbit(im[:, 1:])
    change = neg[:, 1:] != neg[:, :-1]
    rows, cols = np.nonzero(change)
    cols = cols + 1
    t = im[rows, cols] / (im[rows, cols] - im[rows, cols + 1])
    x = re[rows, cols] + t * (re[rows, cols + 1] - re[rows, cols])
    direction = np.where(im[rows, cols + 1] > im[rows, cols], 2.0, -2.0)
    on_axis = path.on_axis[cols] & path.on_axis[cols + 1]
    with np.errstate(divide="ignore"):
        near = (x < 0) & (1.0 / np.abs(x) >= 0.5 * k_range[0]) & (
            1.0 / np.abs(x) <= 2.0 * k_range[1])
    if refine is not None and np.any(on_axis & near):
        sel = np.flatnonzero(on_axis & near)
        x[sel] = _refine(refine, rows[sel], path.s[cols[sel]].imag,
                         path.s[cols[sel] + 1].imag, iterations)
    keep = x < 0
    # the shared start point: the curve passes from the mirror half (Im = -im[1]) to this one
    start = np.flatnonzero(re[:, 0] < 0)
    start_weight = np.where(im[start, 1] > 0, 1.0, -1.0)
    out_rows = np.concatenate([rows[keep], start])
    gains = np.concatenate([1.0 / np.abs(x[keep]), 1.0 / np.abs(re[start, 0])])
    return out_rows, gains, np.concatenate([direction[keep], start_weight])


def _refine(refine, rows: np.ndarray, a: np.ndarray, b: np.ndarray, iterations: int
            ) -> np.ndarray:
    """Regula falsi (Illinois) on ``Im L(jω)`` in ``[a, b]`` per crossing; returns ``Re L``."""
    fa, fb = refine(rows, a).imag, refine(rows, b).imag
    c = b
    for _ in range(iterations):
        with np.errstate(invalid="ignore", divide="ignore"):
            c = b - fb * (b - a) / (fb - fa)
        c = np.where(np.isfinite(c) & (c > np.minimum(a, b)) & (c < np.maximum(a, b)), c,
                     0.5 * (a + b))
        fc = refine(rows, c).imag
        flip = np.signbit(fc) != np.signbit(fb)
        a, fa = np.where(flip, b, a), np.where(flip, fb, 0.5 * fa)
        b, fb = c, fc
    return refine(rows, c).real


def unstable_counts(rows: np.ndarray, gains: np.ndarray, weights: np.ndarray, nrows: int,
                    k: np.ndarray, rhp_poles: int) -> np.ndarray:
    """``Z = P + N(k)`` for every row and every gain of ``k``: array ``(nrows, len(k))``."""
    k = np.asarray(k, dtype=float)
    out = np.full((nrows, k.size), float(rhp_poles))
    order = np.lexsort((gains, rows))
    rows, gains, weights = rows[order], gains[order], weights[order]
    bounds = np.searchsorted(rows, np.arange(nrows + 1))
    for r in range(nrows):
        g = gains[bounds[r]:bounds[r + 1]]
        if g.size == 0:
            continue
        cum = np.concatenate([[0.0], np.cumsum(weights[bounds[r]:bounds[r + 1]])])
        out[r] += cum[np.searchsorted(g, k, side="left")]
    return np.rint(out).astype(int)
