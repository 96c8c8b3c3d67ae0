"""Constructors of :class:`~smithpred.lti.system.DelayLTI`: tf, ss, gain, delay, conversions."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._checks import nonnegative, real_array
from ..errors import (
    DimensionMismatchError,
    InvalidParameterError,
    InvalidSystemError,
)
from .system import DelayLTI

__all__ = ["ss", "tf", "delay", "gain", "from_control", "as_delay_lti"]


def _rational(a, b, c, d, input_names=None, output_names=None) -> DelayLTI:
    n = a.shape[0]
    ny, nu = d.shape
    return DelayLTI(
        A=a,
        B1=b,
        B2=np.zeros((n, 0)),
        C1=c,
        C2=np.zeros((0, n)),
        D11=d,
        D12=np.zeros((ny, 0)),
        D21=np.zeros((0, nu)),
        D22=np.zeros((0, 0)),
        tau=np.zeros(0),
        input_names=input_names,
        output_names=output_names,
    )


def _matrix(name: str, value: Any) -> np.ndarray:
    """A scalar or a 2-D real matrix (a scalar is 1 x 1); 1-D and 3-D arrays are refused."""
    return np.atleast_2d(real_array(name, value, ndim=(0, 2)))


def gain(k: Any, input_names: Any = None, output_names: Any = None) -> DelayLTI:
    """A static gain (scalar or matrix) as a DelayLTI."""
    d = _matrix("gain", k)
    return _rational(
        np.zeros((0, 0)), np.zeros((0, d.shape[1])), np.zeros((d.shape[0], 0)), d,
        input_names, output_names,
    )


def ss(
    A: Any, B: Any = None, C: Any = None, D: Any = None, input_names: Any = None,
    output_names: Any = None,
) -> DelayLTI:
    """Rational state-space system ``x' = A x + B u, y = C x + D u``; ``ss(sys)`` converts.

    Parameters
    ----------
    A, B, C, D : array_like
        Real matrices (scalars are accepted for SISO first-order systems). With ``A`` alone,
        ``A`` is a system: a python-control ``StateSpace``/``TransferFunction`` or a DelayLTI.
    input_names, output_names : sequence of str, optional

    Examples
    --------
    >>> import control, smithpred as sp
    >>> sp.ss(-1.0, 1.0, 1.0, 0.0).evaluate(0.0)
    (1+0j)
    >>> sp.ss(control.ss(-2.0, 1.0, 1.0, 0.0)).evaluate(0.0)
    (0.5+0j)
    """
    if B is None and C is None and D is None:
        return _converted(A, input_names, output_names, missing="B")
    if B is None or C is None or D is None:
        missing = [n for n, v in (("B", B), ("C", C), ("D", D)) if v is None]
        raise InvalidParameterError(
            missing[0], None, "give all of A, B, C, D, or a system alone as ss(sys)"
        )
    a = real_array("A", A, ndim=(0, 2))
    a = np.zeros((0, 0)) if a.size == 0 else np.atleast_2d(a)
    n = a.shape[0]
    if a.shape != (n, n):
        raise DimensionMismatchError(f"A must be square; got shape {a.shape}")
    d = _matrix("D", D)
    ny, nu = d.shape
    why = f"A has {n} state(s), D has {ny} output(s) and {nu} input(s)"
    b = _shaped("B", B, (n, nu), why, vector_ok=nu == 1)
    c = _shaped("C", C, (ny, n), why, vector_ok=ny == 1)
    return _rational(a, b, c, d, input_names, output_names)


def _shaped(name: str, value: Any, shape: tuple[int, int], why: str,
            vector_ok: bool) -> np.ndarray:
    """``value`` with exactly ``shape``; a scalar stands for a 1 x 1 matrix, and a 1-D array
    for the one column of B (one input) or the one row of C (one output). Nothing else is
    reshaped."""
    arr = real_array(name, value, ndim=(0, 1, 2))
    if arr.size == 0 and 0 in shape:
        return np.zeros(shape)
    if arr.ndim == 0 and shape == (1, 1):
        return arr.reshape(1, 1)
    if arr.ndim == 1 and vector_ok and arr.size == shape[0] * shape[1]:
        return arr.reshape(shape)
    if arr.shape != shape:
        raise DimensionMismatchError(f"{name} must have shape {shape} ({why}); got {arr.shape}")
    return arr


def _siso_tf(num: np.ndarray, den: np.ndarray) -> DelayLTI:
    num = np.trim_zeros(np.atleast_1d(num).astype(float), "f")
    den = np.trim_zeros(np.atleast_1d(den).astype(float), "f")
    if den.size == 0:
        raise InvalidParameterError("den", den.tolist(), "the denominator must not be zero")
    if num.size == 0:
        return gain(0.0)
    if num.size > den.size:
        raise InvalidParameterError(
            "num", num.tolist(),
            f"improper transfer function (numerator degree {num.size - 1} > denominator degree "
            f"{den.size - 1}); smithpred systems must be proper",
        )
    with np.errstate(all="ignore"):
        num, den = num / den[0], den / den[0]
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise InvalidParameterError(
            "den", den.tolist(), "its leading coefficient is too small next to the others "
            "(normalising it overflows)"
        )
    n = den.size - 1
    num = np.concatenate([np.zeros(den.size - num.size), num])
    d = num[0]
    if n == 0:
        return gain(d)
    # Observable canonical form, balanced afterwards by scipy for conditioning.
    a = np.zeros((n, n))
    a[:, 0] = -den[1:]
    a[:-1, 1:] = np.eye(n - 1)
    b = (num[1:] - d * den[1:]).reshape(n, 1)
    c = np.zeros((1, n))
    c[0, 0] = 1.0
    return _balanced(a, b, c, np.array([[d]]))


def _balanced(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> DelayLTI:
    """Diagonal similarity balancing of (A, B, C) (scipy's ``matrix_balance``)."""
    from scipy.linalg import matrix_balance

    n = a.shape[0]
    m = np.zeros((n + c.shape[0], n + b.shape[1]))
    m[:n, :n], m[:n, n:], m[n:, :n] = a, b, c
    _, (scale, _perm) = matrix_balance(m, permute=False, separate=True)
    t = scale[:n]
    return _rational(a / t[:, None] * t[None, :], b / t[:, None], c * t[None, :], d)


def tf(num: Any, den: Any = None, input_names: Any = None, output_names: Any = None) -> Any:
    """Rational transfer function from polynomial coefficients (descending powers).

    ``num`` and ``den`` are 1-D for SISO systems, or nested lists ``num[i][j]``, ``den[i][j]`` for
    an ``ny × nu`` transfer matrix. Realised in state space (no polynomial products).
    ``tf(sys)`` converts a python-control ``TransferFunction``/``StateSpace`` (or a DelayLTI).
    ``tf('s')`` is the Laplace variable for rational expressions: it is python-control's
    ``TransferFunction`` ``s`` (a DelayLTI must be proper), and an expression in it becomes a
    DelayLTI when combined with one (``20 / s * sp.delay(0.2)``) or through ``tf(expr)``.

    Examples
    --------
    >>> import smithpred as sp
    >>> C0 = sp.tf([2.2, 1], [1, -0.2])
    >>> round(C0.evaluate(0.0).real, 12)
    -5.0
    >>> s = sp.tf('s')
    >>> G = 20 / s * sp.delay(0.2)
    >>> G.delays, abs(G.evaluate(20j))
    ((0.2,), 1.0)
    >>> sp.tf((s + 1) / (s**2 + 3 * s + 2)).poles().real.round(12).tolist()
    [-2.0, -1.0]
    """
    if isinstance(num, str):
        if num != "s" or den is not None:
            raise InvalidParameterError("num", num, "the only variable name is 's' (tf('s'))")
        import control

        return control.tf("s")
    if den is None:
        return _converted(num, input_names, output_names)
    if _is_nested(num) or _is_nested(den):
        if not (_is_nested(num) and _is_nested(den)):
            raise DimensionMismatchError("num and den must both be nested for a transfer matrix")
        if len(num) != len(den) or any(len(r) != len(q) for r, q in zip(num, den, strict=True)):
            raise DimensionMismatchError("num and den must have the same nesting shape")
        from .algebra import hstack, vstack

        rows = [hstack([_siso_tf(_poly(f"num[{i}][{j}]", n_), _poly(f"den[{i}][{j}]", d_))
                        for j, (n_, d_) in enumerate(zip(rn, rd, strict=True))])
                for i, (rn, rd) in enumerate(zip(num, den, strict=True))]
        sys = vstack(rows)
    else:
        sys = _siso_tf(_poly("num", num), _poly("den", den))
    named = input_names is not None or output_names is not None
    return sys.with_names(input_names, output_names) if named else sys


def _poly(name: str, value: Any) -> np.ndarray:
    """Polynomial coefficients: a scalar or a 1-D array of finite reals."""
    return np.atleast_1d(real_array(name, value, ndim=(0, 1)))


def _converted(sys: Any, input_names: Any, output_names: Any, missing: str = "den") -> DelayLTI:
    if not isinstance(sys, DelayLTI) and not hasattr(sys, "ninputs"):
        raise InvalidParameterError(
            missing, None, "is required unless the first argument is a system"
        )
    out = from_control(sys)
    return out.with_names(input_names, output_names) if (input_names or output_names) else out


def _is_nested(x: Any) -> bool:
    return isinstance(x, (list, tuple)) and len(x) > 0 and isinstance(x[0], (list, tuple))


def delay(tau: float) -> DelayLTI:
    """The exact delay ``e^(-tau s)``; ``tau = 0`` gives the unit gain.

    Examples
    --------
    >>> import smithpred as sp
    >>> sp.delay(0.2).delays
    (0.2,)
    """
    t = nonnegative("tau", tau)
    if t == 0:
        return gain(1.0)
    z = np.zeros
    return DelayLTI(
        A=z((0, 0)), B1=z((0, 1)), B2=z((0, 1)), C1=z((1, 0)), C2=z((1, 0)),
        D11=z((1, 1)), D12=np.ones((1, 1)), D21=np.ones((1, 1)), D22=z((1, 1)), tau=[t],
    )


def from_control(sys: Any) -> DelayLTI:
    """A DelayLTI from a python-control ``StateSpace`` or ``TransferFunction`` (continuous-time)."""
    import control

    if isinstance(sys, DelayLTI):
        return sys
    if isinstance(sys, (control.StateSpace, control.TransferFunction)):
        if not control.isctime(sys, strict=False):
            raise InvalidSystemError(f"only continuous-time systems are supported; got dt={sys.dt}")
    if isinstance(sys, control.StateSpace):
        return _rational(
            np.asarray(sys.A, float), np.asarray(sys.B, float), np.asarray(sys.C, float),
            np.asarray(sys.D, float), *_labels(sys),
        )
    if isinstance(sys, control.TransferFunction):
        nums, dens = sys.num, sys.den
        rows = [[_siso_tf(np.asarray(nums[i][j], float), np.asarray(dens[i][j], float))
                 for j in range(sys.ninputs)] for i in range(sys.noutputs)]
        if sys.ninputs == 1 and sys.noutputs == 1:
            out = rows[0][0]
        else:
            from .algebra import hstack, vstack

            out = vstack([hstack(r) for r in rows])
        return out.with_names(*_labels(sys))
    raise InvalidSystemError(
        f"expected a smithpred DelayLTI, a python-control StateSpace/TransferFunction or a "
        f"number/matrix; got {type(sys).__name__}"
    )


def _labels(sys: Any) -> tuple[tuple[str, ...] | None, tuple[str, ...] | None]:
    """python-control's signal labels, unless they are its defaults ``u[i]``/``y[i]``."""
    def named(labels: Any, stem: str) -> tuple[str, ...] | None:
        labels = tuple(labels or ())
        default = tuple(f"{stem}[{i}]" for i in range(len(labels)))
        return None if not labels or labels == default else labels

    return (named(getattr(sys, "input_labels", None), "u"),
            named(getattr(sys, "output_labels", None), "y"))


def as_delay_lti(x: Any) -> DelayLTI:
    """Coerce a system-like value (DelayLTI, python-control object, scalar, matrix) to DelayLTI."""
    if isinstance(x, DelayLTI):
        return x
    if isinstance(x, (int, float, np.integer, np.floating, np.ndarray, list, tuple)):
        return gain(x)
    return from_control(x)
