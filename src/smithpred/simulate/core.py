"""Exact-delay time responses of DelayLTI systems: :func:`simulate`, :func:`step_response`.

The rational part is integrated exactly (exponential integrator) for inputs that are polynomial
over each internal step, and every delay is exact: the delayed signals are read from a history of
exact one-sided derivatives of the delay inputs, interpolated by Hermite polynomials of degree 9
between internal steps — never a Padé approximation. The internal step is chosen from the system
(its frequency content seen by the delays, the smallest delay, the requested tolerance) and
aligned with the output grid and, whenever possible, with every delay, so that the discontinuities
travelling along the delays (at ``0, τ_i, τ_i + τ_j, ...``) fall on internal grid points. The
output grid therefore does not change the accuracy. See ``../shared/design/MATH.md`` §1 for the
LFT form and :mod:`smithpred.simulate._discretise` for the numerics.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from math import ceil
from typing import Any, Literal

import numpy as np

from .._checks import positive as _check_positive
from ..errors import (
    DimensionMismatchError,
    InvalidParameterError,
    PerformanceWarning,
    UnsupportedOperationError,
)
from ..lti import DelayLTI, as_delay_lti
from . import _kernel
from ._discretise import choose_step, discretise

__all__ = ["TimeResponse", "simulate", "step_response", "impulse_response"]

Engine = Literal["auto", "numba", "numpy"]

#: Default target of the step choice (estimated error per unit input step, see ``choose_step``);
#: on the thesis loop it gives 5 ms steps and errors ~1e-10 (velocity), ~2e-8 of max|u| (torque).
DEFAULT_TOL = 1e-6


@dataclass(frozen=True, eq=False)
class TimeResponse:
    """A simulated time response.

    Attributes
    ----------
    t : numpy.ndarray
        Output times (s), uniform from 0.
    y : numpy.ndarray
        Outputs, shape ``(ny, len(t))``; 1-D ``(len(t),)`` for a single-output system. Values at
        a time where a signal jumps are right limits (``y(0)`` is the value just after the input
        is applied).
    u : numpy.ndarray
        The input used, shape ``(nu, len(t))``; 1-D for a single-input system.
    internal_step : float
        The internal step (s) the response was computed with.
    output_names, input_names : tuple of str or None
        The system's signal names.
    """

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    internal_step: float
    output_names: tuple[str, ...] | None = None
    input_names: tuple[str, ...] | None = None

    def __repr__(self) -> str:
        from .._summary import compact_repr

        return compact_repr(self)

    def plot(self, units: Any = None, inputs: bool = False, axes: Any = None,
             label: str | None = None):
        """One panel per output, labelled with its name and unit; returns the matplotlib Figure
        (see :func:`smithpred.simulate.plot.plot_time_response`).

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, smithpred as sp
        >>> r = sp.step_response(sp.tf([1.0], [1.0, 1.0]), np.linspace(0, 5, 51))
        >>> r.plot(units={"y": "m"}).axes[0].get_ylabel()
        'y [m]'
        """
        from .plot import plot_time_response

        return plot_time_response(self, units=units, inputs=inputs, axes=axes, label=label)

    def to_csv(self, path: Any):
        """Write ``t``, the outputs and the inputs as CSV columns (:mod:`.export`); returns the
        path."""
        from .export import to_csv

        return to_csv(self, path)

    def to_pandas(self):
        """The response as a ``pandas.DataFrame`` indexed by ``t`` (needs pandas)."""
        from .export import to_pandas

        return to_pandas(self)

    def output(self, key: int | str) -> np.ndarray:
        """One output row by index or by name (``resp.output("u")``)."""
        rows = np.atleast_2d(self.y)
        if isinstance(key, str):
            if not self.output_names or key not in self.output_names:
                raise InvalidParameterError("key", key, f"known outputs are {self.output_names}")
            key = self.output_names.index(key)
        if not isinstance(key, (int, np.integer)) or not -rows.shape[0] <= key < rows.shape[0]:
            raise InvalidParameterError("key", key, f"an output index below {rows.shape[0]}")
        return rows[int(key)]


def _time_grid(t: Any) -> tuple[np.ndarray, float]:
    try:
        arr = np.array(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError("t", t, "must be a 1-D array of times") from exc
    if arr.ndim != 1 or arr.size < 2:
        raise InvalidParameterError("t", t, "must be a 1-D array of at least 2 times")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError("t", t, "every time must be finite")
    if arr[0] != 0.0:
        raise InvalidParameterError("t", t, f"must start at 0 (got t[0] = {arr[0]!r})")
    dt = (arr[-1] - arr[0]) / (arr.size - 1)
    if dt <= 0:
        raise InvalidParameterError("t", t, "must be increasing")
    ideal = dt * np.arange(arr.size)
    worst = float(np.max(np.abs(arr - ideal)))
    if worst > 1e-9 * arr[-1]:
        raise InvalidParameterError(
            "t", t, f"must be uniformly spaced (deviates by {worst:.3g} s from a uniform grid)"
        )
    arr.setflags(write=False)
    return arr, float(dt)




def _step_for(sys: DelayLTI, dt: float, tol: float, max_step: float | None) -> tuple[float, int]:
    """Internal step ``h = dt/nsub``; commensurate with every delay when that costs < 4x steps."""
    h0 = dt if max_step is None else min(dt, max_step)
    if not sys.is_rational:
        h0 = min(h0, choose_step(sys, tol))
    nsub = max(1, ceil(dt / h0 * (1 - 1e-12)))
    if sys.is_rational:
        return dt / nsub, nsub
    for cand in range(nsub, 4 * nsub + 1):
        ratio = sys.tau * cand / dt
        if np.all(np.abs(ratio - np.rint(ratio)) <= 1e-9 * np.maximum(ratio, 1.0)):
            return dt / cand, cand
    return dt / nsub, nsub


def _input_on_grid(u: Any, sys: DelayLTI, t: np.ndarray, tg: np.ndarray) -> tuple:
    """The input at the output times (as stored) and on the internal grid ``tg``."""
    nu = sys.ninputs
    if u is None:
        return np.zeros((nu, t.size)), np.zeros((tg.size, nu))
    if callable(u):
        ug = _call_input(u, tg, nu)
        return _call_input(u, t, nu).T, ug
    try:
        arr = np.array(u, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            "u", u, "must be an array of real numbers or a callable"
        ) from exc
    if arr.ndim == 1 and nu == 1:
        arr = arr[None, :]
    if arr.shape != (nu, t.size):
        raise DimensionMismatchError(
            f"u has shape {np.shape(u)}; the system has {nu} input(s) and t has {t.size} points, "
            f"so u must have shape ({nu}, {t.size})" + (f" or ({t.size},)" if nu == 1 else "")
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError("u", "array with non-finite entries", "must be finite")
    # piecewise linear between output times, evaluated on the finer internal grid
    ug = np.column_stack([np.interp(tg, t, row) for row in arr]) if nu else np.zeros((tg.size, 0))
    return arr, ug


def _call_vectorised(u: Callable, times: np.ndarray, nu: int) -> np.ndarray | None:
    """``u(times)`` as ``(len(times), nu)`` when the callable accepts an array, else None."""
    try:
        out = np.asarray(u(times), dtype=float)
    except (TypeError, ValueError):
        return None
    if nu == 1 and out.shape == times.shape:
        return out[:, None]
    if out.shape == (nu, times.size):
        return out.T
    return None


def _call_input(u: Callable, times: np.ndarray, nu: int) -> np.ndarray:
    vals = _call_vectorised(u, times, nu)
    if vals is None:
        vals = np.array([np.atleast_1d(np.asarray(u(float(s)), dtype=float)) for s in times])
    if vals.ndim != 2 or vals.shape[1] != nu:
        raise DimensionMismatchError(
            f"the input callable must return {nu} value(s) per time; got shape {vals.shape[1:]}"
        )
    if not np.all(np.isfinite(vals)):
        raise InvalidParameterError("u", "callable returning non-finite values", "must be finite")
    return vals


@lru_cache(maxsize=1)
def _warn_numpy_fallback() -> None:
    """Warn once per process that the plain-numpy engine is used."""
    warnings.warn(
        "numba cannot be imported: simulating with the plain-numpy engine, about 270x slower "
        "(numba is a dependency of smithpred: pip install numba)", PerformanceWarning,
        stacklevel=4,
    )


def _engine(engine: Any):
    if engine == "auto":
        if not _kernel.HAVE_NUMBA:
            _warn_numpy_fallback()
        return _kernel.run
    if engine == "numpy":
        return _kernel.run_python
    if engine == "numba":
        if not _kernel.HAVE_NUMBA:
            raise UnsupportedOperationError(
                "engine='numba': numba cannot be imported (pip install numba)"
            )
        return _kernel.run
    raise InvalidParameterError("engine", engine, "must be 'auto', 'numba' or 'numpy'")


def _simulate(sys: DelayLTI, t: np.ndarray, dt: float, u: Any, x0: np.ndarray | None,
              tol: float, max_step: float | None, engine: Any) -> TimeResponse:
    run = _engine(engine)
    h, nsub = _step_for(sys, dt, tol, max_step)
    tg = h * np.arange(nsub * (t.size - 1) + 1)
    u_out, ug = _input_on_grid(u, sys, t, tg)
    disc = discretise(sys, h)
    x = np.zeros(sys.nstates) if x0 is None else x0
    c = np.ascontiguousarray
    Y = run(
        c(disc.Phi), c(disc.GuL), c(disc.GuR), c(disc.GwB), c(disc.GwA), c(disc.EA), c(disc.P),
        c(disc.Q), c(disc.C1), c(disc.D11), c(disc.D12), c(disc.lags), c(disc.fractional),
        c(ug), nsub, c(x, dtype=float),
    )
    y = Y.T.copy()
    if sys.noutputs == 1:
        y = y[0]
    if sys.ninputs == 1:
        u_out = u_out[0]
    for arr in (y, u_out):
        arr.setflags(write=False)
    return TimeResponse(t=t, y=y, u=u_out, internal_step=h, output_names=sys.output_names,
                        input_names=sys.input_names)


def simulate(sys: Any, t: Any, u: Any = None, *, tol: float = DEFAULT_TOL,
             max_step: float | None = None, engine: Engine = "auto") -> TimeResponse:
    """Response of a system at rest (x = 0, zero delay history for t < 0) to the input ``u``.

    Parameters
    ----------
    sys : DelayLTI or system-like
        Any system :func:`smithpred.as_delay_lti` accepts.
    t : array_like
        Output times: uniformly spaced, starting at 0, at least two points.
    u : array_like or callable, optional
        ``(nu, len(t))`` samples (``(len(t),)`` for one input), linear between samples;
        ``u[:, 0]`` is applied from t = 0 on (a jump from rest is exact). A callable
        ``u(t) -> (nu,)`` is sampled at the internal grid points and taken linear in between;
        it is first called once with the array of grid times (``u(t_array)`` returning
        ``(len,)`` for one input or ``(nu, len)``), and point by point only if that raises
        ``TypeError``/``ValueError`` or returns another shape. Zero when omitted.
    tol : float
        Target relative interpolation error of the delayed signals (chooses the internal step).
    max_step : float, optional
        Upper bound of the internal step (s).
    engine : {"auto", "numba", "numpy"}
        The stepping loop: compiled with numba (the default; "auto" falls back to numpy with a
        one-time :class:`~smithpred.errors.PerformanceWarning` where numba cannot be imported)
        or plain numpy; same results.

    Returns
    -------
    TimeResponse

    Raises
    ------
    InvalidParameterError
        For a non-uniform grid, a grid not starting at 0, or non-finite values.
    DimensionMismatchError
        If ``u`` does not have one row per input and one column per time.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> G = sp.tf([1.0], [1.0, 0.0]) * sp.delay(0.5)        # integrator after a delay
    >>> r = sp.simulate(G, np.linspace(0, 2, 5), np.ones(5))
    >>> np.round(r.y, 12)
    array([0. , 0. , 0.5, 1. , 1.5])
    """
    sys = as_delay_lti(sys)
    grid, dt = _time_grid(t)
    tol = _check_positive("tol", tol)
    if max_step is not None:
        max_step = _check_positive("max_step", max_step)
    return _simulate(sys, grid, dt, u, None, tol, max_step, engine)


def _input_index(sys: DelayLTI, input: int | str) -> int:
    if isinstance(input, str):
        if not sys.input_names or input not in sys.input_names:
            raise InvalidParameterError("input", input, f"known inputs are {sys.input_names}")
        return sys.input_names.index(input)
    if not isinstance(input, (int, np.integer)) or not 0 <= input < sys.ninputs:
        raise InvalidParameterError("input", input, f"an input index in [0, {sys.ninputs})")
    return int(input)


def step_response(sys: Any, t: Any, input: int | str = 0, *, tol: float = DEFAULT_TOL,
                  max_step: float | None = None, engine: Engine = "auto") -> TimeResponse:
    """Response to a unit step at t = 0 of one input (by index or name), the others zero.

    See :func:`simulate` for the parameters and the conventions.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> r = sp.step_response(sp.tf([1.0], [1.0, 1.0]), [0.0, 1.0, 2.0])
    >>> bool(np.allclose(r.y, 1 - np.exp(-r.t), atol=1e-12))
    True
    """
    sys = as_delay_lti(sys)
    grid, dt = _time_grid(t)
    j = _input_index(sys, input)
    u = np.zeros((sys.ninputs, grid.size))
    u[j] = 1.0
    tol = _check_positive("tol", tol)
    if max_step is not None:
        max_step = _check_positive("max_step", max_step)
    return _simulate(sys, grid, dt, u, None, tol, max_step, engine)


def impulse_response(sys: Any, t: Any, input: int | str = 0, *, tol: float = DEFAULT_TOL,
                     max_step: float | None = None, engine: Engine = "auto") -> TimeResponse:
    """Response to a unit impulse at t = 0 of one input (the state jumps to ``B1[:, input]``).

    Raises
    ------
    UnsupportedOperationError
        If the impulse reaches an output or a delay input directly (``D11`` or ``D21`` column
        non-zero): the response would contain Dirac impulses.
    """
    sys = as_delay_lti(sys)
    grid, dt = _time_grid(t)
    j = _input_index(sys, input)
    if np.any(sys.D11[:, j] != 0) or np.any(sys.D21[:, j] != 0):
        raise UnsupportedOperationError(
            f"input {j} feeds an output or a delay directly (D11/D21 non-zero): the impulse "
            "response contains Dirac impulses; use step_response instead"
        )
    tol = _check_positive("tol", tol)
    if max_step is not None:
        max_step = _check_positive("max_step", max_step)
    return _simulate(sys, grid, dt, None, np.array(sys.B1[:, j]), tol, max_step, engine)
