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
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from ..config.analysis_report import analyse, analysis_report
from .analysis_output import Progress, write_figures, write_tables
from .armfile import add_file_argument, check_out, load_setup, prepare_out, print_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "analyze",
        help="analyse an arm file: margins, vector-margin map, robustness verdicts, figures",
        description="Margins of the true loop, the vector-margin map over (K, Td) and robust "
        "stability over the parameter families of the arm file; tables, JSON and figures go to "
        "DIR.",
    )
    add_file_argument(p)
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output directory (created; existing files are overwritten)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def _print(summary: dict[str, Any]) -> None:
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
            value = summary["margins"][label][key]
            cells.append("none" if value is None else fmt.format(value))
        print(f"  {title:<22}" + "".join(f"{c:>14}" for c in cells))
    for label in labels:
        crossings = summary["margins"][label]["crossovers"]
        if len(crossings) > 1:  # e.g. around the poles of Cv at ±jω of rejected sinusoids
            text = "; ".join(f"{c['frequency']:.4g} rad/s (PM {c['phase_margin_deg']:.4g} deg, "
                             f"DM {c['delay_margin_s']:.4g} s)" for c in crossings)
            print(f"  gain crossovers, {label} plant: {text}")
    vm = summary.get("vm_map")
    if vm:
        print(f"vector-margin map over K in [{vm['K'][0]:g}, {vm['K'][-1]:g}], Td in "
              f"[{vm['Td'][0]:g}, {vm['Td'][-1]:g}] s: {vm['stable_points']}/{vm['points']} "
              "points stable")
    for family, rob in summary["robustness"].items():
        verdict = "all stable" if rob["all_stable"] else "NOT all stable"
        print(f"robustness, {family}: {rob['members']} plants, {rob['stable']} stable (exact), "
              f"{rob['small_gain']} meet |Δm| < 1/|T0| (3.6), worst max|Δm T0| = "
              f"{rob['worst_peak']:.3g} ({rob['worst_member']}): {verdict}")
        if rob["unstable_members"]:
            print(f"  unstable: {', '.join(rob['unstable_members'][:8])}"
                  + (" ..." if len(rob["unstable_members"]) > 8 else ""))


def run(args: argparse.Namespace) -> int:
    problem = check_out(args.out, "analyze")
    if problem:
        print(problem, file=sys.stderr)
        return 2
    setup = load_setup(args)
    result = analyse(setup, Progress(sys.stderr).callback)
    summary = analysis_report(result)
    out = prepare_out(args.out)
    write_tables(out, result, setup)
    write_figures(out, result, setup)
    (out / "analysis.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if args.json:
        print_json(summary)
    else:
        _print(summary)
        print(f"wrote analysis.json, tables and figures to {out}")
    return 0
