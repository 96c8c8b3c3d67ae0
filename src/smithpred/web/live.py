"""What the designer's live plots need, computed exactly from an arm: the setpoint and load-step
responses (velocity y and torque u, exact-delay simulation), |T_yd(jω)| (3.2.2) and the Nyquist
curve of G = P·Cv (3.3) with the true plant, on the arm file's own time and frequency grids.

The margins are not here: the page takes them from ``/api/margins``, which is ``/api/analyze``
(the CLI's ``analyze`` code path) without the sweeps, so every number in its margins table is
the CLI's.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ..config.build import ArmSetup
from ..config.schema import RunSpec, SignalSpec
from ..config.simulation_report import simulate_runs

__all__ = ["live_report"]

#: Largest number of samples of one plotted time series (the simulation keeps its own step).
PLOT_SAMPLES = 1001
_LIVE_RUNS = (
    RunSpec("setpoint", SignalSpec("step", 1.0), None),
    RunSpec("load", None, SignalSpec("step", 1.0)),
)


def _series(x: np.ndarray, stride: int) -> list[float | None]:
    values = np.asarray(x, dtype=float)[::stride]
    return [float(v) if np.isfinite(v) else None for v in values]


def live_report(setup: ArmSetup) -> dict[str, Any]:
    """The live plots' data of an arm: a unit reference step and a unit load step (at t = 0)
    over ``[simulation]``'s horizon and step, and the frequency data on ``[analysis]``'s grid.

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, build, parse_config
    >>> live = live_report(build(parse_config(EXAMPLE_TOML)))
    >>> sorted(live["responses"]), len(live["nyquist"]["re"]) == len(live["omega"])
    (['load', 'setpoint'], True)
    >>> round(live["responses"]["setpoint"]["y"][-1], 3)   # type 1: no steady-state error
    1.0
    """
    from .. import analysis as an

    cfg = setup.config
    live_setup = replace(setup, config=replace(
        cfg, simulation=replace(cfg.simulation, runs=_LIVE_RUNS)))
    responses = {}
    for res in simulate_runs(live_setup):
        stride = max(1, -(-res.t.size // PLOT_SAMPLES))
        responses[res.name] = {
            "t": _series(res.t, stride), "y": _series(res.y, stride),
            "u": _series(res.u, stride), "metrics": res.metrics,
        }
    omega = np.asarray(cfg.analysis.frequencies)
    G = an.loop_gain(setup.true_plant, setup.controller)
    g = an.nyquist_data(G, omega=omega).response
    tyd = an.disturbance_magnitude(setup.true_plant, setup.controller, omega)
    return {
        "responses": responses,
        "omega": _series(omega, 1),
        "nyquist": {"re": _series(g.real, 1), "im": _series(g.imag, 1)},
        "disturbance": _series(tyd, 1),
        "warnings": list(setup.warnings),
        "K_hat": setup.controller.K_hat,
        "Td_hat": setup.controller.Td_hat,
        "true_K": setup.true_plant.K,
        "true_Td": setup.true_plant.Td,
    }
