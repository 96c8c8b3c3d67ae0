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

import numpy as np

from ..config.keys import arm_keys
from .analysis_output import (
    Progress,
    ProgressExecutor,
    margins_json,
    write_figures,
    write_tables,
)
from .armfile import (
    EXIT_UNSTABLE,
    add_file_argument,
    check_out,
    finite_json,
    load_setup,
    print_json,
    staged_out,
    unstable_message,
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


def analyse(setup: Any, progress: Progress) -> dict[str, Any]:
    """Every result of the command (nothing written); arrays stay numpy arrays."""
    from .. import analysis as an

    cfg = setup.config
    omega = np.asarray(cfg.analysis.frequencies)
    loops = {"true": setup.true_plant}
    if cfg.true_plant != cfg.plant:
        loops["model"] = setup.model
    markers = nyquist_marker_frequencies(omega)
    result: dict[str, Any] = {"file": cfg.source, "margins": {}, "nyquist": {},
                              "nyquist_markers": {}}
    result["unstable"] = {}
    for label, plant in loops.items():
        with arm_keys(cfg, "analysis.margins"):
            G = an.loop_gain(plant, setup.controller)
            result["margins"][label] = an.margins(G)
            if not result["margins"][label].stable:
                result["unstable"][label] = unstable_message(
                    an.complementary_sensitivity(plant, setup.controller))
        with arm_keys(cfg, "analysis.frequencies"):
            result["nyquist"][label] = an.nyquist_data(G, omega=omega)
            result["nyquist_markers"][label] = an.nyquist_data(G, omega=markers)
    rejected = tuple(w for w, _ in setup.design.sinusoids)
    with arm_keys(cfg, "analysis.frequencies"):
        w_dist = disturbance_grid(omega, rejected)
        result["disturbance"] = {
            "omega": w_dist,
            "magnitude": an.disturbance_magnitude(setup.true_plant, setup.controller, w_dist),
            "rejected": rejected,
        }
    if cfg.analysis.vm_map_K is not None:
        with arm_keys(cfg, "analysis.vm_map"):
            result["vm_map"] = _vm_map(setup, progress)
    with arm_keys(cfg, "analysis.robustness"):
        result["robustness"] = {
            family: _robustness(setup, family, omega, progress)
            for family in cfg.analysis.families
        }
    if cfg.analysis.time_family is not None:
        result["time_family"] = _time_family(setup, progress)
    return result


def disturbance_grid(omega: np.ndarray, rejected: tuple[float, ...]) -> np.ndarray:
    """The plot grid with every rejected frequency ω_i on it, and points at ω_i (1 ± 10^-k),
    k = 1..6, so that the notch of |T_yd| is drawn to its true depth.

    Examples
    --------
    >>> w = disturbance_grid(np.array([0.1, 10.0]), (1.5,))
    >>> bool(1.5 in w), w.size
    (True, 15)
    """
    near = [w * (1 + sign * 10.0**-k) for w in rejected for k in range(1, 7) for sign in (-1, 1)]
    grid = np.unique(np.concatenate([omega, rejected, near]))
    return grid[(grid >= omega.min()) & (grid <= omega.max())]


def nyquist_marker_frequencies(omega: np.ndarray) -> np.ndarray:
    """Frequencies marked on the Nyquist plot: 1, 2 and 5 times each decade in the range.

    Examples
    --------
    >>> nyquist_marker_frequencies(np.array([0.3, 30.0])).tolist()
    [0.5, 1.0, 2.0, 5.0, 10.0, 20.0]
    """
    lo, hi = float(np.min(omega)), float(np.max(omega))
    decades = range(int(np.floor(np.log10(lo))), int(np.ceil(np.log10(hi))) + 1)
    w = np.array([m * 10.0**e for e in decades for m in (1.0, 2.0, 5.0)])
    return w[(w >= lo) & (w <= hi)]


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

    cfg = setup.config
    values = set(cfg.uncertainty.relative.values())
    rel = values.pop() if len(values) == 1 else dict(cfg.uncertainty.relative)
    if family == "one_at_a_time":
        return an.one_at_a_time(setup.model, rel=rel)
    if family == "corners":
        return an.corners(setup.model, rel=rel)
    return an.monte_carlo(setup.model, rel=rel,
                          n=cfg.analysis.monte_carlo_n if n is None else n,
                          seed=cfg.analysis.seed if seed is None else seed)


def _robustness(setup: Any, family: str, omega: np.ndarray, progress: Progress) -> Any:
    """The family and its :class:`smithpred.analysis.RobustStability` verdicts."""
    from .. import analysis as an

    members = _family_members(setup, family)
    chunks = min(len(members), 20)
    executor = ProgressExecutor(progress.callback(family), chunks)
    verdicts = an.robust_stability(setup.controller, setup.model, members, omega=omega,
                                   executor=executor, chunks=chunks)
    return members, verdicts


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
    progress = Progress(sys.stderr)
    result = analyse(setup, progress)
    unstable = result["unstable"]
    summary = _summary(result)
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


def _summary(result: dict[str, Any]) -> dict[str, Any]:
    from .analysis_output import robustness_json, vm_map_json

    summary: dict[str, Any] = {
        "file": result["file"],
        "unstable": dict(result["unstable"]),
        "margins": {label: margins_json(m) | {"meaningful": label not in result["unstable"]}
                    for label, m in result["margins"].items()},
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
