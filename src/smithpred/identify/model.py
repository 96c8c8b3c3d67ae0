"""The parametric arm model of the fits: parameters, exact response, Jacobian, initial values.

The model is (2.2), ``P(s) = K/s · e^(−Td s) · R0(s)`` with the rigid mode and ``n`` flexible
pairs, evaluated in closed form (no Padé). Its logarithm is a sum of simple terms,

.. math::

    \\log P = \\log K − \\log s − T_d s + 2\\log ω_0 − \\log D_0
             + Σ_k [\\log N_k + 2\\log ω_k − 2\\log \\tilde ω_k − \\log D_k],

with ``D0 = s² + 2ζ0ω0 s + ω0²``, ``N_k = s² + 2ζ̃kω̃k s + ω̃k²``, ``D_k = s² + 2ζkωk s + ωk²``,
so its derivatives are exact and cheap (``∂ log P/∂Td = −s``, ``∂ log P/∂ζ0 = −2ω0 s/D0``, ...).

Free variables of the optimiser (``x``): ``log K`` (in [−60, 60]), ``Td ≥ 0``, ``log ω0``
(within a decade of the measured band), then increments ``log(ω̃1/ω0), log(ω1/ω̃1),
log(ω̃2/ω1), ...`` bounded below by 0 (and above by the log-width of that widened band), and
the dampings bounded to (10⁻⁴, 0.999). The frequencies therefore interlace,
``ω0 < ω̃1 < ω1 < ω̃2 < ω2 < ...`` — the ordering of (2.2) and the pole/zero interlacing of a
collocated flexible joint — which also removes the label switching of modes between starts.

Starting values (:func:`candidates`): with ``G = jω·H`` (the integrator removed), ``K`` is the
median of ``|G|`` over the low-frequency lines (below the first 25 % departure of the
median-smoothed ``|G|`` from its low-frequency level) and ``Td`` minus the slope of the
unwrapped phase there. The resonances ``ωk`` are the ``n`` most prominent peaks of the smoothed
``log|G|`` over the trusted lines (signal-to-noise ratio ``w|H| ≥ 3``, or at least half the
best) that rise at least three noise levels (``3/(w|H|)`` in ``log|H|``) above their
surroundings, log-spaced above the low band when fewer peaks stand out. Lightly damped resonances
stand out; the rigid mode and the anti-resonances often do not (on the thesis arm the rigid
peak rises 7 % above its surroundings), so they are searched on a small grid: each ``ω̃k`` the
deepest point between the previous peak and ``ωk`` or ``0.92 ωk``, with ``ζ̃k ∈ {0.05, 0.2}``;
``ω0`` four log-spaced values below ``0.97·min ω̃k`` and ``ζ0 ∈ {0.1, 0.3, 0.6}``; ``ζk = 0.05``.
The fits rank the candidates by their cost and start from the best.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ModellingAssumptionWarning
from ..plant import FlexibleArm

__all__ = ["ArmModel", "candidates"]

_ZMIN, _ZMAX = 1e-4, 0.999


@dataclass(frozen=True)
class ArmModel:
    """The arm with ``n_modes`` flexible pairs as a function of the optimiser's variables."""

    n_modes: int
    omega_lo: float = 0.0
    omega_hi: float = np.inf

    @classmethod
    def for_band(cls, n_modes: int, omega: np.ndarray) -> ArmModel:
        """The model for data on ``omega``: frequencies kept within a decade of the band."""
        return cls(n_modes, float(omega[0]) / 10, float(omega[-1]) * 10)

    @property
    def size(self) -> int:
        """Number of parameters, ``4 + 4 n``."""
        return 4 + 4 * self.n_modes

    def names(self) -> tuple[str, ...]:
        """Parameter names in the order of :meth:`FlexibleArm.parameters`."""
        out = ["K", "Td"]
        for k in range(1, self.n_modes + 1):
            out += [f"omega_tilde{k}", f"zeta_tilde{k}", f"omega{k}", f"zeta{k}"]
        return (*out, "omega0", "zeta0")

    # -------------------------------------------------------------- x <-> physical
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.n_modes
        wlo = np.log(self.omega_lo) if self.omega_lo > 0 else -np.inf
        whi = np.log(self.omega_hi)
        span = whi - wlo
        lo = np.r_[-60.0, 0.0, wlo, np.zeros(2 * n), np.full(1 + 2 * n, _ZMIN)]
        hi = np.r_[60.0, np.inf, whi, np.full(2 * n, span), np.full(1 + 2 * n, _ZMAX)]
        return lo, hi

    def split(self, x: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray]:
        """``K, Td``, the frequency chain ``[ω0, ω̃1, ω1, ...]`` and the matching dampings."""
        n = self.n_modes
        K, Td = float(np.exp(x[0])), float(x[1])
        freqs = np.exp(x[2] + np.cumsum(np.r_[0.0, x[3:3 + 2 * n]]))
        return K, Td, freqs, np.asarray(x[3 + 2 * n:], dtype=float)

    def from_chain(self, K: float, Td: float, freqs: np.ndarray, zetas: np.ndarray) -> np.ndarray:
        lo, hi = self.bounds()
        f = np.maximum.accumulate(np.asarray(freqs, dtype=float))
        x = np.r_[np.log(K), max(Td, 0.0), np.log(f[0]), np.diff(np.log(f)), zetas]
        return np.clip(x, lo, hi)

    def arm(self, x: np.ndarray) -> FlexibleArm:
        """The arm of ``x``; two frequencies the fit made equal (flagged as poor) do not warn."""
        K, Td, f, z = self.split(x)
        modes = tuple((f[1 + 2 * k], z[1 + 2 * k], f[2 + 2 * k], z[2 + 2 * k])
                      for k in range(self.n_modes))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ModellingAssumptionWarning)
            return FlexibleArm(K=K, Td=Td, omega0=f[0], zeta0=z[0], modes=modes)

    def x_of(self, arm: FlexibleArm) -> np.ndarray:
        freqs = [arm.omega0]
        zetas = [arm.zeta0]
        for m in arm.modes:
            freqs += [m.omega_tilde, m.omega]
            zetas += [m.zeta_tilde, m.zeta]
        return self.from_chain(arm.K, arm.Td, np.array(freqs), np.array(zetas))

    def dx_dtheta(self, x: np.ndarray) -> np.ndarray:
        """``∂x/∂θ`` (rows: variables, columns: :meth:`names`), to map Jacobians to θ."""
        K, _, f, _ = self.split(x)
        n = self.n_modes
        col = {name: j for j, name in enumerate(self.names())}
        chain = ["omega0"] + [f"omega_tilde{k // 2 + 1}" if k % 2 == 0 else f"omega{k // 2 + 1}"
                              for k in range(2 * n)]
        zetas = [name.replace("omega", "zeta") for name in chain]
        D = np.zeros((self.size, self.size))
        D[0, col["K"]] = 1.0 / K
        D[1, col["Td"]] = 1.0
        D[2, col["omega0"]] = 1.0 / f[0]
        for i in range(2 * n):
            D[3 + i, col[chain[i + 1]]] = 1.0 / f[i + 1]
            D[3 + i, col[chain[i]]] = -1.0 / f[i]
        for j, name in enumerate(zetas):
            D[3 + 2 * n + j, col[name]] = 1.0
        return D

    # -------------------------------------------------------------- response
    def log_response(self, x: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``log P(s)`` and its Jacobian ``∂ log P/∂x`` (shape ``(len(s), size)``)."""
        K, Td, f, z = self.split(x)
        n = self.n_modes
        s2 = s * s
        J = np.empty((s.size, self.size), dtype=complex)
        J[:, 0] = 1.0
        J[:, 1] = -s
        # d log P / d log(freq_j) for each frequency of the chain, and d/d zeta_j
        dlogf = np.empty((s.size, 1 + 2 * n), dtype=complex)
        dz = np.empty((s.size, 1 + 2 * n), dtype=complex)
        w, zz = f[0], z[0]
        D = s2 + 2 * zz * w * s + w * w
        logP = np.log(K) - np.log(s) - Td * s + 2 * np.log(w) - np.log(D)
        dlogf[:, 0] = 2.0 - w * (2 * zz * s + 2 * w) / D
        dz[:, 0] = -2 * w * s / D
        for k in range(n):
            wt, zt, wr, zr = f[1 + 2 * k], z[1 + 2 * k], f[2 + 2 * k], z[2 + 2 * k]
            N = s2 + 2 * zt * wt * s + wt * wt
            D = s2 + 2 * zr * wr * s + wr * wr
            logP = logP + np.log(N) - np.log(D) + 2 * np.log(wr) - 2 * np.log(wt)
            dlogf[:, 1 + 2 * k] = wt * (2 * zt * s + 2 * wt) / N - 2.0
            dz[:, 1 + 2 * k] = 2 * wt * s / N
            dlogf[:, 2 + 2 * k] = 2.0 - wr * (2 * zr * s + 2 * wr) / D
            dz[:, 2 + 2 * k] = -2 * wr * s / D
        # x[2] = log ω0 moves the whole chain; x[3 + i] moves chain entries i + 1 onwards
        tail = np.cumsum(dlogf[:, ::-1], axis=1)[:, ::-1]
        J[:, 2] = tail[:, 0]
        J[:, 3:3 + 2 * n] = tail[:, 1:]
        J[:, 3 + 2 * n:] = dz
        return logP, J

    def physical_jacobian(self, x: np.ndarray, s: np.ndarray) -> np.ndarray:
        """``∂ log P/∂θ`` for θ in the order of :meth:`names` (shape ``(len(s), size)``)."""
        K, _, f, z = self.split(x)
        _, J = self.log_response(x, s)
        n = self.n_modes
        tail = J[:, 2:3 + 2 * n]
        dlogf = tail - np.c_[tail[:, 1:], np.zeros((s.size, 1))]  # undo the cumulative sum
        dfreq = dlogf / f[None, :]
        dz = J[:, 3 + 2 * n:]
        cols = [J[:, 0] / K, J[:, 1]]
        for k in range(n):
            cols += [dfreq[:, 1 + 2 * k], dz[:, 1 + 2 * k], dfreq[:, 2 + 2 * k], dz[:, 2 + 2 * k]]
        cols += [dfreq[:, 0], dz[:, 0]]
        return np.column_stack(cols)


def _smooth(v: np.ndarray, width: int) -> np.ndarray:
    from scipy.ndimage import median_filter

    return median_filter(v, size=max(1, width), mode="nearest")


def candidates(model: ArmModel, omega: np.ndarray, H: np.ndarray,
               snr: np.ndarray) -> np.ndarray:
    """Candidate starting variables, one per row (module docstring)."""
    import itertools

    from scipy.signal import find_peaks

    G = 1j * omega * H
    L = omega.size
    logm = _smooth(np.log(np.abs(G)), 5 if L >= 40 else 1)
    n0 = max(3, L // 10)
    k0 = float(np.median(logm[:n0]))
    off = np.flatnonzero(np.abs(logm - k0) > np.log(1.25))
    off = off[off >= n0]
    low = max(3, int(off[0]) if off.size else L // 3)
    phase = np.unwrap(np.angle(G[:low]))
    Td = max(0.0, -float(np.polyfit(omega[:low], phase, 1)[0]))
    K = float(np.exp(np.median(np.log(np.abs(G[:low])))))
    r = logm - np.log(K)
    trusted = (snr >= 3.0) | (snr >= 0.5 * np.max(snr))
    idx = np.flatnonzero(trusted)
    last = int(idx[-1]) if idx.size else L - 1
    n = model.n_modes
    peaks, props = find_peaks(r, prominence=0.05)
    real = trusted[peaks] & (props["prominences"] >= 3.0 / np.maximum(snr[peaks], 1e-12))
    peaks, prom = peaks[real], props["prominences"][real]
    keep = np.argsort(prom)[::-1][:n]
    res = sorted(float(omega[p]) for p in peaks[keep])
    edge = float(omega[min(low, last)])
    while len(res) < n:
        res = sorted(res + [float(np.exp(np.log(edge) + (len(res) + 1) / (n + 1)
                                         * np.log(omega[last] / edge)))])
    anti = []
    for k in range(n):
        a = res[k - 1] if k else edge
        between = np.flatnonzero((omega > a) & (omega < res[k]))
        deep = float(omega[between[np.argmin(r[between])]]) if between.size else res[k] * 0.9
        anti.append(sorted({deep, 0.92 * res[k]}))
    top0 = 0.97 * min(a[0] for a in anti) if n else float(omega[last])
    w0s = np.geomspace(min(max(edge, top0 / 4), top0), top0, 4)
    rows = []
    for w0, z0 in itertools.product(w0s, (0.1, 0.3, 0.6)):
        for choice in itertools.product(*[[(wt, zt) for wt in anti[k] for zt in (0.05, 0.2)]
                                          for k in range(n)]):
            chain, zetas = [w0], [z0]
            for k, (wt, zt) in enumerate(choice):
                chain += [wt, res[k]]
                zetas += [zt, 0.05]
            rows.append(model.from_chain(K, Td, np.array(chain), np.array(zetas)))
    return np.array(rows)
