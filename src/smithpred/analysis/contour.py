"""Indented paths up the imaginary axis and adaptive sampling of complex functions along them.

Every exact verdict of :mod:`smithpred.analysis` is an argument-principle count along the upper
half of the Nyquist contour: from the small real point ``s = r`` along a quarter circle of radius
``r`` to ``j r``, then up the imaginary axis, detouring to the right around given points ``j ω0``
(imaginary-axis poles, hidden roots) on semicircles of radius ``r``. The lower half is the mirror
image (real systems), so it never needs sampling.

The sampler bisects in the path parameter until the principal argument increment of every sampled
function between neighbouring points is below a bound: the continuous argument is then the sum of
the increments, without unwrapping of a fixed grid.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Piece", "Samples", "axis_grid", "circle_path", "sample_path", "upper_path",
    "winding_increments",
]


@dataclass(frozen=True)
class Piece:
    """One piece of a path: an arc ``s = j·center + radius·e^(jt)`` or the axis ``s = j t``.

    Parameters
    ----------
    kind : {"arc", "axis"}
    start, stop : float
        Parameter range (angle in rad for arcs, ω in rad/s on the axis), traversed in order.
    center, radius : float
        For arcs only.
    """

    kind: str
    start: float
    stop: float
    center: float = 0.0
    radius: float = 0.0

    def points(self, t: np.ndarray) -> np.ndarray:
        """The complex points at parameters ``t``."""
        t = np.asarray(t, dtype=float)
        if self.kind == "arc":
            return 1j * self.center + self.radius * np.exp(1j * t)
        return 1j * t


@dataclass(frozen=True)
class Samples:
    """Sampled path: points ``s``, function values (rows), and unresolved intervals.

    ``stuck`` lists ``(piece_index, t_left, t_right)`` of intervals that could not be refined
    below the argument bound down to the minimum width (a zero or a pole on the path).
    """

    s: np.ndarray
    values: np.ndarray
    stuck: tuple[tuple[int, float, float], ...]


def upper_path(radius: float, omega_max: float, indent: Sequence[float] = ()) -> list[Piece]:
    """Upper half of the indented Nyquist contour, from ``s = radius`` to ``s = j·omega_max``.

    Parameters
    ----------
    radius : float
        Radius of the quarter circle at 0 and of the detours.
    omega_max : float
        End of the axis part.
    indent : sequence of float
        Frequencies ``ω0 > 0`` where the path detours to the right around ``j ω0``.
    """
    pieces = [Piece("arc", 0.0, np.pi / 2, 0.0, radius)]
    w = radius
    for w0 in sorted(float(x) for x in indent if x > 2 * radius):
        if w0 - radius > w:
            pieces.append(Piece("axis", w, w0 - radius))
        pieces.append(Piece("arc", -np.pi / 2, np.pi / 2, w0, radius))
        w = w0 + radius
    pieces.append(Piece("axis", w, max(omega_max, 2 * w)))
    return pieces


def circle_path(center: complex, radius: float) -> list[Piece]:
    """A full counter-clockwise circle (as one arc piece) around ``center`` on the axis."""
    return [Piece("arc", 0.0, 2 * np.pi, float(np.imag(center)), radius)]


def axis_grid(start: float, stop: float, per_decade: int = 40, max_step: float = np.inf
              ) -> np.ndarray:
    """Log-spaced grid on ``[start, stop]`` with steps no larger than ``max_step``."""
    decades = max(np.log10(stop / start), 1e-3)
    grid = np.geomspace(start, stop, max(int(np.ceil(per_decade * decades)) + 1, 3))
    if np.isfinite(max_step):
        extra = [np.linspace(a, b, int(np.ceil((b - a) / max_step)) + 1)[1:-1]
                 for a, b in zip(grid[:-1], grid[1:], strict=True) if b - a > max_step]
        if extra:
            grid = np.sort(np.concatenate([grid, *extra]))
    return grid


def _initial(piece: Piece, per_decade: int, max_step: float) -> np.ndarray:
    if piece.kind == "arc":
        n = max(int(np.ceil(abs(piece.stop - piece.start) / (np.pi / 16))) + 1, 3)
        return np.linspace(piece.start, piece.stop, n)
    return axis_grid(piece.start, piece.stop, per_decade, max_step)


def sample_path(
    pieces: Sequence[Piece],
    func: Callable[[np.ndarray], np.ndarray],
    max_angle: float = 0.5,
    per_decade: int = 40,
    max_step: float = np.inf,
    active: Callable[[np.ndarray], np.ndarray] | None = None,
    max_passes: int = 60,
    max_points: int = 100_000,
) -> Samples:
    """Sample ``func`` along the path until argument increments are below ``max_angle``.

    Parameters
    ----------
    pieces : sequence of Piece
        The path, pieces joined end to end.
    func : callable
        Maps a 1-D array of complex points to values of shape ``(m, len)`` (``m`` functions) or
        ``(len,)``.
    max_angle : float
        Bound on ``|arg(v[k+1]/v[k])|`` for every function.
    per_decade, max_step : float
        Initial axis grid (see :func:`axis_grid`).
    active : callable, optional
        Maps values ``(m, len)`` to a boolean ``(m, len)`` mask of where the bound applies (e.g.
        only where ``|G|`` is not negligible); an interval is checked when either end is active.
    max_passes, max_points : int
        Bisection passes and points per piece; intervals still violating the bound after the
        last pass (or at the point budget), or narrower than ``1e-13·(1 + |t|)``, are reported
        in ``Samples.stuck``.
    """
    all_s, all_v, stuck = [], [], []
    for index, piece in enumerate(pieces):
        t = _initial(piece, per_decade, max_step)
        v = np.atleast_2d(func(piece.points(t)))
        for _ in range(max_passes):
            bad = _violations(v, max_angle, active)
            width = np.diff(t)
            small = width <= 1e-13 * (1.0 + np.abs(t[:-1]))
            split = bad & ~small
            if not split.any() or t.size + np.count_nonzero(split) > max_points:
                break
            mids = 0.5 * (t[:-1] + t[1:])[split]
            vm = np.atleast_2d(func(piece.points(mids)))
            t = np.concatenate([t, mids])
            v = np.concatenate([v, vm], axis=1)
            order = np.argsort(t, kind="stable")
            t, v = t[order], v[:, order]
        bad = _violations(v, max_angle, active)
        stuck.extend((index, float(a), float(b)) for a, b in
                     zip(t[:-1][bad], t[1:][bad], strict=True))
        s = piece.points(t)
        if all_s:
            s, v = s[1:], v[:, 1:]
        all_s.append(s)
        all_v.append(v)
    return Samples(np.concatenate(all_s), np.concatenate(all_v, axis=1), tuple(stuck))


def _violations(v: np.ndarray, max_angle: float, active) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        incr = np.abs(np.angle(v[:, 1:] / v[:, :-1]))
    bad = ~np.isfinite(incr) | (incr > max_angle)
    if active is not None:
        act = active(v)
        bad &= act[:, 1:] | act[:, :-1]
    return bad.any(axis=0)


def winding_increments(values: np.ndarray) -> float:
    """Sum of principal argument increments of a sampled function (its continuous arg change)."""
    return float(np.sum(np.angle(values[1:] / values[:-1])))
