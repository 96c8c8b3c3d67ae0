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
from pathlib import Path

import numpy as np

from ..config.simulation_report import (
    RunResult,
    closed_loop,
    loop_is_stable,
    simulate_runs,
    simulation_report,
)
from .armfile import (
    EXIT_UNSTABLE,
    FIGURE_DPI,
    add_file_argument,
    all_finite,
    check_out,
    load_setup,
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
    problem = check_out(args.out, "simulate")
    if problem:
        print(problem, file=sys.stderr)
        return 2
    setup = load_setup(args)
    if not setup.config.simulation.runs:
        print(f"smithpred simulate: error: {args.file} has no [[simulation.runs]]", file=sys.stderr)
        return 2
    loop = closed_loop(setup)
    stable = loop_is_stable(setup, loop)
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
        print_json(simulation_report(setup, results, stable, out=str(args.out)))
    else:
        _print(results)
        print(f"wrote {', '.join(f'{r.name}.csv/.png' for r in results)} to {args.out}")
    if not stable:
        print("smithpred simulate: warning: these are the responses of an UNSTABLE closed loop "
              "(exit code 3)", file=sys.stderr)
        return EXIT_UNSTABLE
    return 0
