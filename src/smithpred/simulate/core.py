"""Exact-delay time responses of DelayLTI systems: :func:`simulate`, :func:`step_response`.

The rational part is integrated exactly (exponential integrator) for inputs that are polynomial
over each internal step, and every delay is exact: the delayed signals are read from a history of
exact one-sided derivatives of the delay inputs, interpolated by Hermite polynomials of degree 9
between internal steps — never a Padé approximation. The internal step is chosen from the system
(its frequency content seen by the delays, the smallest delay, the requested tolerance) and
aligned with the output grid and, whenever possible, with every delay, so that the discontinuities
travelling along the delays (at ``0, τ_i, τ_i + τ_j, ...``) fall on internal grid points. The
output grid therefore does not change the accuracy. See ``docs/math/delay-systems.md`` for the
LFT form and :mod:`smithpred.simulate._discretise` for the numerics. Distributed delays (moving
integrals, ``DelayLTI.distributed``) are first realised as an integrator and a point delay
(:func:`smithpred.lti.lower_distributed`), which is exact from rest.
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
from ..limits import DEFAULT_LIMITS, Limits, check_memory, check_work
from ..lti import DelayLTI, as_delay_lti, lower_distributed
from . import _kernel
from ._discretise import HERMITE_ORDER, StepBound, cached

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
    from .._checks import MAX_PHYSICAL, real_array

    arr = real_array("t", t, ndim=1, min_size=2, max_abs=MAX_PHYSICAL,
                     what="a 1-D array of times")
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




@dataclass(frozen=True)
class _Plan:
    """The internal grid of one simulation: step ``h = dt/nsub`` and ``steps`` internal steps."""

    h: float
    nsub: int
    steps: int


def _step_for(sys: DelayLTI, dt: float, npts: int, tol: float, max_step: float | None,
              limits: Limits | None = None) -> _Plan:
    """Internal step ``h = dt/nsub``; commensurate with every delay when that costs < 4x steps.

    The number of internal steps is checked against ``limits.max_simulation_steps`` before any
    integer arithmetic on it (a horizon of 1e300 s or a delay of 1e-12 s is refused, not run).
    """
    return plan_steps(cached("step", sys, tol), sys.tau, dt, npts, max_step, limits)


def plan_steps(bound: StepBound, tau: np.ndarray, dt: float, npts: int, max_step: float | None,
               limits: Limits | None = None) -> _Plan:
    """:func:`_step_for` from the step bound of the system and its delays ``tau``."""
    lim = DEFAULT_LIMITS if limits is None else limits
    h0, name, value, change = dt, "t", f"output step {dt:.6g} s", "use fewer output points"
    if max_step is not None and max_step < h0:
        h0, name, value, change = max_step, "max_step", max_step, "raise max_step"
    if bound.step < h0:
        h0, name, value = bound.step, bound.cause, bound.value
        change = ("remove or enlarge that delay" if bound.cause == "delay"
                  else "loosen tol or model that mode more slowly (it is that fast)")
    ratio = dt / h0
    sub = ratio if not ratio < 2.0**52 else max(1.0, float(ceil(ratio * (1 - 1e-12))))
    estimate = (npts - 1) * sub
    horizon = (npts - 1) * dt
    check_work(
        name, value, estimate, lim.max_simulation_steps, "internal steps",
        f"the internal step must be at most {h0:.3g} s (set by "
        f"{bound.describe() if name in ('delay', 'mode') else name}) over a horizon of "
        f"{horizon:.6g} s; shorten the horizon, {change}, or raise "
        "Limits.max_simulation_steps",
    )
    nsub = max(1, ceil(dt / h0 * (1 - 1e-12)))
    if tau.size:
        for cand in range(nsub, 4 * nsub + 1):
            ratio = tau * cand / dt
            if np.all(np.abs(ratio - np.rint(ratio)) <= 1e-9 * np.maximum(ratio, 1.0)):
                if (npts - 1) * cand <= lim.max_simulation_steps:
                    nsub = cand
                break
    return _Plan(dt / nsub, nsub, (npts - 1) * nsub)


def _check_memory(sys: DelayLTI, npts: int, plan: _Plan, limits: Limits | None) -> None:
    """Refuse a simulation whose arrays (internal grid, input, history, outputs) exceed the
    memory limit, before allocating them."""
    nu, ny, nw = sys.ninputs, sys.noutputs, sys.ndelays
    q1 = 2 * HERMITE_ORDER + 2
    k1 = plan.steps + 1
    nbytes = 8.0 * (k1 * (1 + 3 * nu) + npts * (2 * ny + nu) + (k1 + 4) * nw * q1 * (nw > 0))
    check_memory("t", f"{npts} points, {plan.steps} internal steps of {plan.h:.3g} s", nbytes,
                 limits, "use fewer output points or a shorter horizon, or raise "
                 "Limits.max_memory_bytes")


def _input_on_grid(u: Any, sys: DelayLTI, t: np.ndarray, tg: np.ndarray) -> tuple:
    """The input at the output times (as stored) and on the internal grid ``tg``."""
    nu = sys.ninputs
    if u is None:
        return np.zeros((nu, t.size)), np.zeros((tg.size, nu))
    if callable(u):
        ug = _call_input(u, tg, nu)
        return _call_input(u, t, nu).T, ug
    from .._checks import MAX_SIGNAL, real_array

    if isinstance(u, np.ndarray | list | tuple) or np.ndim(u) > 0:
        arr = real_array("u", u, ndim=(1, 2), max_abs=MAX_SIGNAL)
    else:
        raise InvalidParameterError("u", u, "must be an array of real numbers or a callable")
    if arr.ndim == 1 and nu == 1:
        arr = arr[None, :]
    if arr.shape != (nu, t.size):
        raise DimensionMismatchError(
            f"u has shape {np.shape(u)}; the system has {nu} input(s) and t has {t.size} points, "
            f"so u must have shape ({nu}, {t.size})" + (f" or ({t.size},)" if nu == 1 else "")
        )
    # piecewise linear between output times, evaluated on the finer internal grid
    ug = np.column_stack([np.interp(tg, t, row) for row in arr]) if nu else np.zeros((tg.size, 0))
    return arr, ug


def _call_vectorised(u: Callable, times: np.ndarray, nu: int) -> np.ndarray | None:
    """``u(times)`` as ``(len(times), nu)`` when the callable accepts an array, else None."""
    from .._checks import MAX_SIGNAL, real_array

    try:
        raw = u(times)
    except (TypeError, ValueError):
        return None
    try:
        shape = np.shape(raw)
    except (TypeError, ValueError):
        return None
    if nu == 1 and shape == times.shape:
        return real_array("u(t)", raw, max_abs=MAX_SIGNAL)[:, None]
    if shape == (nu, times.size):
        return real_array("u(t)", raw, max_abs=MAX_SIGNAL).T
    return None


def _call_input(u: Callable, times: np.ndarray, nu: int) -> np.ndarray:
    from .._checks import MAX_SIGNAL, real_array

    vals = _call_vectorised(u, times, nu)
    if vals is None:
        rows = []
        for s in times:
            row = np.atleast_1d(real_array("u(t)", u(float(s)), ndim=(0, 1), max_abs=MAX_SIGNAL))
            if row.shape != (nu,):
                raise DimensionMismatchError(
                    f"the input callable must return {nu} value(s) per time; got shape "
                    f"{row.shape} at t = {s:g}"
                )
            rows.append(row)
        vals = np.array(rows).reshape(times.size, nu)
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
              tol: float, max_step: float | None, engine: Any,
              limits: Limits | None = None) -> TimeResponse:
    run = _engine(engine)
    plan = _step_for(sys, dt, t.size, tol, max_step, limits)
    _check_memory(sys, t.size, plan, limits)
    h, nsub = plan.h, plan.nsub
    tg = h * np.arange(plan.steps + 1)
    u_out, ug = _input_on_grid(u, sys, t, tg)
    disc = cached("disc", sys, h, HERMITE_ORDER, plan.steps)
    x = np.zeros((1, sys.nstates)) if x0 is None else np.array(x0, dtype=float)[None]
    Y = run(disc, np.ascontiguousarray(ug), nsub, x)
    y = Y[0].T.copy()
    if sys.noutputs == 1:
        y = y[0]
    if sys.ninputs == 1:
        u_out = u_out[0]
    for arr in (y, u_out):
        arr.setflags(write=False)
    return TimeResponse(t=t, y=y, u=u_out, internal_step=h, output_names=sys.output_names,
                        input_names=sys.input_names)


def simulate(sys: Any, t: Any, u: Any = None, *, tol: float = DEFAULT_TOL,
             max_step: float | None = None, engine: Engine = "auto",
             limits: Limits | None = None) -> TimeResponse:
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
    limits : smithpred.Limits, optional
        Bounds on the number of internal steps and on memory (default ``smithpred.Limits()``).

    Returns
    -------
    TimeResponse

    Raises
    ------
    InvalidParameterError
        For a non-uniform grid, a grid not starting at 0, or non-finite values.
    DimensionMismatchError
        If ``u`` does not have one row per input and one column per time.
    WorkLimitError
        Before anything is allocated, if the internal steps (horizon / internal step) or the
        memory would exceed ``limits``; the message names what forces the step (the smallest
        delay, the fastest mode, ``max_step`` or the output grid), the step and what to change.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> G = sp.tf([1.0], [1.0, 0.0]) * sp.delay(0.5)        # integrator after a delay
    >>> r = sp.simulate(G, np.linspace(0, 2, 5), np.ones(5))
    >>> np.round(r.y, 12)
    array([0. , 0. , 0.5, 1. , 1.5])
    """
    sys = lower_distributed(as_delay_lti(sys))
    grid, dt = _time_grid(t)
    tol = _check_positive("tol", tol)
    if max_step is not None:
        max_step = _check_positive("max_step", max_step)
    return _simulate(sys, grid, dt, u, None, tol, max_step, engine, limits)


def _input_index(sys: DelayLTI, input: int | str) -> int:
    if isinstance(input, str):
        if not sys.input_names or input not in sys.input_names:
            raise InvalidParameterError("input", input, f"known inputs are {sys.input_names}")
        return sys.input_names.index(input)
    if not isinstance(input, (int, np.integer)) or not 0 <= input < sys.ninputs:
        raise InvalidParameterError("input", input, f"an input index in [0, {sys.ninputs})")
    return int(input)


def step_response(sys: Any, t: Any, input: int | str = 0, *, tol: float = DEFAULT_TOL,
                  max_step: float | None = None, engine: Engine = "auto",
             limits: Limits | None = None) -> TimeResponse:
    """Response to a unit step at t = 0 of one input (by index or name), the others zero.

    See :func:`simulate` for the parameters and the conventions.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> r = sp.step_response(sp.tf([1.0], [1.0, 1.0]), [0.0, 1.0, 2.0])
    >>> bool(np.allclose(r.y, 1 - np.exp(-r.t), atol=1e-12))
    True
    """
    sys = lower_distributed(as_delay_lti(sys))
    grid, dt = _time_grid(t)
    j = _input_index(sys, input)
    u = np.zeros((sys.ninputs, grid.size))
    u[j] = 1.0
    tol = _check_positive("tol", tol)
    if max_step is not None:
        max_step = _check_positive("max_step", max_step)
    return _simulate(sys, grid, dt, u, None, tol, max_step, engine, limits)


def impulse_response(sys: Any, t: Any, input: int | str = 0, *, tol: float = DEFAULT_TOL,
                     max_step: float | None = None, engine: Engine = "auto",
             limits: Limits | None = None) -> TimeResponse:
    """Response to a unit impulse at t = 0 of one input (the state jumps to ``B1[:, input]``).

    Raises
    ------
    UnsupportedOperationError
        If the impulse reaches an output or a delay input directly (``D11`` or ``D21`` column
        non-zero): the response would contain Dirac impulses.
    """
    sys = lower_distributed(as_delay_lti(sys))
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
    return _simulate(sys, grid, dt, None, np.array(sys.B1[:, j]), tol, max_step, engine, limits)
