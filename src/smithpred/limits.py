"""Bounded work: the documented limits every size-dependent computation checks before it starts.

Anything whose cost grows with a user's numbers (simulation horizons and steps, frequency grids,
vector-margin maps, plant families, Padé orders, design sizes) estimates its work and memory
first and raises :class:`smithpred.errors.WorkLimitError` past a limit, instead of allocating
without bound or running for hours. The limits are a frozen value passed explicitly
(``limits=`` keyword; the command line and the designer use the defaults); there is no global
mutable setting.

Examples
--------
>>> import smithpred as sp
>>> sp.Limits().max_memory_bytes
2147483648
>>> tight = sp.Limits(max_simulation_steps=1000)
>>> try:
...     sp.limits.check_work("horizon", 100.0, 5e4, tight.max_simulation_steps,
...                          "internal steps", "shorten the horizon")
... except sp.errors.WorkLimitError as exc:
...     print(exc.name, exc.estimate, exc.limit, exc.unit)
horizon 50000.0 1000.0 internal steps
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .errors import WorkLimitError

__all__ = ["Limits", "DEFAULT_LIMITS", "check_work", "check_memory"]


@dataclass(frozen=True)
class Limits:
    """Upper bounds on the work of one call (documented defaults; pass your own to raise them).

    Attributes
    ----------
    max_memory_bytes : int
        Largest array memory one computation may allocate (2 GiB).
    max_simulation_steps : int
        Largest number of internal steps of one exact-delay simulation (10^7).
    max_grid_points : int
        Largest number of evaluation points of one frequency grid or map (10^7).
    max_family_size : int
        Largest number of plants in one family or sweep (10^6).
    max_pade_order : int
        Largest Padé order of one delay (20).
    max_design_order : int
        Largest number of interpolation conditions of one internal-model design (40).
    """

    max_memory_bytes: int = 2 * 1024**3
    max_simulation_steps: int = 10_000_000
    max_grid_points: int = 10_000_000
    max_family_size: int = 1_000_000
    max_pade_order: int = 20
    max_design_order: int = 40


#: The limits used when a caller passes none.
DEFAULT_LIMITS = Limits()


def check_work(name: str, value: Any, estimate: float, limit: float, unit: str,
               hint: str = "") -> None:
    """Raise :class:`WorkLimitError` when ``estimate`` exceeds ``limit`` (both in ``unit``).

    Parameters
    ----------
    name, value : str, object
        The parameter (or arm-file key) driving the cost, and its value.
    estimate, limit : float
        The estimated work and the limit.
    unit : str
        What is counted.
    hint : str, optional
        What to change.
    """
    if not estimate <= limit:  # also catches NaN and inf estimates
        raise WorkLimitError(name, value, float(estimate), float(limit), unit, hint)


def check_memory(name: str, value: Any, nbytes: float, limits: Limits | None = None,
                 hint: str = "") -> None:
    """Raise :class:`WorkLimitError` when ``nbytes`` exceeds ``limits.max_memory_bytes``."""
    lim = DEFAULT_LIMITS if limits is None else limits
    check_work(name, value, nbytes, lim.max_memory_bytes, "bytes", hint)
