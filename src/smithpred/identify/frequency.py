"""Exact-delay fit of the arm (2.2) to frequency-response measurements.

Given lines ``ω_i`` and measured ``H_i ≈ P(jω_i)`` with weights ``w_i`` (``1/std`` of each
complex estimate), :func:`identify_frequency_response` minimises

.. math::

    \\sum_i w_i^2 \\, |P_θ(jω_i) − H_i|^2

over ``θ = (K, Td, ω0, ζ0, ω̃k, ζ̃k, ωk, ζk)`` with ``P_θ`` evaluated exactly (delay
``e^(−jωTd)``, no Padé) — the maximum-likelihood fit for independent complex Gaussian errors of
those standard deviations. From each starting point it first minimises the equivalent
logarithmic error ``Σ (w_i|H_i|)² |log(P_θ(jω_i)/H_i)|²`` (log-magnitude and phase, the phase
of the ratio taken in (−π, π], no unwrapping), which is far better conditioned around lightly
damped resonances and anti-resonances, then the error above from where that ends.
``scipy.optimize.least_squares`` (trust-region reflective, analytic Jacobian, bounds of the
parametrisation of :mod:`.model`) runs both stages. The starts are the ``starts`` candidates of
:func:`.model.candidates` with the lowest logarithmic cost, the best one first; when there are
fewer candidates, random perturbations of the best (frequencies by 3 %, dampings by a factor
``e^(±0.5)``, the delay by 5 %, ``numpy.random.default_rng(seed)``) fill in. The lowest final
cost wins.

Without ``weights``: ``w = γ/(|H| √(1 − γ²))`` from the squared coherence ``γ²`` (its
inverse is proportional to the standard deviation of an H1 estimate), else ``w = 1/|H|`` (a
relative error). Only the ratios of the weights matter for the fit; the common scale is
estimated from the residuals (:mod:`.result`).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..errors import DimensionMismatchError, InvalidParameterError, PoorFitWarning
from ..limits import DEFAULT_LIMITS, Limits, check_work
from .model import ArmModel, candidates
from .result import Identification, as_identification, poor_notes, std_of
from .weight import uncertainty_weight

__all__ = ["identify_frequency_response"]


def _modes(n_modes: Any) -> int:
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 0:
        raise InvalidParameterError("n_modes", n_modes, "must be an integer >= 0")
    if n_modes > 10:
        raise InvalidParameterError("n_modes", n_modes, "at most 10 flexible pairs")
    return int(n_modes)


def _starts(starts: Any) -> int:
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 1:
        raise InvalidParameterError("starts", starts, "must be an integer >= 1")
    return int(starts)


def _lines(omega: Any, response: Any, model: ArmModel) -> tuple[np.ndarray, np.ndarray]:
    try:
        w = np.array(omega, dtype=float).reshape(-1)
        H = np.array(response, dtype=complex).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError("omega/response", "non-numeric data",
                                    "must be arrays of real frequencies and complex values") \
            from exc
    if w.size != H.size:
        raise DimensionMismatchError(f"omega has {w.size} points but response has {H.size}")
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise InvalidParameterError("omega", "array with non-finite or non-positive entries",
                                    "frequencies must be finite and > 0")
    if np.any(np.diff(w) <= 0):
        raise InvalidParameterError("omega", "non-increasing frequencies", "must be increasing")
    if not np.all(np.isfinite(H)) or np.any(H == 0):
        raise InvalidParameterError("response", "array with NaN, infinite or zero entries",
                                    "every value must be finite and non-zero")
    if w.size < 2 * model.size:
        raise InvalidParameterError(
            "omega", f"{w.size} frequency points",
            f"n_modes = {model.n_modes} needs at least {2 * model.size} points "
            f"({model.size} parameters)")
    return w, H


def _weights(weights: Any, coherence: Any, H: np.ndarray) -> np.ndarray:
    if weights is not None:
        try:
            w = np.array(weights, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError("weights", weights, "must be an array of numbers") \
                from exc
        name = "weights"
    elif coherence is not None:
        try:
            g2 = np.array(coherence, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError("coherence", coherence, "must be an array in [0, 1]") \
                from exc
        if g2.size == H.size and (np.any(~np.isfinite(g2)) or np.any((g2 < 0) | (g2 > 1))):
            raise InvalidParameterError("coherence", "values outside [0, 1]",
                                        "squared coherences lie in [0, 1]")
        g2 = np.minimum(g2, 1 - 1e-9)
        w = np.sqrt(g2 / (1 - g2)) / np.abs(H) if g2.size == H.size else g2
        name = "coherence"
    else:
        return 1.0 / np.abs(H)
    if w.size != H.size:
        raise DimensionMismatchError(f"{name} has {w.size} values for {H.size} frequencies")
    if np.any(~np.isfinite(w)) or np.any(w < 0) or np.count_nonzero(w) < 2:
        raise InvalidParameterError(name, "invalid weights",
                                    "weights must be finite, >= 0 and mostly positive")
    return w


class _Problem:
    """The two residuals of the module docstring and their Jacobians."""

    def __init__(self, model: ArmModel, omega: np.ndarray, H: np.ndarray, w: np.ndarray):
        self.model, self.s, self.H = model, 1j * omega, H
        self.w = np.sqrt(2.0) * w  # unit variance per real component when w = 1/std
        self.logH = np.log(H)
        self.wl = w * np.abs(H)

    def log_residual(self, x: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            lp, _ = self.model.log_response(x, self.s)
            d = lp - self.logH
            d = d.real + 1j * (np.mod(d.imag + np.pi, 2 * np.pi) - np.pi)
            e = self.wl * d
        return _finite(np.r_[e.real, e.imag])

    def log_jacobian(self, x: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            _, J = self.model.log_response(x, self.s)
            J = self.wl[:, None] * J
        return _finite_jacobian(np.r_[J.real, J.imag])

    def residual(self, x: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            lp, _ = self.model.log_response(x, self.s)
            e = self.w * (np.exp(lp) - self.H)
        return _finite(np.r_[e.real, e.imag])

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            lp, J = self.model.log_response(x, self.s)
            J = (self.w * np.exp(lp))[:, None] * J
        return _finite_jacobian(np.r_[J.real, J.imag])


def _finite(r: np.ndarray) -> np.ndarray:
    """A residual with overflowed entries (trial points far outside the data) made huge."""
    return r if np.all(np.isfinite(r)) else np.full(r.size, 1e150)


def _finite_jacobian(J: np.ndarray) -> np.ndarray:
    return J if np.all(np.isfinite(J)) else np.nan_to_num(J, nan=0.0, posinf=0.0, neginf=0.0)


def _perturb(model: ArmModel, x0: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    n = model.n_modes
    x = x0.copy()
    x[1] *= 1 + 0.05 * rng.standard_normal()
    x[2] += 0.03 * rng.standard_normal()
    x[3:3 + 2 * n] *= np.exp(0.3 * rng.standard_normal(2 * n))
    x[3 + 2 * n:] *= np.exp(0.5 * rng.standard_normal(1 + 2 * n))
    lo, hi = model.bounds()
    return np.clip(x, lo, hi)


def fit_lines(model: ArmModel, omega: np.ndarray, H: np.ndarray, w: np.ndarray, seed: int,
              starts: int) -> tuple[np.ndarray, bool]:
    """Best variables over the starts (module docstring) and whether that run converged."""
    from scipy.optimize import least_squares

    prob = _Problem(model, omega, H, w)
    lo, hi = model.bounds()
    rng = np.random.default_rng(seed)
    cands = candidates(model, omega, H, w * np.abs(H))
    costs = np.array([np.sum(prob.log_residual(c) ** 2) for c in cands])
    cands = cands[np.argsort(costs)][:starts]
    x0 = cands[0]
    best: tuple[float, np.ndarray, bool] | None = None
    for i in range(starts):
        xs = cands[i] if i < len(cands) else _perturb(model, x0, rng)
        with np.errstate(all="ignore"):
            one = least_squares(prob.log_residual, xs, jac=prob.log_jacobian, bounds=(lo, hi),
                                method="trf", x_scale="jac", max_nfev=60 * model.size)
            two = least_squares(prob.residual, one.x, jac=prob.jacobian, bounds=(lo, hi),
                                method="trf", x_scale="jac", max_nfev=60 * model.size)
        if np.isfinite(two.cost) and (best is None or two.cost < best[0]):
            best = (float(two.cost), two.x, bool(two.status > 0))
    if best is None:
        return x0, False
    return best[1], best[2]


def at_bounds(model: ArmModel, x: np.ndarray) -> list[str]:
    """What the optimum puts on a bound of the parametrisation (names of the parameters)."""
    n = model.n_modes
    lo, hi = model.bounds()
    chain = ["omega0"] + [f"omega{'_tilde' if j % 2 == 0 else ''}{j // 2 + 1}"
                          for j in range(2 * n)]
    labels = ["K", "Td", "omega0"]
    labels += [f"{chain[j + 1]} = {chain[j]}" for j in range(2 * n)]
    labels += [c.replace("omega", "zeta") for c in chain]
    out = []
    for j, label in enumerate(labels):
        tol = 1e-7 * max(1.0, abs(lo[j]) if np.isfinite(lo[j]) else 1.0)
        if np.isfinite(lo[j]) and x[j] <= lo[j] + tol:
            out.append(label)
        elif np.isfinite(hi[j]) and x[j] >= hi[j] - 1e-7 * max(1.0, abs(hi[j])):
            out.append(label.split(" = ")[0] + " (upper bound)" if " = " in label else label)
    return out


def covariance(J: np.ndarray, r: np.ndarray,
               nuisance: int = 0) -> tuple[np.ndarray, float, float, int]:
    """``s² (JᵀJ)⁻¹``, ``s``, the condition number of ``JᵀJ`` and the degrees of freedom
    (``nuisance`` more parameters eliminated from the residual)."""
    dof = max(J.shape[0] - J.shape[1] - nuisance, 1)
    s2 = float(r @ r) / dof
    A = J.T @ J
    d = np.sqrt(np.maximum(np.diag(A), 1e-300))
    An = A / np.outer(d, d)
    cond = float(np.linalg.cond(An))
    try:
        cov = np.linalg.inv(An) / np.outer(d, d) * s2
    except np.linalg.LinAlgError:
        cov = np.full_like(A, np.inf)
    return cov, float(np.sqrt(s2)), cond, dof


def finish(model: ArmModel, x: np.ndarray, converged: bool, J_phys: np.ndarray,
           J_x: np.ndarray, r: np.ndarray, residuals: np.ndarray, fit_percent: float,
           omega: np.ndarray, H: np.ndarray | None, w: np.ndarray | None, seed: int,
           starts: int, nuisance: int = 0, line_scale: float | None = None) -> Identification:
    """Covariances, uncertainty weight and verdict of a fit (shared by the time fits).

    ``line_scale`` is the noise scale of the weights ``w`` of the lines ``H`` (default: the
    fit's own ``s``)."""
    cov, scale, cond, dof = covariance(J_phys, r, nuisance)
    cov_x, _, _, _ = covariance(J_x, r, nuisance)
    arm = model.arm(x)
    std = std_of(model.names(), cov)
    W, _, _ = uncertainty_weight(model, x, cov_x, omega, H, w,
                                 scale if line_scale is None else line_scale, seed)
    notes = poor_notes(arm, std, converged, at_bounds(model, x), cond, fit_percent)
    if notes:
        warnings.warn("identification flagged as poor: " + "; ".join(notes), PoorFitWarning,
                      stacklevel=3)
    return as_identification(
        arm=arm, std=std, covariance=cov, dof=dof, residuals=residuals,
        fit_percent=fit_percent, noise_scale=scale, uncertainty_weight=W,
        omega_band=(float(omega[0]), float(omega[-1])), quality="poor" if notes else "good",
        notes=notes, starts=starts)


def identify_frequency_response(omega: Any, response: Any, *, n_modes: int, weights: Any = None,
                                coherence: Any = None, seed: int = 0, starts: int = 8,
                                limits: Limits | None = None) -> Identification:
    """Fit K, Td, the rigid mode and ``n_modes`` flexible pairs of (2.2) to a frequency response.

    Parameters
    ----------
    omega : array_like
        Increasing frequencies (rad/s), at least ``2·(4 + 4·n_modes)`` of them.
    response : array_like
        Measured complex ``P(jω)`` (torque to velocity).
    n_modes : int
        Number of flexible pairs (0 to 10).
    weights : array_like, optional
        ``1/std`` of each complex measurement (e.g. ``1/FrequencyResponseData.std``).
    coherence : array_like, optional
        Squared coherence of each line (used when ``weights`` is None).
    seed : int
        Seed of the perturbed starting points and of the weight's parameter draws.
    starts : int
        Number of starting points (module docstring).
    limits : Limits, optional
        Bounds the number of lines (``max_grid_points``).

    Returns
    -------
    Identification

    Raises
    ------
    InvalidParameterError
        Non-increasing or non-positive frequencies, NaN or zero responses, invalid weights or
        too few frequency points for ``n_modes``.
    DimensionMismatchError
        Lengths that differ.

    Warns
    -----
    PoorFitWarning
        When the fit is flagged poor (``Identification.notes`` says why).

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> true = sp.FlexibleArm.thesis()
    >>> w = np.geomspace(1.0, 300.0, 200)
    >>> fit = sp.identify_frequency_response(w, true.transfer_function().frequency_response(w),
    ...                                      n_modes=1, starts=2)
    >>> {k: round(v, 4) for k, v in fit.arm.parameters().items()} == true.parameters()
    True
    >>> fit.quality
    'good'
    """
    w_lines, H = _lines(omega, response, ArmModel(_modes(n_modes)))
    model = ArmModel.for_band(_modes(n_modes), w_lines)
    lim = DEFAULT_LIMITS if limits is None else limits
    check_work("omega", f"{w_lines.size} points", w_lines.size, lim.max_grid_points,
               "frequency points")
    wt = _weights(weights, coherence, H)
    n_starts = _starts(starts)
    x, ok = fit_lines(model, w_lines, H, wt, int(seed), n_starts)
    prob = _Problem(model, w_lines, H, wt)
    r = prob.residual(x)
    lp, _ = model.log_response(x, 1j * w_lines)
    P = np.exp(lp)
    Jp = (prob.w * P)[:, None] * model.physical_jacobian(x, 1j * w_lines)
    Jp = np.r_[Jp.real, Jp.imag]
    fit = 100.0 * (1.0 - float(np.linalg.norm(wt * (H - P)) / np.linalg.norm(wt * H)))
    return finish(model, x, ok, Jp, prob.jacobian(x), r, H - P, fit, w_lines, H, wt,
                  int(seed), n_starts)
