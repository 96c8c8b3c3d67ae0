"""The stepping loop of the exact-delay simulator (compiled by numba when present).

:func:`run_python` is the plain-numpy stepping loop (array products per step). :func:`run_loops`
is the same recursion with every product written out as loops, which numba compiles to tight code
without temporaries; :data:`run` is its compiled form (``numba.njit(cache=True)``, so the machine
code is reused across processes) when the optional ``fast`` extra is installed, and
:func:`run_python` otherwise. Both give the same result up to rounding (tested). The
mathematics is in :mod:`smithpred.simulate._discretise`.
"""

from __future__ import annotations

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

    Same arguments, same recursion, same result up to rounding.
    """
    K = ug.shape[0] - 1
    nu = ug.shape[1]
    nw = lags.size
    n = x0.size
    m1 = P.shape[0]
    q1 = 2 * m1
    ny = C1.shape[0]
    ns = 3
    for i in range(nw):
        if lags[i] + 3 > ns:
            ns = lags[i] + 3
    hist = np.zeros((ns, nw, q1))
    wd = np.zeros((nw, q1))
    v = np.zeros((m1, nu + nw))
    Y = np.zeros((K // nsub + 1, ny))
    x = x0.copy()
    xn = np.zeros(n)
    for k in range(K + 1):
        for i in range(nw):
            j = k - lags[i]
            if not fractional[i]:
                for p in range(q1):
                    wd[i, p] = hist[j % ns, i, p] if j >= 0 else 0.0
            else:
                for r in range(m1):
                    a = 0.0
                    b = 0.0
                    for p in range(q1):
                        if j - 1 >= 0:
                            a += EA[i, r, p] * hist[(j - 1) % ns, i, p]
                        if j >= 0:
                            b += EA[i, r, p] * hist[j % ns, i, p]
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
            if end == 1:
                for a in range(n):
                    acc = 0.0
                    for b in range(n):
                        acc += Phi[a, b] * x[b]
                    for c in range(nu):
                        acc += GuL[a, c] * ug[k, c] + GuR[a, c] * ug[k + 1, c]
                    for i in range(nw):
                        j = k - lags[i]
                        if j >= 0:
                            for p in range(q1):
                                acc += GwB[i, a, p] * hist[j % ns, i, p]
                        if fractional[i] and j - 1 >= 0:
                            for p in range(q1):
                                acc += GwA[i, a, p] * hist[(j - 1) % ns, i, p]
                    xn[a] = acc
                for a in range(n):
                    x[a] = xn[a]
            off = end * m1
            for l in range(m1):
                for c in range(nu):
                    if l == 0:
                        v[l, c] = ug[k + end, c]
                    elif l == 1:
                        v[l, c] = ug[k + 1, c] - ug[k, c]
                    else:
                        v[l, c] = 0.0
                for i in range(nw):
                    v[l, nu + i] = wd[i, off + l]
            for r in range(m1):
                for i in range(nw):
                    acc = 0.0
                    for b in range(n):
                        acc += P[r, i, b] * x[b]
                    for l in range(r + 1):
                        for c in range(nu + nw):
                            acc += Q[r, l, i, c] * v[l, c]
                    hist[k % ns, i, off + r] = acc
    return Y


try:  # numba is the optional ``fast`` extra
    import numba

    HAVE_NUMBA = True
    run = numba.njit(cache=True)(run_loops)
except ImportError:  # pragma: no cover - exercised only without the extra
    HAVE_NUMBA = False
    run = run_python
