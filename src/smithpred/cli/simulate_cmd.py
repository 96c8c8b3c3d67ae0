"""``smithpred simulate arm.toml --out DIR``: time responses of an arm file's runs.

Each run of ``[simulation]`` drives the velocity loop of Fig. 2.2 (true plant, Smith predictor,
reference filter) with its reference r and load d (a torque at the plant input, y = P (u + d)),
simulated with exact delays. The inputs are sampled on the output grid (spacing ``dt``) and
linear in between, so a step switched on at t0 > 0 rises over one ``dt``. For each run
``DIR/<name>.csv`` (columns t, r, d, y, u) and ``DIR/<name>.png`` are written and step metrics
are printed.

The loop's exact stability verdict comes first: an unstable closed loop is said loudly
("closed loop UNSTABLE (exact verdict): rightmost roots ...") and nothing is simulated or
written, exit code 3; ``--allow-unstable`` simulates it anyway, writes the (growing) responses
and still exits with 3. A response that overflows double precision is never written.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..config.keys import arm_keys
from .armfile import (
    EXIT_UNSTABLE,
    FIGURE_DPI,
    add_file_argument,
    all_finite,
    check_out,
    load_setup,
    number_json,
    print_json,
    staged_out,
    unstable_message,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "simulate",
        help="simulate an arm file's runs: CSV (t, r, d, y, u) and a PNG per run",
        description="Simulate the runs of [simulation] with the true plant (exact delays); "
        "write DIR/<run>.csv and DIR/<run>.png and print step metrics. Exit codes: 0 success, "
        "2 invalid input, 3 the closed loop is unstable (exact verdict; nothing is simulated "
        "unless --allow-unstable).",
    )
    add_file_argument(p)
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output directory (created; existing files are overwritten)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.add_argument("--allow-unstable", action="store_true",
                   help="simulate and write an unstable closed loop anyway (exit code still 3)")
    p.set_defaults(func=run)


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


def closed_loop(setup: Any) -> Any:
    """The velocity loop of Fig. 2.2 with the true plant (inputs r, d; outputs y, u)."""
    from ..design import velocity_loop

    with arm_keys(setup.config, "controller"):
        return velocity_loop(setup.true_plant, setup.controller, H=setup.H)


def simulate_runs(setup: Any, loop: Any = None) -> list[RunResult]:
    """Simulate every run of ``setup.config.simulation`` (nothing written)."""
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


def write_run(out: Path, res: RunResult, title: str) -> None:
    """``<name>.csv`` and ``<name>.png`` of one run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = np.column_stack([res.t, res.r, res.d, res.y, res.u])
    np.savetxt(out / f"{res.name}.csv", data, delimiter=",", header="t,r,d,y,u", comments="",
               fmt="%.10g")
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8.5, 5), layout="constrained")
    top.plot(res.t, res.r, "k--", lw=1, label="reference r")
    top.plot(res.t, res.y, lw=1.5, label="velocity y")
    top.set_ylabel("velocity (rad/s)")
    top.set_title(f"{title}: run {res.name!r}")
    bottom.plot(res.t, res.u, lw=1.2, color="tab:red", label="torque u")
    if np.any(res.d):
        bottom.plot(res.t, res.d, "k:", lw=1, label="load d")
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel("torque (N·m)")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    # right of the axes, off the data (a steady sinusoid leaves no free corner)
    fig.legend(loc="outside right upper", fontsize=9, frameon=False)
    fig.savefig(out / f"{res.name}.png", dpi=FIGURE_DPI)
    plt.close(fig)


def _print(results: list[RunResult]) -> None:
    labels = {
        "settling_time_2pct": ("2% settling time", "s"),
        "rise_time": ("rise time", "s"),
        "overshoot_pct": ("overshoot", "%"),
        "peak": ("peak", ""),
        "peak_time": ("peak time", "s"),
        "peak_abs_error": ("peak |r - y|", ""),
        "final_abs_error": ("|r - y| over the last 10%", ""),
        "iae": ("IAE", ""),
        "peak_abs_torque": ("peak |u|", ""),
    }
    for res in results:
        print(f"run {res.name}:")
        for key, value in res.metrics.items():
            label, unit = labels[key]
            text = "n/a (not reached)" if value is None else f"{value:.4g} {unit}".rstrip()
            print(f"  {label:<26} {text}")


def run(args: argparse.Namespace) -> int:
    from ..analysis import is_stable

    problem = check_out(args.out, "simulate")
    if problem:
        print(problem, file=sys.stderr)
        return 2
    setup = load_setup(args)
    if not setup.config.simulation.runs:
        print(f"smithpred simulate: error: {args.file} has no [[simulation.runs]]", file=sys.stderr)
        return 2
    loop = closed_loop(setup)
    with arm_keys(setup.config, "analysis.margins"):
        stable = is_stable(loop)
    if not stable:
        print(f"smithpred simulate: {unstable_message(loop)} ([plant.true] with this "
              "controller)", file=sys.stderr)
        if not args.allow_unstable:
            print("smithpred simulate: nothing simulated or written (exit code 3); pass "
                  "--allow-unstable to simulate the unstable loop anyway", file=sys.stderr)
            return EXIT_UNSTABLE
    results = simulate_runs(setup, loop)
    overflow = [res.name for res in results if not all_finite(res.y, res.u)]
    if overflow:
        print(f"smithpred simulate: the response of run(s) {', '.join(overflow)} overflows double "
              "precision (the loop is unstable); nothing written", file=sys.stderr)
        return EXIT_UNSTABLE
    with staged_out(args.out) as tmp:
        for res in results:
            write_run(tmp, res, str(args.file))
    if args.json:
        print_json({"file": str(args.file), "out": str(args.out), "stable": bool(stable),
                    "runs": {res.name: res.metrics for res in results}})
    else:
        _print(results)
        print(f"wrote {', '.join(f'{r.name}.csv/.png' for r in results)} to {args.out}")
    if not stable:
        print("smithpred simulate: warning: these are the responses of an UNSTABLE closed loop "
              "(exit code 3)", file=sys.stderr)
        return EXIT_UNSTABLE
    return 0
