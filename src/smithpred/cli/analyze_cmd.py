"""``smithpred analyze arm.toml --out DIR [--json]``: margins, VM map and robustness verdicts.

* Margins (3.3) of the loop gain G = P·Cv with the true plant (and with the model when they
  differ): gain-margin interval, phase, delay and vector margins, exact stability.
* The vector-margin map over the true (K, Td) with the controller fixed (Fig. 3.7): the true
  plant's flexible modes are kept and its gain and delay swept.
* Robust stability (3.5)-(3.6) over the parameter families of [analysis.robustness] built from
  [plant.uncertainty] around the model P0: the exact stability verdict of every member and the
  multiplicative test |Δm| < 1/|T0|.

Writes ``analysis.json``, ``margins.csv``, ``vm_map.csv``, ``robustness_<family>.csv`` and the
figures ``nyquist.png``, ``disturbance.png``, ``vm_map.png``, ``robustness.png`` to DIR; a text
progress bar goes to stderr during the sweeps. Every number comes from
:mod:`smithpred.analysis`.

An unstable closed loop (exact verdict) is said first and loudly ("closed loop UNSTABLE (exact
verdict): rightmost roots ..."), its margins are marked meaningless, and the command exits with
code 3 after writing its outputs.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from ..config.analysis_report import analyse, analysis_report
from .analysis_output import Progress, write_figures, write_tables
from .armfile import (
    EXIT_UNSTABLE,
    add_file_argument,
    check_out,
    finite_json,
    load_setup,
    print_json,
    staged_out,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "analyze",
        help="analyse an arm file: margins, vector-margin map, robustness verdicts, figures",
        description="Margins of the true loop, the vector-margin map over (K, Td) and robust "
        "stability over the parameter families of the arm file; tables, JSON and figures go to "
        "DIR. Exit codes: 0 success, 2 invalid input, 3 a closed loop is unstable (exact "
        "verdict; the outputs are still written, its margins marked meaningless).",
    )
    add_file_argument(p)
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output directory (created; existing files are overwritten)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def _number(value: Any, fmt: str = "{:.4g}") -> str:
    return "none" if value is None else fmt.format(value)


def _print(summary: dict[str, Any], unstable: dict[str, str]) -> None:
    for label, message in unstable.items():
        print(f"{label} plant: {message}")
    rows = [
        ("stable (exact)", "stable", "{}"),
        ("gain margin, lower", "gain_margin_lower", "{:.4g}"),
        ("gain margin, upper", "gain_margin_upper", "{:.4g}"),
        ("phase margin [deg]", "phase_margin_deg", "{:.4g}"),
        ("crossover [rad/s]", "crossover_frequency", "{:.4g}"),
        ("delay margin [s]", "delay_margin_s", "{:.4g}"),
        ("vector margin", "vector_margin", "{:.4g}"),
        ("  at [rad/s]", "vector_margin_frequency", "{:.4g}"),
    ]
    labels = list(summary["margins"])
    print(f"{summary['file']}: margins of G = P·Cv (3.3)")
    print(f"  {'':<22}" + "".join(f"{label + ' plant':>14}" for label in labels))
    for title, key, fmt in rows:
        cells = []
        for label in labels:
            text = _number(summary["margins"][label][key], fmt)
            if label in unstable and key != "stable":
                text += " !"
            cells.append(text)
        print(f"  {title:<22}" + "".join(f"{c:>14}" for c in cells))
    if unstable:
        print(f"  ! meaningless: the loop with the {' and '.join(unstable)} plant is UNSTABLE "
              "(margins measure the distance to instability of a stable loop)")
    for label in labels:
        crossings = summary["margins"][label]["crossovers"]
        if len(crossings) > 1:  # e.g. around the poles of Cv at ±jω of rejected sinusoids
            text = "; ".join(f"{_number(c['frequency'])} rad/s (PM "
                             f"{_number(c['phase_margin_deg'])} deg, DM "
                             f"{_number(c['delay_margin_s'])} s)" for c in crossings)
            print(f"  gain crossovers, {label} plant: {text}")
    vm = summary.get("vm_map")
    if vm:
        print(f"vector-margin map over K in [{vm['K'][0]:g}, {vm['K'][-1]:g}], Td in "
              f"[{vm['Td'][0]:g}, {vm['Td'][-1]:g}] s: {vm['stable_points']}/{vm['points']} "
              "points stable")
    nominal_unstable = "model" in unstable or ("true" in unstable and len(labels) == 1)
    for family, rob in summary["robustness"].items():
        verdict = (f"all {rob['members']} stable" if rob["all_stable"]
                   else f"{rob['members'] - rob['stable']} UNSTABLE")
        print(f"robustness, {family} (around the model [plant]): {rob['members']} plants, "
              f"{rob['stable']} stable (exact), {rob['small_gain']} meet |Δm| < 1/|T0| (3.6), "
              f"worst max|Δm T0| = {_number(rob['worst_peak'], '{:.3g}')} "
              f"({rob['worst_member']}): {verdict}"
              + ("; the nominal loop itself is UNSTABLE, so (3.6) proves nothing"
                 if nominal_unstable else ""))
        if rob["unstable_members"]:
            print(f"  unstable: {', '.join(rob['unstable_members'][:8])}"
                  + (" ..." if len(rob["unstable_members"]) > 8 else ""))


def _print_time_family(summary: dict[str, Any]) -> None:
    tf = summary.get("time_family")
    if not tf:
        return
    for name, resp in tf["responses"].items():
        p = resp["percentiles"]
        q = ", ".join(f"{v:g}" for v in tf["percentiles"])
        print(f"time family ({tf['family']}, {tf['members']} plants), step of {name}, "
              f"percentiles {q}:")
        for key, label in (("settling_time", "settling time [s]"),
                           ("overshoot_pct", "overshoot [%]"), ("peak", "peak |y|"),
                           ("peak_torque", "peak torque |u|")):
            if all(v is None for v in p[key]):
                continue
            print(f"  {label:<20}" + "".join("        none" if v is None else f"{v:12.4g}"
                                             for v in p[key]))


def run(args: argparse.Namespace) -> int:
    problem = check_out(args.out, "analyze")
    if problem:
        print(problem, file=sys.stderr)
        return 2
    setup = load_setup(args)
    result = analyse(setup, Progress(sys.stderr).callback)
    unstable = result["unstable"]
    summary = analysis_report(result)
    with staged_out(args.out) as tmp:
        write_tables(tmp, result, setup)
        write_figures(tmp, result, setup)
        (tmp / "analysis.json").write_text(
            json.dumps(finite_json(summary), indent=2, allow_nan=False) + "\n", encoding="utf-8")
    if args.json:
        print_json(summary)
    else:
        _print(summary, unstable)
        _print_time_family(summary)
        print(f"wrote analysis.json, tables and figures to {args.out}")
    for label, message in unstable.items():
        print(f"smithpred analyze: {label} plant: {message}", file=sys.stderr)
    return EXIT_UNSTABLE if unstable else 0
