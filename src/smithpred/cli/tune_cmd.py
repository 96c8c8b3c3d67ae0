"""``smithpred tune arm.toml --out DIR [--json]``: tune the design of an arm file (:func:`sp.tune`).

Reads the ``[tune]`` table (:mod:`smithpred.config.tune`), runs the search with a progress bar on
stderr, and writes ``tuned.toml`` (the arm file with the tuned ``[design]``, and ``[filter]`` when
ω_h was tuned: ``design``, ``simulate`` and ``analyze`` accept it as it is), ``tune.json``,
``pareto.png`` (objective against vector margin) and ``comparison.png`` (load-step and setpoint
responses of the file's design and of the tuned one). The tuning and its JSON are
:mod:`smithpred.config.tune_report`'s, shared with the web API.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..config.parse import parse_config
from ..config.tune import tuned_design_text
from ..config.tune_report import tune_arm, tune_report, tuned_parameters
from .armfile import add_file_argument, check_out, load_setup, staged_out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tune",
        help="tune the design parameters of an arm file under margin and robustness constraints",
        description="Tune the free parameters of the arm file's design as its [tune] table "
        "asks; write tuned.toml, tune.json, pareto.png and comparison.png to --out.",
    )
    add_file_argument(p)
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON instead")
    p.set_defaults(func=run)


class _Bar:
    def __init__(self) -> None:
        self.last = -1

    def __call__(self, done: int, total: int) -> None:
        if self.last == 100:
            return
        pct = int(100 * done / max(total, 1))
        if pct != self.last:
            self.last = pct
            n = pct // 4
            print(f"\rtuning [{'#' * n}{'.' * (25 - n)}] {pct:3d}% ({done}/{total} evaluations)",
                  end="", file=sys.stderr, flush=True)
        if done >= total:
            print(file=sys.stderr, flush=True)


def _responses(setup: Any, controller: Any, H: Any):
    import smithpred as sp

    t = np.linspace(0.0, 20.0, 2001)
    load = sp.step_response(sp.velocity_loop(setup.model, controller), t, input="d")
    ref = sp.step_response(sp.velocity_loop(setup.model, controller, H), t, input="r")
    return t, load.output("y"), ref.output("y")


def _figures(out: Path, setup: Any, result: Any, spec: Any) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import smithpred as sp

    hist = [e for e in result.history if math.isfinite(e.objective) and e.objective < 1e5]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.scatter([e.vector_margin for e in hist], [e.objective for e in hist], s=8, c="0.7",
               label="evaluations")
    ax.plot(result.pareto.vector_margin, result.pareto.objective, "o-", ms=3, color="C0",
            label="Pareto front (cheap constraints)")
    ax.plot([result.margins.vector_margin], [result.objective_value], "*", ms=14, color="C3",
            label="tuned design")
    if "vector_margin" in spec.constraints:
        ax.axvline(spec.constraints["vector_margin"], color="C3", ls=":", lw=1,
                   label="VM bound")
    ax.set_xlabel("vector margin")
    ax.set_ylabel(result.objective)
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "pareto.png", dpi=110)
    plt.close(fig)

    H_new = setup.H if result.omega_h is None else sp.reference_filter(result.omega_h)
    before = _responses(setup, setup.controller, setup.H)
    after = _responses(setup, result.controller, H_new)
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    for (t, yl, yr), label, style in ((before, "file's design", "--"),
                                      (after, "tuned design", "-")):
        axes[0].plot(t, yl, style, label=label)
        axes[1].plot(t, yr, style, label=label)
    axes[0].set_ylabel("y, unit load step")
    axes[1].set_ylabel("y, unit setpoint step")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "comparison.png", dpi=110)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    bad = check_out(args.out, "tune")
    if bad:
        print(bad, file=sys.stderr)
        return 2
    setup = load_setup(args)
    spec = setup.config.tune
    tuned = tune_arm(setup, progress=_Bar())
    result, kind = tuned.result, tuned.kind
    text = Path(args.file).read_text(encoding="utf-8")
    text = tuned_design_text(text, kind, tuned_parameters(kind, result),
                             result.omega_h if spec.objective == "setpoint_settling" else None)
    parse_config(text, "tuned.toml")  # the written file must be a valid arm file
    rep = tune_report(setup, tuned)
    out = args.out
    with staged_out(out) as tmp:
        (tmp / "tuned.toml").write_text(text, encoding="utf-8")
        (tmp / "tune.json").write_text(json.dumps(rep, indent=2) + "\n", encoding="utf-8")
        _figures(tmp, setup, result, spec)
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{rep['file']}: tuned {kind!r} for {rep['objective']} = "
          f"{result.objective_value:.6g} in {result.time_s:.1f} s ({result.evaluations} "
          "evaluations)")
    print("  parameters: " + ", ".join(f"{k} = {v:.6g}" for k, v in rep["parameters"].items()))
    for ck in result.constraints:
        print(f"  {ck.name}: {ck.value:.6g} (bound {ck.bound:g}) {'met' if ck.met else 'VIOLATED'}")
    print(f"wrote {out / 'tuned.toml'}, tune.json, pareto.png, comparison.png")
    return 0
