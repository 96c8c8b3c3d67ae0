"""Margins of a sampled Smith predictor against the sample time.

For each Ts: :func:`.discretise` (same options for all), the exact sampled loop with the true
plant (:func:`.sampled_loop`), its stability verdict and, when stable, its margins.
:func:`largest_sample_time` is the largest Ts of the sweep up to which every point is stable
with ``VM >= vector_margin`` (the sampled loop's stability is not monotone in Ts near the
Nyquist frequency of lightly damped modes, so only the contiguous range from the smallest Ts
counts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..analysis.margins import Margins
from ..limits import Limits, check_work
from .controller import discretise
from .sampled import sampled_loop

__all__ = ["SampleTimePoint", "sample_time_sweep", "largest_sample_time"]


@dataclass(frozen=True)
class SampleTimePoint:
    """One sample time: the verdict, the spectral radius and the margins (None if unstable)."""

    Ts: float
    stable: bool
    spectral_radius: float
    margins: Margins | None


def sample_time_sweep(plant: Any, controller: Any, Ts: Any, *, H: Any = None,
                      limits: Limits | None = None, **options: Any
                      ) -> tuple[SampleTimePoint, ...]:
    """The points of the module docstring for each sample time in ``Ts`` (s).

    ``options`` go to :func:`discretise` (``method``, ``computation_delay``, ``strict``).
    """
    values = np.atleast_1d(np.asarray(Ts, dtype=float))
    check_work("Ts", values.size, values.size, (limits or Limits()).max_family_size,
               "sample times")
    out = []
    for ts in values:
        loop = sampled_loop(plant, discretise(controller, float(ts), H=H, **options),
                            limits=limits)
        stable = loop.is_stable
        out.append(SampleTimePoint(float(ts), stable, loop.spectral_radius,
                                   loop.margins() if stable else None))
    return tuple(out)


def largest_sample_time(points: tuple[SampleTimePoint, ...], vector_margin: float = 0.5
                        ) -> float:
    """Largest Ts such that every point up to it is stable with VM >= ``vector_margin``
    (NaN when even the smallest fails)."""
    best = math.nan
    for p in sorted(points, key=lambda p: p.Ts):
        if not (p.stable and p.margins is not None
                and p.margins.vector_margin >= vector_margin):
            break
        best = p.Ts
    return best
