"""Per-system matrices of the exact-delay simulator: step choice, exponential integrator, Hermite.

Over one internal step ``[t_k, t_k + h]`` (local variable ``s = θ/h`` in ``[0, 1]``) every input of
the rational part — the external inputs ``u`` and the delayed signals ``w`` — is a polynomial, and
the state is propagated exactly for that polynomial (an exponential integrator; the integrals of
``e^{A(h-θ)} B θ^p`` come from one block matrix exponential, Van Loan 1978).

A delayed signal over a step is the Hermite interpolant of degree ``2m+1`` of ``z`` over an
earlier step, built from exact one-sided derivatives ``z^{(r)}(t_j^+)``, ``z^{(r)}(t_{j+1}^-)``,
``r = 0..m``, which the state gives in closed form:

.. math::

    x^{(r)} = A x^{(r-1)} + B v^{(r-1)},\\qquad z^{(r)} = C_2 x^{(r)} + [D_{21}\\;D_{22}]\\,v^{(r)}.

Every derivative is stored scaled, ``h^r z^{(r)}``. Discontinuities that travel along the delays
(at ``0, τ_i, τ_i + τ_j, ...``) sit on step boundaries when every delay is a multiple of ``h``
(the step is chosen so whenever possible) and are then never interpolated across.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from dataclasses import dataclass
from functools import lru_cache
from math import comb, factorial

import numpy as np

from ..lti import DelayLTI, lower_distributed

__all__ = [
    "Discretisation", "Members", "StepBound", "choose_step", "discretise", "cached",
    "HERMITE_ORDER",
]

#: Number of exact derivatives ``m`` kept at each end of a step (interpolant degree ``2m + 1``).
HERMITE_ORDER = 4


@lru_cache(maxsize=8)
def _hermite_to_monomial(m: int) -> np.ndarray:
    """``T`` with ``c = T d``: monomial coefficients (in ``s``) from end data ``d = [a; b]``.

    ``a_r = p^{(r)}(0)`` and ``b_r = p^{(r)}(1)``, ``r = 0..m``, for ``p`` of degree ``2m+1``.
    """
    q1 = 2 * m + 2
    M = np.zeros((q1, q1))
    for r in range(m + 1):
        M[r, r] = factorial(r)
        for p in range(r, q1):
            M[m + 1 + r, p] = factorial(p) / factorial(p - r)
    T = np.linalg.inv(M)
    T.setflags(write=False)
    return T


def _derivatives_at(m: int, a: float) -> np.ndarray:
    """``R`` with ``R c = [p(a), p'(a), ..., p^{(m)}(a)]`` for monomial coefficients ``c``."""
    q1 = 2 * m + 2
    R = np.zeros((m + 1, q1))
    for r in range(m + 1):
        for p in range(r, q1):
            R[r, p] = factorial(p) / factorial(p - r) * a ** (p - r)
    return R


def _shift(m: int, a: float) -> np.ndarray:
    """``S`` with ``S c`` the coefficients of ``p(a + s)`` in powers of ``s``."""
    q1 = 2 * m + 2
    S = np.zeros((q1, q1))
    for p in range(q1):
        for l in range(p + 1):
            S[l, p] = comb(p, l) * a ** (p - l)
    return S


@dataclass(frozen=True)
class StepBound:
    """The largest internal step meeting the tolerance and what forces it.

    ``cause`` is ``"delay"`` (the smallest delay, ``value`` in s) or ``"mode"`` (the mode of
    modulus ``value`` rad/s); a system without modes and delays has step ``inf``, cause ``None``.
    """

    step: float
    cause: str | None
    value: float

    def describe(self) -> str:
        """``"the smallest delay τ = 0.2 s"`` or ``"the mode at |λ| = 1e+03 rad/s"``."""
        if self.cause == "delay":
            return f"the smallest delay τ = {self.value:.6g} s"
        if self.cause == "mode":
            return f"the mode at |λ| = {self.value:.6g} rad/s"
        return "nothing"


def choose_step(sys: DelayLTI, tol: float, m: int = HERMITE_ORDER) -> StepBound:
    """Largest internal step meeting ``tol`` for the delayed signals (before grid alignment).

    Between the discontinuities that the grid resolves, a delayed signal ``z`` is a sum of the
    modes ``e^{λ_i t}`` of ``A`` times polynomials. A mode of modulus ``ω = |λ_i|`` enters ``z``
    with an amplitude of about ``|G_z(jω)|`` per unit step of the inputs ``[u; w]``
    (``G_z(s) = C_2 (sI - A)^{-1} [B_1 B_2]``, evaluated without eigenvectors, so defective or
    clustered modes are fine; resonant modes are over-estimated by about ``1/(2ζ)``), and the
    Hermite interpolant of degree ``2m+1`` misses a fraction ``(ωh)^{2m+2}/((2m+2)! 2^{2m+2})``
    of it. The outputs are sampled where the delayed signals are exact (grid points), so the
    interpolation error acts only through the state equation, which integrates it: weight
    ``1/ω``. The step is the largest ``h`` keeping ``|G_z(jω)|/ω`` times the missed fraction below
    ``tol`` for every mode, and never more than the smallest delay. Polynomial content (modes at
    0) is interpolated exactly and sets no bound. The estimate is a heuristic; the tests check the
    resulting accuracy against closed forms and an independent reference.
    """
    if sys.ndelays == 0:
        return StepBound(float("inf"), None, float("nan"))
    tau_min = float(np.min(sys.tau))
    by_delay = StepBound(tau_min, "delay", tau_min)
    if sys.nstates == 0:
        return by_delay
    lam = np.abs(np.linalg.eigvals(sys.A))
    omega = np.unique(lam[lam > 1e-9 * max(1.0, float(np.max(lam)))])
    if omega.size == 0:
        return by_delay
    B = np.hstack([sys.B1, sys.B2])
    jw = 1j * omega[:, None, None] * np.eye(sys.nstates) - sys.A
    g = sys.C2 @ np.linalg.solve(jw, np.broadcast_to(B, (omega.size,) + B.shape))
    amplitude = np.max(np.abs(g), axis=(1, 2)) / omega
    q = 2 * m + 2
    with np.errstate(divide="ignore"):
        bound = (tol * factorial(q) * 2.0**q / amplitude) ** (1.0 / q) / omega
    k = int(np.argmin(bound))
    if bound[k] < tau_min:
        return StepBound(float(bound[k]), "mode", float(omega[k]))
    return by_delay


def _gamma(A: np.ndarray, blocks: list[tuple[np.ndarray, int]], length: float,
           h: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """``e^{AL}`` and, per block ``(B, q)``, ``G[p] = ∫_0^L e^{A(L-σ)} B (σ/h)^p dσ``, ``p < q``.

    One matrix exponential of the block matrix (Van Loan)

    ``[[A L, B_1 L, 0, ..., B_2 L, 0, ...], [0, 0, I, ...], ...]``

    with a nilpotent chain of ``q`` levels per input block; ``G`` has shape ``(q, n, nb)``.
    """
    n = A.shape[0]
    size = n + sum(q * B.shape[1] for B, q in blocks)
    M = np.zeros((size, size))
    M[:n, :n] = A * length
    starts = []
    col = n
    for B, q in blocks:
        nb = B.shape[1]
        starts.append(col)
        M[:n, col:col + nb] = B * length
        chain = np.arange(col, col + (q - 1) * nb)
        M[chain, chain + nb] = 1.0
        col += q * nb
    from scipy.linalg import expm  # lazily: scipy is not needed to import smithpred

    E = expm(M) if size else M
    out = []
    for (B, q), c0 in zip(blocks, starts, strict=True):
        nb = B.shape[1]
        G = np.zeros((q, n, nb))
        for p in range(q):
            G[p] = E[:n, c0 + p * nb:c0 + (p + 1) * nb] * factorial(p) * (length / h) ** p
        out.append(G)
    return E[:n, :n], out


@dataclass(frozen=True)
class Members:
    """The rational parts of several systems of one structure (leading axis: member).

    Same fields as :class:`~smithpred.DelayLTI` (``A`` is ``(members, n, n)``, ``tau`` is
    ``(members, nw)``, ...); :meth:`member` gives one as an object the step choice accepts.
    """

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray
    tau: np.ndarray

    @classmethod
    def of(cls, sys: DelayLTI) -> Members:
        """One DelayLTI as a single member (distributed delays lowered, exact from rest)."""
        sys = lower_distributed(sys)
        return cls(**{name: np.asarray(getattr(sys, name), dtype=float)[None] for name in
                      ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22", "tau")})

    def __len__(self) -> int:
        return self.A.shape[0]

    def member(self, p: int) -> _Member:
        """Member ``p`` (its matrices, for :func:`choose_step`)."""
        return _Member(self.A[p], self.B1[p], self.B2[p], self.C2[p], self.tau[p])

    def take(self, index: np.ndarray) -> Members:
        """The members at ``index``."""
        return Members(**{name: getattr(self, name)[index] for name in
                          ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22", "tau")})


@dataclass(frozen=True)
class _Member:
    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C2: np.ndarray
    tau: np.ndarray

    @property
    def nstates(self) -> int:
        return self.A.shape[0]

    @property
    def ndelays(self) -> int:
        return self.tau.size


@dataclass(frozen=True)
class Discretisation:
    """Matrices of one simulation run (see the module docstring); built by :func:`discretise`.

    Every array has a leading member axis (one member for a single system). Shapes use ``n``
    states, ``nu`` inputs, ``ny`` outputs, ``nw`` delays, ``q1 = 2m+2`` Hermite data per step,
    ``m1 = m+1`` derivatives and ``L`` entries of the step vector (see the kernel).
    """

    h: float
    m: int
    lags: np.ndarray          # (nw,) int: τ_i = lags_i h + δ_i
    fractional: np.ndarray    # (nw,) bool: δ_i > 0
    aslot: np.ndarray         # (nw,) int: slot of delay i among the fractional ones, or -1
    Phi: np.ndarray           # (n, n) e^{Ah}
    GuL: np.ndarray           # (n, nu) weight of u(t_k+) (linear input over the step)
    GuR: np.ndarray           # (n, nu) weight of u(t_{k+1}-)
    GwB: np.ndarray           # (nw, n, q1) weight of the data of step k - lags_i
    GwA: np.ndarray           # (nw, n, q1) weight of the data of step k - lags_i - 1 (fractional)
    EA: np.ndarray            # (nw, m1, q1) derivatives at offset h - δ_i of a stored step
    P: np.ndarray             # (m1, nw, n) C2 (hA)^r
    Q: np.ndarray             # (m1, m1, nw, nu + nw) weights of the scaled input derivatives
    C1: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    Mx: np.ndarray            # (n, L) x_{k+1} = Mx S_k, S = [x; u_k; u_{k+1}; B data; A data]
    N0: np.ndarray            # (m1 nw, L) left end data of step k (row r nw + i) = N0 S_k
    N1: np.ndarray            # (m1 nw, L) right end data = N1 S_k with x_{k+1} in S's x slot
    Nout: np.ndarray          # (ny, L) outputs at t_k = Nout S_k


def _stepping_matrices(sys: Members, m: int, fractional: np.ndarray, aslot: np.ndarray,
                       Phi, GuL, GuR, GwB, GwA, EA, P, Q) -> dict:
    """The recursion as dense products with the step vector ``S_k`` (see the kernel).

    ``S_k = [x_k; u(t_k); u(t_{k+1}); B_k; A_k]``: ``B_k`` holds, per delay, the stored end data
    of step ``k - lags_i`` (the step the delayed signal comes from) and ``A_k`` that of the step
    before it (for the delays fractional in some member, slot ``aslot_i``). Every quantity of
    step ``k`` is linear in ``S_k``: the state ``x_{k+1}`` (``Mx``), the outputs (``Nout``), the
    delayed signals' end data (``W S``, a copy for whole delays and ``EA`` for fractional ones)
    and so the left and right end data of the delay inputs ``z`` (``N0``, ``N1``), from ``P``
    and ``Q``.
    """
    npm, n, nu = sys.B1.shape
    nw, ny = sys.tau.shape[1], sys.C1.shape[1]
    q1, m1 = 2 * m + 2, m + 1
    nwq = nw * q1
    bbase = n + 2 * nu
    abase = bbase + nwq
    L = abase + q1 * int(np.sum(aslot >= 0))
    Mx = np.zeros((npm, n, L))
    Mx[:, :, :n] = Phi
    Mx[:, :, n:n + nu] = GuL
    Mx[:, :, n + nu:bbase] = GuR
    WL = np.zeros((npm, m1, nw, L))  # delayed data at the left end (t_k+) of step k
    WR = np.zeros((npm, m1, nw, L))  # at the right end (t_{k+1}-)
    for i in range(nw):
        b0 = bbase + i * q1
        Mx[:, :, b0:b0 + q1] = GwB[:, i]
        whole = ~fractional[:, i]
        for l in range(m1):
            WL[whole, l, i, b0 + l] = 1.0
            WR[whole, l, i, b0 + m1 + l] = 1.0
        if aslot[i] >= 0:
            a0 = abase + aslot[i] * q1
            frac = fractional[:, i]
            Mx[frac, :, a0:a0 + q1] = GwA[frac, i]
            WL[frac, :, i, a0:a0 + q1] = EA[frac, i]
            WR[frac, :, i, b0:b0 + q1] = EA[frac, i]
    N0 = np.zeros((npm, m1 * nw, L))
    N1 = np.zeros((npm, m1 * nw, L))
    uk, uk1 = slice(n, n + nu), slice(n + nu, bbase)
    for r in range(m1):
        for i in range(nw):
            ri = r * nw + i
            N0[:, ri, :n] = P[:, r, i]
            N1[:, ri, :n] = P[:, r, i]
            for l in range(r + 1):
                qu, qw = Q[:, r, l, i, :nu], Q[:, r, l, i, nu:]
                if l == 0:
                    N0[:, ri, uk] += qu
                    N1[:, ri, uk1] += qu
                elif l == 1:
                    for N in (N0, N1):
                        N[:, ri, uk1] += qu
                        N[:, ri, uk] -= qu
                N0[:, ri] += (qw[:, None, :] @ WL[:, l])[:, 0]
                N1[:, ri] += (qw[:, None, :] @ WR[:, l])[:, 0]
    Nout = np.zeros((npm, ny, L))
    Nout[:, :, :n] = sys.C1
    Nout[:, :, uk] = sys.D11
    Nout += sys.D12 @ WL[:, 0]
    return {"Mx": Mx, "N0": N0, "N1": N1, "Nout": Nout}


def _lags(tau: np.ndarray, h: float, max_lag: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Whole steps and fractional remainders of the delays: ``τ = lags·h + δ``."""
    ratio = tau / h
    if max_lag is not None:
        ratio = np.minimum(ratio, float(max_lag + 1))
    lags = np.floor(ratio + 1e-9).astype(np.int64)
    delta = np.where(np.abs(ratio - np.rint(ratio)) <= 1e-9, 0.0, (ratio - lags) * h)
    lags = np.where(delta == 0.0, np.rint(ratio), lags).astype(np.int64)
    return lags, delta


def discretise(sys: DelayLTI | Members, h: float, m: int = HERMITE_ORDER,
               max_lag: int | None = None) -> Discretisation:
    """Precompute every matrix of the stepping recursion for step ``h`` (one or many members).

    A delay longer than ``max_lag`` steps (the run's length) never delivers a value during the
    run: it is kept as ``max_lag + 1`` whole steps, so the history stays as short as the run.
    """
    mem = sys if isinstance(sys, Members) else Members.of(sys)
    npm, n, nu = mem.B1.shape
    nw = mem.tau.shape[1]
    q1, m1 = 2 * m + 2, m + 1
    T = _hermite_to_monomial(m)
    lags, delta = _lags(mem.tau, h, max_lag)
    fractional = delta > 0
    aslot = np.full(nw, -1, dtype=np.int64)
    used = np.flatnonzero(np.any(fractional, axis=0))
    aslot[used] = np.arange(used.size)
    Phi = np.zeros((npm, n, n))
    GuL, GuR = np.zeros((npm, n, nu)), np.zeros((npm, n, nu))
    GwB = np.zeros((npm, nw, n, q1))
    GwA = np.zeros((npm, nw, n, q1))
    EA = np.zeros((npm, nw, m1, q1))
    P = np.zeros((npm, m1, nw, n))
    Q = np.zeros((npm, m1, m1, nw, nu + nw))
    for p in range(npm):
        A, B1, B2 = mem.A[p], mem.B1[p], mem.B2[p]
        # one exponential: e^{Ah}, the linear-input weights of u and the full-step weights of w
        Phi[p], (Gu, Gw) = _gamma(A, [(B1, 2), (B2, q1)], h, h)
        GuL[p], GuR[p] = Gu[0] - Gu[1], Gu[1]
        for i in range(nw):
            if not fractional[p, i]:
                GwB[p, i] = Gw[:, :, i].T @ T
                continue
            b = B2[:, i:i + 1]
            d = float(delta[p, i])
            a = (h - d) / h
            E_rest, (G_rest,) = _gamma(A, [(b, q1)], h - d, h)
            GwB[p, i] = G_rest[:, :, 0].T @ T
            Gd = _gamma(A, [(b, q1)], d, h)[1][0][:, :, 0]  # (q1, n): powers of θ/h on [0, δ]
            GwA[p, i] = E_rest @ Gd.T @ _shift(m, a) @ T
            EA[p, i] = _derivatives_at(m, a) @ T
        hA = A * h
        B = np.hstack([B1, B2])
        D2 = np.hstack([mem.D21[p], mem.D22[p]])
        powers = [mem.C2[p].copy()]
        for _ in range(m):
            powers.append(powers[-1] @ hA)
        for r in range(m1):
            P[p, r] = powers[r]
            Q[p, r, r] = D2
            for l in range(r):
                Q[p, r, l] = powers[r - 1 - l] @ (B * h)
    arrays = _stepping_matrices(mem, m, fractional, aslot, Phi, GuL, GuR, GwB, GwA, EA, P, Q)
    arrays |= {"lags": lags, "fractional": fractional, "aslot": aslot, "Phi": Phi, "GuL": GuL,
               "GuR": GuR, "GwB": GwB, "GwA": GwA, "EA": EA, "P": P, "Q": Q, "C1": mem.C1,
               "D11": mem.D11, "D12": mem.D12}
    for key, arr in arrays.items():  # contiguous, read-only: ready for the kernel and a cache
        kind = arr.dtype if key in ("lags", "fractional", "aslot") else float
        arrays[key] = np.array(arr, dtype=kind, order="C")
        arrays[key].setflags(write=False)
    return Discretisation(h=h, m=m, **arrays)


_CACHE: OrderedDict = OrderedDict()
_CACHE_SIZE = 32
_CACHE_LOCK = threading.Lock()


def _system_key(sys: DelayLTI) -> bytes:
    digest = hashlib.blake2b(digest_size=16)
    for name in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22", "tau"):
        arr = np.ascontiguousarray(getattr(sys, name), dtype=float)
        digest.update(repr(arr.shape).encode())
        digest.update(arr.tobytes())
    return digest.digest()


def cached(kind: str, sys: DelayLTI, *args):
    """``choose_step(sys, *args)`` (``kind="step"``) or ``discretise(sys, *args)``
    (``kind="disc"``), memoised on the system's matrices (least recently used of 32).

    Both results are immutable values; repeated simulations of one system (a parameter study,
    a benchmark, a figure with several inputs) then skip the matrix exponentials.
    """
    key = (kind, _system_key(sys), args)
    with _CACHE_LOCK:
        hit = _CACHE.get(key)
        if hit is not None:
            _CACHE.move_to_end(key)
            return hit
    value = choose_step(sys, *args) if kind == "step" else discretise(sys, *args)
    with _CACHE_LOCK:
        _CACHE[key] = value
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return value
