"""Characteristic roots of systems with delays: spectral discretisation refined by Newton.

Each delay of the LFT realisation is a transport equation: ``u_i(t, θ) = z_i(t + θ)`` on
``[−τ_i, 0]`` with ``∂_t u_i = ∂_θ u_i``, fed at ``θ = 0`` by ``z_i = C2_i x + D22_i w`` and read
at ``θ = −τ_i`` as ``w_i``. Collocating every ``u_i`` at extremal Chebyshev nodes (a spectral
discretisation of the infinitesimal generator, in the spirit of Breda, Maset and Vermiglio)
gives a matrix of size ``n + n_w N`` whose rightmost eigenvalues approximate the rightmost
characteristic roots with spectral accuracy. Each is refined by Newton's method on the
characteristic function ``χ`` of the realisation as given (:func:`.charfun.newton_step`, step
``1/tr(M(s)^(-1) M'(s))``), so moving integrals stay exact elements: a realisation with
distributed channels is discretised through its lowered form (an integrator and a point delay
per window, one extra root at 0 each), and those roots at 0, absent from ``χ``, are no attractor
of the refinement. Refined roots are grouped, their multiplicity taken from the
argument principle on a small circle, roots that are not poles of the transfer matrix (hidden
modes of the realisation, ``docs/math/smith-predictor.md``) set apart, and the result checked by
the argument principle on a line just left of the ``n``-th root.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._checks import integer, limits_of
from ..errors import IllConditionedError
from ..limits import Limits, check_memory
from ..lti import DelayLTI, as_delay_lti, lower_distributed
from .charfun import characteristic_phase, newton_step, retarded_form
from .contour import Piece, sample_path, winding_increments
from .stability import is_pole, stability_report

__all__ = ["rightmost_roots"]

#: Roots with ``|e^(-s θ_max)|`` above ``e^20`` (about 5·10^8) are out of reach: there the
#: characteristic function is a difference of huge terms and double precision cannot locate them.
_EXP_LIMIT = 20.0


def _chebyshev(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Extremal Chebyshev nodes ``x_j = cos(jπ/n)`` and the differentiation matrix."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    dx = x[:, None] - x[None, :] + np.eye(n + 1)
    d = np.outer(c, 1.0 / c) / dx
    d -= np.diag(d.sum(axis=1))
    return x, d


def _generator(sys: DelayLTI, degree: int) -> np.ndarray:
    """Collocation matrix of the loop with each delay a transport equation on ``[−τ_i, 0]``.

    The delayed signal ``u_i(t, θ) = z_i(t + θ)`` obeys ``∂_t u_i = ∂_θ u_i`` with the boundary
    value ``u_i(t, 0) = C2_i x + D22_i w`` and ``w_i = u_i(t, −τ_i)``. ``u_i`` is collocated at
    the ``N + 1`` extremal Chebyshev nodes of ``[−τ_i, 0]``; the boundary node is eliminated, so
    the state is ``x`` and ``N`` values per delay: size ``n + n_w N`` (instead of ``n (N + 1)``
    for the state history), the same spectrum.
    """
    n, nw, N = sys.nstates, sys.ndelays, degree
    _, d = _chebyshev(N)
    size = n + nw * N
    big = np.zeros((size, size))
    big[:n, :n] = sys.A
    last = [n + i * N + (N - 1) for i in range(nw)]          # u_i at θ = −τ_i (node N)
    for i in range(nw):
        big[:n, last[i]] += sys.B2[:, i]
    for i, tau in enumerate(sys.tau):
        rows = slice(n + i * N, n + (i + 1) * N)              # nodes 1..N of delay i
        scale = 2.0 / float(tau)
        big[rows, n + i * N:n + (i + 1) * N] += scale * d[1:, 1:]
        # boundary node u_i(0) = C2_i x + Σ_k D22_ik u_k(−τ_k)
        coupling = scale * d[1:, 0]
        big[rows, :n] += np.outer(coupling, sys.C2[i, :])
        for k in range(nw):
            if sys.D22[i, k] != 0:
                big[rows, last[k]] += coupling * sys.D22[i, k]
    return big


def _newton(sys: DelayLTI, s: complex, iterations: int = 60) -> complex | None:
    """Newton on ``χ`` (:func:`.charfun.newton_step`), stopping at convergence or at the noise
    floor (steps that stop shrinking); None unless the last step was below
    ``10^-6·(1 + |s|)`` (a double root converges linearly and stalls near ``sqrt(eps)``)."""
    previous = np.inf
    for _ in range(iterations):
        try:
            step = newton_step(sys, s)
        except np.linalg.LinAlgError:
            return s
        if not np.isfinite(step):
            return None
        if abs(step) > 2.0 * previous:
            break
        s = s - step
        previous = abs(step)
        if previous <= 1e-13 * (1.0 + abs(s)):
            return s
    return s if previous <= 1e-6 * (1.0 + abs(s)) else None


def _multiplicity(sys, center: complex, radius: float) -> int:
    """Number of roots of ``χ`` inside the circle ``|s − center| = radius``."""
    samples = sample_path([Piece("arc", 0.0, 2 * np.pi, 0.0, radius)],
                          lambda s: characteristic_phase(sys, s + center))
    turns = winding_increments(samples.values[0]) / (2 * np.pi)
    return int(round(turns)) if np.isfinite(turns) else 0


def rightmost_roots(closed_loop: Any, n: int = 6, degree: int = 48,
                    keep_hidden: bool = False, *, limits: Limits | None = None) -> np.ndarray:
    """The ``n`` rightmost characteristic roots of a system with delays.

    Parameters
    ----------
    closed_loop : DelayLTI or system-like
        A retarded realisation (every delay loop passes through dynamics).
    n : int
        Number of roots to return (with multiplicity).
    degree : int
        Chebyshev degree ``N`` of the spectral discretisation; roots with
        ``|s|·θ_max`` up to roughly ``N`` are captured. The result is checked with the argument
        principle (the number of characteristic roots right of the ``n``-th one found must
        equal the number found there); the degree is doubled, up to twice, if it is not.
    keep_hidden : bool
        Keep characteristic roots of the realisation that are not poles of the transfer
        matrix (hidden modes); by default they are dropped. Distributed delays (moving
        integrals) are exact elements throughout: only the starting points come from the
        spectral discretisation of their lowered realisation
        (:func:`smithpred.lti.lower_distributed`); Newton's method, multiplicities and the pole
        test work on the exact characteristic function, which has no root at 0 from a window
        (a true root at or near 0 is found like any other).
    limits : smithpred.Limits, optional
        Bounds the memory of the discretisation (its size grows with ``degree``).

    Returns
    -------
    numpy.ndarray
        Complex roots sorted by decreasing real part (then increasing imaginary part), each
        repeated by its multiplicity; fewer than ``n`` if the discretisation found fewer, or if
        the others lie so far left (``Re s < −20/θ_max``) that double precision cannot
        locate them.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> from scipy.special import lambertw
    >>> T = sp.feedback(0.5 * sp.delay(1.0) * sp.tf([1], [1, 0]))   # s + 0.5 e^(-s) = 0
    >>> r = sp.rightmost_roots(T, n=2)
    >>> np.round(r, 6)
    array([-0.794024-0.770112j, -0.794024+0.770112j])
    >>> bool(np.isclose(r[1], lambertw(-0.5, 0)))                   # s = W_0(-K L)/L
    True
    """
    n = integer("n", n, minimum=1)
    degree = integer("degree", degree, minimum=4)
    given = as_delay_lti(closed_loop)
    known = sum(given.distributed)  # roots at 0 of the lowered windows, not of the system
    sys = lower_distributed(given)
    size = sys.nstates + sys.ndelays * 4 * degree  # the degree may be doubled twice
    check_memory("degree", degree, 32.0 * size * size, limits_of(limits), "lower the degree")
    form = retarded_form(sys)
    if sys.nstates == 0:
        return np.zeros(0, dtype=complex)
    if form.thetas.size == 0:
        eig = np.linalg.eigvals(form.A)
        roots = np.array([z for z in eig if keep_hidden or is_pole(sys, complex(z))],
                         dtype=complex)
        return _sorted(_without_zeros(roots, known))[:n]
    deg = int(degree)
    for _ in range(3):
        eig = np.linalg.eigvals(_generator(sys, deg))
        visible, hidden = _refined_roots(given, float(form.thetas[-1]), eig, n)
        if _complete(sys, known, visible, hidden, n):
            break
        deg *= 2
    roots = np.concatenate([visible, hidden]) if keep_hidden else visible
    return _sorted(roots)[:n]


def _without_zeros(roots: np.ndarray, count: int) -> np.ndarray:
    """``roots`` less ``count`` roots at 0 (the lowered windows' integrators, known a priori)."""
    drop = np.flatnonzero(np.abs(roots) < 1e-6)[:count]
    return np.delete(roots, drop)


def _sorted(roots: np.ndarray) -> np.ndarray:
    return roots[np.lexsort((roots.imag, -np.round(roots.real, 9)))]


def _shifted(sys: DelayLTI, c: float) -> DelayLTI:
    """The realisation whose characteristic function is ``χ(s + c)``."""
    scale = np.exp(-c * sys.tau)
    return DelayLTI(A=sys.A - c * np.eye(sys.nstates), B1=sys.B1, B2=sys.B2 * scale[None, :],
                    C1=sys.C1, C2=sys.C2, D11=sys.D11, D12=sys.D12 * scale[None, :], D21=sys.D21,
                    D22=sys.D22 * scale[None, :], tau=sys.tau)


def _complete(lowered: DelayLTI, known: int, visible: np.ndarray, hidden: np.ndarray,
              n: int) -> bool:
    """Check with the argument principle that no root right of the n-th one was missed: the
    count of characteristic roots with ``Re s > c`` (just left of the n-th visible root) must
    equal the number found there (hidden ones included). The count is taken on the lowered
    realisation (a shift ``s → s + c`` keeps point delays point delays), whose characteristic
    function is ``s^known`` times the exact one: its ``known`` roots at 0 count when ``c < 0``."""
    if visible.size == 0:
        return True
    cut = np.sort(visible.real)[::-1][min(n, visible.size) - 1]
    c = cut - 1e-6 * (1.0 + abs(cut))
    try:
        count = stability_report(_shifted(lowered, c)).rhp_roots
    except IllConditionedError:
        return True
    found = np.count_nonzero(visible.real > c) + np.count_nonzero(hidden.real > c)
    return count == found + (known if c < 0 else 0)


def _refined_roots(sys: DelayLTI, theta_max: float, eig: np.ndarray, n: int
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Newton-refine the discretised eigenvalues rightmost first (on the exact characteristic
    function of ``sys``, distributed channels included), until ``n`` visible roots are found and
    every remaining candidate lies to their left; group, count multiplicities, and split into
    poles of the transfer matrix and hidden modes."""
    eig = eig[np.argsort(-eig.real)]
    eig = eig[eig.imag >= -1e-9 * (1 + np.abs(eig))]
    groups: list[complex] = []
    out: list[complex] = []
    hidden: list[complex] = []
    for z in eig[: 400]:
        if len(out) >= n and z.real < min(r.real for r in out) - 1e-6 * (1 + abs(z)):
            break
        r = _newton(sys, complex(z))
        if r is None or -r.real * theta_max > _EXP_LIMIT:
            continue
        if any(abs(r - g) <= 1e-6 * (1 + abs(g)) for g in groups):
            continue
        groups.append(r)
        radius = 1e-5 * (1 + abs(r))
        if abs(r.imag) < radius:
            r = complex(r.real, 0.0)   # a real root, or a cluster straddling the real axis
        if r.imag < 0:
            continue
        mult = _multiplicity(sys, r, radius)
        if mult < 1:
            continue
        copies = [r] * mult if r.imag == 0 else [r, r.conjugate()] * mult
        (out if is_pole(sys, r) else hidden).extend(copies)
    return np.array(out, dtype=complex), np.array(hidden, dtype=complex)
