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

import numpy as np

from .analysis_output import (
    Progress,
    ProgressExecutor,
    margins_json,
    write_figures,
    write_tables,
)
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


def analyse(setup: Any, progress: Progress) -> dict[str, Any]:
    """Every result of the command (nothing written); arrays stay numpy arrays."""
    from .. import analysis as an

    cfg = setup.config
    omega = np.asarray(cfg.analysis.frequencies)
    loops = {"true": setup.true_plant}
    if cfg.true_plant != cfg.plant:
        loops["model"] = setup.model
    result: dict[str, Any] = {"file": cfg.source, "margins": {}, "nyquist": {}}
    for label, plant in loops.items():
        G = an.loop_gain(plant, setup.controller)
        result["margins"][label] = an.margins(G)
        result["nyquist"][label] = an.nyquist_data(G, omega=omega)
    result["disturbance"] = {
        "omega": omega,
        "magnitude": an.disturbance_magnitude(setup.true_plant, setup.controller, omega),
    }
    if cfg.analysis.vm_map_K is not None:
        result["vm_map"] = _vm_map(setup, progress)
    result["robustness"] = {
        family: _robustness(setup, family, omega, progress) for family in cfg.analysis.families
    }
    if cfg.analysis.time_family is not None:
        result["time_family"] = _time_family(setup, progress)
    return result


def _time_family(setup: Any, progress: Progress) -> dict[str, Any]:
    """[analysis.time_family]: exact step responses over the family, per input stepped."""
    from .. import analysis as an

    cfg = setup.config
    spec = cfg.analysis.time_family
    members = _family_members(setup, spec.family, spec.n, spec.seed)
    n = int(round(cfg.simulation.horizon / cfg.simulation.dt))
    t = np.linspace(0.0, n * cfg.simulation.dt, n + 1)
    out = {"spec": spec, "family": members, "responses": {}}
    for name in spec.responses:
        out["responses"][name] = an.family_step_responses(
            setup.controller, members, t, H=setup.H, input=name,
            progress=progress.callback(f"time family, step of {name}"))
    return out


def _vm_map(setup: Any, progress: Progress) -> Any:
    from ..analysis import vector_margin_map

    K = np.asarray(setup.config.analysis.vm_map_K)
    Td = np.asarray(setup.config.analysis.vm_map_Td)
    chunks = min(Td.size, 20)
    executor = ProgressExecutor(progress.callback("VM map"), chunks)
    return vector_margin_map(setup.controller, setup.true_plant, K=K, Td=Td, executor=executor,
                                chunks=chunks)


def _family_members(setup: Any, family: str, n: int | None = None,
                    seed: int | None = None) -> Any:
    """The family built by :mod:`smithpred.analysis` from [plant.uncertainty] (Monte-Carlo
    size and seed of [analysis.robustness] unless given)."""
    from .. import analysis as an
    from ..config import ConfigError, Issue
    from ..errors import SmithPredError

    cfg = setup.config
    values = set(cfg.uncertainty.relative.values())
    rel = values.pop() if len(values) == 1 else dict(cfg.uncertainty.relative)
    try:
        if family == "one_at_a_time":
            return an.one_at_a_time(setup.model, rel=rel)
        if family == "corners":
            return an.corners(setup.model, rel=rel)
        return an.monte_carlo(setup.model, rel=rel,
                              n=cfg.analysis.monte_carlo_n if n is None else n,
                              seed=cfg.analysis.seed if seed is None else seed)
    except SmithPredError as exc:
        raise ConfigError(cfg.source, [Issue("plant.uncertainty", f"{family}: {exc}")]) from None


def _robustness(setup: Any, family: str, omega: np.ndarray, progress: Progress) -> Any:
    """The family and its :class:`smithpred.analysis.RobustStability` verdicts."""
    from .. import analysis as an

    members = _family_members(setup, family)
    chunks = min(len(members), 20)
    executor = ProgressExecutor(progress.callback(family), chunks)
    verdicts = an.robust_stability(setup.controller, setup.model, members, omega=omega,
                                   executor=executor, chunks=chunks)
    return members, verdicts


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
    progress = Progress(sys.stderr)
    result = analyse(setup, progress)
    summary = _summary(result)
    out = prepare_out(args.out)
    write_tables(out, result, setup)
    write_figures(out, result, setup)
    (out / "analysis.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if args.json:
        print_json(summary)
    else:
        _print(summary)
        _print_time_family(summary)
        print(f"wrote analysis.json, tables and figures to {out}")
    return 0


def _summary(result: dict[str, Any]) -> dict[str, Any]:
    from .analysis_output import robustness_json, vm_map_json

    summary: dict[str, Any] = {
        "file": result["file"],
        "margins": {label: margins_json(m) for label, m in result["margins"].items()},
    }
    if "vm_map" in result:
        summary["vm_map"] = vm_map_json(result["vm_map"])
    summary["robustness"] = {
        f: robustness_json(*pair) for f, pair in result["robustness"].items()
    }
    if "time_family" in result:
        from .analysis_output import time_family_json

        summary["time_family"] = time_family_json(result["time_family"])
    return summary
