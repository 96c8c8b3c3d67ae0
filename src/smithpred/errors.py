"""Typed exceptions and warnings of smithpred.

Every error names the parameter, the value received and what is allowed, and subclasses the
built-in exception a caller would expect (``ValueError`` for bad values, ``TypeError`` for
unsupported operations), so ``except ValueError`` keeps working.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "SmithPredError",
    "InvalidParameterError",
    "DimensionMismatchError",
    "IllPosedLoopError",
    "IllConditionedError",
    "UnsupportedOperationError",
    "InvalidSystemError",
    "WorkLimitError",
    "ModellingAssumptionWarning",
    "PoorFitWarning",
    "PerformanceWarning",
    "InfeasibleTuningError",
]


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class SmithPredError(Exception):
    """Base class of every error raised by smithpred."""


class InvalidParameterError(SmithPredError, ValueError):
    """A parameter has a value outside what is allowed.

    Parameters
    ----------
    name : str
        The parameter's name as the caller wrote it (e.g. ``"tau"``, ``"plant.modes[1].zeta"``).
    value : object
        The value received.
    allowed : str
        What is allowed, in words (e.g. ``"must be finite and >= 0"``).
    """

    def __init__(self, name: str, value: Any, allowed: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name} = {_short(value)}: {allowed}")


class DimensionMismatchError(SmithPredError, ValueError):
    """Shapes or numbers of inputs/outputs do not fit together."""


class IllPosedLoopError(SmithPredError, ValueError):
    """A delay-free algebraic loop cannot be solved (``I - D K`` is singular)."""


class IllConditionedError(SmithPredError, ValueError):
    """A linear solve is too ill-conditioned for its result to be trusted."""


class UnsupportedOperationError(SmithPredError, TypeError):
    """The operation is not defined for this kind of system (e.g. inverting a delay)."""


class InvalidSystemError(SmithPredError, TypeError):
    """An argument that should be a system (or a scalar/matrix gain) is not one."""


class WorkLimitError(SmithPredError, ValueError):
    """A computation would exceed a work or memory limit (see :class:`smithpred.Limits`).

    Raised *before* anything is allocated or computed. The message names the parameter that
    drives the cost, the estimate, the limit and what to change.

    Parameters
    ----------
    name : str
        The parameter (or arm-file key) whose value drives the cost.
    value : object
        That parameter's value.
    estimate : float
        The estimated work (or memory), in ``unit``.
    limit : float
        The limit it exceeds, in ``unit``.
    unit : str
        What is counted (e.g. ``"internal steps"``, ``"bytes"``, ``"plants"``).
    hint : str, optional
        What to change to stay within the limit.
    """

    def __init__(self, name: str, value: Any, estimate: float, limit: float, unit: str,
                 hint: str = "") -> None:
        self.name = name
        self.value = value
        self.estimate = estimate
        self.limit = limit
        self.unit = unit
        self.hint = hint
        text = (f"{name} = {_short(value)}: would need about {estimate:.3g} {unit}, above the "
                f"limit of {limit:.3g} {unit} (smithpred.Limits)")
        super().__init__(text + (f"; {hint}" if hint else ""))


class ModellingAssumptionWarning(UserWarning):
    """Parameters break a modelling assumption of the thesis but are still usable."""


class PoorFitWarning(UserWarning):
    """An identification returned a model flagged as poor (see ``Identification.notes``)."""


class PerformanceWarning(UserWarning):
    """A slower code path is used (e.g. the numpy simulator when numba cannot be imported)."""


class InfeasibleTuningError(SmithPredError, ValueError):
    """No candidate of a tuning run met every constraint (:func:`smithpred.tune`).

    Attributes
    ----------
    constraint : str
        The binding constraint (the worst-violated one at the candidate closest to feasibility).
    value, bound : float
        Its value there and its bound.
    """

    def __init__(self, constraint: str, value: float, bound: float, detail: str) -> None:
        self.constraint = constraint
        self.value = value
        self.bound = bound
        super().__init__(f"no feasible design found: constraint {constraint!r} is binding "
                         f"(best value {value:.6g} against bound {bound:.6g}; {detail}); relax it "
                         "or widen the bounds")
