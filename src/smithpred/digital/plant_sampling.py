"""The ZOH-sampled continuous plant with its exact delay (the modified z-transform).

For ``x' = A x + B u(t − Td)``, ``y = C x`` with ``u`` held on ``[kTs, (k+1)Ts)`` and
``Td = (Np + φ)·Ts`` (``0 <= φ < 1``), the delayed input on ``[kTs, (k+1)Ts)`` is ``u[k−Np−1]`` for
the first ``φ·Ts`` and ``u[k−Np]`` after, so exactly

    x[k+1] = Φ x[k] + Γ1 u[k−Np−1] + Γ0 u[k−Np],
    Φ = e^(A Ts),  Γ0 = ∫_0^((1−φ)Ts) e^(Aσ) dσ B,  Γ1 = e^(A(1−φ)Ts) ∫_0^(φTs) e^(Aσ) dσ B.

Between samples, at ``t = kTs + τ``, the same integrals over ``[0, τ]`` give the state exactly
(:meth:`SampledPlant.intersample`). Every matrix comes from one exponential of an augmented matrix
(Van Loan), no quadrature. The plant must be strictly proper (no feedthrough), as every
torque-to-velocity model is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from ..errors import InvalidSystemError
from ..lti import as_delay_lti, series, tf
from ..plant import FlexibleArm

__all__ = ["SampledPlant", "sample_plant", "plant_parts"]


def plant_parts(plant: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(A, B, C, Td) of a FlexibleArm or of a SISO system ``rational · e^(−Td s)``."""
    if isinstance(plant, FlexibleArm):
        core = series(tf([plant.K], [1.0, 0.0]), plant.R0)
        return core.A, core.B1, core.C1, plant.Td
    sys = as_delay_lti(plant)
    if not sys.is_siso:
        raise InvalidSystemError(f"the plant must be SISO; shape {sys.shape}")
    if sys.ndelays == 0:
        if np.any(sys.D11 != 0):
            raise InvalidSystemError("the plant must be strictly proper (no feedthrough)")
        return sys.A, sys.B1, sys.C1, 0.0
    pure_input = (sys.ndelays == 1 and not np.any(sys.B1) and not np.any(sys.D11)
                  and not np.any(sys.C2) and not np.any(sys.D22) and sys.D21[0, 0] == 1.0
                  and not np.any(sys.D12))
    pure_output = (sys.ndelays == 1 and not np.any(sys.B2) and not np.any(sys.D11)
                   and not np.any(sys.D22) and sys.D12[0, 0] == 1.0 and not np.any(sys.C1)
                   and not np.any(sys.D21))
    if pure_input:
        return sys.A, sys.B2, sys.C1, float(sys.tau[0])
    if pure_output:
        return sys.A, sys.B1, sys.C2, float(sys.tau[0])
    raise InvalidSystemError(
        "the plant must be a FlexibleArm or rational · e^(−Td s) (one input or output delay, "
        "strictly proper) for exact sampling"
    )


def _integrals(A: np.ndarray, B: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^(Aτ), ∫_0^τ e^(Aσ) dσ B)."""
    n, m = A.shape[0], B.shape[1]
    big = np.zeros((n + m, n + m))
    big[:n, :n] = A * tau
    big[:n, n:] = B * tau
    E = scipy.linalg.expm(big)
    return E[:n, :n], E[:n, n:]


@dataclass(frozen=True, eq=False)
class SampledPlant:
    """The exact sampled plant (module docstring): ``Phi``, ``Gamma0``, ``Gamma1``, ``C`` and
    the delay ``Td = (Np + phi)·Ts``; ``A``, ``B`` the continuous rational part."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Td: float
    Ts: float
    Np: int
    phi: float
    Phi: np.ndarray
    Gamma0: np.ndarray
    Gamma1: np.ndarray

    def intersample(self, tau: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(E, G1, G0) with ``x(kTs + τ) = E x[k] + G1 u[k−Np−1] + G0 u[k−Np]``, 0 <= τ < Ts."""
        E, _ = _integrals(self.A, self.B, tau)
        split = self.phi * self.Ts
        if tau <= split:
            _, G1 = _integrals(self.A, self.B, tau)
            return E, G1, np.zeros_like(G1)
        Ea, G1a = _integrals(self.A, self.B, split)
        Eb, G0 = _integrals(self.A, self.B, tau - split)
        return E, Eb @ G1a, G0

    def response(self, z: np.ndarray) -> np.ndarray:
        """``C (zI − Φ)^(−1) (Γ0 + Γ1 z^(−1)) z^(−Np)`` at the points z."""
        z = np.asarray(z, complex).reshape(-1)
        n = self.A.shape[0]
        M = z[:, None, None] * np.eye(n)[None] - self.Phi[None]
        rhs = self.Gamma0[None] + self.Gamma1[None] / z[:, None, None]
        x = np.linalg.solve(M, rhs)
        return (self.C[None] @ x)[:, 0, 0] * z ** (-self.Np)


def sample_plant(plant: Any, Ts: float) -> SampledPlant:
    """The ZOH-sampled plant with its delay (module docstring)."""
    A, B, C, Td = plant_parts(plant)
    A, B, C = (np.atleast_2d(np.asarray(x, float)) for x in (A, B, C))
    q = Td / Ts
    if abs(q - round(q)) <= 1e-9 * max(q, 1.0):
        Np, phi = int(round(q)), 0.0
    else:
        Np, phi = int(math.floor(q)), float(q - math.floor(q))
    Phi, _ = _integrals(A, B, Ts)
    Ea, G1a = _integrals(A, B, phi * Ts)
    Eb, G0 = _integrals(A, B, (1.0 - phi) * Ts)
    return SampledPlant(A=A, B=B, C=C, Td=Td, Ts=Ts, Np=Np, phi=phi, Phi=Phi, Gamma0=G0,
                        Gamma1=Eb @ G1a)
