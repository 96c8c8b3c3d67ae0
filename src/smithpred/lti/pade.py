"""Rational (Padé) approximation of the delays of a DelayLTI (an implementation, on request)."""

from __future__ import annotations

from math import factorial
from typing import Any

import numpy as np

from .._checks import integer, limits_of, positive
from ..errors import InvalidParameterError
from ..limits import Limits, check_work
from .system import DelayLTI

__all__ = ["pade_coefficients", "pade_delay", "pade_moving_integral", "pade_system"]


def pade_coefficients(tau: float, order: int, *,
                      limits: Limits | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (descending powers of s) of the (n, n) Padé approximant.

    ``e^(-tau s) ≈ N(s)/D(s)`` with ``D(s) = Σ_k c_k (tau s)^k``,
    ``c_k = (2n-k)! n! / ((2n)! k! (n-k)!)`` and ``N(s) = D(-s)``.

    Examples
    --------
    >>> num, den = pade_coefficients(0.2, 2)
    >>> [round(float(x), 12) for x in den / den[-1]]
    [0.003333333333, 0.1, 1.0]
    """
    n = _order(order, "order", limits)
    tau = positive("tau", tau)
    k = np.arange(n + 1)
    c = np.array([factorial(2 * n - i) * factorial(n) / (factorial(2 * n) * factorial(i)
                  * factorial(n - i)) for i in k])
    den = (c * float(tau) ** k)[::-1]
    num = (c * (-float(tau)) ** k)[::-1]
    return num, den


def _order(order: Any, name: str, limits: Limits | None) -> int:
    n = integer(name, order, minimum=0)
    lim = limits_of(limits)
    check_work(name, n, n, lim.max_pade_order, "Padé order",
               "high orders are ill-conditioned and buy nothing; raise Limits.max_pade_order "
               "to go further")
    return n


def pade_delay(tau: float, order: int, *, limits: Limits | None = None) -> DelayLTI:
    """State-space realisation of the (n, n) Padé approximant of ``e^(-tau s)``.

    Realised in the scaled variable ``σ = tau s`` (coefficients of order one) and scaled back, so
    high orders stay well conditioned.
    """
    from .construct import _siso_tf, gain

    n = _order(order, "order", limits)
    t = positive("tau", tau)
    if n == 0:
        return gain(1.0)
    num, den = pade_coefficients(1.0, n, limits=limits)
    unit = _siso_tf(num, den)
    return DelayLTI(
        A=unit.A / t, B1=unit.B1 / t, B2=unit.B2, C1=unit.C1, C2=unit.C2, D11=unit.D11,
        D12=unit.D12, D21=unit.D21, D22=unit.D22, tau=unit.tau,
    )


def pade_moving_integral(tau: float, order: int, *, limits: Limits | None = None) -> DelayLTI:
    """State-space realisation of ``(1 − Padé_n(e^(−tau s)))/s``, the factor ``s`` cancelled.

    With ``Padé_n = D(−s)/D(s)``, ``D(s) − D(−s) = 2 Σ_{k odd} c_k (tau s)^k`` is divisible by
    ``s``: the approximant is ``2 Σ_{k odd} c_k tau^k s^(k−1) / D(s)``, strictly proper of order
    ``n`` with value ``2 c_1 tau = tau`` at 0 (``M_tau(0)``), and no pole at 0. Realised in
    ``σ = tau s`` and scaled back like :func:`pade_delay`. Order 0 gives the zero gain.

    Examples
    --------
    >>> import numpy as np
    >>> M = pade_moving_integral(0.2, 4)
    >>> M.nstates, bool(abs(M.evaluate(0.0) - 0.2) < 1e-15)
    (4, True)
    >>> bool(abs(M.evaluate(2j) - (1 - np.exp(-0.4j)) / 2j) < 1e-9)
    True
    """
    from .construct import _siso_tf, gain

    n = _order(order, "order", limits)
    t = positive("tau", tau)
    if n == 0:
        return gain(0.0)
    _num, den = pade_coefficients(1.0, n, limits=limits)
    c = den[::-1]  # ascending c_k
    odd = np.zeros(n)  # ascending coefficients of 2 Σ_{k odd} c_k σ^(k−1)
    odd[0:n:2] = 2.0 * c[1:n + 1:2]
    unit = _siso_tf(odd[::-1], den)
    return DelayLTI(
        A=unit.A / t, B1=unit.B1 / t, B2=unit.B2, C1=unit.C1 * t, C2=unit.C2, D11=unit.D11 * t,
        D12=unit.D12, D21=unit.D21, D22=unit.D22, tau=unit.tau,
    )


def pade_system(sys: DelayLTI, order: Any = 2, *, limits: Limits | None = None):
    """``sys`` with each delay replaced by its Padé approximant, as a ``control.StateSpace``.

    Point delays get :func:`pade_delay`, distributed channels :func:`pade_moving_integral`.
    """
    import control

    from .algebra import append, select, static_feedback

    orders = [order] * sys.ndelays if np.ndim(order) == 0 else list(order)
    if len(orders) != sys.ndelays:
        raise InvalidParameterError(
            "order", order, f"give one order or one per delay ({sys.ndelays} delays)"
        )
    orders = [_order(o, "order" if np.ndim(order) == 0 else f"order[{i}]", limits)
              for i, o in enumerate(orders)]
    nu, ny, nw = sys.ninputs, sys.noutputs, sys.ndelays
    rational = DelayLTI(
        A=sys.A, B1=np.hstack([sys.B1, sys.B2]), B2=np.zeros((sys.nstates, 0)),
        C1=np.vstack([sys.C1, sys.C2]), C2=np.zeros((0, sys.nstates)),
        D11=np.block([[sys.D11, sys.D12], [sys.D21, sys.D22]]), D12=np.zeros((ny + nw, 0)),
        D21=np.zeros((0, nu + nw)), D22=np.zeros((0, 0)), tau=[],
    )
    if nw:
        blocks = append(rational, *[
            (pade_moving_integral if d else pade_delay)(t, o, limits=limits)
            for t, o, d in zip(sys.tau, orders, sys.distributed, strict=True)])
        # rational inputs [u; w], outputs [y; z]; Padé inputs z, outputs w.
        K = np.zeros((nu + 2 * nw, ny + 2 * nw))
        K[nu:nu + nw, ny + nw:] = np.eye(nw)  # w <- Padé outputs
        K[nu + nw:, ny:ny + nw] = np.eye(nw)  # Padé inputs <- z
        closed = static_feedback(blocks, K)
        rational = select(closed, list(range(ny)), list(range(nu)))
    else:
        rational = select(rational, list(range(ny)), list(range(nu)))
    return control.ss(rational.A, rational.B1, rational.C1, rational.D11)
