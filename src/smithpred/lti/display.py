"""Text and LaTeX forms of a :class:`~smithpred.lti.system.DelayLTI` (``repr``, ``str``, notebooks).

A rational SISO system prints as its transfer function. A SISO system with one delay τ is
always ``G = (P11 + M·e^(−τs)) / (1 − P22·e^(−τs))`` with ``M = P12·P21 − P11·P22`` (the LFT
closure of the module :mod:`.system`, written over a common denominator), and prints in that
form with each rational factor as a transfer function: ``20 / s · e^(-0.2s)``, or its
unity-feedback loop ``(20 / s · e^(-0.2s)) / (1 + 20 / s · e^(-0.2s))``. Other systems print
their sizes, signal names and delays. The rational factors are computed in state space and
converted to polynomials for display only (common pole-zero pairs cancelled), with 4 significant
digits.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .system import DelayLTI

__all__ = ["system_repr", "system_str", "system_latex", "polynomial_text", "roots_text"]

_DIGITS = 4
_CANCEL = 1e-8
_MAX_REPR = 160
_MAX_STR = 600


def _num(x: float) -> str:
    text = f"{x:.{_DIGITS}g}"
    return "0" if text in ("-0", "0") else text


def polynomial_text(coeffs: np.ndarray, var: str = "s", latex: bool = False) -> str:
    """``5.117 s^3 + 2 s - 0.6`` from descending real coefficients (zero terms dropped)."""
    coeffs = np.asarray(coeffs, dtype=float)
    deg = coeffs.size - 1
    parts: list[tuple[str, str]] = []
    for i, c in enumerate(coeffs):
        if c == 0:
            continue
        p = deg - i
        mag = abs(c)
        power = "" if p == 0 else (var if p == 1 else (f"{var}^{{{p}}}" if latex else f"{var}^{p}"))
        if p and _num(mag) == "1":
            body = power
        else:
            body = _num(mag) + (("" if latex else " ") + power if power else "")
        parts.append(("-" if c < 0 else "+", body))
    if not parts:
        return "0"
    text = ("-" if parts[0][0] == "-" else "") + parts[0][1]
    for sign, body in parts[1:]:
        text += f" {sign} {body}"
    return text


def _reachable(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Orthonormal basis of the Krylov space ``span{b, Ab, A²b, ...}`` (rank by SVD)."""
    n = a.shape[0]
    tol = 1e-10 * max(1.0, float(np.linalg.norm(a)), float(np.linalg.norm(b)))
    basis = np.zeros((n, 0))
    block = b
    for _ in range(n):
        for _ in range(2):  # orthogonalise twice against the basis found so far
            block = block - basis @ (basis.T @ block)
        if block.size == 0:
            break
        u, sv, _ = np.linalg.svd(block, full_matrices=False)
        rank = int(np.sum(sv > tol))
        if rank == 0:
            break
        new = u[:, :rank]
        basis = np.hstack([basis, new])
        block = a @ new
    return basis


def _minimal(sys: DelayLTI) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C)`` of the reachable and observable part of a rational system."""
    v = _reachable(sys.A, sys.B1)
    a, b, c = v.T @ sys.A @ v, v.T @ sys.B1, sys.C1 @ v
    w = _reachable(a.T, c.T)
    return w.T @ a @ w, w.T @ b, c @ w


def _polynomials(sys: DelayLTI) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) of a rational SISO system, den monic, common roots cancelled."""
    from scipy.signal import ss2tf

    a, b, c = _minimal(sys) if sys.nstates else (sys.A, sys.B1, sys.C1)
    if a.shape[0] == 0:
        return np.array([sys.D11[0, 0]]), np.array([1.0])
    num, den = ss2tf(a, b, c, sys.D11)
    num = np.atleast_1d(num[0]) / den[0]
    den = den / den[0]
    scale = max(1.0, float(np.max(np.abs(num))))
    nz = np.flatnonzero(np.abs(num) > 1e-12 * scale)
    if nz.size == 0:
        return np.array([0.0]), np.array([1.0])
    num = num[nz[0]:]
    gain = num[0]
    zeros, poles = list(np.roots(num)), list(np.roots(den))
    for z in list(zeros):
        match = [p for p in poles if abs(p - z) <= _CANCEL * (1.0 + abs(z))]
        if match:
            poles.remove(min(match, key=lambda p: abs(p - z)))
            zeros.remove(z)
    return gain * _monic(zeros), _monic(poles)


def _monic(roots: list) -> np.ndarray:
    """Real monic polynomial with these roots; coefficients below 1e-10 of their bound
    ``poly(-|roots|)`` (rounding of cancelling terms) are set to zero."""
    if not roots:
        return np.array([1.0])
    coeffs = np.real(np.poly(roots))
    bound = np.poly(-np.abs(np.asarray(roots)))
    coeffs[np.abs(coeffs) < 1e-10 * bound] = 0.0
    return coeffs


def _is_zero(num: np.ndarray) -> bool:
    return bool(np.all(num == 0))


def _fraction(num: np.ndarray, den: np.ndarray, latex: bool) -> str:
    n, d = polynomial_text(num, latex=latex), polynomial_text(den, latex=latex)
    if latex:
        return n if d == "1" else f"\\frac{{{n}}}{{{d}}}"
    if d == "1":
        return n
    return f"{_wrap(n)} / {_wrap(d)}"


def _wrap(text: str) -> str:
    return f"({text})" if (" + " in text or " - " in text) else text


def _delay(tau: float, latex: bool) -> str:
    return f"e^{{-{_num(tau)} s}}" if latex else f"e^(-{_num(tau)}s)"


def _element(sys: DelayLTI, i: int, latex: bool) -> str:
    """Channel ``i``'s Δ: ``e^(-τs)``, or the moving integral ``(1 - e^(-τs))/s``."""
    e = _delay(float(sys.tau[i]), latex)
    if not sys.distributed[i]:
        return e
    return f"\\frac{{1 - {e}}}{{s}}" if latex else f"(1 - {e})/s"


def _siso_parts(sys: DelayLTI):
    """``(P11, M, P22)`` as (num, den) pairs for a SISO system with one delay."""
    from .algebra import parallel, series
    from .construct import ss

    def block(b, c, d):
        return ss(sys.A, b, c, d)

    p11 = block(sys.B1, sys.C1, sys.D11)
    p12 = block(sys.B2, sys.C1, sys.D12)
    p21 = block(sys.B1, sys.C2, sys.D21)
    p22 = block(sys.B2, sys.C2, sys.D22)
    m = parallel(series(p21, p12), series(p22, p11), sign=-1.0)
    return _polynomials(p11), _polynomials(m), _polynomials(p22)


def _signed(part: tuple[np.ndarray, np.ndarray], factor: str, latex: bool) -> tuple[str, str]:
    """``(sign, text)`` of ``part · factor`` with the sign of its leading coefficient pulled out."""
    num, den = part
    sign = "-" if num[np.flatnonzero(num)[0]] < 0 else "+"
    frac = _fraction(-num if sign == "-" else num, den, latex)
    if not factor:
        return sign, frac
    if frac == "1":
        return sign, factor
    return sign, f"{frac}{' ' if latex else ' · '}{factor}"


def _sum(terms: list[tuple[str, str]]) -> str:
    text = ("-" if terms[0][0] == "-" else "") + terms[0][1]
    return text + "".join(f" {sign} {body}" for sign, body in terms[1:])


def _formula(sys: DelayLTI, latex: bool) -> str | None:
    """The SISO transfer function as text, or None when it has no short closed form (or its
    polynomials cannot be computed: the display then falls back to sizes and delays)."""
    if not sys.is_siso or sys.ndelays > 1:
        return None
    try:
        return _closed_form(sys, latex)
    except (np.linalg.LinAlgError, ValueError):
        return None


def _closed_form(sys: DelayLTI, latex: bool) -> str:
    if sys.is_rational:
        return _fraction(*_polynomials(sys), latex)
    p11, m, p22 = _siso_parts(sys)
    delay = _element(sys, 0, latex)
    terms = [] if _is_zero(p11[0]) else [_signed(p11, "", latex)]
    if not _is_zero(m[0]):
        terms.append(_signed(m, delay, latex))
    top = _sum(terms) if terms else "0"
    if _is_zero(p22[0]):
        return top
    bottom = _sum([("+", "1"), _signed((-p22[0], p22[1]), delay, latex)])
    if latex:
        return f"\\frac{{{top}}}{{{bottom}}}"
    return f"({top}) / ({bottom})"


def _header(sys: DelayLTI) -> str:
    kind = "SISO" if sys.is_siso else f"{sys.noutputs}x{sys.ninputs}"
    states = f"{sys.nstates} state{'s' if sys.nstates != 1 else ''}"
    delays = "no delays" if sys.is_rational else f"delays {list(sys.delays)} s"
    if sys.has_distributed:
        windows = [t for t, d in zip(sys.delays, sys.distributed, strict=True) if d]
        delays += f" (moving integrals: {windows})"
    return f"{kind}, {states}, {delays}"


def system_repr(sys: DelayLTI) -> str:
    """One line: the transfer function when it is short, sizes and delays otherwise."""
    formula = _formula(sys, latex=False)
    if formula is not None and len(formula) <= _MAX_REPR:
        return f"DelayLTI({formula})"
    names = ""
    if sys.input_names:
        names += f", inputs {', '.join(sys.input_names)}"
    if sys.output_names:
        names += f", outputs {', '.join(sys.output_names)}"
    return f"DelayLTI({_header(sys)}{names})"


def system_str(sys: DelayLTI) -> str:
    """Several lines: sizes, delays, signal names and the SISO transfer function."""
    lines = [f"DelayLTI: {_header(sys)} (exact, LFT form)"]
    if sys.input_names:
        lines.append(f"  inputs:  {', '.join(sys.input_names)}")
    if sys.output_names:
        lines.append(f"  outputs: {', '.join(sys.output_names)}")
    formula = _formula(sys, latex=False)
    if formula is not None and len(formula) <= _MAX_STR:
        lines.append(f"  G(s) = {formula}")
    elif formula is not None:
        tau = _element(sys, 0, False)
        lines.append(f"  G(s) = (P11 + M·{tau}) / (1 - P22·{tau}), M = P12·P21 - P11·P22, with "
                     "rational factors too long to print (see .rational_part())")
    elif sys.ndelays:
        lines.append("  G = P11 + P12·Δ·(I - P22·Δ)^-1·P21, Δ = diag("
                     + ", ".join(_element(sys, i, False) for i in range(sys.ndelays)) + ")")
    return "\n".join(lines)


def system_latex(sys: DelayLTI) -> str | None:
    """``$G(s) = ...$`` for notebooks (SISO systems with at most one delay), else None."""
    formula = _formula(sys, latex=True)
    return None if formula is None else f"$G(s) = {formula}$"


def roots_text(roots: np.ndarray, tol: float = 1e-6) -> str:
    """``-1 (x2), -1 ± 1.414j``: real roots then conjugate pairs (upper half), multiplicities."""
    roots = np.asarray(roots, dtype=complex).reshape(-1)
    items: list[list] = []  # [root, count]
    for r in sorted(roots, key=lambda z: (-z.real, abs(z.imag))):
        if r.imag < -tol * (1.0 + abs(r)):
            continue
        r = complex(r.real, 0.0) if abs(r.imag) <= tol * (1.0 + abs(r)) else r
        if abs(r.real) <= 1e-12 * abs(r):  # rounding of a root on the imaginary axis
            r = complex(0.0, r.imag)
        for item in items:
            if abs(item[0] - r) <= tol * (1.0 + abs(r)):
                item[1] += 1
                break
        else:
            items.append([r, 1])
    parts = []
    for r, count in items:
        if r.imag == 0:
            text = _num(r.real)
        elif r.real == 0:
            text = f"±{_num(r.imag)}j"
        else:
            text = f"{_num(r.real)} ± {_num(r.imag)}j"
        parts.append(text + (f" (x{count})" if count > 1 else ""))
    return ", ".join(parts) if parts else "none"
