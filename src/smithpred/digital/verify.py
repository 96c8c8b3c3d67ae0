"""Verification of a sampled controller against the continuous design, with the true plant.

Figures (all from :mod:`.sampled`, exact sampled-data analysis with the continuous plant):

* ``margins`` of the sampled loop and ``continuous_margins`` of ``P·Cv`` (3.3);
* ``spectral_radius`` and the verdict ``stable``;
* ``rejection``: for each disturbance frequency ω of the design (0 for the integrator, ω_i),
  the steady-state gain from a load ``sin(ωt)`` at the plant input to the samples ``y[k]``,
  ``|P(jω)|·|S(e^(jωTs))|`` with ``S = 1/(1 + L)`` (the load's response is sampled, then the
  loop acts on it), next to the continuous ``|T_yd(jω)|``. For ω = 0 both are evaluated at
  ``ω = 1e-6`` rad/s (a constant load: ``|P|`` is infinite at 0, ``|S|`` zero);
* ``step_deviation``: ``max_t |y_sampled(t) − y_continuous(t)|`` of the unit reference step over
  the horizon (continuous: :func:`smithpred.step_response` of :func:`smithpred.velocity_loop`);
* ``aliasing``: the Nyquist frequency ``π/Ts`` is below the fastest mode of R̂ε^(−1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..analysis.loops import disturbance_magnitude, loop_gain
from ..analysis.margins import Margins, margins
from ..design.smith import plant_system, velocity_loop
from ..errors import InvalidParameterError
from ..simulate import step_response
from .controller import DiscreteController
from .sampled import SampledLoop, sampled_loop

__all__ = ["Rejection", "Verification", "verify", "require_stable"]

_ZERO = 1e-6


@dataclass(frozen=True)
class Rejection:
    """Steady-state load-to-velocity gain at one disturbance frequency (rad/s)."""

    frequency: float
    sampled_gain: float
    continuous_gain: float


@dataclass(frozen=True, eq=False)
class Verification:
    """See the module docstring."""

    Ts: float
    stable: bool
    spectral_radius: float
    margins: Margins
    continuous_margins: Margins
    rejection: tuple[Rejection, ...]
    step_deviation: float
    horizon_s: float
    nyquist_frequency: float
    fastest_inverse_mode: float
    aliasing: bool
    fractional_delay_error: float
    loop: SampledLoop


def verify(plant: Any, dcontroller: DiscreteController, *, horizon: float = 20.0,
           dt: float = 0.01) -> Verification:
    """Every figure of the module docstring for ``dcontroller`` on ``plant``.

    Parameters
    ----------
    plant : FlexibleArm or system-like
        The true plant.
    dcontroller : DiscreteController
    horizon, dt : float
        The step-response comparison's horizon and output spacing (s).
    """
    loop = sampled_loop(plant, dcontroller)
    cv = dcontroller.source
    stable = loop.is_stable
    m = loop.margins() if stable else None
    mc = margins(loop_gain(plant, cv))
    design = cv.design
    freqs = [0.0] + [w for w, _ in design.sinusoids]
    P = plant_system(plant)
    rej = []
    for w in freqs:
        x = _ZERO if w == 0 else w
        L = loop.loop_gain_response(np.array([x]))[0]
        sampled = abs(P.frequency_response([x])[0]) / abs(1.0 + L)
        rej.append(Rejection(w, float(sampled), float(disturbance_magnitude(plant, cv, [x])[0])))
    t = np.linspace(0.0, horizon, int(round(horizon / dt)) + 1)
    if stable:
        ys = loop.simulate(t, r=1.0).output("y")
        yc = step_response(velocity_loop(plant, cv, dcontroller.H), t, tol=1e-9).y[0]
        dev = float(np.max(np.abs(ys - yc)))
    else:
        dev = math.inf
    fastest = float(np.max(np.abs(np.linalg.eigvals(cv.inverse.A)))) if cv.inverse.nstates \
        else 0.0
    nyq = math.pi / dcontroller.Ts
    return Verification(
        Ts=dcontroller.Ts, stable=stable, spectral_radius=loop.spectral_radius,
        margins=m, continuous_margins=mc, rejection=tuple(rej), step_deviation=dev,
        horizon_s=float(horizon), nyquist_frequency=nyq, fastest_inverse_mode=fastest,
        aliasing=nyq < fastest, fractional_delay_error=dcontroller.fractional_delay_error,
        loop=loop,
    )


def require_stable(v: Verification) -> None:
    """Raise :class:`InvalidParameterError` (naming Ts) when the sampled loop is unstable."""
    if not v.stable:
        raise InvalidParameterError(
            "Ts", v.Ts, f"must give a stable sampled loop: with the true plant it is unstable "
            f"(spectral radius {v.spectral_radius:.6g} >= 1); use a smaller sample time")
