"""The stepping loop of the exact-delay simulator (compiled by numba when present).

:func:`run_numpy` is the plain-numpy stepping loop (array products per step, the matrices of the
derivation). :func:`run_loops` is the same recursion as a few dense products per step with one
step vector, written out as loops, which numba compiles to tight code without temporaries;
:func:`run` calls its compiled form (``numba.njit(cache=True)``, so the
machine code is reused across processes; numba is imported on first use) when the optional
``fast`` extra is installed, and :func:`run_python` otherwise. Both give the same result up to
rounding (tested). The mathematics is in :mod:`smithpred.simulate._discretise`.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache

import numpy as np

__all__ = ["run", "run_compiled", "run_python", "run_numpy", "run_loops", "HAVE_NUMBA"]


def run_numpy(Phi, GuL, GuR, GwB, GwA, EA, P, Q, C1, D11, D12, lags, fractional, ug, nsub, x0):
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


def run_loops(Mx, N0, N1, Nout, lags, fractional, aslot, ug, nsub, x0):
    """:func:`run_numpy`'s recursion as dense products with the step vector, for many members.

    ``Mx``, ``N0``, ``N1``, ``Nout``, ``lags``, ``fractional`` and ``x0`` have a leading member
    axis (the matrices of ``_discretise._stepping_matrices``); every member is driven by the same
    input ``ug``. Per member and step, ``S = [x_k; u_k; u_{k+1}; B; A]`` is filled from the
    history, then ``y_k = Nout S``, the left end data ``N0 S`` (copied from step ``k - 1``'s
    right end data when the inputs are continuous at ``t_k``, which is most steps),
    ``x_{k+1} = Mx S`` and the right end data ``N1 S`` with ``x_{k+1}`` in place of ``x_k``.
    Same recursion as :func:`run_numpy`, same result up to rounding.

    Returns
    -------
    numpy.ndarray
        ``(members, K // nsub + 1, ny)``.
    """
    K = ug.shape[0] - 1
    nu = ug.shape[1]
    npm, n, L = Mx.shape
    nw = lags.shape[1]
    R = N0.shape[1]
    m1 = R // nw if nw else 1
    q1 = 2 * m1
    nwq = nw * q1
    ny = Nout.shape[1]
    bbase = n + 2 * nu
    abase = bbase + nwq
    Y = np.zeros((npm, K // nsub + 1, ny))
    S = np.zeros(L)
    xn = np.zeros(n)
    for mem in range(npm):
        ns = 3
        for i in range(nw):
            if lags[mem, i] + 3 > ns:
                ns = lags[mem, i] + 3
        hist = np.zeros((ns, nwq))  # row j: for each delay i, q1 scaled end data of step j
        for b in range(L):
            S[b] = 0.0
        for b in range(n):
            S[b] = x0[mem, b]
        for k in range(K + 1):
            for c in range(nu):
                S[n + c] = ug[k, c]
                S[n + nu + c] = ug[k + 1, c] if k < K else 0.0
            for i in range(nw):
                j = k - lags[mem, i]
                b0 = bbase + i * q1
                if j >= 0:
                    row = j % ns
                    for p in range(q1):
                        S[b0 + p] = hist[row, i * q1 + p]
                else:
                    for p in range(q1):
                        S[b0 + p] = 0.0
                if aslot[i] >= 0:
                    a0 = abase + aslot[i] * q1
                    if fractional[mem, i] and j >= 1:
                        row = (j - 1) % ns
                        for p in range(q1):
                            S[a0 + p] = hist[row, i * q1 + p]
                    else:
                        for p in range(q1):
                            S[a0 + p] = 0.0
            if k % nsub == 0:
                for o in range(ny):
                    acc = 0.0
                    for b in range(L):
                        acc += Nout[mem, o, b] * S[b]
                    Y[mem, k // nsub, o] = acc
            if k == K:
                break
            now = k % ns
            # inputs continuous at t_k (slope, delayed data): left data = step k - 1's right data
            same = k > 0
            for c in range(nu):
                same = same and ug[k + 1, c] - ug[k, c] == ug[k, c] - ug[k - 1, c]
            for i in range(nw):
                if not same:
                    break
                if fractional[mem, i]:
                    continue  # t_k is interior to a stored step: the data are smooth there
                j = k - lags[mem, i]
                for r in range(m1):
                    left = hist[j % ns, i * q1 + r] if j >= 0 else 0.0
                    right = hist[(j - 1) % ns, i * q1 + m1 + r] if j >= 1 else 0.0
                    same = same and left == right
            if same:
                prev = (k - 1) % ns
                for i in range(nw):
                    for r in range(m1):
                        hist[now, i * q1 + r] = hist[prev, i * q1 + m1 + r]
            else:
                for ri in range(R):
                    acc = 0.0
                    for b in range(L):
                        acc += N0[mem, ri, b] * S[b]
                    hist[now, (ri % nw) * q1 + ri // nw] = acc
            for a in range(n):
                acc = 0.0
                for b in range(L):
                    acc += Mx[mem, a, b] * S[b]
                xn[a] = acc
            for a in range(n):
                S[a] = xn[a]
            for ri in range(R):
                acc = 0.0
                for b in range(L):
                    acc += N1[mem, ri, b] * S[b]
                hist[now, (ri % nw) * q1 + m1 + ri // nw] = acc
    return Y


#: True when the optional ``fast`` extra (numba) is installed; numba is imported on first use.
HAVE_NUMBA = importlib.util.find_spec("numba") is not None


@lru_cache(maxsize=1)
def compiled():
    """:func:`run_loops` compiled by numba (``cache=True``: reused across processes).

    numba keeps the machine code beside this file, or in its user-wide cache directory when
    that is read-only (``NUMBA_CACHE_DIR`` chooses another); with no writable place at all the
    kernel is compiled in memory (about a second, once per process) instead of failing.
    """
    import numba

    try:
        return numba.njit(cache=True, fastmath=True)(run_loops)
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return numba.njit(fastmath=True)(run_loops)


def run_compiled(disc, ug, nsub, x0):
    """The compiled stepping loop for a ``Discretisation`` of one or many members (numba
    required); ``x0`` is ``(members, n)``; returns ``(members, K // nsub + 1, ny)``."""
    return compiled()(disc.Mx, disc.N0, disc.N1, disc.Nout, disc.lags, disc.fractional,
                      disc.aslot, ug, nsub, x0)


def run_python(disc, ug, nsub, x0):
    """The plain-numpy stepping loop (:func:`run_numpy`) for a ``Discretisation``, member by
    member; same arguments and result as :func:`run_compiled`."""
    return np.stack([
        run_numpy(disc.Phi[p], disc.GuL[p], disc.GuR[p], disc.GwB[p], disc.GwA[p], disc.EA[p],
                  disc.P[p], disc.Q[p], disc.C1[p], disc.D11[p], disc.D12[p], disc.lags[p],
                  disc.fractional[p], ug, nsub, x0[p])
        for p in range(disc.Mx.shape[0])
    ])


def run(disc, ug, nsub, x0):
    """The stepping loop: the numba kernel when numba is installed, else :func:`run_python`."""
    return run_compiled(disc, ug, nsub, x0) if HAVE_NUMBA else run_python(disc, ug, nsub, x0)
