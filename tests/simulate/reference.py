"""Independent method-of-steps reference for DelayLTI step responses (a test helper).

Between breakpoints ``k·base`` (every delay a multiple of ``base`` ≤ the smallest delay), the
delayed signals are known functions of the past, so the rational part is an ordinary ODE. Each
interval is integrated with ``scipy.integrate.solve_ivp`` (DOP853, tight tolerances) and its dense
output kept; ``w_i(t) = z_i(t − τ_i)`` is evaluated from the dense output of the interval that
holds ``t − τ_i`` (chosen per interval, so one-sided limits at breakpoints are respected), with
``z = C2 x + D21 u + D22 w`` evaluated recursively along the non-zero entries of ``D22``.

Several constant inputs (the columns of ``u0``) are integrated side by side in one ODE (the
system is linear, so they do not interact); for speed the DOP853 dense output, which is linear in
its stored ``y_old`` and ``F`` (scipy's ``Dop853DenseOutput``), is projected once onto ``z``.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np
from scipy.integrate import solve_ivp

from smithpred.lti import lower_distributed


class _History:
    """``(C2 x(t))_i`` for every input column on one interval (projected dense output).

    Per DOP853 step the interpolant ``y_old + x(F_6 + (1-x)(F_5 + x(...)))``, ``x = (t-t_old)/h``,
    is projected onto ``z`` and rewritten in powers of ``x`` (plain floats, for speed).
    """

    def __init__(self, sol, C2: np.ndarray, ncol: int):
        n = C2.shape[1]
        self.t_old = [float(ip.t_old) for ip in sol.interpolants]
        self.h = [float(ip.h) for ip in sol.interpolants]
        self.coef = []
        for ip in sol.interpolants:
            poly = np.zeros((1, C2.shape[0], ncol))  # ascending powers of x
            for m, f in enumerate(np.asarray(ip.F)[::-1]):
                poly = poly.copy()
                poly[0] += C2 @ f.reshape(n, ncol)
                factor = [0.0, 1.0] if m % 2 == 0 else [1.0, -1.0]
                nxt = np.zeros((poly.shape[0] + 1,) + poly.shape[1:])
                nxt[:-1] += factor[0] * poly
                nxt[1:] += factor[1] * poly
                poly = nxt
            poly[0] += C2 @ np.asarray(ip.y_old).reshape(n, ncol)
            # coef[i][c] = descending coefficients for component i, column c
            self.coef.append(np.transpose(poly[::-1], (1, 2, 0)).tolist())

    def component(self, i: int, t: float) -> list[float]:
        k = min(max(bisect_right(self.t_old, t) - 1, 0), len(self.t_old) - 1)
        x = (t - self.t_old[k]) / self.h[k]
        out = []
        for c in self.coef[k][i]:
            y = 0.0
            for a in c:
                y = y * x + a
            out.append(y)
        return out


class MethodOfSteps:
    """Responses of ``sys`` at rest to constant inputs (columns of ``u0``) applied at t = 0."""

    def __init__(self, sys, u0, t_end: float, base: float, rtol: float = 1e-10,
                 atol: float = 1e-12):
        # moving integrals as an integrator and a point delay: exact from rest
        self.sys = sys = lower_distributed(sys)
        u0 = np.asarray(u0, dtype=float)
        self.u0 = u0.reshape(sys.ninputs, -1)
        self.ncol = ncol = self.u0.shape[1]
        self.base = base
        self.lags = np.rint(sys.tau / base).astype(int)
        if not np.allclose(self.lags * base, sys.tau, rtol=0, atol=1e-12) or self.lags.min() < 1:
            raise ValueError("every delay must be a positive multiple of base")
        self.nint = int(np.ceil(t_end / base - 1e-9))
        self.sols, self.hist = [], []
        self.du = (sys.D21 @ self.u0).tolist()
        self.feed = [[(int(l), float(sys.D22[i, l])) for l in np.flatnonzero(sys.D22[i])]
                     for i in range(sys.ndelays)]
        self.steps = 0
        n = sys.nstates
        x = np.zeros(n * ncol)
        Bu = sys.B1 @ self.u0
        A, B2 = sys.A, sys.B2
        for k in range(self.nint):
            def rhs(t, xx, k=k):
                X = xx.reshape(n, ncol)
                return (A @ X + Bu + B2 @ self.w(k, t)).ravel()

            sol = solve_ivp(rhs, (k * base, (k + 1) * base), x, method="DOP853", rtol=rtol,
                            atol=atol, dense_output=True)
            if not sol.success:
                raise RuntimeError(sol.message)
            self.sols.append(sol.sol)
            self.hist.append(_History(sol.sol, sys.C2, ncol))
            self.steps += sol.t.size - 1
            x = sol.y[:, -1]

    def w(self, k: int, t: float) -> np.ndarray:
        """Delayed signals ``(nw, ncol)`` at ``t`` inside interval ``k`` (one-sided at its ends)."""
        out = np.zeros((self.sys.ndelays, self.ncol))
        for i in range(self.sys.ndelays):
            out[i] = self.w_i(i, k, t)
        return out

    def w_i(self, i: int, k: int, t: float) -> list[float]:
        j = k - self.lags[i]
        return self.z_i(i, j, t - self.sys.tau[i]) if j >= 0 else [0.0] * self.ncol

    def z_i(self, i: int, j: int, t: float) -> list[float]:
        """``z_i`` at ``t`` in interval ``j``; recurses only along non-zero ``D22[i, l]``."""
        z = [a + b for a, b in zip(self.hist[j].component(i, t), self.du[i], strict=True)]
        for l, g in self.feed[i]:
            z = [a + g * b for a, b in zip(z, self.w_i(l, j, t), strict=True)]
        return z

    def outputs(self, t: np.ndarray) -> np.ndarray:
        """Outputs ``(ncol, ny, len(t))`` (right limits at breakpoints)."""
        s = self.sys
        n = s.nstates
        y = np.zeros((self.ncol, s.noutputs, t.size))
        for m, tt in enumerate(t):
            k = min(int(np.floor(tt / self.base + 1e-9)), self.nint - 1)
            X = self.sols[k](tt).reshape(n, self.ncol)
            y[:, :, m] = (s.C1 @ X + s.D11 @ self.u0 + s.D12 @ self.w(k, tt)).T
        return y
