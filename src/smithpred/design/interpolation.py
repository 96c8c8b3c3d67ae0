"""Interpolation conditions of the internal-model design, solved as one linear system.

``docs/math/internal-model-design.md``. Let F(s) = s + C0(s)(1 − e^(−T̂d s)); Cv of (2.3) has a
pole of
order m at s0 ≠ 0 iff F has a zero of order m there, and a pole of order m at 0 iff F has a zero of
order m + 1 at 0 (F(0) = 0 always). With C0 = (a s + a² + s Q)/(s + a − Q) (2.8) and Q = N/D,
multiplying F by (s + a − Q)·D gives a function that is linear in N:

    Ψ(s) = (s + a)(s + a(1 − e^(−T̂d s))) D(s) − s e^(−T̂d s) N(s).

The conditions are Ψ^(k)(0) = 0 for k = 1..m0 (type m0; (2.10), (2.14)-(2.17)) and
Ψ^(k)(jω_i) = 0 for k = 0..m_i − 1 (sinusoid ω_i of multiplicity m_i; (2.21)-(2.23)); the
conjugate conditions hold automatically for real coefficients. A condition at 0 is one real
equation and one at jω_i two, so r real equations fix the r coefficients of N (deg N = r − 1).

Derivatives of e^(−T̂d s)·polynomial are computed exactly from truncated Taylor series at each
point (Leibniz rule), never by finite differences.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial
from typing import Any

import numpy as np

from .._checks import MAX_PHYSICAL, count, integer, nonnegative, positive, real_array
from ..errors import IllConditionedError, InvalidParameterError
from ..limits import Limits

__all__ = [
    "InterpolationCondition",
    "ConditionResiduals",
    "interpolation_conditions",
    "number_of_equations",
    "solve_numerator",
    "condition_residuals",
    "COND_LIMIT",
    "RESIDUAL_LIMIT",
]

#: Largest condition number (after row/column equilibration) accepted for the solve.
COND_LIMIT = 1e11
#: Largest relative residual of a condition accepted after the solve.
RESIDUAL_LIMIT = 1e-8


@dataclass(frozen=True)
class InterpolationCondition:
    """One condition Ψ^(k)(s0) = 0 (equivalently on Φ = s·den(C0) + num(C0)(1 − e^(−T̂d s))).

    Attributes
    ----------
    point : complex
        s0: 0 for the integrator conditions, jω for a sinusoid.
    order : int
        k, the derivative that must vanish.
    """

    point: complex
    order: int

    @property
    def real_equations(self) -> int:
        """1 at s0 = 0, 2 at s0 = jω (real and imaginary part)."""
        return 1 if self.point == 0 else 2

    def __str__(self) -> str:
        where = "0" if self.point == 0 else f"j{self.point.imag:g}"
        return f"Psi^({self.order})({where}) = 0"


@dataclass(frozen=True, eq=False)
class ConditionResiduals:
    """Residuals of the interpolation conditions of a design, evaluated with the exact exponential.

    Attributes
    ----------
    conditions : tuple of InterpolationCondition
    absolute : numpy.ndarray
        |Φ^(k)(s0)|/k! for each condition, Φ(s) = s·den(C0)(s) + num(C0)(s)(1 − e^(−T̂d s)).
    relative : numpy.ndarray
        ``absolute`` divided by the sum of the magnitudes of the three terms of Φ^(k)(s0)/k!.
    """

    conditions: tuple[InterpolationCondition, ...]
    absolute: np.ndarray
    relative: np.ndarray

    @property
    def max_relative(self) -> float:
        """The largest relative residual (0 when there are no conditions)."""
        return float(np.max(self.relative)) if self.relative.size else 0.0


def interpolation_conditions(
    system_type: int, sinusoids: tuple[tuple[float, int], ...], *, limits: Limits | None = None
) -> tuple[InterpolationCondition, ...]:
    """The conditions for Cv of type ``system_type`` with poles at ±jω_i of multiplicity m_i.

    Their number is bounded by ``limits.max_design_order`` (:class:`smithpred.Limits`).
    """
    system_type = integer("system_type", system_type, minimum=0)
    pairs = []
    for i, item in enumerate(_sequence("sinusoids", sinusoids)):
        if not isinstance(item, tuple | list) or len(item) != 2:
            raise InvalidParameterError(f"sinusoids[{i}]", item, "must be a pair (omega, "
                                        "multiplicity)")
        pairs.append((positive(f"sinusoids[{i}].omega", item[0], max_abs=MAX_PHYSICAL),
                      integer(f"sinusoids[{i}].multiplicity", item[1], minimum=1)))
    r = system_type + 2 * sum(m for _, m in pairs)
    count("system_type + 2·sum(multiplicity)", r, "max_design_order",
          "interpolation conditions", limits, "lower the type or the multiplicities")
    out = [InterpolationCondition(0j, k) for k in range(1, system_type + 1)]
    for omega, mult in pairs:
        out.extend(InterpolationCondition(1j * omega, k) for k in range(mult))
    return tuple(out)


def _sequence(name: str, value: Any) -> list:
    if isinstance(value, str | bytes | dict) or not hasattr(value, "__iter__"):
        raise InvalidParameterError(name, value, "must be a sequence")
    return list(value)


def _conditions(conditions: Any) -> tuple[InterpolationCondition, ...]:
    items = tuple(_sequence("conditions", conditions))
    if not all(isinstance(c, InterpolationCondition) for c in items):
        raise InvalidParameterError("conditions", conditions, "must be InterpolationConditions "
                                    "(from interpolation_conditions)")
    return items


def _polynomial(name: str, value: Any) -> np.ndarray:
    return np.atleast_1d(real_array(name, value, ndim=(0, 1), min_size=1))


def number_of_equations(conditions: tuple[InterpolationCondition, ...]) -> int:
    """r, the number of real equations (one per condition at 0, two per condition at jω)."""
    return sum(c.real_equations for c in _conditions(conditions))


def _taylor(poly: np.ndarray, s0: complex, order: int) -> np.ndarray:
    """Ascending Taylor coefficients p^(k)(s0)/k!, k = 0..order, of a polynomial (descending)."""
    p = np.asarray(poly, dtype=complex)
    out = np.zeros(order + 1, dtype=complex)
    for k in range(order + 1):
        out[k] = np.polyval(p, s0) / factorial(k)
        p = np.polyder(p) if p.size > 1 else np.zeros(1, dtype=complex)
    return out


def _taylor_exp(tau: float, s0: complex, order: int) -> np.ndarray:
    """Ascending Taylor coefficients of e^(−tau s) at s0."""
    k = np.arange(order + 1)
    return np.exp(-tau * s0) * np.array([(-tau) ** i / factorial(i) for i in k])


def _taylor_delay(tau: float, s0: complex, order: int, pade_order: int | None) -> np.ndarray:
    """Ascending Taylor coefficients at s0 of e^(−tau s), or of its (n, n) Padé approximant
    N_n/D_n when ``pade_order = n`` (series division; D_n has no zero on the axis)."""
    if pade_order is None or tau == 0:
        return _taylor_exp(tau, s0, order)
    from ..lti.pade import pade_coefficients

    num, den = pade_coefficients(tau, pade_order)
    tn, td = _taylor(num, s0, order), _taylor(den, s0, order)
    out = np.zeros(order + 1, dtype=complex)
    for k in range(order + 1):
        out[k] = (tn[k] - np.dot(out[:k], td[k:0:-1])) / td[0]
    return out


def _mul(x: np.ndarray, y: np.ndarray, order: int) -> np.ndarray:
    return np.convolve(x, y)[: order + 1]


def _one(order: int) -> np.ndarray:
    e = np.zeros(order + 1, dtype=complex)
    e[0] = 1.0
    return e


def _by_point(conditions: tuple[InterpolationCondition, ...]) -> dict[complex, list[int]]:
    groups: dict[complex, list[int]] = {}
    for c in conditions:
        groups.setdefault(c.point, []).append(c.order)
    return groups


def _equilibrated(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row and column scalings making every row and column of ``M`` of unit max-norm."""
    rows = np.ones(M.shape[0])
    cols = np.ones(M.shape[1])
    S = M.copy()
    for _ in range(3):
        r = np.max(np.abs(S), axis=1)
        r[r == 0] = 1.0
        S /= r[:, None]
        rows /= r
        c = np.max(np.abs(S), axis=0)
        c[c == 0] = 1.0
        S /= c[None, :]
        cols /= c
    return S, rows, cols


def condition_matrix(a: float, Td_hat: float, D: np.ndarray,
                     conditions: tuple[InterpolationCondition, ...], ncoef: int,
                     pade_order: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``M n = rhs``: the interpolation conditions on Ψ as real equations on the ``ncoef``
    ascending coefficients ``n`` of N (one row per real equation; Taylor expansion of Ψ at each
    condition's point, e^(−T̂d s) replaced by its Padé approximant when ``pade_order`` is given).
    """
    rows, rhs = [], []
    for s0, orders in _by_point(conditions).items():
        K = max(orders)
        tE = _taylor_delay(Td_hat, s0, K, pade_order)
        ts = _taylor(np.array([1.0, 0.0]), s0, K)
        tA = _mul(_mul(_taylor(np.array([1.0, a]), s0, K), ts + a * (_one(K) - tE), K),
                  _taylor(D, s0, K), K)
        tsE = _mul(ts, tE, K)
        # column j: coefficient of s^j in N
        cols = [_mul(tsE, _taylor(np.r_[1.0, np.zeros(j)], s0, K), K) for j in range(ncoef)]
        for k in orders:
            for part in ((np.real, np.imag) if s0 != 0 else (np.real,)):
                rows.append([part(c[k]) for c in cols])
                rhs.append(part(tA[k]))
    return np.array(rows, dtype=float).reshape(-1, ncoef), np.array(rhs, dtype=float)


def solve_numerator(
    a: float, Td_hat: float, D: np.ndarray, conditions: tuple[InterpolationCondition, ...],
    pade_order: int | None = None,
) -> tuple[np.ndarray, float]:
    """Solve the interpolation conditions for N (deg N = r − 1), docs/math/internal-model-design.md.

    With ``pade_order = n`` the conditions are those of the Padé-approximated predictor:
    e^(−T̂d s) in Ψ is replaced by its (n, n) Padé approximant, so the rational Cv1 of the Padé
    implementation (2.4) of that order has its internal-model poles exactly where asked.

    Parameters
    ----------
    a : float
        Youla parameter.
    Td_hat : float
        Delay estimate T̂d used in the predictor.
    D : numpy.ndarray
        Denominator of Q (descending, monic, degree r − 1).
    conditions : tuple of InterpolationCondition

    Returns
    -------
    N : numpy.ndarray
        Numerator of Q, descending, length r.
    cond : float
        Condition number of the equilibrated real system.

    Raises
    ------
    IllConditionedError
        If the equilibrated system's condition number exceeds :data:`COND_LIMIT`.
    """
    a = positive("a", a, max_abs=MAX_PHYSICAL)
    Td_hat = nonnegative("Td_hat", Td_hat, max_abs=MAX_PHYSICAL)
    D = _polynomial("D", D)
    conditions = _conditions(conditions)
    r = number_of_equations(conditions)
    if D.size != max(r, 1):
        raise InvalidParameterError("D", D.tolist(), f"must have r = {r} coefficients (degree "
                                    "r - 1) for these conditions")
    if r == 0:
        return np.zeros(1), 1.0
    M, rhs = condition_matrix(a, Td_hat, D, conditions, r, pade_order)
    S, rs, cs = _equilibrated(M)
    cond = float(np.linalg.cond(S))
    if not np.isfinite(cond) or cond > COND_LIMIT:
        raise IllConditionedError(
            f"the interpolation system is too ill-conditioned to trust (condition number "
            f"{cond:.3g} > {COND_LIMIT:.0e}); spread the sinusoid frequencies further apart, "
            "lower their multiplicities or the type, or choose a different T̂d"
        )
    nu = np.linalg.solve(S, rhs * rs) * cs
    return nu[::-1].copy(), cond


def condition_residuals(
    Td_hat: float, c0_num: np.ndarray, c0_den: np.ndarray,
    conditions: tuple[InterpolationCondition, ...], pade_order: int | None = None,
) -> ConditionResiduals:
    """Residuals of the conditions for C0 = c0_num/c0_den, from Φ = s·den + num·(1 − e^(−T̂d s)).

    Φ = Ψ·(common factor) computed from C0's own coefficients, an independent path from the solve.
    With ``pade_order``, e^(−T̂d s) is its Padé approximant (see :func:`solve_numerator`).
    """
    Td_hat = nonnegative("Td_hat", Td_hat, max_abs=MAX_PHYSICAL)
    c0_num, c0_den = _polynomial("c0_num", c0_num), _polynomial("c0_den", c0_den)
    conditions = _conditions(conditions)
    absolute = np.zeros(len(conditions))
    relative = np.zeros(len(conditions))
    for i, c in enumerate(conditions):
        K = c.order
        tE = _taylor_delay(Td_hat, c.point, K, pade_order)
        t_sd = _mul(_taylor(np.array([1.0, 0.0]), c.point, K), _taylor(c0_den, c.point, K), K)
        t_n = _taylor(c0_num, c.point, K)
        t_nE = _mul(t_n, tE, K)
        value = t_sd[K] + t_n[K] - t_nE[K]
        scale = abs(t_sd[K]) + abs(t_n[K]) + abs(t_nE[K])
        absolute[i] = abs(value)
        relative[i] = abs(value) / scale if scale > 0 else abs(value)
    return ConditionResiduals(conditions, absolute, relative)
