"""A rational weight bounding the relative model error of an identified arm (for (3.5)-(3.6)).

The true plant is ``P = P̂ (1 + Δm)`` (3.5). Over the measured band ``[ω_min, ω_max]``
:func:`uncertainty_weight` bounds ``|Δm(jω)|`` by ``|W(jω)|`` on a 200-point log grid, where the
bound ``m(ω)`` to cover is the larger of

- the parametric part: the 95th percentile over 400 draws ``x ~ N(x̂, cov(x))`` of the fit's
  variables (the parametrisation keeps every draw a valid arm) of ``|P_x(jω)/P̂(jω) − 1|``;
- the unexplained part: on the measured lines, the moving RMS (9 lines) of ``|H/P̂ − 1|`` in
  excess of the RMS the noise explains (``s/(w|P̂|)``, ``w`` the fit's weights, ``s`` the noise
  scale), interpolated on the grid — zero when the residuals are noise only, large where a mode
  is missing from the model.

``W(s) = g · Π_{i=1}^{m} (s/z_i + 1)/(s/p_i + 1)`` with ``z_i, p_i > 0`` (stable and minimum
phase) and ``m = 3 + 2n`` sections for ``n`` flexible pairs is fitted to ``log m(ω)`` by least
squares (under-bounding penalised ten times more), then ``g`` is raised until ``|W| ≥ m`` at
every grid point. Outside the band ``W`` is only an extrapolation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .model import ArmModel

if TYPE_CHECKING:
    import control

__all__ = ["uncertainty_weight"]

GRID_POINTS = 200
DRAWS = 400


def _moving_rms(v: np.ndarray, width: int) -> np.ndarray:
    from scipy.ndimage import uniform_filter1d

    return np.sqrt(uniform_filter1d(v * v, size=max(1, min(width, v.size)), mode="nearest"))


def envelope(model: ArmModel, x: np.ndarray, cov_x: np.ndarray, omega: np.ndarray,
             H: np.ndarray | None, w: np.ndarray | None, scale: float, grid: np.ndarray,
             rng: np.random.Generator) -> np.ndarray:
    """The bound ``m(ω)`` on ``grid`` (module docstring)."""
    s = 1j * grid
    log0, _ = model.log_response(x, s)
    band = np.zeros(grid.size)
    if np.all(np.isfinite(cov_x)):
        lo, hi = model.bounds()
        try:
            chol = np.linalg.cholesky(cov_x + 1e-15 * np.eye(len(x)) * np.max(np.abs(cov_x)))
        except np.linalg.LinAlgError:
            chol = np.diag(np.sqrt(np.maximum(np.diag(cov_x), 0.0)))
        draws = np.clip(x[None, :] + rng.standard_normal((DRAWS, len(x))) @ chol.T, lo, hi)
        errs = np.array([np.abs(np.exp(model.log_response(d, s)[0] - log0) - 1.0)
                         for d in draws])
        band = np.percentile(errs, 95, axis=0)
    else:
        band[:] = np.inf
    if H is not None and w is not None:
        Pm = np.exp(model.log_response(x, 1j * omega)[0])
        obs = _moving_rms(np.abs(H / Pm - 1.0), 9)
        expected = _moving_rms(scale / (w * np.abs(Pm)), 9)
        excess = np.sqrt(np.maximum(obs**2 - expected**2, 0.0))
        band = np.maximum(band, np.interp(np.log(grid), np.log(omega), excess))
    return band


def fit_weight(grid: np.ndarray, bound: np.ndarray, sections: int) -> control.TransferFunction:
    """``W(s)`` of the module docstring with ``|W(jω)| ≥ bound`` on ``grid``."""
    import control
    from scipy.optimize import least_squares

    target = np.log(np.maximum(bound, 1e-9))
    lw = np.log(grid)
    knots = np.linspace(lw[0], lw[-1], 2 * sections)

    def parts(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rz = (grid[:, None] / np.exp(p[None, 1:1 + sections])) ** 2
        rp = (grid[:, None] / np.exp(p[None, 1 + sections:])) ** 2
        mag = p[0] + 0.5 * np.sum(np.log1p(rz), axis=1) - 0.5 * np.sum(np.log1p(rp), axis=1)
        return mag, -rz / (1 + rz), rp / (1 + rp)

    def logmag(p: np.ndarray) -> np.ndarray:
        return parts(p)[0]

    def resid(p: np.ndarray) -> np.ndarray:
        e = logmag(p) - target
        return np.where(e < 0, 10.0 * e, e)

    def jac(p: np.ndarray) -> np.ndarray:
        mag, dz, dp = parts(p)
        scale = np.where(mag - target < 0, 10.0, 1.0)[:, None]
        return scale * np.column_stack([np.ones(grid.size), dz, dp])

    p0 = np.r_[float(np.median(target)), knots[0::2], knots[1::2]]
    sol = least_squares(resid, p0, jac=jac, method="trf", max_nfev=50 * len(p0))
    p = sol.x
    p[0] += max(0.0, float(np.max(target - logmag(p)))) + 1e-9
    z, q = np.exp(p[1:1 + sections]), np.exp(p[1 + sections:])
    gain = float(np.exp(p[0]) * np.prod(q) / np.prod(z))
    return control.tf(control.zpk(-z, -q, gain))


def uncertainty_weight(model: ArmModel, x: np.ndarray, cov_x: np.ndarray, omega: np.ndarray,
                       H: np.ndarray | None, w: np.ndarray | None, scale: float,
                       seed: int) -> tuple[control.TransferFunction, np.ndarray, np.ndarray]:
    """``W(s)``, its grid and the bound it covers there (module docstring)."""
    grid = np.geomspace(float(omega[0]), float(omega[-1]), GRID_POINTS)
    rng = np.random.default_rng(seed)
    bound = envelope(model, x, cov_x, omega, H, w, scale, grid, rng)
    if not np.all(np.isfinite(bound)):
        bound = np.where(np.isfinite(bound), bound, 1e6)
    return fit_weight(grid, bound, 3 + 2 * model.n_modes), grid, bound
