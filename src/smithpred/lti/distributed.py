"""Distributed delays: the moving integral ``M_T(s) = (1 − e^(−Ts))/s`` as an exact element.

A distributed channel of a :class:`~smithpred.lti.system.DelayLTI` closes
``w_i(t) = ∫_{t−τ_i}^t z_i(σ) dσ`` (``Δ_i = M_τi``), the window integral of the Smith
predictor's inner loop (2.3), (2.34) (``docs/math/smith-predictor.md``). Evaluated exactly and
stably (:func:`~smithpred.lti.system.moving_integral_response`); as a transfer function it is
entire, so the characteristic function of a loop built with it has no root at ``s = 0`` from the
window.

:func:`lower_distributed` realises every distributed channel with an integrator and a point delay
for consumers that only know point delays (the simulator, the spectral root finder).
"""

from __future__ import annotations

import numpy as np

from .._checks import nonnegative
from .construct import gain
from .system import DelayLTI

__all__ = ["moving_integral", "lower_distributed"]


def moving_integral(T: float) -> DelayLTI:
    """The moving integral ``M_T(s) = (1 − e^(−Ts))/s``: ``y(t) = ∫_{t−T}^t u(σ) dσ``.

    One distributed delay channel, no states: exact, entire (value ``T`` at 0), no hidden root.
    ``T = 0`` gives the zero gain.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> M = sp.moving_integral(0.2)
    >>> M.distributed, M.nstates
    ((True,), 0)
    >>> s = 1e-8j                       # M(s) = T − T² s/2 + O(s²) near 0
    >>> bool(abs(M.evaluate(s) - (0.2 - 0.02 * s)) < 1e-17)
    True
    >>> bool(abs(M.evaluate(3j) - (1 - np.exp(-0.6j)) / 3j) < 1e-15)
    True
    """
    t = nonnegative("T", T, "the window length must be finite and >= 0 seconds")
    if t == 0:
        return gain(0.0)
    z = np.zeros
    return DelayLTI(
        A=z((0, 0)), B1=z((0, 1)), B2=z((0, 1)), C1=z((1, 0)), C2=z((1, 0)),
        D11=z((1, 1)), D12=np.ones((1, 1)), D21=np.ones((1, 1)), D22=z((1, 1)), tau=[t],
        distributed=(True,),
    )


def lower_distributed(sys: DelayLTI) -> DelayLTI:
    """The same transfer matrix with every distributed channel an integrator and a point delay.

    Channel ``i`` (distributed, window ``τ_i``) becomes ``w_i = q_i`` with a new state
    ``q_i' = z_i(t) − z_i(t − τ_i)``, the point delay ``z_i(t − τ_i)`` taking the channel's
    place (same index, same ``τ_i``): ``q_i(t) = ∫_{t−τ_i}^t z_i`` exactly from rest (``z = 0``
    before 0, ``q_i(0) = 0``). The realisation gains one state per distributed channel and, with
    it, a hidden characteristic root at ``s = 0`` (the integrator no input-output map sees).
    Systems without distributed channels are returned as they are.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> M = sp.moving_integral(0.5)
    >>> L = sp.lti.lower_distributed(M)
    >>> L.nstates, L.distributed
    (1, (False,))
    >>> s = np.array([0.3j, 2.0 + 1j])
    >>> bool(np.allclose(L.evaluate(s), M.evaluate(s), rtol=1e-14))
    True
    """
    if not sys.has_distributed:
        return sys
    n, nw = sys.nstates, sys.ndelays
    dist = np.flatnonzero(sys.distributed)
    nd = dist.size
    E = np.zeros((nw, nd))  # w_old = E q + F w_new
    E[dist, np.arange(nd)] = 1.0
    F = np.diag([0.0 if d else 1.0 for d in sys.distributed])
    sel = np.eye(nw)[dist]  # rows of the distributed channels
    A = np.block([[sys.A, sys.B2 @ E], [sel @ sys.C2, sel @ sys.D22 @ E]])
    B1 = np.vstack([sys.B1, sel @ sys.D21])
    B2 = np.vstack([sys.B2 @ F, sel @ sys.D22 @ F - sel])
    C1 = np.hstack([sys.C1, sys.D12 @ E])
    C2 = np.hstack([sys.C2, sys.D22 @ E])
    return DelayLTI(
        A=A.reshape(n + nd, n + nd), B1=B1, B2=B2, C1=C1, C2=C2, D11=sys.D11,
        D12=sys.D12 @ F, D21=sys.D21, D22=sys.D22 @ F, tau=sys.tau,
        input_names=sys.input_names, output_names=sys.output_names,
    )
