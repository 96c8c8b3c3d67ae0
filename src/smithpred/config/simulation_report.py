"""Time responses of an arm file's runs and their step metrics: one code path for ``smithpred
simulate --json`` and the web API's ``/api/simulate``.

Each run of ``[simulation]`` drives the velocity loop of Fig. 2.2 (true plant, Smith predictor,
reference filter) with its reference r and load d (a torque at the plant input, y = P (u + d)),
simulated with exact delays by :func:`smithpred.simulate.simulate`. The report carries the
loop's exact stability verdict (``stable``); a response that overflows double precision gets
no metrics (nothing NaN or infinite is reported).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .build import ArmSetup
from .jsonout import all_finite, number_json
from .keys import arm_keys

__all__ = ["RunResult", "closed_loop", "loop_is_stable", "signal_samples", "simulate_runs",
           "simulation_report"]


@dataclass(frozen=True)
class RunResult:
    """One simulated run: samples of r, d, y, u and its metrics."""

    name: str
    t: np.ndarray
    r: np.ndarray
    d: np.ndarray
    y: np.ndarray
    u: np.ndarray
    metrics: dict[str, Any]


def signal_samples(spec: Any, t: np.ndarray | float) -> np.ndarray:
    """Samples of a [simulation.runs] signal at the times ``t`` (zeros when absent)."""
    t = np.asarray(t, dtype=float)
    if spec is None:
        return np.zeros_like(t)
    on = t >= spec.start
    tau = np.where(on, t - spec.start, 0.0)
    if spec.kind == "step":
        shape = np.ones_like(t)
    elif spec.kind == "ramp":
        shape = tau
    else:
        shape = np.sin(spec.omega * tau)
    return np.where(on, spec.amplitude * shape, 0.0)


def _metrics(run: Any, t: np.ndarray, r: np.ndarray, y: np.ndarray, u: np.ndarray) -> dict:
    from ..simulate import iae, step_info

    out: dict[str, Any] = {}
    ref = run.reference
    if ref is not None and ref.kind == "step" and run.load is None and ref.amplitude != 0:
        on = t >= ref.start
        info = step_info(t[on] - ref.start, y[on] / ref.amplitude, steady_state=1.0)
        out |= {
            "settling_time_2pct": number_json(info.settling_time),
            "rise_time": number_json(info.rise_time),
            "overshoot_pct": number_json(info.overshoot_pct),
            "peak": number_json(info.peak * ref.amplitude),
            "peak_time": number_json(info.peak_time + ref.start),
        }
    else:
        tail = t >= t[-1] - 0.1 * (t[-1] - t[0])
        out |= {
            "peak_abs_error": float(np.max(np.abs(r - y))),
            "final_abs_error": float(np.max(np.abs((r - y)[tail]))),
        }
    return out | {"iae": float(iae(t, r - y)), "peak_abs_torque": float(np.max(np.abs(u)))}


def closed_loop(setup: ArmSetup) -> Any:
    """The velocity loop of Fig. 2.2 with the true plant (inputs r, d; outputs y, u)."""
    from ..design import velocity_loop

    with arm_keys(setup.config, "controller"):
        return velocity_loop(setup.true_plant, setup.controller, H=setup.H)


def loop_is_stable(setup: ArmSetup, loop: Any = None) -> bool:
    """The exact stability verdict of the loop :func:`closed_loop` builds."""
    from ..analysis import is_stable

    loop = closed_loop(setup) if loop is None else loop
    with arm_keys(setup.config, "analysis.margins"):
        return bool(is_stable(loop))


def simulate_runs(setup: ArmSetup, loop: Any = None) -> list[RunResult]:
    """Simulate every run of ``setup.config.simulation`` with the true plant (nothing written).

    A run whose response is not finite (an unstable loop overflowing) gets no metrics.

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, build, parse_config
    >>> runs = simulate_runs(build(parse_config(EXAMPLE_TOML)))
    >>> [r.name for r in runs], float(runs[0].t[-1])
    (['reference_step', 'load_step', 'load_sinusoid'], 20.0)
    """
    from ..simulate import simulate

    sim = setup.config.simulation
    loop = closed_loop(setup) if loop is None else loop
    n = int(round(sim.horizon / sim.dt))
    t = np.linspace(0.0, n * sim.dt, n + 1)
    results = []
    for k, run in enumerate(sim.runs, start=1):
        r = signal_samples(run.reference, t)
        d = signal_samples(run.load, t)
        with arm_keys(setup.config, f"simulation.runs[{k}]"):
            resp = simulate(loop, t, np.vstack([r, d]))
        y, u = np.asarray(resp.y)[0], np.asarray(resp.y)[1]
        metrics = _metrics(run, t, r, y, u) if all_finite(y, u) else {}
        results.append(RunResult(run.name, t, r, d, y, u, metrics))
    return results


def simulation_report(setup: ArmSetup, results: list[RunResult], stable: bool,
                      out: str | None = None) -> dict[str, Any]:
    """The stability verdict and the metrics of every run as JSON (``out``: the directory the
    CLI wrote, if any)."""
    report: dict[str, Any] = {"file": setup.config.source}
    if out is not None:
        report["out"] = out
    return report | {"stable": bool(stable), "runs": {res.name: res.metrics for res in results}}
