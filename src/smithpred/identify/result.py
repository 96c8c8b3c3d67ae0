"""The result of an identification: the fitted arm, its uncertainty and the fit's quality.

Standard deviations come from the linearised least-squares problem at the optimum: with ``J``
the Jacobian of the weighted residual vector ``r`` (real and imaginary parts, or time samples)
with respect to the physical parameters θ (the names of :meth:`FlexibleArm.parameters`),
``cov(θ) = s² (JᵀJ)⁻¹`` and ``s² = rᵀr/(n_r − p)`` (the residual variance, ``n_r`` residuals,
``p`` parameters). Confidence intervals are ``θ ± t_{(1+level)/2, n_r−p} · std``. They assume
the model structure is right and the residuals are independent with the variances the weights
imply up to the common factor ``s²``; a flexible mode the model lacks shows up as ``s²`` far
above its noise-only value and in :attr:`Identification.uncertainty_weight`.

A fit is flagged ``quality = "poor"`` (and :class:`~smithpred.errors.PoorFitWarning` is
issued) when the optimiser did not converge, a parameter sits on a bound of the
parametrisation (a damping at 10⁻⁴ or 0.999, two interlaced frequencies equal), ``JᵀJ`` is
numerically singular (condition number above 10¹²), the relative standard deviation of ``K``,
``Td`` or a frequency exceeds 10 %, or ``fit_percent`` is below 80; :attr:`Identification.notes`
says which.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._checks import real_number
from .._frozen import FrozenMap
from ..errors import InvalidParameterError
from ..plant import FlexibleArm

if TYPE_CHECKING:  # python-control is imported lazily
    import control

__all__ = ["Identification", "Interval", "Quality"]

#: Verdict of a fit.
Quality = Literal["good", "poor"]


@dataclass(frozen=True)
class Interval:
    """A confidence interval ``[lower, upper]`` of one parameter."""

    lower: float
    upper: float

    def contains(self, value: float) -> bool:
        """``lower <= value <= upper``."""
        return self.lower <= value <= self.upper


@dataclass(frozen=True, eq=False)
class Identification:
    """A fitted arm with its parameter uncertainty (see the module docstring).

    Attributes
    ----------
    arm : FlexibleArm
        The fitted model (2.2).
    std : Mapping of str to float
        Standard deviation of each parameter, by the names of :meth:`FlexibleArm.parameters`.
    covariance : numpy.ndarray
        ``cov(θ)`` in the order of ``std``.
    dof : int
        Residual degrees of freedom ``n_r − p``.
    residuals : numpy.ndarray
        Data minus model: complex ``H(jω) − P(jω)`` on the measured lines for a frequency fit,
        ``y − ŷ`` (after the fitted offset and drift) for a time fit.
    fit_percent : float
        Frequency fit: ``100 (1 − ‖w·(H − P)‖/‖w·H‖)`` with the fit's weights ``w``; time fit:
        ``100 (1 − ‖y − ŷ‖/‖y − mean(y)‖)`` (the NRMSE fit).
    noise_scale : float
        ``s``, the residual standard deviation in units of the weights (≈ 1 when the weights
        are the inverse noise standard deviations and the model is right).
    uncertainty_weight : control.TransferFunction
        Stable, minimum-phase W(s) with ``|W(jω)| ≥`` the relative model error over the
        measured band (see :func:`smithpred.identify.weight.uncertainty_weight`).
    omega_band : tuple of float
        The measured band ``(ω_min, ω_max)`` (rad/s) ``uncertainty_weight`` bounds.
    quality : {"good", "poor"}
        The verdict; ``notes`` says why a fit is poor.
    notes : tuple of str
        Reasons for a poor verdict (empty when good).
    starts : int
        Number of starting points tried.
    """

    arm: FlexibleArm
    std: Mapping[str, float]
    covariance: np.ndarray
    dof: int
    residuals: np.ndarray
    fit_percent: float
    noise_scale: float
    uncertainty_weight: control.TransferFunction
    omega_band: tuple[float, float]
    quality: Quality
    notes: tuple[str, ...]
    starts: int

    def ci(self, level: float = 0.95) -> dict[str, Interval]:
        """Confidence intervals ``θ ± t·std`` per parameter at the given level (Student t).

        Raises
        ------
        InvalidParameterError
            If ``level`` is not in (0, 1).
        """
        from scipy.stats import t as student

        lv = real_number("level", level)
        if not 0 < lv < 1:
            raise InvalidParameterError("level", level, "must lie in (0, 1)")
        q = float(student.ppf(0.5 + lv / 2, max(self.dof, 1)))
        values = self.arm.parameters()
        return {name: Interval(values[name] - q * sd, values[name] + q * sd)
                for name, sd in self.std.items()}

    def relative_uncertainty(self, level: float = 0.95) -> dict[str, float]:
        """Half-width of each interval over the parameter's value (for ``[plant.uncertainty]``)."""
        values = self.arm.parameters()
        out = {}
        for name, iv in self.ci(level).items():
            v = values[name]
            out[name] = float("inf") if v == 0 else (iv.upper - iv.lower) / 2 / abs(v)
        return out


def poor_notes(arm: FlexibleArm, std: Mapping[str, float], converged: bool, at_bound: list[str],
               condition: float, fit_percent: float) -> tuple[str, ...]:
    """The reasons a fit is poor (module docstring), empty for a good fit."""
    notes = []
    if not converged:
        notes.append("the optimiser did not converge")
    if at_bound:
        notes.append("parameters on a bound of the parametrisation: " + ", ".join(at_bound))
    if not np.isfinite(condition) or condition > 1e12:
        notes.append(f"the Jacobian is numerically singular (condition {condition:.3g}): some "
                     "parameters are not identifiable from these data")
    values = arm.parameters()
    loose = [name for name, sd in std.items()
             if not name.startswith("zeta") and values[name] > 0
             and not sd <= 0.1 * values[name]]
    if loose:
        notes.append("relative standard deviation above 10 %: " + ", ".join(loose))
    if not fit_percent >= 80.0:
        notes.append(f"fit of {fit_percent:.1f} % is below 80 %")
    return tuple(notes)


def std_of(names: tuple[str, ...], cov: np.ndarray) -> dict[str, float]:
    """Per-name standard deviations from a covariance matrix (NaN/inf kept as inf)."""
    d = np.diag(cov)
    return {n: float(np.sqrt(v)) if np.isfinite(v) and v >= 0 else float("inf")
            for n, v in zip(names, d, strict=True)}


def as_identification(**fields: Any) -> Identification:
    """Build an :class:`Identification`, freezing its arrays."""
    for key in ("covariance", "residuals"):
        fields[key].setflags(write=False)
    fields["std"] = FrozenMap(dict(fields["std"]))
    return Identification(**fields)
