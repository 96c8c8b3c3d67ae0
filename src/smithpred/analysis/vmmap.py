"""The vector-margin map of Fig. 3.7: VM and an exact stability verdict over true (K, Td).

The controller is fixed (K̂, T̂d) and the true plant ``P = K·P1(s)·e^(−Td s)`` varies over a grid
of ``K`` and ``Td`` (``P1 = R0(s)/s`` for a :class:`~smithpred.FlexibleArm`). The loop gain
separates,

.. math::

    L(s; K, T_d) = K\\,e^{-s T_d}\\,B(s),\\qquad B = P_1 \\cdot \\text{feedback\\_path},

so ``B`` is evaluated once on an indented Nyquist path (:func:`.encirclement.loop_path`) and every
grid point is an array operation:

- ``VM(K, Td) = min_ω |1 + K e^(−jωTd) B(jω)|`` (3.4): the grid minimum per point (vectorised
  over ``K`` and ``ω`` per ``Td`` column), refined on a 32-fold finer exact sub-grid of its
  bracket and a last parabolic step on the exact response;
- the verdict: the open-loop right-half-plane roots ``P`` do not depend on ``(K, Td)``, so per
  ``Td`` column the crossings of the negative real axis by ``e^(−jωTd)B(jω)`` (located by regula
  falsi on the exact response) give ``Z(K) = P + N(K)`` for the whole column at once
  (:mod:`.encirclement`). Stable iff ``Z = 0`` and ``VM > 0``.

Columns are split in chunks that run on any ``concurrent.futures.Executor`` (:mod:`.sweep`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import count, grid
from ..errors import InvalidSystemError
from ..limits import Limits
from ..lti import DelayLTI, as_delay_lti, series, tf
from ..plant import FlexibleArm
from .encirclement import crossing_table, loop_path, unstable_counts
from .loops import feedback_path
from .sweep import chunk_slices, run_chunks

__all__ = ["VectorMarginMap", "vector_margin_map"]


@dataclass(frozen=True)
class VectorMarginMap:
    """VM and exact stability over a grid of true plant gains and delays (Fig. 3.7).

    Attributes
    ----------
    K, Td : numpy.ndarray
        The grid axes (true plant gain and delay in seconds).
    vm : numpy.ndarray
        ``vm[i, j] = min_ω |1 + L(jω)|`` for ``K[i]``, ``Td[j]``, at most 1 (the limit at
        ``ω → ∞`` of a strictly proper loop); reported for unstable points too, where it is not
        a margin (see :attr:`vm_where_stable`).
    stable : numpy.ndarray
        ``stable[i, j]``: exact closed-loop stability for ``K[i]``, ``Td[j]``.
    """

    K: np.ndarray
    Td: np.ndarray
    vm: np.ndarray
    stable: np.ndarray

    def __repr__(self) -> str:
        from .._summary import compact_repr

        return compact_repr(self)

    @property
    def vm_where_stable(self) -> np.ndarray:
        """``vm`` with NaN where the loop is unstable."""
        return np.where(self.stable, self.vm, np.nan)

    def plot(self, ax: Any = None, nominal: Any = None):
        """Draw the map (Fig. 3.7): VM where stable, the exact stability boundary; returns the
        matplotlib Figure (see :func:`.plots.vector_margin_map_plot`).

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, smithpred as sp
        >>> cv = sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0)
        >>> m = sp.vector_margin_map(cv, sp.tf([1], [1, 0]), K=[10, 20, 60, 120], Td=[0, 0.2, 0.4])
        >>> m.plot(nominal=(20.0, 0.2)).axes[0].get_xlabel()
        'true delay Td [s]'
        """
        from .plots import vector_margin_map_plot

        return vector_margin_map_plot(self, ax=ax, nominal=nominal)


def _axis(name: str, values: Any, minimum: float, strict: bool) -> np.ndarray:
    return grid(name, values, minimum=minimum, strict=strict, what="values")


def _base_plant(plant: Any) -> DelayLTI:
    if isinstance(plant, FlexibleArm):
        return series(tf([1.0], [1.0, 0.0]), plant.R0)
    base = as_delay_lti(plant)
    if not base.is_siso:
        raise InvalidSystemError(f"the plant must be SISO; shape {base.shape}")
    return base


def vector_margin_map(controller: Any, plant: Any, K: Any, Td: Any, executor: Any = None,
                      chunks: int | None = None, *,
                      limits: Limits | None = None) -> VectorMarginMap:
    """Vector margin and exact stability for true plant gains ``K`` and delays ``Td``.

    Parameters
    ----------
    controller : object with ``feedback_path``
        Fixed controller (e.g. :class:`smithpred.SmithPredictor` with K̂ = 20, T̂d = 0.2).
    plant : FlexibleArm or SISO system-like
        For a FlexibleArm, its R0 (flexible modes) is kept and ``K``, ``Td`` are the true gain and
        delay; for a system ``P1``, the true plant is ``K·P1(s)·e^(−Td s)``.
    K : array_like
        True gains (> 0).
    Td : array_like
        True delays in seconds (>= 0).
    executor : concurrent.futures.Executor, optional
        Runs the ``Td`` chunks (e.g. ``ProcessPoolExecutor``, ``Client.get_executor()``).
    chunks : int, optional
        Number of chunks (default: see :func:`.sweep.chunk_slices`).
    limits : smithpred.Limits, optional
        ``max_grid_points`` bounds ``len(K)·len(Td)`` (and each axis).

    Returns
    -------
    VectorMarginMap
        ``vm[i, j]`` and ``stable[i, j]`` belong to ``K[i]``, ``Td[j]``.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> cv = sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0)
    >>> m = sp.vector_margin_map(cv, sp.tf([1], [1, 0]), K=[20.0, 120.0], Td=[0.2])
    >>> m.stable[:, 0].tolist()        # the nominal loop's upper gain margin is 5.0
    [True, False]
    """
    k = _axis("K", K, 0.0, strict=True)
    td = _axis("Td", Td, 0.0, strict=False)
    count("K x Td", k.size * td.size, "max_grid_points", "map points", limits,
          "use fewer K or Td values")
    base = series(feedback_path(controller), _base_plant(plant))
    path = loop_path(base, k_max=float(k.max()), extra_delay=float(td.max()))
    values = base.evaluate(path.s)
    tasks = [(base, path, values, td[sl], k) for sl in chunk_slices(td.size, executor, chunks)]
    parts = run_chunks(_columns, tasks, executor)
    vm = np.concatenate([p[0] for p in parts], axis=1)
    stable = np.concatenate([p[1] for p in parts], axis=1)
    for arr in (k, td, vm, stable):
        arr.setflags(write=False)
    return VectorMarginMap(k, td, vm, stable)


def _columns(task: tuple) -> tuple[np.ndarray, np.ndarray]:
    """VM and verdicts for a chunk of delay columns (module level: runs in worker processes)."""
    base, path, values, td, k = task
    s = path.s
    rot = np.exp(-s[None, :] * td[:, None])
    curves = rot * values[None, :]

    def refine(rows: np.ndarray, omega: np.ndarray) -> np.ndarray:
        return np.exp(-1j * omega * td[rows]) * base.evaluate(1j * omega)

    rows, gains, weights = crossing_table(curves, path, refine, (float(k.min()), float(k.max())))
    z = unstable_counts(rows, gains, weights, td.size, k, path.rhp_poles)  # (ntd, nk)
    # |1 + kL| >= 999 wherever k_min |L| > 1000: those points can never hold the minimum
    use = path.on_axis & (np.abs(values) * k.min() <= 1e3)
    vm = _vector_margins(curves[:, use], s[use].imag, k, td, base)
    return vm, (z.T == 0) & (vm > 0)


def _vector_margins(curves: np.ndarray, omega: np.ndarray, k: np.ndarray, td: np.ndarray,
                    base: DelayLTI, sub: int = 32) -> np.ndarray:
    """``min_ω |1 + k L(jω)|`` for every gain and column: ``(nk, ncol)``.

    The grid minimum of each point brackets a local minimum in ``[ω_(i−1), ω_(i+1)]``. ``B`` is
    evaluated exactly on ``sub + 1`` points inside each bracket that any point uses (shared by
    all gains and delays), the minimum over those is taken, a parabola through its neighbours
    gives the vertex, and the exact value there is the last candidate.
    """
    nk, ncol, n = k.size, curves.shape[0], omega.size
    idx = np.empty((nk, ncol), dtype=int)
    for j, curve in enumerate(curves):
        d2 = 1.0 + k[:, None] * (2.0 * curve.real)[None, :] + (k * k)[:, None] * (
            np.abs(curve) ** 2)[None, :]
        idx[:, j] = np.argmin(d2, axis=1)
    idx = np.clip(idx, 1, n - 2).ravel()
    brackets, which = np.unique(idx, return_inverse=True)
    frac = np.linspace(0.0, 1.0, sub + 1)
    lo, hi = omega[brackets - 1], omega[brackets + 1]
    fine = lo[:, None] + (hi - lo)[:, None] * frac[None, :]          # (nb, sub + 1)
    table = base.evaluate(1j * fine.ravel()).reshape(fine.shape)
    kk = np.repeat(k, ncol)
    tt = np.tile(td, nk)
    w = fine[which]                                                    # (npoint, sub + 1)
    d2 = np.abs(1.0 + kk[:, None] * np.exp(-1j * w * tt[:, None]) * table[which]) ** 2
    m = np.clip(np.argmin(d2, axis=1), 1, sub - 1)
    rows = np.arange(m.size)
    best = d2[rows, m]
    xv = _vertex(w[rows, m - 1], w[rows, m], w[rows, m + 1],
                 d2[rows, m - 1], best, d2[rows, m + 1])
    exact = np.abs(1.0 + kk * np.exp(-1j * xv * tt) * base.evaluate(1j * xv)) ** 2
    return np.sqrt(np.minimum(np.minimum(best, exact), 1.0)).reshape(nk, ncol)


def _vertex(x0, x1, x2, y0, y1, y2) -> np.ndarray:
    """Abscissa of the parabola's vertex through three points, kept strictly inside
    ``(x0, x2)`` and away from ``x1`` (a golden-section step into the larger side otherwise)."""
    d01, d12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
    curv = (d12 - d01) / (x2 - x0)
    with np.errstate(invalid="ignore", divide="ignore"):
        xv = 0.5 * (x0 + x1) - d01 / (2.0 * curv)
    golden = np.where(x2 - x1 > x1 - x0, x1 + 0.382 * (x2 - x1), x1 - 0.382 * (x1 - x0))
    tiny = 1e-3 * (x2 - x0)
    ok = (curv > 0) & np.isfinite(xv) & (xv > x0 + tiny) & (xv < x2 - tiny) & (
        np.abs(xv - x1) > 1e-6 * (x2 - x0))
    return np.where(ok, xv, golden)
