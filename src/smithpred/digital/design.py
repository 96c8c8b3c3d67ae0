"""The sampled Smith predictor's C0 re-solved in discrete time (the δ-operator form).

Definitions
-----------
With the sample time Ts, the delta operator is ``δ = (z − 1)/Ts`` (``z = 1 + Ts δ``); a rational
function of δ behaves like one of s as ``Ts → 0`` and its roots stay well separated where those
of ``z`` crowd at ``z = 1``. The predictor's moving integral driven by the held signal v is exact
as a window sum (the ZOH equivalent of (1 − e^(−T_w s))/s over the window ``T_w = (N + f)·Ts``,
``0 <= f < 1``)::

    M_d(z) = Ts · (Σ_{i=1..N} z^(−i) + f z^(−N−1)) = (1/δ) · (1 − Δ(z)),
    Δ(z) = z^(−N) ((1 − f) + f z^(−1)),

where ``1/δ = Ts/(z − 1)`` is the ZOH integrator (the model K̂/s without its gain) and Δ the ZOH
equivalent of the window delay (exact for ZOH inputs; the fractional tap is the linear
interpolation between z^(−N) and z^(−N−1)).

The discrete design
-------------------
``C0_d = ñ(δ)/d̃(δ)``. The delay-free model loop ``C0_d/(δ + C0_d)`` gets the characteristic
polynomial ``δ d̃ + ñ = Ã``, ``Ã(δ) = Π (δ − λ_i)`` with ``λ_i = (e^(p_i Ts) − 1)/Ts`` for the
continuous design's closed-loop poles p_i (−a twice and the roots of D): each continuous pole maps
to ``z = e^(p Ts)`` exactly. As in ``docs/math/internal-model-design.md``,
``Cv1_d = C0_d/(1 + C0_d M_d)`` has a pole at z0 iff

    Ψ_d(δ) = (1 + Ts δ)^(N+1) Ã(δ) − ñ(δ) (1 + (1 − f) Ts δ)

vanishes there (Ψ_d is ``δ z^(N+1)`` times the denominator of Cv1_d; ``Ψ_d(0) = 0`` also makes
``d̃ = (Ã − ñ)/δ`` a polynomial). The conditions, linear in the r + 1 coefficients of ñ
(deg ñ = deg d̃ = r, deg Ã = r + 1, r the continuous design's number of real equations):

* ``Ψ_d^(k)(0) = 0`` for ``k = 0..m0`` (type m0: poles at z = 1 of multiplicity m0);
* ``Ψ_d^(k)(δ_i) = 0`` for ``k = 0..m_i − 1``, ``δ_i = (e^(jω_i Ts) − 1)/Ts`` (poles at
  ``z = e^(±jω_i Ts)``: a sampled sinusoid of frequency ω_i is rejected exactly).

Numerics
--------
Taylor coefficients at each point are exact: ``(1 + Ts δ)^(N+1)`` has the closed-form derivatives
``binom(N+1, k) Ts^k z0^(N+1−k)`` with ``z0^(N+1−k) = e^(jω(N+1−k)Ts)`` evaluated directly; the
points δ_i come from ``expm1`` (no cancellation in ``e^(jωTs) − 1``). The real system is row and
column equilibrated before the solve and refused past :data:`COND_LIMIT`;
:func:`condition_residuals` re-checks the conditions from the z-domain roots of the result, an
independent path.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb, factorial

import numpy as np

from ..design.interpolation import COND_LIMIT
from ..design.velocity import VelocityDesign
from ..errors import IllConditionedError

__all__ = ["DiscreteC0", "discrete_c0", "condition_residuals"]


@dataclass(frozen=True, eq=False)
class DiscreteC0:
    """C0 of the sampled predictor in δ (see the module docstring).

    Attributes
    ----------
    numerator, denominator : numpy.ndarray
        ñ(δ) and d̃(δ), descending coefficients (d̃ monic).
    closed_loop_delta_poles : numpy.ndarray
        λ_i, the roots of Ã (the continuous poles mapped by ``(e^(pTs) − 1)/Ts``).
    points : tuple of (complex, int)
        The δ-points of the conditions and how many derivatives vanish there (k = 0..count−1).
    Ts, N, f : float, int, float
        Sample time and the window ``(N + f)·Ts``.
    condition_number : float
        Of the equilibrated real system.
    """

    numerator: np.ndarray
    denominator: np.ndarray
    closed_loop_delta_poles: np.ndarray
    points: tuple[tuple[complex, int], ...]
    Ts: float
    N: int
    f: float
    condition_number: float


def _taylor_poly(asc: np.ndarray, x0: complex, order: int) -> np.ndarray:
    """Ascending Taylor coefficients at x0 of a polynomial given by ascending coefficients."""
    p = np.polynomial.polynomial
    c = np.asarray(asc, dtype=complex)
    out = np.zeros(order + 1, dtype=complex)
    for k in range(order + 1):
        out[k] = p.polyval(x0, c) / factorial(k)
        c = p.polyder(c) if c.size > 1 else np.zeros(1, dtype=complex)
    return out


def _taylor_power(Ts: float, n: int, theta: float, order: int) -> np.ndarray:
    """Taylor coefficients in δ of (1 + Ts δ)^n at the point where 1 + Ts δ = e^(jθ)."""
    return np.array([comb(n, k) * Ts**k * np.exp(1j * theta * (n - k)) if k <= n else 0.0
                     for k in range(order + 1)], dtype=complex)


def _mul(x: np.ndarray, y: np.ndarray, order: int) -> np.ndarray:
    return np.convolve(x, y)[: order + 1]


def discrete_c0(design: VelocityDesign, Ts: float, N: int, f: float) -> DiscreteC0:
    """Re-solve the design's interpolation conditions for the sampled predictor.

    Parameters
    ----------
    design : VelocityDesign
        Its closed-loop poles, type and sinusoids are kept.
    Ts : float
        Sample time (s).
    N, f : int, float
        The predictor window is ``(N + f)·Ts`` (N >= 1, 0 <= f < 1).

    Returns
    -------
    DiscreteC0

    Raises
    ------
    IllConditionedError
        If the equilibrated system's condition number exceeds COND_LIMIT.
    """
    poles = np.concatenate([[-design.a, -design.a], np.asarray(design.free_poles, complex)])
    lam = np.expm1(poles * Ts) / Ts
    A_asc = np.real_if_close(np.poly(lam)[::-1], tol=1e6).real
    points = [(0j, 0.0, design.system_type + 1)]
    points += [(np.expm1(1j * w * Ts) / Ts, w * Ts, m) for w, m in design.sinusoids]
    r1 = A_asc.size - 1  # unknowns: ñ_0..ñ_r, r + 1 = deg Ã
    rows, rhs = [], []
    for x0, theta, count in points:
        K = count - 1
        tE = _taylor_power(Ts, N + 1, theta, K)
        lhs = _mul(tE, _taylor_poly(A_asc, x0, K), K)
        lin = _taylor_poly(np.array([1.0, (1.0 - f) * Ts]), x0, K)
        cols = [_mul(_taylor_poly(np.r_[np.zeros(j), 1.0], x0, K), lin, K) for j in range(r1)]
        for k in range(count):
            for part in ((np.real, np.imag) if x0 != 0 else (np.real,)):
                rows.append([part(c[k]) for c in cols])
                rhs.append(part(lhs[k]))
    M, b = np.array(rows), np.array(rhs)
    if M.shape != (r1, r1):  # pragma: no cover - guaranteed by the counting in the docstring
        raise IllConditionedError(f"the discrete conditions are not square: {M.shape}")
    rs = 1.0 / np.max(np.abs(M), axis=1)
    S = M * rs[:, None]
    cs = 1.0 / np.max(np.abs(S), axis=0)
    S = S * cs[None, :]
    cond = float(np.linalg.cond(S))
    if not np.isfinite(cond) or cond > COND_LIMIT:
        raise IllConditionedError(
            f"the discrete interpolation system is too ill-conditioned (condition number "
            f"{cond:.3g} > {COND_LIMIT:.0e}); choose a larger Ts or a smaller design"
        )
    n_asc = np.linalg.solve(S, b * rs) * cs
    d_asc = (A_asc - np.r_[n_asc, 0.0])[1:]
    return DiscreteC0(
        numerator=n_asc[::-1].copy(), denominator=d_asc[::-1].copy(),
        closed_loop_delta_poles=lam,
        points=tuple((complex(x0), int(c)) for x0, _, c in points),
        Ts=float(Ts), N=int(N), f=float(f), condition_number=cond,
    )


def condition_residuals(c0_num: np.ndarray, c0_den: np.ndarray, Ts: float, N: int, f: float,
                        points: tuple[tuple[complex, int], ...]) -> np.ndarray:
    """Relative residuals of the conditions for ``C0_d = c0_num(δ)/c0_den(δ)`` (descending).

    ``Ψ_d = (1 + Ts δ)^(N+1) (δ·den + num) − num·(1 + (1 − f) Ts δ)`` and its derivatives
    ``k = 0..count − 1`` at each point, each divided by the sum of the magnitudes of its two terms.
    Computed from the polynomials given (e.g. those of the realised sections), not from the solve.
    """
    num = np.asarray(c0_num, float)[::-1]
    den = np.asarray(c0_den, float)[::-1]
    char = np.polynomial.polynomial.polyadd(np.r_[0.0, den], num)
    out = []
    for x0, count in points:
        K = count - 1
        theta = float(np.angle(1.0 + Ts * x0))
        first = _mul(_taylor_power(Ts, N + 1, theta, K), _taylor_poly(char, x0, K), K)
        second = _mul(_taylor_poly(num, x0, K),
                      _taylor_poly(np.array([1.0, (1.0 - f) * Ts]), x0, K), K)
        for k in range(count):
            scale = abs(first[k]) + abs(second[k])
            out.append(abs(first[k] - second[k]) / scale if scale > 0 else 0.0)
    return np.array(out)
