"""Youla parametrisation of the controllers stabilising the integrator 1/s, (2.5)-(2.8).

With the coprime factors Np = 1/(s + a), Dp = s/(s + a) (a > 0) and the Bezout pair X = a, Y = 1
(Np X + Dp Y = 1, (2.6)-(2.7)), every C0 that stabilises 1/s in unity feedback is (2.8)

    C0 = (X + Dp Q)/(Y − Np Q) = (a s + a² + s Q)/(s + a − Q),   Q stable and proper.

Then s + C0 = (s + a)²/(s + a − Q), so with Q = N/D the loop 1/(1 + C0/s) has the poles −a
(double) and the roots of D (``docs/math/internal-model-design.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import MAX_PHYSICAL, positive, real_number
from ..errors import InvalidParameterError, InvalidSystemError

if TYPE_CHECKING:  # python-control is imported lazily (it takes seconds to import)
    import control

__all__ = ["YoulaFactors", "youla_factors", "c0_from_q"]


def check_a(a: Any) -> float:
    """Validate the Youla parameter a (the double closed-loop pole is at −a)."""
    return positive(
        "a", a, "must be finite and > 0 (it places the double closed-loop pole at -a)",
        max_abs=MAX_PHYSICAL,
    )


@dataclass(frozen=True, eq=False)
class YoulaFactors:
    """Coprime factorisation of 1/s and its Bezout pair, (2.5)-(2.7).

    Attributes
    ----------
    a : float
        The free parameter (> 0).
    Np, Dp, X, Y : control.TransferFunction
        Np = 1/(s + a), Dp = s/(s + a), X = a, Y = 1.
    """

    a: float
    Np: control.TransferFunction
    Dp: control.TransferFunction
    X: control.TransferFunction
    Y: control.TransferFunction

    def bezout_residual(self, omega: Any = None) -> float:
        """max |Np X + Dp Y − 1| over the frequencies ``omega`` (default: a log grid), (2.6)."""
        w = np.logspace(-3, 3, 61) if omega is None else np.atleast_1d(np.asarray(omega, float))
        s = 1j * w
        val = (self.Np(s) * self.X(s) + self.Dp(s) * self.Y(s)) - 1.0
        return float(np.max(np.abs(val)))


def youla_factors(a: float) -> YoulaFactors:
    """The factors Np, Dp, X, Y of 1/s for the parameter ``a`` > 0, (2.5)-(2.7).

    Examples
    --------
    >>> f = youla_factors(1.5)
    >>> f.bezout_residual() < 1e-14
    True
    """
    import control

    a = check_a(a)
    return YoulaFactors(
        a=a,
        Np=control.tf([1.0], [1.0, a]),
        Dp=control.tf([1.0, 0.0], [1.0, a]),
        X=control.tf([a], [1.0]),
        Y=control.tf([1.0], [1.0]),
    )


def _q_polynomials(Q: Any) -> tuple[np.ndarray, np.ndarray]:
    import control

    if isinstance(Q, (int, float, np.integer, np.floating)):
        return np.array([real_number("Q", Q, max_abs=MAX_PHYSICAL)]), np.array([1.0])
    if not isinstance(Q, control.TransferFunction) or Q.ninputs != 1 or Q.noutputs != 1:
        raise InvalidSystemError(
            f"Q must be a SISO control.TransferFunction or a number; got {type(Q).__name__}"
        )
    num = np.trim_zeros(np.asarray(Q.num[0][0], float), "f")
    den = np.trim_zeros(np.asarray(Q.den[0][0], float), "f")
    if num.size > den.size:
        raise InvalidParameterError("Q", Q, "must be proper (deg numerator <= deg denominator)")
    if den.size > 1 and np.any(np.real(np.roots(den)) >= 0):
        raise InvalidParameterError("Q", Q, "must be stable (every pole in Re s < 0)")
    return num if num.size else np.array([0.0]), den


def c0_from_q(a: float, Q: Any) -> control.TransferFunction:
    """C0 = (a s + a² + s Q)/(s + a − Q) of (2.8).

    With Q = N/D this is ((a s + a²) D + s N)/((s + a) D − N); the polynomials have the degree of
    Q plus one, so forming them directly is exact and well conditioned.

    Parameters
    ----------
    a : float
        Youla parameter (> 0).
    Q : control.TransferFunction or float
        Stable, proper Youla parameter.

    Examples
    --------
    >>> c0 = c0_from_q(1.0, 1.2)  # 2.3.1 with a = 1, T̂d = 0.2: Q = a(1 + a T̂d)
    >>> [round(float(x), 12) for x in c0.num[0][0]], [round(float(x), 12) for x in c0.den[0][0]]
    ([2.2, 1.0], [1.0, -0.2])
    """
    import control

    a = check_a(a)
    n, d = _q_polynomials(Q)
    n = np.concatenate([np.zeros(d.size - n.size), n])
    num = np.polyadd(np.polymul([a, a * a], d), np.polymul([1.0, 0.0], n))
    den = np.polysub(np.polymul([1.0, a], d), n)
    # deg((s + a) D) > deg N, so den[0] = D's leading coefficient is non-zero: C0 is monic.
    return control.tf(num / den[0], den / den[0])
