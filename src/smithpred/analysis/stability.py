"""Exact stability verdicts for systems with delays: the argument principle on ``χ(s)``.

The number of characteristic roots in the open right half plane is counted with the argument
principle on the characteristic function ``χ`` of the realisation (:mod:`.charfun`) along the
indented Nyquist contour (:mod:`.contour`). For a retarded realisation with ``n`` states,
``χ(s) ~ s^n`` on the large half circle, and the conjugate symmetry ``χ(s̄) = conj χ(s)`` gives

.. math::

    Z_{\\mathrm{RHP}} = \\frac{n}{2} - \\frac{1}{\\pi}\\,\\Delta_{s=r \\to j\\infty}\\arg\\chi(s),

where the argument change is taken along the upper path (quarter circle of radius ``r`` at 0,
then the axis, detouring to the right of any root found on it; the tail beyond the sampled range
is analytic, :func:`.charfun.tail_argument`).

Roots on the imaginary axis (within ``r`` of it) are classified separately: a root that is a pole
of the transfer matrix makes the system not stable (marginal); a root that no input-output
transfer function sees is a *hidden mode* of the realisation and is not counted. The typical
hidden mode is the root at ``s = 0`` that the FIR block ``(1/s)(1 − e^(−T̂d s))`` of the Smith
predictor acquires when realised as an integrator and a delay (``docs/math/smith-predictor.md``):
the loop as implemented with a true FIR (a window sum) does not have it, and neither does the
loop built with the exact window :func:`smithpred.lti.moving_integral` (a distributed channel,
``Δ_i = M_τ(s)``, entire with ``M_τ(0) = τ``): its ``χ`` is analysed directly, and the lowered
realisation's ``χ`` is ``s`` times it.
A root is a pole when ``‖G(s0 + δ)‖`` grows by more than a factor of 3 as ``δ`` shrinks from
``10^-3`` to ``10^-4`` (times ``1 + |s0|``): a pole of order m grows by ``10^m``, a removable
point not at all.
Roots in the open right half plane are always counted (a hidden unstable mode is an internal
instability of the realisation).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import positive
from ..errors import IllConditionedError
from ..lti import DelayLTI, as_delay_lti
from .charfun import characteristic_phase, check_retarded, tail_argument
from .contour import circle_path, sample_path, upper_path, winding_increments

__all__ = ["StabilityReport", "is_pole", "is_stable", "stability_report"]


@dataclass(frozen=True)
class StabilityReport:
    """Exact stability verdict of a DelayLTI realisation.

    Attributes
    ----------
    stable : bool
        No pole of the transfer matrix in the closed right half plane, and no characteristic root
        in the open right half plane.
    rhp_roots : int
        Characteristic roots with ``Re s > 0`` (outside the indentations of radius ``radius``).
    axis_poles : tuple of complex
        Roots on the imaginary axis that are poles of the transfer matrix.
    hidden_axis_roots : tuple of complex
        Roots on the imaginary axis that are not poles (hidden modes; not counted).
    radius : float
        Indentation radius used (rad/s).
    """

    stable: bool
    rhp_roots: int
    axis_poles: tuple[complex, ...]
    hidden_axis_roots: tuple[complex, ...]
    radius: float


def is_pole(sys: DelayLTI, s0: complex) -> bool:
    """True when the transfer matrix of ``sys`` is unbounded at ``s0`` (see module docstring).

    ``‖G‖`` is compared at distances ``10^-4`` and ``10^-3`` (times ``1 + |s0|``) in four
    directions; the largest growth decides (a direction towards a nearby pole with an opposite
    residue can hide the growth, the others do not).
    """
    scale = 1.0 + abs(s0)
    directions = np.array([1.0, -1.0, 1j, -1j])
    points = np.concatenate([s0 + 1e-4 * scale * directions, s0 + 1e-3 * scale * directions])
    try:
        values = np.atleast_1d(sys.evaluate(points))
    except np.linalg.LinAlgError:
        return True
    norms = np.linalg.norm(values.reshape(-1, points.size), axis=0)
    if not np.all(np.isfinite(norms)):
        return True
    return bool(np.max(norms[:4] / np.maximum(norms[4:], 1e-300)) > 3.0)


def _omega_max(sys: DelayLTI) -> tuple[float, float]:
    lam = np.linalg.eigvals(sys.A) if sys.nstates else np.zeros(0)
    omega = 2.0 * float(np.max(np.abs(lam), initial=1.0)) + 10.0
    for _ in range(12):
        tail = tail_argument(sys, omega)
        if tail is not None:
            return omega, tail
        omega *= 4.0
    raise IllConditionedError(
        "could not certify the high-frequency behaviour of the characteristic function "
        f"(|P22(jω)| does not decay below one up to ω = {omega:.3g} rad/s)"
    )


def stability_report(system: Any, radius: float | None = None) -> StabilityReport:
    """Exact stability of a system with delays (characteristic roots, hidden modes excluded).

    Parameters
    ----------
    system : DelayLTI or system-like
        Typically a closed loop such as :func:`smithpred.velocity_loop`'s.
    radius : float, optional
        Radius of the indentations around imaginary-axis roots (rad/s); roots closer than this
        to the axis are treated as on it. By default ``10^-6``, then ``10^-4`` and ``10^-2`` if
        the characteristic function is too flat on the smaller circle to be resolved (a root of
        high multiplicity at 0, e.g. an open loop with three integrators and the hidden FIR root).

    Returns
    -------
    StabilityReport

    Raises
    ------
    UnsupportedOperationError
        For a neutral realisation (a delay loop without dynamics).
    """
    sys = as_delay_lti(system)
    check_retarded(sys)
    if radius is not None:
        return _report(sys, positive("radius", radius))
    for r in (1e-6, 1e-4):
        try:
            return _report(sys, r)
        except IllConditionedError:
            continue
    return _report(sys, 1e-2)


def _report(sys: DelayLTI, radius: float) -> StabilityReport:
    if sys.nstates == 0:
        return StabilityReport(True, 0, (), (), radius)

    def func(s: np.ndarray) -> np.ndarray:
        return characteristic_phase(sys, s)

    axis_poles: list[complex] = []
    hidden: list[complex] = []
    circle = sample_path(circle_path(0.0, radius), func)
    if circle.stuck:
        raise IllConditionedError(f"χ is not resolved on the circle of radius {radius} at 0")
    if round(winding_increments(circle.values[0]) / (2 * np.pi)) > 0:
        (axis_poles if is_pole(sys, 0.0) else hidden).append(0j)

    omega_max, tail = _omega_max(sys)
    max_step = 1.0 / max(float(np.sum(sys.tau)), 1e-12) if sys.ndelays else np.inf
    indent: list[float] = []
    for _ in range(8):
        pieces = upper_path(radius, omega_max, indent)
        samples = sample_path(pieces, func, max_step=max_step)
        found = [0.5 * (a + b) for (i, a, b) in samples.stuck if pieces[i].kind == "axis"]
        if any(pieces[i].kind == "arc" for (i, _a, _b) in samples.stuck):
            raise IllConditionedError(
                f"a characteristic root lies on an indentation of radius {radius}; retry with "
                "another radius"
            )
        if not found:
            break
        for w0 in found:
            (axis_poles if is_pole(sys, 1j * w0) else hidden).append(1j * w0)
        indent.extend(found)
    else:  # pragma: no cover - defensive
        raise IllConditionedError("could not resolve the roots on the imaginary axis")
    delta = winding_increments(samples.values[0]) + tail
    z = sys.nstates / 2.0 - delta / np.pi
    count = int(round(z))
    if abs(z - count) > 0.05:
        raise IllConditionedError(
            f"the argument-principle count did not come out an integer ({z:.4f}); the "
            "characteristic function is too badly scaled for an exact verdict"
        )
    conj = [complex(r.real, -r.imag) for r in axis_poles if r.imag > 0]
    hidden_all = hidden + [complex(r.real, -r.imag) for r in hidden if r.imag > 0]
    return StabilityReport(
        stable=count == 0 and not axis_poles,
        rhp_roots=count,
        axis_poles=tuple(axis_poles + conj),
        hidden_axis_roots=tuple(hidden_all),
        radius=radius,
    )


def is_stable(system: Any) -> bool:
    """Exact stability verdict of a (closed-loop) system with delays.

    True when no characteristic root lies in the closed right half plane, except hidden modes on
    the imaginary axis that no input-output transfer function sees (such as the root at 0 of the
    Smith predictor's FIR block realised with an integrator, ``docs/math/smith-predictor.md``).
    Never inferred from margins; see :func:`stability_report` for the method and the counts.

    Examples
    --------
    >>> import smithpred as sp
    >>> loop = lambda K, L: sp.feedback(K * sp.delay(L) * sp.tf([1], [1, 0]))
    >>> sp.is_stable(loop(1.0, 1.5)), sp.is_stable(loop(1.0, 1.6))   # stable iff K·L < π/2
    (True, False)
    """
    return stability_report(system).stable
