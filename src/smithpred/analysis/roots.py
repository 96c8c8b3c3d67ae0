"""Characteristic roots of systems with delays: spectral discretisation refined by Newton.

The realisation is put in retarded form ``x' = A x + Σ_k A_k x(t − θ_k)``
(:func:`.charfun.retarded_form`). Its infinitesimal generator, acting on functions on
``[−θ_max, 0]``, is discretised by Chebyshev collocation on ``N + 1`` extremal nodes (Breda,
Maset and Vermiglio's spectral method): the derivative rows are the Chebyshev differentiation
matrix, the row at ``θ = 0`` is ``A φ(0) + Σ_k A_k φ(−θ_k)`` with ``φ(−θ_k)`` the barycentric
interpolant. The rightmost eigenvalues of that matrix approximate the rightmost characteristic
roots with spectral accuracy; each is then refined by Newton's method on
``det T(s) = det(sI − A − Σ A_k e^(−sθ_k))`` (step ``1/tr(T(s)^(-1) T'(s))``). Refined roots are
grouped, their multiplicity taken from the argument principle on a small circle, and roots that
are not poles of the transfer matrix (hidden modes of the realisation, ``../shared/design/MATH.md``
§2) are dropped.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import IllConditionedError, InvalidParameterError
from ..lti import DelayLTI, as_delay_lti
from .charfun import RetardedForm, characteristic_phase, retarded_form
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


def _barycentric_row(x: np.ndarray, point: float) -> np.ndarray:
    """Lagrange basis values at ``point`` for the extremal Chebyshev nodes ``x``."""
    n = x.size - 1
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = point - x
    hit = np.isclose(diff, 0.0, atol=1e-14)
    if hit.any():
        row = np.zeros(n + 1)
        row[np.argmax(hit)] = 1.0
        return row
    terms = w / diff
    return terms / terms.sum()


def _generator(form: RetardedForm, degree: int) -> np.ndarray:
    n = form.A.shape[0]
    if form.thetas.size == 0:
        return form.A
    theta_max = float(form.thetas[-1])
    x, d = _chebyshev(degree)
    big = np.kron(d * (2.0 / theta_max), np.eye(n))
    top = np.zeros((n, n * (degree + 1)))
    top[:, :n] = form.A
    for theta, mat in zip(form.thetas, form.mats, strict=True):
        row = _barycentric_row(x, 1.0 - 2.0 * theta / theta_max)
        top += np.kron(row[None, :], mat)
    big[:n, :] = top
    return big


def _newton(form: RetardedForm, s: complex, iterations: int = 60) -> complex | None:
    """Newton on ``det T``, stopping at convergence or at the noise floor (steps that stop
    shrinking); None unless the last step was below ``10^-6·(1 + |s|)`` (a double root
    converges linearly and stalls near ``sqrt(eps)``)."""
    previous = np.inf
    for _ in range(iterations):
        try:
            step = 1.0 / np.trace(np.linalg.solve(form.matrix(s), form.derivative(s)))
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


def rightmost_roots(closed_loop: Any, n: int = 6, degree: int = 32,
                    keep_hidden: bool = False) -> np.ndarray:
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
        matrix (hidden modes); by default they are dropped.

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
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidParameterError("n", n, "must be an integer >= 1")
    if not isinstance(degree, (int, np.integer)) or degree < 4:
        raise InvalidParameterError("degree", degree, "must be an integer >= 4")
    sys = as_delay_lti(closed_loop)
    form = retarded_form(sys)
    if sys.nstates == 0:
        return np.zeros(0, dtype=complex)
    if form.thetas.size == 0:
        eig = np.linalg.eigvals(form.A)
        roots = np.array([z for z in eig if keep_hidden or is_pole(sys, complex(z))],
                         dtype=complex)
        return _sorted(roots)[:n]
    deg = int(degree)
    for _ in range(3):
        visible, hidden = _refined_roots(sys, form, np.linalg.eigvals(_generator(form, deg)), n)
        if _complete(sys, visible, hidden, n):
            break
        deg *= 2
    roots = np.concatenate([visible, hidden]) if keep_hidden else visible
    return _sorted(roots)[:n]


def _sorted(roots: np.ndarray) -> np.ndarray:
    return roots[np.lexsort((roots.imag, -np.round(roots.real, 9)))]


def _shifted(sys: DelayLTI, c: float) -> DelayLTI:
    """The realisation whose characteristic function is ``χ(s + c)``."""
    scale = np.exp(-c * sys.tau)
    return DelayLTI(A=sys.A - c * np.eye(sys.nstates), B1=sys.B1, B2=sys.B2 * scale[None, :],
                    C1=sys.C1, C2=sys.C2, D11=sys.D11, D12=sys.D12 * scale[None, :], D21=sys.D21,
                    D22=sys.D22 * scale[None, :], tau=sys.tau)


def _complete(sys: DelayLTI, visible: np.ndarray, hidden: np.ndarray, n: int) -> bool:
    """Check with the argument principle that no root right of the n-th one was missed: the
    count of characteristic roots with ``Re s > c`` (just left of the n-th visible root) must
    equal the number found there (hidden ones included)."""
    if visible.size == 0:
        return True
    cut = np.sort(visible.real)[::-1][min(n, visible.size) - 1]
    c = cut - 1e-6 * (1.0 + abs(cut))
    try:
        count = stability_report(_shifted(sys, c)).rhp_roots
    except IllConditionedError:
        return True
    found = np.count_nonzero(visible.real > c) + np.count_nonzero(hidden.real > c)
    return count == found


def _refined_roots(sys, form: RetardedForm, eig: np.ndarray, n: int
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Newton-refine the discretised eigenvalues rightmost first, until ``n`` visible roots are
    found and every remaining candidate lies to their left; group, count multiplicities, and
    split into poles of the transfer matrix and hidden modes."""
    eig = eig[np.argsort(-eig.real)]
    eig = eig[eig.imag >= -1e-9 * (1 + np.abs(eig))]
    theta_max = float(form.thetas[-1])
    groups: list[complex] = []
    out: list[complex] = []
    hidden: list[complex] = []
    for z in eig[: 400]:
        if len(out) >= n and z.real < min(r.real for r in out) - 1e-6 * (1 + abs(z)):
            break
        r = _newton(form, complex(z))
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
