"""What the designer's live plots need, computed exactly from an arm: the setpoint and load-step
responses (velocity y and torque u, exact-delay simulation), |T_yd(jω)| (3.2.2) and the Nyquist
curve of G = P·Cv (3.3) with the true plant, on the arm file's own time and frequency grids.

It runs on every keystroke, so each system is built once per request: the true plant P (2.2)
once, for the loop and for the frequency data; the velocity loop once, for both responses; and
G(jω) = P(jω)·Cv(jω) and T_yd(jω) = P(jω)/(1 + G(jω)) pointwise from the exact responses of P
and Cv (the values :func:`smithpred.loop_gain` and :func:`smithpred.disturbance_magnitude` give).

The margins are not here: the page takes them from ``/api/margins``, which is ``/api/analyze``
(the CLI's ``analyze`` code path) without the sweeps, so every number in its margins table is
the CLI's.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache
from typing import Any

import numpy as np

from ..config.build import ArmSetup
from ..config.keys import arm_keys
from ..config.schema import RunSpec, SignalSpec
from ..config.simulation_report import simulate_runs

__all__ = ["live_report"]

#: Largest number of samples of one plotted time series (the simulation keeps its own step).
PLOT_SAMPLES = 1001
_LIVE_RUNS = (
    RunSpec("setpoint", SignalSpec("step", 1.0), None),
    RunSpec("load", None, SignalSpec("step", 1.0)),
)


def _series(x: Any, stride: int = 1) -> list[float | None]:
    """Every ``stride``-th sample as JSON numbers (None where not finite)."""
    values = np.asarray(x, dtype=float)[::stride].tolist()
    return [v if math.isfinite(v) else None for v in values]


@lru_cache(maxsize=8)
def _plant_data(true_plant: Any, omega: tuple[float, ...]) -> tuple[Any, np.ndarray]:
    """The true plant's system and its response on the grid: a change of the controller (the
    usual edit) leaves both as they were, so they are kept for the next requests (the arm is a
    frozen value, equal arms hash equal)."""
    from ..analysis.loops import plant_system

    P = plant_system(true_plant)
    p = P.frequency_response(np.array(omega))
    p.setflags(write=False)
    return P, p


def live_report(setup: ArmSetup) -> dict[str, Any]:
    """The live plots' data of an arm: a unit reference step and a unit load step (at t = 0)
    over ``[simulation]``'s horizon and step, and the frequency data on ``[analysis]``'s grid.
    Every number is finite (a sample that is not is None): the answer is JSON as it is.

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, build, parse_config
    >>> live = live_report(build(parse_config(EXAMPLE_TOML)))
    >>> sorted(live["responses"]), len(live["nyquist"]["re"]) == len(live["omega"])
    (['load', 'setpoint'], True)
    >>> round(live["responses"]["setpoint"]["y"][-1], 3)   # type 1: no steady-state error
    1.0
    """
    from ..analysis.loops import feedback_path
    from ..design import velocity_loop

    cfg = setup.config
    omega = np.asarray(cfg.analysis.frequencies)
    with arm_keys(cfg, "controller"):
        P, p = _plant_data(setup.true_plant, tuple(omega.tolist()))
        loop = velocity_loop(P, setup.controller, H=setup.H)
        Cv = feedback_path(setup.controller)
    live_setup = replace(setup, config=replace(
        cfg, simulation=replace(cfg.simulation, runs=_LIVE_RUNS)))
    responses = {}
    for res in simulate_runs(live_setup, loop):
        stride = max(1, -(-res.t.size // PLOT_SAMPLES))
        responses[res.name] = {
            "t": _series(res.t, stride), "y": _series(res.y, stride),
            "u": _series(res.u, stride), "metrics": res.metrics,
        }
    with arm_keys(cfg, "analysis.frequencies"), np.errstate(all="ignore"):
        g = p * Cv.frequency_response(omega)
        tyd = np.abs(p / (1.0 + g))
    return {
        "responses": responses,
        "omega": _series(omega),
        "nyquist": {"re": _series(g.real), "im": _series(g.imag)},
        "disturbance": _series(tyd),
        "warnings": list(setup.warnings),
        "K_hat": setup.controller.K_hat,
        "Td_hat": setup.controller.Td_hat,
        "true_K": setup.true_plant.K,
        "true_Td": setup.true_plant.Td,
    }
