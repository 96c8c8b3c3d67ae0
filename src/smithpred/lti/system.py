"""The one system type of smithpred: a rational state space closed by exact delays (LFT form).

A :class:`DelayLTI` is the rational system

.. math::

    \\dot x = A x + B_1 u + B_2 w,\\quad y = C_1 x + D_{11} u + D_{12} w,\\quad
    z = C_2 x + D_{21} u + D_{22} w,

closed by the point delays :math:`w_i(t) = z_i(t - \\tau_i)` or, on the channels flagged
``distributed``, by the distributed delays (moving integrals)
:math:`w_i(t) = \\int_{t-\\tau_i}^{t} z_i(\\sigma)\\,d\\sigma`. Its transfer matrix is

.. math::

    G(s) = P_{11}(s) + P_{12}(s)\\,\\Delta(s)\\,(I - P_{22}(s)\\Delta(s))^{-1} P_{21}(s),\\quad
    \\Delta_i(s) = e^{-s\\tau_i} \\ \\text{or}\\ M_{\\tau_i}(s) = \\frac{1 - e^{-s\\tau_i}}{s},

which is exact for any block diagram with delays inside loops (``docs/math/delay-systems.md``).
``M_τ`` is entire (value ``τ`` at 0): a distributed channel has no integrator and so no hidden
root at ``s = 0``. A rational system is a DelayLTI with no delays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .._checks import complex_array, limits_of, real_array, real_number
from ..errors import DimensionMismatchError, InvalidParameterError, UnsupportedOperationError
from ..limits import Limits, check_memory

__all__ = ["DelayLTI"]

_MATRICES = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")
_CHUNK_BYTES = 2**27  # scratch memory of one chunk of evaluation points


def _as_matrix(name: str, value: Any, shape: tuple[int, int]) -> np.ndarray:
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == shape:
        if not value.flags.writeable and value.flags.owndata:
            return value  # a matrix of another DelayLTI: validated, read-only, shared as it is
        if np.isfinite(value).all():  # the common case of real_array's checks, done directly
            arr = value.copy()
            arr.setflags(write=False)
            return arr
    arr = real_array(name, value)
    if arr.size == 0:
        arr = np.zeros(shape)
    if arr.ndim != 2 or arr.shape != shape:
        raise DimensionMismatchError(
            f"{name} has shape {arr.shape}; the other matrices require {shape}"
        )
    arr.setflags(write=False)
    return arr


def _names(kind: str, names: Any, count: int) -> tuple[str, ...] | None:
    if names is None:
        return None
    if isinstance(names, str):
        names = (names,)
    if isinstance(names, dict) or not hasattr(names, "__iter__"):
        raise InvalidParameterError(f"{kind}_names", names, "must be a sequence of strings")
    names = tuple(names)
    if not all(isinstance(n, str) for n in names):
        raise InvalidParameterError(f"{kind}_names", names, "must be a sequence of strings")
    if len(names) != count:
        raise DimensionMismatchError(f"{kind} names {names} given for {count} {kind}s")
    if len(set(names)) != len(names):
        raise InvalidParameterError(f"{kind}_names", names, "names must be distinct")
    return names


def _flags(value: Any, count: int) -> tuple[bool, ...]:
    if value is None:
        return (False,) * count
    flags = tuple(np.atleast_1d(np.asarray(value, dtype=object)).reshape(-1))
    if not all(isinstance(f, (bool, np.bool_)) for f in flags):
        raise InvalidParameterError("distributed", value, "one bool per delay channel")
    if len(flags) != count:
        raise DimensionMismatchError(f"distributed has {len(flags)} flag(s) for {count} delay(s)")
    return tuple(bool(f) for f in flags)


#: Taylor coefficients (of x^j, j = 0..20) of φ(x) = (1 − e^(−x))/x and of φ'(x).
_PHI = np.array([(-1.0) ** j / math.factorial(j + 1) for j in range(21)])
_DPHI = np.array([(-1.0) ** (j + 1) * (j + 1) / math.factorial(j + 2) for j in range(21)])


def _phi(s: np.ndarray, tau: np.ndarray, derivative: bool) -> np.ndarray:
    """``τ φ(sτ)`` or ``τ² φ'(sτ)``: the series for ``|sτ| < 1`` (error below 1e-19), the
    closed forms ``φ = −expm1(−x)/x`` and ``φ' = (e^(−x) − φ)/x`` beyond, where they lose no
    digits."""
    s, tau = np.broadcast_arrays(np.asarray(s, dtype=complex), np.asarray(tau, dtype=float))
    x = s * tau
    small = np.abs(x) < 1.0
    out = np.empty(x.shape, dtype=complex)
    xs = x[small]
    acc = np.zeros(xs.shape, dtype=complex)
    for c in (_DPHI if derivative else _PHI)[::-1]:  # Horner
        acc = acc * xs + c
    out[small] = acc
    xl = x[~small]
    phi = -np.expm1(-xl) / xl
    out[~small] = (np.exp(-xl) - phi) / xl if derivative else phi
    return tau * tau * out if derivative else tau * out


def moving_integral_response(s: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``M_τ(s) = (1 − e^(−sτ))/s`` at every ``(s, τ)`` pair (broadcast), to full relative accuracy.

    Written ``τ φ(sτ)`` with ``φ(x) = (1 − e^(−x))/x``: the Taylor series
    ``Σ_k (−x)^k/(k+1)!`` for ``|x| < 1``, the closed form beyond. The direct form
    ``(1 − e^(−sτ))/s`` loses ``eps/|sτ|`` near 0.

    Examples
    --------
    >>> import numpy as np
    >>> m = moving_integral_response(np.array([1e-9j, 2.0j]), np.array([0.2]))
    >>> bool(abs(m[0] - (0.2 - 0.02e-9j)) < 1e-17), bool(abs(m[1] + np.expm1(-0.4j) / 2j) < 1e-16)
    (True, True)
    """
    return _phi(s, tau, derivative=False)


def moving_integral_derivative(s: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``M_τ'(s)``, the derivative of ``(1 − e^(−sτ))/s``, to full relative accuracy.

    ``M_τ'(s) = τ² φ'(sτ)`` with ``φ'(x) = Σ_k (−1)^k k x^(k−1)/(k+1)!`` for ``|x| < 1`` and
    ``φ'(x) = (e^(−x) − φ(x))/x`` beyond; ``M_τ'(0) = −τ²/2``.

    Examples
    --------
    >>> import numpy as np
    >>> d = moving_integral_derivative(np.array([0.0, 3j]), np.array([0.2]))
    >>> bool(abs(d[0] + 0.02) < 1e-17)
    True
    >>> x = 0.6j                                  # closed form away from 0
    >>> bool(abs(d[1] - 0.04 * (np.exp(-x) + np.expm1(-x) / x) / x) < 1e-16)
    True
    """
    return _phi(s, tau, derivative=True)


@dataclass(frozen=True, eq=False)
class DelayLTI:
    """Linear time-invariant system with exact internal delays (LFT form).

    Build systems with :func:`smithpred.tf`, :func:`smithpred.ss`, :func:`smithpred.delay` and
    :meth:`DelayLTI.from_control`, and combine them with ``+``, ``-``, ``*``,
    :func:`smithpred.feedback`, indexing and stacking; the constructor itself checks shapes.

    Parameters
    ----------
    A, B1, B2, C1, C2, D11, D12, D21, D22 : array_like
        Blocks of the rational part (see the module docstring). ``B2``, ``C2``, ``D12``,
        ``D21``, ``D22`` have one column/row per delay.
    tau : array_like
        Delays in seconds, each finite and > 0.
    input_names, output_names : sequence of str, optional
        Signal names; used for display and for indexing by name.
    distributed : sequence of bool, optional
        One flag per delay channel: True makes channel i the moving integral
        ``w_i(t) = ∫_{t−τ_i}^t z_i`` (``Δ_i = M_τi``) instead of the point delay. Default: all
        point delays.

    Examples
    --------
    >>> import smithpred as sp
    >>> G = sp.tf([20], [1, 0]) * sp.delay(0.2)
    >>> G.delays
    (0.2,)
    >>> abs(G.evaluate(1j * 20.0))
    1.0
    """

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray
    tau: np.ndarray
    input_names: tuple[str, ...] | None = field(default=None)
    output_names: tuple[str, ...] | None = field(default=None)
    distributed: tuple[bool, ...] | None = field(default=None)

    def __post_init__(self) -> None:
        tau = real_array("tau", self.tau, ndim=(0, 1)).reshape(-1)
        if np.any(tau <= 0):
            raise InvalidParameterError("tau", tau.tolist(), "every delay must be finite and > 0")
        tau.setflags(write=False)
        object.__setattr__(self, "tau", tau)
        nw = tau.size
        object.__setattr__(self, "distributed", _flags(self.distributed, nw))
        a = real_array("A", self.A)
        n = (a.shape[0] if a.ndim else 1) if a.size else 0
        d11 = np.atleast_2d(real_array("D11", self.D11, ndim=(0, 1, 2)))
        ny, nu = d11.shape
        shapes = {
            "A": (n, n),
            "B1": (n, nu),
            "B2": (n, nw),
            "C1": (ny, n),
            "C2": (nw, n),
            "D11": (ny, nu),
            "D12": (ny, nw),
            "D21": (nw, nu),
            "D22": (nw, nw),
        }
        for name in _MATRICES:
            object.__setattr__(self, name, _as_matrix(name, getattr(self, name), shapes[name]))
        object.__setattr__(self, "input_names", _names("input", self.input_names, nu))
        object.__setattr__(self, "output_names", _names("output", self.output_names, ny))

    # ------------------------------------------------------------------ sizes and properties
    @property
    def nstates(self) -> int:
        """Number of states of the rational part."""
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        """Number of external inputs."""
        return self.D11.shape[1]

    @property
    def noutputs(self) -> int:
        """Number of external outputs."""
        return self.D11.shape[0]

    @property
    def ndelays(self) -> int:
        """Number of internal delays."""
        return self.tau.size

    @property
    def shape(self) -> tuple[int, int]:
        """``(noutputs, ninputs)``."""
        return self.D11.shape

    @property
    def delays(self) -> tuple[float, ...]:
        """The internal delays in seconds."""
        return tuple(float(t) for t in self.tau)

    @property
    def has_distributed(self) -> bool:
        """True when some delay channel is a moving integral (see ``distributed``)."""
        return any(self.distributed)

    @property
    def is_rational(self) -> bool:
        """True when the system has no delays."""
        return self.ndelays == 0

    @property
    def is_siso(self) -> bool:
        """True for one input and one output."""
        return self.shape == (1, 1)

    def rational_part(self):
        """The rational part P as a ``control.StateSpace``.

        Inputs are ``[u; w]`` and outputs ``[y; z]``; closing ``w_i(t) = z_i(t - tau_i)`` gives
        the system.
        """
        import control

        b = np.hstack([self.B1, self.B2])
        c = np.vstack([self.C1, self.C2])
        d = np.block([[self.D11, self.D12], [self.D21, self.D22]])
        return control.ss(self.A, b, c, d)

    def to_control(self):
        """The system as a ``control.StateSpace`` with the signal names; only for rational
        systems.

        Raises
        ------
        UnsupportedOperationError
            If the system has delays (use :meth:`pade` for a rational approximation).
        """
        if not self.is_rational:
            raise UnsupportedOperationError(
                f"the system has {self.ndelays} delay(s) {self.delays}; python-control has no "
                "exact delays: use .pade(order) for a rational approximation"
            )
        import control

        names = {}
        if self.input_names:
            names["inputs"] = list(self.input_names)
        if self.output_names:
            names["outputs"] = list(self.output_names)
        return control.ss(self.A, self.B1, self.C1, self.D11, **names)

    def to_tf(self):
        """The system as a ``control.TransferFunction`` (rational systems only)."""
        import control

        return control.tf(self.to_control())

    def with_names(self, inputs: Any = None, outputs: Any = None) -> DelayLTI:
        """A copy with the given signal names (``None`` keeps the current ones)."""
        from dataclasses import replace

        return replace(
            self,
            input_names=self.input_names if inputs is None else inputs,
            output_names=self.output_names if outputs is None else outputs,
        )

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, s: Any, *, limits: Limits | None = None) -> np.ndarray:
        """Exact transfer matrix at complex points ``s``.

        Parameters
        ----------
        s : complex or array_like of complex
            Evaluation points (a 1-D array, or a scalar).
        limits : smithpred.Limits, optional
            Bounds the memory of the evaluation (default :data:`smithpred.limits.DEFAULT_LIMITS`).

        Returns
        -------
        numpy.ndarray
            Shape ``(len(s),)`` for SISO systems and ``(ny, nu, len(s))`` otherwise; a scalar
            ``s`` gives a complex number (SISO) or an ``(ny, nu)`` array.

        Raises
        ------
        InvalidParameterError
            For non-numeric or non-finite points, or a point at a pole of the rational part.
        WorkLimitError
            If the evaluation would need more memory than ``limits`` allow.
        """
        return self._checked_evaluate("s", s, complex_array("s", s, ndim=(0, 1)), limits)

    def _checked_evaluate(self, name: str, raw: Any, pts: np.ndarray,
                          limits: Limits | None) -> np.ndarray:
        scalar = pts.ndim == 0
        pts = pts.reshape(-1)
        n, m = self.nstates, self.ninputs + self.ndelays
        check_memory(name, f"{pts.size} points", 16.0 * pts.size * self.noutputs * self.ninputs,
                     limits_of(limits), "evaluate fewer points at a time")
        per_point = 32.0 * (n * n + n * m + (self.noutputs + self.ndelays) * m + 1)
        step = max(1, int(_CHUNK_BYTES // per_point))  # bounded scratch memory per chunk
        try:
            with np.errstate(all="ignore"):
                g = np.concatenate([self._evaluate(pts[i:i + step])
                                    for i in range(0, max(pts.size, 1), step)])
        except np.linalg.LinAlgError:
            raise InvalidParameterError(
                name, raw, "must not contain a pole of the system (s I - A or the delay loop "
                "is singular there)"
            ) from None
        if np.any(np.isnan(g)):
            raise InvalidParameterError(
                name, raw, "gives an undefined response (e^(-s tau) overflowing far in the "
                "left half-plane, or a point too near a pole to resolve)"
            )
        if self.is_siso:
            out = g[:, 0, 0]
            return complex(out[0]) if scalar else out
        out = np.moveaxis(g, 0, -1)
        return out[..., 0] if scalar else out

    def frequency_response(self, omega: Any, *, limits: Limits | None = None) -> np.ndarray:
        """Exact frequency response at the angular frequencies ``omega`` (rad/s).

        Returns shape ``(len(omega),)`` for SISO systems and ``(ny, nu, len(omega))`` otherwise.

        Examples
        --------
        >>> import numpy as np, smithpred as sp
        >>> w = np.array([1.0, 10.0])
        >>> np.allclose(sp.delay(0.5).frequency_response(w), np.exp(-0.5j * w))
        True
        """
        w = real_array("omega", omega, ndim=(0, 1))
        return self._checked_evaluate("omega", omega, 1j * np.atleast_1d(w), limits)

    __call__ = evaluate

    def _evaluate(self, pts: np.ndarray) -> np.ndarray:
        """Transfer matrix at each point: array ``(len(pts), ny, nu)``; at a pole of the rational
        part its limit, or ``inf`` where it diverges (:mod:`.evaluation`)."""
        from .evaluation import limit_values, near_eigenvalues

        eig = self._eigenvalues
        near = near_eigenvalues(eig, pts)
        out = np.empty((pts.size, self.noutputs, self.ninputs), dtype=complex)
        try:
            out[~near] = self._evaluate_direct(pts[~near])
        except np.linalg.LinAlgError:  # a characteristic root of the delay closure at a point
            for i in np.flatnonzero(~near):
                try:
                    out[i] = self._evaluate_direct(pts[i:i + 1])[0]
                except np.linalg.LinAlgError:
                    near[i] = True
        for i in np.flatnonzero(near):
            out[i] = limit_values(self, eig, complex(pts[i]))
        return out

    def _closure_singular(self, pts: np.ndarray) -> np.ndarray:
        """True where ``I − P22(s) Δ(s)`` is singular to working precision: a characteristic root
        of the delay closure (e.g. a window's pole at 0 inside a loop)."""
        n, nw = self.nstates, self.ndelays
        p22 = np.broadcast_to(self.D22.astype(complex), (pts.size, nw, nw)).copy()
        if n:
            m = pts[:, None, None] * np.eye(n) - self.A
            p22 += self.C2 @ np.linalg.solve(m, np.broadcast_to(self.B2, (pts.size, n, nw)))
        loop = p22 * self.delta(pts)[:, None, :]
        with np.errstate(all="ignore"):
            smallest = np.linalg.svd(np.eye(nw) - loop, compute_uv=False)[:, -1]
            scale = 1.0 + np.linalg.norm(loop, ord=2, axis=(1, 2))
            return ~(smallest > 1e-13 * scale)

    def _closure_singular_at_zero(self) -> bool:
        if np.any(np.abs(self._eigenvalues) <= 1e-12):  # s = 0 is a pole of the rational part
            return False
        return bool(self._closure_singular(np.zeros(1))[0])

    def _evaluate_direct(self, pts: np.ndarray) -> np.ndarray:
        """The LFT formula at points that are not poles of the rational part."""
        n, nu, ny, nw = self.nstates, self.ninputs, self.noutputs, self.ndelays
        b = np.hstack([self.B1, self.B2])
        c = np.vstack([self.C1, self.C2])
        d = np.block([[self.D11, self.D12], [self.D21, self.D22]])
        p = np.broadcast_to(d.astype(complex), (pts.size, ny + nw, nu + nw)).copy()
        if n:
            m = pts[:, None, None] * np.eye(n) - self.A
            p += c @ np.linalg.solve(m, np.broadcast_to(b, (pts.size, n, nu + nw)))
        if nw == 0:
            return p
        p11, p12 = p[:, :ny, :nu], p[:, :ny, nu:]
        p21, p22 = p[:, ny:, :nu], p[:, ny:, nu:]
        delta = self.delta(pts)  # (len, nw)
        lhs = np.eye(nw) - p22 * delta[:, None, :]
        return p11 + (p12 * delta[:, None, :]) @ np.linalg.solve(lhs, p21)

    @cached_property
    def _eigenvalues(self) -> np.ndarray:
        return self.poles_rational()

    def delta(self, s: np.ndarray) -> np.ndarray:
        """``Δ(s)`` as an array ``(len(s), ndelays)``: ``e^(−sτ_i)`` or ``M_τi(s)`` per channel."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        delta = np.exp(-s[:, None] * self.tau[None, :])
        if self.has_distributed:
            d = np.array(self.distributed)
            delta[:, d] = moving_integral_response(s[:, None], self.tau[None, d])
        return delta

    def delta_derivative(self, s: np.ndarray) -> np.ndarray:
        """``Δ'(s)``, ``(len(s), ndelays)``: ``−τ_i e^(−sτ_i)`` or ``M_τi'(s)`` per channel."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        out = -self.tau[None, :] * np.exp(-s[:, None] * self.tau[None, :])
        if self.has_distributed:
            d = np.array(self.distributed)
            out[:, d] = moving_integral_derivative(s[:, None], self.tau[None, d])
        return out

    def poles_rational(self) -> np.ndarray:
        """Eigenvalues of ``A`` (the rational part's poles, not the loop's characteristic roots)."""
        return np.linalg.eigvals(self.A) if self.nstates else np.zeros(0, dtype=complex)

    def dcgain(self) -> np.ndarray | float:
        """Gain at s = 0 (real part): the limit ``G(0)``, ``inf`` where an entry diverges.

        Examples
        --------
        >>> import smithpred as sp
        >>> G = sp.tf([20], [1, 0]) * sp.delay(0.2)
        >>> G.dcgain(), round(sp.feedback(G).dcgain(), 12)
        (inf, 1.0)
        """
        g = self.evaluate(0.0)
        if self.ndelays and np.all(np.isfinite(g)) and self._closure_singular_at_zero():
            # a root of the delay closure at 0 (e.g. the internal-model pole of Cv built with
            # the exact moving integral): the limit, as at a pole of the rational part
            from .evaluation import limit_values

            try:
                g = limit_values(self, self._eigenvalues, 0j)
            except np.linalg.LinAlgError:
                pass
            g = g[0, 0] if self.is_siso and np.ndim(g) == 2 else g
        return float(np.real(g)) if self.is_siso else np.real(g)

    def poles(self) -> np.ndarray:
        """Poles of a rational system (eigenvalues of ``A``); a typed error pointing to
        :func:`smithpred.rightmost_roots` for a system with delays (:mod:`.interop`)."""
        from .interop import poles

        return poles(self)

    def zeros(self) -> np.ndarray:
        """Invariant zeros of a rational system; a typed error for a system with delays."""
        from .interop import zeros

        return zeros(self)

    def to_frd(self, omega: Any):
        """Exact frequency response as a ``control.FrequencyResponseData`` (:mod:`.interop`).

        Examples
        --------
        >>> import numpy as np, smithpred as sp
        >>> frd = (sp.tf([20], [1, 0]) * sp.delay(0.2)).to_frd([1.0, 20.0, 100.0])
        >>> bool(np.isclose(abs(frd.eval(20.0)), 1.0))
        True
        """
        from .interop import to_frd

        return to_frd(self, omega)

    # ------------------------------------------------------------------ Padé
    def pade(self, order: int | Any = 2, *, limits: Limits | None = None):
        """Rational approximation: every delay replaced by its (n, n) Padé approximant.

        A distributed channel ``M_τ`` becomes ``(1 − Padé_n(e^(−sτ)))/s`` with the factor ``s``
        cancelled exactly (:func:`smithpred.lti.pade_moving_integral`).

        Parameters
        ----------
        order : int or sequence of int
            One order for every delay, or one per delay (in the order of :attr:`delays`).
        limits : smithpred.Limits, optional
            ``max_pade_order`` bounds the order (default 20).

        Returns
        -------
        control.StateSpace
        """
        from .pade import pade_system

        return pade_system(self, order, limits=limits)

    # ------------------------------------------------------------------ indexing
    def _index(self, key: Any, names: tuple[str, ...] | None, count: int, kind: str) -> list:
        if isinstance(key, str) or (
            isinstance(key, (list, tuple)) and key and all(isinstance(k, str) for k in key)
        ):
            keys = [key] if isinstance(key, str) else list(key)
            if names is None:
                raise InvalidParameterError(f"{kind} index", key, f"the system has no {kind} names")
            missing = [k for k in keys if k not in names]
            if missing:
                raise InvalidParameterError(f"{kind} index", key, f"known {kind}s are {names}")
            return [names.index(k) for k in keys]
        idx = np.arange(count)[key]
        return [int(i) for i in np.atleast_1d(idx)]

    def __getitem__(self, key: Any) -> DelayLTI:
        if not isinstance(key, tuple) or len(key) != 2:
            raise InvalidParameterError(
                "index", key, "index a system as G[outputs, inputs], e.g. G[0, 1] or G[:, 0]"
            )
        try:
            rows = self._index(key[0], self.output_names, self.noutputs, "output")
            cols = self._index(key[1], self.input_names, self.ninputs, "input")
        except IndexError as exc:
            raise InvalidParameterError("index", key, f"system shape is {self.shape}") from exc
        from .algebra import select

        return select(self, rows, cols)

    # ------------------------------------------------------------------ operators
    def __neg__(self) -> DelayLTI:
        from .algebra import scale

        return scale(self, -1.0)

    def __add__(self, other: Any) -> DelayLTI:
        from .algebra import parallel

        return parallel(self, other)

    def __radd__(self, other: Any) -> DelayLTI:
        from .algebra import parallel

        return parallel(other, self)

    def __sub__(self, other: Any) -> DelayLTI:
        from .algebra import parallel

        return parallel(self, other, sign=-1.0)

    def __rsub__(self, other: Any) -> DelayLTI:
        from .algebra import parallel

        return parallel(other, self, sign=-1.0)

    def __mul__(self, other: Any) -> DelayLTI:
        from .algebra import series

        return series(other, self)

    def __rmul__(self, other: Any) -> DelayLTI:
        from .algebra import series

        return series(self, other)

    def __truediv__(self, other: Any) -> DelayLTI:
        from .algebra import invert, series

        if np.ndim(other) == 0 and not hasattr(other, "ninputs") and not hasattr(other, "num"):
            k = real_number("divisor", other)
            if k == 0:
                raise InvalidParameterError("divisor", other, "must be finite and non-zero")
            return series(1.0 / k, self)
        return series(invert(other), self)

    def __rtruediv__(self, other: Any) -> DelayLTI:
        from .algebra import invert, series

        return series(invert(self), other)

    def __pow__(self, power: int) -> DelayLTI:
        if not isinstance(power, (int, np.integer)) or power < 0:
            raise InvalidParameterError("power", power, "must be an integer >= 0")
        from .algebra import series
        from .construct import as_delay_lti

        if self.noutputs != self.ninputs:
            raise DimensionMismatchError(f"only square systems have powers; shape is {self.shape}")
        result = as_delay_lti(np.eye(self.noutputs))
        for _ in range(int(power)):
            result = series(result, self)
        return result

    def __repr__(self) -> str:
        from .display import system_repr

        return system_repr(self)

    def __str__(self) -> str:
        from .display import system_str

        return system_str(self)

    def _repr_latex_(self) -> str | None:
        from .display import system_latex

        return system_latex(self)

    @classmethod
    def from_control(cls, sys: Any) -> DelayLTI:
        """A DelayLTI from a python-control ``TransferFunction`` or ``StateSpace``."""
        from .construct import from_control

        return from_control(sys)
