"""The stepping loop of the exact-delay simulator (compiled by numba when present).

:func:`run_python` is the plain-numpy stepping loop (array products per step). :func:`run_loops`
is the same recursion with every product written out as loops, which numba compiles to tight code
without temporaries; :func:`run` calls its compiled form (``numba.njit(cache=True)``, so the
machine code is reused across processes; numba is imported on first use) when the optional
``fast`` extra is installed, and :func:`run_python` otherwise. Both give the same result up to
rounding (tested). The mathematics is in :mod:`smithpred.simulate._discretise`.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache

import numpy as np

__all__ = ["run", "run_python", "run_loops", "HAVE_NUMBA"]


def run_python(Phi, GuL, GuR, GwB, GwA, EA, P, Q, C1, D11, D12, lags, fractional, ug, nsub, x0):
    """March ``len(ug) - 1`` internal steps from the state ``x0``.

    ``ug`` (K+1, nu) holds the input at the internal grid points (linear in between; ``ug[0]`` is
    the value just after t = 0, the system being at rest before). The history ``hist`` keeps, for
    each of the last steps ``j`` and each delay input ``z_i``, the scaled one-sided derivatives
    ``h^r z_i^{(r)}`` at ``t_j^+`` (columns ``:m1``) and ``t_{j+1}^-`` (columns ``m1:``).

    Returns
    -------
    numpy.ndarray
        Outputs (right limits) at every ``nsub``-th grid point, shape ``(K // nsub + 1, ny)``.
    """
    K = ug.shape[0] - 1
    nu = ug.shape[1]
    nw = lags.size
    m1 = P.shape[0]
    ny = C1.shape[0]
    ns = 3
    for i in range(nw):
        if lags[i] + 3 > ns:
            ns = lags[i] + 3
    hist = np.zeros((ns, nw, 2 * m1))
    wd = np.zeros((nw, 2 * m1))
    v = np.zeros(nu + nw)
    Y = np.zeros((K // nsub + 1, ny))
    x = x0.copy()
    for k in range(K + 1):
        # scaled end data of the delayed signals over step k
        for i in range(nw):
            j = k - lags[i]
            if not fractional[i]:
                if j >= 0:
                    wd[i, :] = hist[j % ns, i, :]
                else:
                    wd[i, :] = 0.0
            else:  # the step straddles steps j - 1 and j: both ends are interior points
                if j - 1 >= 0:
                    wd[i, :m1] = EA[i] @ hist[(j - 1) % ns, i, :]
                else:
                    wd[i, :m1] = 0.0
                if j >= 0:
                    wd[i, m1:] = EA[i] @ hist[j % ns, i, :]
                else:
                    wd[i, m1:] = 0.0
        if k % nsub == 0:
            Y[k // nsub] = C1 @ x + D11 @ ug[k] + D12 @ wd[:, 0].copy()
        if k == K:
            break
        slope = ug[k + 1] - ug[k]
        for end in range(2):
            if end == 1:  # propagate the state exactly over the step
                xn = Phi @ x + GuL @ ug[k] + GuR @ ug[k + 1]
                for i in range(nw):
                    j = k - lags[i]
                    if j >= 0:
                        xn = xn + GwB[i] @ hist[j % ns, i, :]
                    if fractional[i] and j - 1 >= 0:
                        xn = xn + GwA[i] @ hist[(j - 1) % ns, i, :]
                x = xn
            off = end * m1
            for r in range(m1):
                acc = P[r] @ x
                for l in range(r + 1):
                    if l == 0:
                        v[:nu] = ug[k + end]
                    elif l == 1:
                        v[:nu] = slope
                    else:
                        v[:nu] = 0.0
                    for i in range(nw):
                        v[nu + i] = wd[i, off + l]
                    acc = acc + Q[r, l] @ v
                for i in range(nw):
                    hist[k % ns, i, off + r] = acc[i]
    return Y


def run_loops(Phi, GuL, GuR, GwB, GwA, EA, P, Q, C1, D11, D12, lags, fractional, ug, nsub, x0):
    """:func:`run_python` with every product written as a loop (for numba: no temporaries).

    Same arguments, same recursion, same result up to rounding. The state update is one dense
    product ``[Φ, Γ_uL, Γ_uR, Γ_w] [x; u_k; u_{k+1}; w-data]`` and the end data one product
    ``[C2 (hA)^r, Q] [x; v]``; ``C2 (hA)^r x`` is formed once per grid point for both one-sided
    limits, and the left data is copied when the inputs are continuous there.
    """
    K = ug.shape[0] - 1
    nu = ug.shape[1]
    nw = lags.size
    n = x0.size
    m1 = P.shape[0]
    q1 = 2 * m1
    nv = nu + nw
    ny = C1.shape[0]
    ns = 3
    any_fractional = False
    for i in range(nw):
        if lags[i] + 3 > ns:
            ns = lags[i] + 3
        any_fractional = any_fractional or fractional[i]
    nwq = nw * q1
    L = n + 2 * nu + (2 * nwq if any_fractional else nwq)
    Mx = np.zeros((n, L))
    for a in range(n):
        for b in range(n):
            Mx[a, b] = Phi[a, b]
        for c in range(nu):
            Mx[a, n + c] = GuL[a, c]
            Mx[a, n + nu + c] = GuR[a, c]
        for i in range(nw):
            for p in range(q1):
                Mx[a, n + 2 * nu + i * q1 + p] = GwB[i, a, p]
                if any_fractional:
                    Mx[a, n + 2 * nu + nwq + i * q1 + p] = GwA[i, a, p]
    R = m1 * nw
    Pm = np.zeros((R, n))
    Qm = np.zeros((R, m1 * nv))
    for r in range(m1):
        for i in range(nw):
            for b in range(n):
                Pm[r * nw + i, b] = P[r, i, b]
            for l in range(r + 1):
                for c in range(nv):
                    Qm[r * nw + i, l * nv + c] = Q[r, l, i, c]
    S = np.zeros(L)
    hist = np.zeros((ns, nw, q1))
    wd = np.zeros((nw, q1))     # delayed data over the current step (end values, derivatives)
    v = np.zeros(m1 * nv)
    px = np.zeros(R)
    Y = np.zeros((K // nsub + 1, ny))
    x = x0.copy()
    for k in range(K + 1):
        for i in range(nw):
            j = k - lags[i]
            base = n + 2 * nu + i * q1
            for p in range(q1):
                S[base + p] = hist[j % ns, i, p] if j >= 0 else 0.0
                if any_fractional:
                    S[base + nwq + p] = hist[(j - 1) % ns, i, p] if (fractional[i] and j >= 1) \
                        else 0.0
            if not fractional[i]:
                for p in range(q1):
                    wd[i, p] = S[base + p]
            else:
                for r in range(m1):
                    a = 0.0
                    b = 0.0
                    for p in range(q1):
                        a += EA[i, r, p] * S[base + nwq + p]
                        b += EA[i, r, p] * S[base + p]
                    wd[i, r] = a
                    wd[i, m1 + r] = b
        if k % nsub == 0:
            for o in range(ny):
                acc = 0.0
                for b in range(n):
                    acc += C1[o, b] * x[b]
                for c in range(nu):
                    acc += D11[o, c] * ug[k, c]
                for i in range(nw):
                    acc += D12[o, i] * wd[i, 0]
                Y[k // nsub, o] = acc
        if k == K:
            break
        for end in range(2):
            if end == 1:  # propagate the state exactly over the step
                for b in range(n):
                    S[b] = x[b]
                for c in range(nu):
                    S[n + c] = ug[k, c]
                    S[n + nu + c] = ug[k + 1, c]
                for a in range(n):
                    acc = 0.0
                    for b in range(L):
                        acc += Mx[a, b] * S[b]
                    x[a] = acc
            if end == 1 or k == 0:  # else C2 (hA)^r x_k is still there from step k - 1
                for ri in range(R):
                    acc = 0.0
                    for b in range(n):
                        acc += Pm[ri, b] * x[b]
                    px[ri] = acc
            off = end * m1
            same = end == 0 and k > 0  # inputs continuous at t_k: left data = right data
            for l in range(m1):
                for c in range(nu):
                    if l == 0:
                        val = ug[k + end, c]
                    elif l == 1:
                        val = ug[k + 1, c] - ug[k, c]
                    else:
                        val = 0.0
                    same = same and v[l * nv + c] == val
                    v[l * nv + c] = val
                for i in range(nw):
                    same = same and v[l * nv + nu + i] == wd[i, off + l]
                    v[l * nv + nu + i] = wd[i, off + l]
            if same:
                for r in range(m1):
                    for i in range(nw):
                        hist[k % ns, i, r] = hist[(k - 1) % ns, i, m1 + r]
                continue
            for r in range(m1):
                for i in range(nw):
                    ri = r * nw + i
                    acc = px[ri]
                    for c in range((r + 1) * nv):
                        acc += Qm[ri, c] * v[c]
                    hist[k % ns, i, off + r] = acc
    return Y


#: True when the optional ``fast`` extra (numba) is installed; numba is imported on first use.
HAVE_NUMBA = importlib.util.find_spec("numba") is not None


@lru_cache(maxsize=1)
def compiled():
    """:func:`run_loops` compiled by numba (``cache=True``: reused across processes)."""
    import numba

    return numba.njit(cache=True, fastmath=True)(run_loops)


def run(*args):
    """The stepping loop: the numba kernel when numba is installed, else :func:`run_python`."""
    return compiled()(*args) if HAVE_NUMBA else run_python(*args)
