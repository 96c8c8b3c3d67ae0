"""``smithpred export arm.toml --Ts 0.001 --out DIR [--precision double|float] [--json]``.

Discretises the arm file's controller (:func:`smithpred.discretise`), verifies it on the true
plant with the exact sampled-data analysis (:func:`smithpred.digital.verify`) and writes the C
controller, its test program and vectors (:func:`smithpred.digital.export_c`) and
``verification.json`` to DIR. Refuses (exit 2) when Ts >= T̂d or the sampled loop is unstable;
warns when π/Ts is below the fastest mode of R̂ε^(−1).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..config.export_report import PRECISIONS, verified_export, write_export
from .armfile import add_file_argument, check_out, load_setup, print_json, staged_out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help="discretise the controller, verify it on the true plant and write C code",
        description="Sample the arm file's Smith predictor at Ts, verify the sampled loop with "
        "the continuous true plant (margins, stability, disturbance rejection, step deviation) "
        "and write a C99 controller with test vectors and a test program to DIR.",
    )
    add_file_argument(p)
    p.add_argument("--Ts", type=float, required=True, help="sample time (s), below T̂d")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output directory (created; existing files are overwritten)")
    p.add_argument("--precision", choices=PRECISIONS, default="double",
                   help="C floating-point type (default double)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def _print(s: dict[str, Any], file: str) -> None:
    ms, mc = s["margins"]["sampled"], s["margins"]["continuous"]
    print(f"{file}: sampled controller at Ts = {s['Ts']:g} s ({s['precision']}), window "
          f"N = {s['window']['N']} samples + f = {s['window']['f']:.4g}")
    print(f"  sampled loop stable (exact): {s['stable']} (spectral radius "
          f"{s['spectral_radius']:.9f})")
    print(f"  {'':<22}{'sampled':>12}{'continuous':>12}")
    for title, key in (("gain margin, lower", "gain_margin_lower"),
                       ("gain margin, upper", "gain_margin_upper"),
                       ("phase margin [deg]", "phase_margin_deg"),
                       ("delay margin [s]", "delay_margin_s"),
                       ("vector margin", "vector_margin")):
        cells = ["none" if m[key] is None else f"{m[key]:.4g}" for m in (ms, mc)]
        print(f"  {title:<22}{cells[0]:>12}{cells[1]:>12}")
    for r in s["rejection"]:
        w = "0 (constant)" if r["frequency"] == 0 else f"{r['frequency']:g} rad/s"
        print(f"  load rejection at {w}: |y/d| = {r['sampled_gain']:.3g} sampled, "
              f"{r['continuous_gain']:.3g} continuous")
    print(f"  step response: max |y_sampled - y_continuous| = "
          f"{s['step_deviation']['max_abs']:.3g} over {s['step_deviation']['horizon_s']:g} s")


def run(args: argparse.Namespace) -> int:
    problem = check_out(args.out, "export")
    if problem:
        print(problem, file=sys.stderr)
        return 2
    setup = load_setup(args)
    verified = verified_export(setup, args.Ts)
    v = verified.verification
    if v.aliasing:
        print(f"smithpred export: warning: the Nyquist frequency pi/Ts = {v.nyquist_frequency:.4g}"
              f" rad/s is below the fastest mode of the inverse filter "
              f"({v.fastest_inverse_mode:.4g} rad/s): it aliases; use a smaller Ts",
              file=sys.stderr)
    out = args.out
    with staged_out(out) as tmp:
        s = write_export(setup, verified, tmp, args.precision)
    if args.json:
        print_json(s)
    else:
        _print(s, setup.config.source)
        print(f"wrote the C controller, tests, vectors and verification.json to {out}")
    return 0
