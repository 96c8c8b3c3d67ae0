"""Second-order sections in the δ-operator form: discretisation, evaluation, state space.

Definitions
-----------
A section is ``H_i(δ) = (b0 δ² + b1 δ + b2)/(δ² + a1 δ + a2)`` with ``δ = (z − 1)/Ts``, stored as
``[b0, b1, b2, a1, a2]`` and realised as the δ-analogue of the transposed direct form II::

    y = b0 x + s1,   s1 ← s1 + Ts (b1 x − a1 y + s2),   s2 ← s2 + Ts (b2 x − a2 y),

the two additions compensated (Kahan; :func:`run_sections`).

A first-order section has ``b0 = a2 = 0`` or ``b2 = a2 = 0`` (its second state stays exactly 0).
A chain of sections is their product; the gain sits in the first section. Coefficients in δ are of
the size of the continuous ones, so lightly damped or slow poles near ``z = 1`` keep their relative
accuracy in single precision, where direct-form z coefficients (``1 + a1 + a2`` of order
``(p Ts)²``) lose it. High-order polynomials are never formed: sections are built from roots.

Discretisation of a rational continuous system (A, B, C, D)
-----------------------------------------------------------
``"zoh"``: ``W = ∫_0^Ts e^(Aσ) dσ`` (one matrix exponential of ``[[A, I], [0, 0]]·Ts``), then
``A_δ = A W/Ts``, ``B_δ = W B/Ts`` (the ZOH equivalent, poles ``(e^(pTs) − 1)/Ts`` exactly).
``"tustin"``: ``M = (I − A Ts/2)^(−1)``, ``A_δ = M A``, ``B_δ = M B``, ``C_δ = C M``,
``D_δ = D + C M B Ts/2``. Poles are the eigenvalues of A_δ, zeros the finite generalised
eigenvalues of the Rosenbrock pencil, the gain from one evaluation away from every root.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.linalg

from ..errors import InvalidParameterError

__all__ = ["Method", "delta_state_space", "zpk_sections", "sections_from_system",
           "sections_response", "sections_state_space", "run_sections"]

Method = Literal["zoh", "tustin"]


def delta_state_space(A, B, C, D, Ts: float, method: Method):
    """(A_δ, B_δ, C_δ, D_δ) of the discretised system (module docstring)."""
    A, B, C, D = (np.atleast_2d(np.asarray(x, float)) for x in (A, B, C, D))
    n = A.shape[0]
    if method == "zoh":
        big = np.zeros((2 * n, 2 * n))
        big[:n, :n] = A * Ts
        big[:n, n:] = np.eye(n) * Ts
        W = scipy.linalg.expm(big)[:n, n:]
        return A @ W / Ts, W @ B / Ts, C, D
    if method == "tustin":
        M = np.linalg.inv(np.eye(n) - A * Ts / 2)
        return M @ A, M @ B, C @ M, D + C @ M @ B * Ts / 2
    raise InvalidParameterError("method", method, "one of 'zoh', 'tustin'")


def _pairs(roots: np.ndarray) -> list[np.ndarray]:
    """Roots grouped into conjugate pairs, then real roots in pairs (ascending |root|)."""
    roots = np.asarray(roots, complex)
    cplx = roots[roots.imag > 1e-12 * np.maximum(1.0, np.abs(roots))]
    real = np.sort_complex(roots[np.abs(roots.imag) <= 1e-12 * np.maximum(1.0, np.abs(roots))]
                           .real.astype(complex))
    groups = [np.array([c, c.conjugate()]) for c in cplx]
    groups += [real[i:i + 2].real.astype(complex) for i in range(0, real.size, 2)]
    return sorted(groups, key=lambda g: float(np.min(np.abs(g))))


def zpk_sections(zeros: np.ndarray, poles: np.ndarray, gain: float) -> np.ndarray:
    """Sections ``[b0, b1, b2, a1, a2]`` (rows) of ``gain·Π(δ − zeros)/Π(δ − poles)``.

    Pole pairs first take the nearest remaining zero pair (a lightly damped mode is cancelled
    locally), single poles a single zero; the gain goes into the first section. A first-order
    section ``(b0 δ + b1)/(δ + a1)`` is stored as ``[b0, b1, 0, a1, 0]``, a constant k as
    ``[k, 0, 0, 0, 0]``.
    """
    if len(np.asarray(zeros)) > len(np.asarray(poles)):
        raise InvalidParameterError("system", "improper", "a proper system (deg num <= deg den)")
    pgroups = _pairs(poles)
    zgroups = _pairs(zeros)
    chosen: dict[int, np.ndarray] = {}
    for i in sorted(range(len(pgroups)), key=lambda i: -pgroups[i].size):
        size = pgroups[i].size
        cand = [j for j, zg in enumerate(zgroups) if zg.size == size] or \
               [j for j, zg in enumerate(zgroups) if zg.size < size]
        if cand:
            j = min(cand, key=lambda j: float(np.min(np.abs(zgroups[j][:, None]
                                                            - pgroups[i][None, :]))))
            chosen[i] = zgroups.pop(j)
    rows = []
    for i, pg in enumerate(pgroups):
        zg = chosen.get(i, np.zeros(0, complex))
        den = np.real(np.poly(pg))
        num = np.real(np.poly(zg)) if zg.size else np.ones(1)
        if den.size == 3:
            rows.append(np.r_[np.zeros(3 - num.size), num, den[1:]])
        else:
            rows.append(np.r_[np.zeros(2 - num.size), num, 0.0, den[1], 0.0])
    if not rows:
        rows.append(np.array([1.0, 0.0, 0.0, 0.0, 0.0]))
    out = np.array(rows, float)
    out[0, :3] *= gain
    return out


def _pencil_zeros(A, B, C, D) -> np.ndarray:
    n = A.shape[0]
    M = np.block([[A, B], [C, D]])
    Nm = np.zeros_like(M)
    Nm[:n, :n] = np.eye(n)
    w = scipy.linalg.eigvals(M, Nm)
    return w[np.isfinite(w) & (np.abs(w) < 1e12)]


def _tf_eval(A, B, C, D, x: complex) -> complex:
    n = A.shape[0]
    return complex((C @ np.linalg.solve(x * np.eye(n) - A, B) + D)[0, 0])


def sections_from_system(A, B, C, D, Ts: float, method: Method) -> np.ndarray:
    """Sections of a SISO rational continuous system discretised by ``method``."""
    Ad, Bd, Cd, Dd = delta_state_space(A, B, C, D, Ts, method)
    if Ad.shape[0] == 0:
        return zpk_sections(np.zeros(0), np.zeros(0), float(Dd[0, 0]))
    poles = np.linalg.eigvals(Ad)
    zeros = _pencil_zeros(Ad, Bd, Cd, Dd)
    scale = 1.0 + np.max(np.abs(np.r_[poles, zeros]))
    x = 1.7j * scale + 0.3 * scale
    k = _tf_eval(Ad, Bd, Cd, Dd, x) * np.prod(x - poles) / np.prod(x - zeros)
    return zpk_sections(zeros, poles, float(np.real(k)))


def sections_response(sos: np.ndarray, z: np.ndarray, Ts: float) -> np.ndarray:
    """The chain's value at the points z (complex array)."""
    d = (np.asarray(z, complex) - 1.0) / Ts
    out = np.ones(d.shape, complex)
    for b0, b1, b2, a1, a2 in np.asarray(sos, float):
        if a2 == 0 and b2 == 0:
            out *= b0 if a1 == 0 and b1 == 0 else (b0 * d + b1) / (d + a1)
        else:
            out *= (b0 * d * d + b1 * d + b2) / (d * d + a1 * d + a2)
    return out


def sections_state_space(sos: np.ndarray, Ts: float):
    """The chain as a z-domain state space (A, B, C, D): two states per second-order section,
    one per first-order section, none for a constant (the inert states are left out)."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for b0, b1, b2, a1, a2 in np.asarray(sos, float):
        if a2 == 0 and b2 == 0 and a1 == 0 and b1 == 0:
            Ai, Bi, Ci = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0))
        elif a2 == 0 and b2 == 0:
            Ai = np.array([[1 - Ts * a1]])
            Bi = Ts * np.array([[b1 - a1 * b0]])
            Ci = np.array([[1.0]])
        else:
            Ai = np.array([[1 - Ts * a1, Ts], [-Ts * a2, 1.0]])
            Bi = Ts * np.array([[b1 - a1 * b0], [b2 - a2 * b0]])
            Ci = np.array([[1.0, 0.0]])
        Di = np.array([[b0]])
        n, ni = A.shape[0], Ai.shape[0]
        A = np.block([[A, np.zeros((n, ni))], [Bi @ C, Ai]])
        B = np.vstack([B, Bi @ D])
        C = np.hstack([Di @ C, Ci])
        D = Di @ D
    return A, B, C, D


def run_sections(sos: list, state: list, x: float, Ts: float) -> float:
    """One step of the chain (plain Python floats; the order of operations of the C code).

    Each state update ``s ← s + Ts·(...)`` is compensated (Kahan): ``state[i][2:4]`` carry the
    rounding error of the last additions into the next, so the states integrate their increments
    without a systematic rounding drift (the internal-model modes are marginal open-loop).
    """
    for i, (b0, b1, b2, a1, a2) in enumerate(sos):
        s = state[i]
        y = b0 * x + s[0]
        i1 = Ts * (b1 * x - a1 * y + s[1]) - s[2]
        t1 = s[0] + i1
        i2 = Ts * (b2 * x - a2 * y) - s[3]
        t2 = s[1] + i2
        s[2] = (t1 - s[0]) - i1
        s[3] = (t2 - s[1]) - i2
        s[0] = t1
        s[1] = t2
        x = y
    return x
