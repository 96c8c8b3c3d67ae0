"""Robust (H∞) design of Q for a given multiplicative-uncertainty bound (thesis Ch. 4, (3.5)-(3.6)).

The thesis closes (Ch. 4): "if an upper bound of multiplicative uncertainty is given, then it is
possible to use H∞ control techniques to modify the design of C0 accordingly." With
``|Δm(jω)| <= |W(jω)|``, (3.6) holds for every such plant iff ``max_ω |W(jω) T0(jω)| < 1``, so
the design that tolerates the most uncertainty of that shape minimises

    γ = max_ω |W(jω) T0(jω)|   (optionally max(γ, max_ω |Wp(jω) S0(jω)|), S0 = 1 − T0)

over Youla parameters Q that meet the interpolation conditions of :mod:`.interpolation` (the
disturbances Cv must reject). ``S0 = 1 − T0`` is the nominal disturbance response divided by the
plant (y/d = P0 S0, ``docs/math/smith-predictor.md``), so a performance weight ``Wp`` shapes
load rejection.

Convexity. Fix the poles of Q: ``Q = N/D`` with ``D = (s + a)^order`` (a Laguerre-type basis,
complete as the order grows). Then (``docs/math/internal-model-design.md``)

    T0(s) = ((a s + a²) D(s) + s N(s)) / ((s + a)² D(s)) · e^(−T̂d s)

is affine in the coefficients of N, and the interpolation conditions Ψ^(k)(s0) = 0 are linear
in them. On a frequency grid the problem is a second-order cone programme (minimise t subject to
``|W(jω_k)(A_k + B_k n)| <= t`` and ``M n = r``), solved by cvxpy with Clarabel (the ``robust``
extra). The solution is then projected onto ``M n = r`` (least-norm correction) so that the
conditions hold to rounding, re-checked from C0's coefficients (:meth:`VelocityDesign.verify`),
and γ is evaluated on a grid 20 times finer than the solver's, including the exact delay of S0.
``coefficients`` of the returned design hold ``gamma`` (fine grid), ``gamma_grid`` (solver's
grid) and ``pole`` (the repeated pole of Q).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from .. import limits as _limits
from ..errors import IllConditionedError, InvalidParameterError, UnsupportedOperationError
from ..lti import as_delay_lti
from .interpolation import (
    RESIDUAL_LIMIT,
    interpolation_conditions,
    number_of_equations,
)
from .interpolation import condition_matrix as _condition_matrix
from .velocity import VelocityDesign, _check_sinusoids, _check_td, _check_type, _real_zeros
from .youla import c0_from_q, check_a

__all__ = ["robust_internal_model_design"]

#: The solver's frequency grid (rad/s); the verification grid is 20 times finer.
SOLVER_GRID = np.geomspace(1e-3, 1e4, 600)


def _weight_response(name: str, weight: Any, w: np.ndarray) -> np.ndarray:
    try:
        sys = as_delay_lti(weight)
    except Exception as exc:  # any non-system value: report it as this parameter
        raise InvalidParameterError(name, weight, "must be a stable rational SISO system "
                                    "(e.g. sp.uncertainty_weight(...))") from exc
    if not sys.is_siso or sys.delays:
        raise InvalidParameterError(name, weight, "must be a rational SISO system")
    mag = np.abs(sys.frequency_response(w))
    if not np.all(np.isfinite(mag)):
        raise InvalidParameterError(name, weight, "its frequency response must be finite on "
                                    f"[{w[0]:g}, {w[-1]:g}] rad/s")
    return mag


def _affine(a: float, Td: float, D: np.ndarray, w: np.ndarray, ncoef: int
            ) -> tuple[np.ndarray, np.ndarray]:
    """T0(jω) = A + B n (delay included), n ascending."""
    s = 1j * w
    den = (s + a) ** 2 * np.polyval(D, s)
    delay = np.exp(-Td * s)
    A = (a * s + a * a) * np.polyval(D, s) / den * delay
    B = np.stack([s ** (j + 1) / den * delay for j in range(ncoef)], axis=1)
    return A, B


def _gamma(A, B, n, wt, wp) -> float:
    T = A + B @ n
    g = float(np.max(wt * np.abs(T)))
    if wp is not None:
        g = max(g, float(np.max(wp * np.abs(1.0 - T))))
    return g


def robust_internal_model_design(
    Td_hat: float, a: float, system_type: int = 1, sinusoids: Sequence[tuple[float, int]] = (),
    *, weight: Any, performance_weight: Any = None, order: int | None = None,
    limits: _limits.Limits | None = None,
) -> VelocityDesign:
    """Internal-model design whose Q minimises ``max_ω |W T0|`` under the interpolation conditions.

    See the module docstring for the problem and the method.

    Parameters
    ----------
    Td_hat : float
        Delay estimate T̂d (s, >= 0).
    a : float
        Youla parameter (> 0): a double closed-loop pole at −a, and the repeated pole of Q.
    system_type : int
        Poles of Cv at s = 0.
    sinusoids : sequence of (omega, multiplicity)
        Sinusoidal disturbances Cv rejects (2.21).
    weight : system-like
        The uncertainty bound W (rational, SISO), e.g. :func:`smithpred.uncertainty_weight`.
    performance_weight : system-like, optional
        Wp: also bound ``|Wp S0|`` (the disturbance response y/d = P0 S0) by the same γ.
    order : int, optional
        Degree of D (= number of poles of Q), at least r − 1 for r real conditions; default
        r + 3.
    limits : Limits, optional
        ``max_design_order`` bounds ``order``.

    Returns
    -------
    VelocityDesign
        ``name`` is ``"robust"``; ``coefficients`` hold ``gamma``, ``gamma_grid`` and ``pole``.

    Raises
    ------
    InvalidParameterError
        Bad a, T̂d, type, sinusoids, order, or a weight that is not a finite rational system.
    UnsupportedOperationError
        When cvxpy or clarabel is not installed (``pip install 'smithpred[robust]'``).
    IllConditionedError
        When the solver fails or the conditions are not met after the projection.

    Examples
    --------
    >>> import smithpred as sp
    >>> arm = sp.FlexibleArm.thesis()
    >>> W = sp.uncertainty_weight(arm, sp.one_at_a_time(arm, 0.2), order=3)
    >>> d = sp.design.robust_internal_model_design(0.2, 1.0, 1, [(1.5, 1)], weight=W, order=4)
    >>> d.verify().max_relative < 1e-8, 0.2 < d.coefficients["gamma"] < 0.3
    (True, True)
    """
    import control

    a = check_a(a)
    Td_hat = _check_td(Td_hat)
    system_type = _check_type(system_type)
    sinusoids = _check_sinusoids(sinusoids)
    conditions = interpolation_conditions(system_type, sinusoids)
    r = number_of_equations(conditions)
    lim = _limits.DEFAULT_LIMITS if limits is None else limits
    if order is None:
        order = r + 3
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < max(r - 1, 0):
        raise InvalidParameterError("order", order, f"must be an integer >= {max(r - 1, 0)} "
                                    f"(r - 1 for the r = {r} real conditions)")
    _limits.check_work("order", order, int(order), lim.max_design_order, "poles of Q",
                       "lower the order")
    order = int(order)
    ncoef = order + 1
    fine = np.geomspace(SOLVER_GRID[0], SOLVER_GRID[-1], 20 * SOLVER_GRID.size)
    wt, wt_fine = (_weight_response("weight", weight, g) for g in (SOLVER_GRID, fine))
    wp = wp_fine = None
    if performance_weight is not None:
        wp, wp_fine = (_weight_response("performance_weight", performance_weight, g)
                       for g in (SOLVER_GRID, fine))
    D = np.poly(np.full(order, -a)) if order else np.array([1.0])
    M, rhs = _condition_matrix(a, Td_hat, D, conditions, ncoef)
    A, B = _affine(a, Td_hat, D, SOLVER_GRID, ncoef)
    scale = np.max(np.abs(B), axis=0)
    n = _solve(A, B / scale, M / scale, rhs, wt, wp) / scale
    if M.size:
        n = n - np.linalg.lstsq(M, M @ n - rhs, rcond=None)[0]
    Af, Bf = _affine(a, Td_hat, D, fine, ncoef)
    N = n[::-1].copy()
    Q = control.tf(N, D)
    C0 = c0_from_q(a, Q)
    design = VelocityDesign(
        a=a, Td_hat=Td_hat, system_type=system_type, sinusoids=sinusoids,
        free_poles=np.roots(D).astype(complex) if order else np.zeros(0, complex), Q=Q, C0=C0,
        closed_loop_poles=np.concatenate([[-a, -a], np.full(order, -a)]).astype(complex),
        T0_numerator=np.asarray(C0.num[0][0], float),
        T0_real_zeros=_real_zeros(np.asarray(C0.num[0][0], float)),
        conditions=conditions, condition_number=float(np.linalg.cond(M)) if M.size else 1.0,
        name="robust")
    worst = design.verify().max_relative
    if not worst <= RESIDUAL_LIMIT:
        raise IllConditionedError(f"the robust design misses its interpolation conditions "
                                  f"(relative residual {worst:.3g}); lower the order")
    return replace(design, coefficients={"gamma": _gamma(Af, Bf, n, wt_fine, wp_fine),
                                         "gamma_grid": _gamma(A, B, n, wt, wp), "pole": -a})


def _solve(A, B, M, rhs, wt, wp) -> np.ndarray:
    try:
        import clarabel  # noqa: F401
        import cvxpy as cp
    except ImportError as exc:
        raise UnsupportedOperationError(
            "the robust Q design needs cvxpy and clarabel: pip install 'smithpred[robust]'"
        ) from exc
    x = cp.Variable(B.shape[1])
    t = cp.Variable()
    T_re = A.real + B.real @ x
    T_im = A.imag + B.imag @ x
    cons = [cp.norm(cp.vstack([cp.multiply(wt, T_re), cp.multiply(wt, T_im)]), 2, axis=0) <= t]
    if wp is not None:
        cons.append(cp.norm(cp.vstack([cp.multiply(wp, 1.0 - T_re), cp.multiply(wp, -T_im)]), 2,
                            axis=0) <= t)
    if M.size:
        cons.append(M @ x == rhs)
    prob = cp.Problem(cp.Minimize(t), cons)
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        raise IllConditionedError(f"the convex solver failed: {exc}") from exc
    if prob.status not in ("optimal", "optimal_inaccurate") or x.value is None:
        raise IllConditionedError(f"the convex robust design did not solve (status "
                                  f"{prob.status}); lower the order or change a")
    return np.asarray(x.value, dtype=float)
