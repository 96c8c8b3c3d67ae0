"""The characteristic function of a DelayLTI realisation and its retarded (delay-differential) form.

For the LFT realisation ``x' = A x + B2 w``, ``z = C2 x + D22 w``, ``w_i(t) = z_i(t − τ_i)``
(inputs set to zero), the characteristic function is (``docs/math/delay-systems.md``)

.. math::

    \\chi(s) = \\det\\begin{bmatrix} sI - A & -B_2\\Delta(s) \\\\ -C_2 & I - D_{22}\\Delta(s)
    \\end{bmatrix} = \\det(sI - A)\\,\\det(I - P_{22}(s)\\Delta(s)),

an entire function whose zeros are the characteristic roots of the realisation. When the direct
delay-to-delay paths of ``D22`` form no cycle (every loop through a delay passes through
dynamics), ``det(I − D22 Δ) ≡ 1`` and the realisation is the retarded system
``x' = A x + Σ_k A_k x(t − θ_k)`` (:func:`retarded_form`), ``χ(s) = det(sI − A − Σ A_k e^(−sθ_k))``.
Delay loops closed through ``D22`` alone (neutral systems) are not supported. On a distributed
channel (``DelayLTI.distributed``) ``Δ_i = M_τi(s) = (1 − e^(−sτ_i))/s``, which decays like
``1/|s|``: a ``D22`` cycle through it is not neutral, so only cycles through point delays are.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UnsupportedOperationError
from ..lti import DelayLTI

__all__ = [
    "RetardedForm",
    "characteristic_matrix",
    "characteristic_phase",
    "check_retarded",
    "newton_step",
    "retarded_form",
    "tail_argument",
]


def check_retarded(sys: DelayLTI) -> None:
    """Raise unless every delay loop of ``sys`` passes through dynamics or a distributed channel.

    The test is that ``|D22|`` restricted to the point-delay channels is nilpotent.

    Raises
    ------
    UnsupportedOperationError
        For a neutral realisation (a delay loop closed through ``D22`` alone).
    """
    point = np.flatnonzero(~np.array(sys.distributed, dtype=bool))
    nw = point.size
    if nw == 0:
        return
    pattern = (np.abs(sys.D22[np.ix_(point, point)]) > 0).astype(float)
    if np.any(np.linalg.matrix_power(pattern, nw) > 0):
        raise UnsupportedOperationError(
            "the realisation has a delay loop with no dynamics in it (D22 has a cycle): a "
            "neutral delay system, whose exact stability analysis smithpred does not support"
        )


def characteristic_matrix(sys: DelayLTI, s: np.ndarray) -> np.ndarray:
    """The block matrix ``[[sI − A, −B2 Δ], [−C2, I − D22 Δ]]`` at each point, ``(len, N, N)``."""
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    n, nw = sys.nstates, sys.ndelays
    m = np.zeros((s.size, n + nw, n + nw), dtype=complex)
    m[:, :n, :n] = s[:, None, None] * np.eye(n) - sys.A
    if nw:
        delta = sys.delta(s)
        m[:, :n, n:] = -sys.B2[None, :, :] * delta[:, None, :]
        m[:, n:, :n] = -sys.C2
        m[:, n:, n:] = np.eye(nw) - sys.D22[None, :, :] * delta[:, None, :]
    return m


def newton_step(sys: DelayLTI, s: complex) -> complex:
    """``χ(s)/χ'(s) = 1/tr(M(s)^(-1) M'(s))`` for the block matrix ``M`` of
    :func:`characteristic_matrix`, ``M' = [[I, −B2 Δ'], [0, −D22 Δ']]``: a Newton step on the
    characteristic function itself, distributed channels evaluated exactly (``M_τ'`` included),
    so a loop with moving integrals has no root at 0 from its windows. NaN where ``χ'`` vanishes.

    Raises
    ------
    numpy.linalg.LinAlgError
        When ``M(s)`` is exactly singular (``s`` is a root).
    """
    m = characteristic_matrix(sys, np.array([s]))[0]
    n, nw = sys.nstates, sys.ndelays
    d = np.zeros_like(m)
    d[:n, :n] = np.eye(n)
    if nw:
        dd = sys.delta_derivative(np.array([s]))[0]
        d[:n, n:] = -sys.B2 * dd[None, :]
        d[n:, n:] = -sys.D22 * dd[None, :]
    trace = np.trace(np.linalg.solve(m, d))
    with np.errstate(divide="ignore", invalid="ignore"):
        step = 1.0 / trace
    return complex(step) if np.isfinite(step) else complex(np.nan)


def characteristic_phase(sys: DelayLTI, s: np.ndarray) -> np.ndarray:
    """``χ(s)/|χ(s)|`` at each point (0 where ``χ`` vanishes numerically)."""
    m = characteristic_matrix(sys, s)
    if m.shape[1] == 0:
        return np.ones(m.shape[0], dtype=complex)
    sign, _ = np.linalg.slogdet(m)
    return sign


def tail_argument(sys: DelayLTI, omega: float) -> float | None:
    """Continuous change of ``arg χ(jω)`` from ``ω = omega`` to ``∞``, or None if not certified.

    ``arg det(jωI − A)`` changes by ``Σ_i (π/2 − arg(jω − λ_i))`` (exact when ``omega`` exceeds
    every ``|Im λ_i|``). For the delay factor, if the entrywise modulus ``|P22(jω)|`` has spectral
    radius below one for all larger ω, every eigenvalue ``1 − μ_i`` of ``I − P22 Δ`` stays in the
    right half plane, so the factor's argument moves continuously to 0: its change is
    ``−Σ arg(1 − μ_i(jω))``. The radius is checked on a geometric grid up to ``10^4·omega``;
    the columns of distributed channels are weighted by ``|M_τ(jω)| ≤ min(τ, 2/ω)``.
    """
    lam = np.linalg.eigvals(sys.A) if sys.nstates else np.zeros(0)
    if lam.size and omega <= np.max(np.abs(lam.imag)):
        return None
    rational = float(np.sum(np.pi / 2 - np.angle(1j * omega - lam)))
    if sys.ndelays == 0:
        return rational
    probe = np.geomspace(omega, 1e4 * omega, 200)
    p22 = _p22(sys, 1j * probe)
    dist = np.array(sys.distributed, dtype=bool)
    bound = np.where(dist[None, :], np.minimum(sys.tau[None, :], 2.0 / probe[:, None]), 1.0)
    radius = np.max(np.abs(np.linalg.eigvals(np.abs(p22) * bound[:, None, :])), axis=1)
    if np.any(radius >= 0.9):
        return None
    mu = np.linalg.eigvals(p22[0] * sys.delta(1j * omega)[0][None, :])
    return rational - float(np.sum(np.angle(1.0 - mu)))


def _p22(sys: DelayLTI, s: np.ndarray) -> np.ndarray:
    n = sys.nstates
    out = np.broadcast_to(sys.D22.astype(complex), (s.size, *sys.D22.shape)).copy()
    if n:
        res = np.linalg.solve(s[:, None, None] * np.eye(n) - sys.A,
                              np.broadcast_to(sys.B2, (s.size, *sys.B2.shape)))
        out += sys.C2 @ res
    return out


@dataclass(frozen=True)
class RetardedForm:
    """``x' = A x + Σ_k A_k x(t − θ_k)``: ``thetas`` (distinct, ascending) and ``mats`` ``A_k``."""

    A: np.ndarray
    thetas: np.ndarray
    mats: np.ndarray


def retarded_form(sys: DelayLTI) -> RetardedForm:
    """Eliminate ``w``: ``w = Σ_k (Δ D22)^k Δ C2 x`` (a finite sum when ``|D22|`` is nilpotent).

    Each path ``i0 → i1 → … → ik`` of non-zero ``D22`` entries contributes
    ``B2[:, i0] · D22[i0, i1] ⋯ D22[i_{k−1}, i_k] · C2[i_k, :]`` with delay ``τ_i0 + … + τ_ik``;
    equal delays (to ``1e-12`` relative) are merged. Distributed channels have no such form:
    lower them first (:func:`smithpred.lti.lower_distributed`).

    Raises
    ------
    UnsupportedOperationError
        For a neutral realisation, or one with distributed channels.
    """
    if sys.has_distributed:
        raise UnsupportedOperationError(
            "the realisation has distributed delays (moving integrals); the retarded form needs "
            "point delays: apply smithpred.lti.lower_distributed first"
        )
    check_retarded(sys)
    terms: dict[float, np.ndarray] = {}
    n = sys.nstates
    stack = [(i, i, float(sys.tau[i]), 1.0) for i in range(sys.ndelays)]
    while stack:
        first, last, theta, coef = stack.pop()
        term = coef * np.outer(sys.B2[:, first], sys.C2[last, :])
        key = next((k for k in terms if abs(k - theta) <= 1e-12 * max(k, theta)), theta)
        terms[key] = terms.get(key, np.zeros((n, n))) + term
        for nxt in np.flatnonzero(sys.D22[last, :]):
            stack.append((first, int(nxt), theta + float(sys.tau[nxt]),
                          coef * float(sys.D22[last, nxt])))
    keep = sorted(k for k, m in terms.items() if np.any(m != 0))
    mats = np.array([terms[k] for k in keep]) if keep else np.zeros((0, n, n))
    return RetardedForm(np.array(sys.A, dtype=float), np.array(keep, dtype=float), mats)
