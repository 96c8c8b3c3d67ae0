"""``smithpred design arm.toml [--json]``: the designed controller of an arm file.

Prints C0 and Q (2.8), the closed-loop poles and zeros of the nominal T0, the interpolation
residuals, the structure of Cv (2.3), the reference filter (2.5) and the Padé implementation
(2.4, Table 2.1).
"""

from __future__ import annotations

import argparse
from typing import Any

from ..config.design_report import design_report
from .armfile import add_file_argument, load_setup, poly_str, print_json, roots_str


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "design",
        help="design the controller of an arm file: C0, Q, Cv, poles, Padé implementation",
        description="Design the Smith-predictor controller an arm file describes and print C0, "
        "Q, the closed-loop poles, the structure of Cv and its Padé implementation.",
    )
    add_file_argument(p)
    p.add_argument("--json", action="store_true", help="print machine-readable JSON instead")
    p.set_defaults(func=run)


def _fmt(value: float | None, spec: str) -> str:
    return "none (not finite)" if value is None else format(value, spec)


def _print(rep: dict[str, Any]) -> None:
    d = rep["design"]
    c = rep["controller"]
    params = ", ".join(f"{k} = {v:g}" for k, v in d["parameters"].items()
                       if isinstance(v, int | float))
    print(f"{rep['file']}: design {d['kind']!r} ({d['section']}), T̂d = {d['Td_hat']:g} s")
    if params:
        print(f"  parameters: {params}")
    if rep["design"]["kind"] == "general":
        gp = d["parameters"]
        sins = ", ".join(f"{s['omega']:g} rad/s (x{s['multiplicity']})" for s in gp["sinusoids"])
        print(f"  system type {gp['system_type']}; sinusoids: {sins or 'none'}")
    if d["coefficients"]:
        coefficients = ", ".join(f"{k} = {v:.6g}" for k, v in d["coefficients"].items())
        print(f"  coefficients: {coefficients}")
    print()
    print(f"Q(s)  = ({poly_str(d['Q']['num'])}) / ({poly_str(d['Q']['den'])})")
    print(f"C0(s) = ({poly_str(d['C0']['num'])}) / ({poly_str(d['C0']['den'])})")
    print(f"T0(s) = ({poly_str(d['T0']['num'])}) / ({poly_str(d['T0']['den'])}) · "
          f"e^(-{d['T0']['delay']:g} s)   (nominal: P = P0, K̂ = K, T̂d = Td, ε → 0)")
    poles = [complex(p["re"], p["im"]) for p in d["closed_loop_poles"]]
    print(f"closed-loop poles: {roots_str(poles)}")
    print(f"real zeros of T0:  {roots_str(d['T0_real_zeros'])}")
    print(f"interpolation conditions met to "
          f"{_fmt(d['interpolation_residual_max_relative'], '.2e')} (relative); condition number "
          f"{_fmt(d['condition_number'], '.3g')}")
    print()
    print("Cv(s) = R̂ε^-1(s)/K̂ · C0(s) / (1 + C0(s) (1 - e^(-T̂d s))/s)          (2.3)")
    print(f"  K̂ = {c['K_hat']:g}, T̂d = {c['Td_hat']:g} s")
    if c["R0_hat"] is None:
        print("  R̂ε^-1 = 1 (no inverse of the flexible modes)")
    else:
        r0 = c["R0_hat"]
        modes = "; ".join(
            f"ω̃ = {m['omega_tilde']:g}, ζ̃ = {m['zeta_tilde']:g}, ω = {m['omega']:g}, "
            f"ζ = {m['zeta']:g}" for m in r0["modes"]
        )
        print(f"  R̂ε^-1 = R̂0^-1/(1 + {c['eps']:g} s)^2, R̂0: ω0 = {r0['omega0']:g}, "
              f"ζ0 = {r0['zeta0']:g}" + (f"; modes {modes}" if modes else ""))
    print(f"  realisation: {c['Cv_states']} states, exact internal delay(s) {c['Cv_delays']} s")
    w = rep["filter"]["omega_h"]
    print(f"reference filter: H(s) = 1/(1 + s/{w:g})   (2.5)" if w else "reference filter: none")
    print()
    p = rep["pade"]
    print(f"Padé implementation (order {p['order']}, 2.4): e^(-T̂d s) in Cv1 by its Padé "
          "approximant")
    print(f"  Cv1(s) ≈ ({poly_str(p['Cv1']['num'])}) / ({poly_str(p['Cv1']['den'])})")
    print(f"  poles of Cv1: {roots_str([complex(z['re'], z['im']) for z in p['Cv1_poles']])}")
    print(f"  type {p['system_type']} kept; static-gain compensation K1p = "
          f"{_fmt(p['static_gain_compensation'], '.6g')}"
          + (" (applied)" if p["compensated"] else ""))
    for sp in p["sinusoid_poles"]:
        z = complex(sp["pole"]["re"], sp["pole"]["im"])
        print(f"  pole at j{sp['omega']:g} moved to {z.real:.4g} + {z.imag:.6g}j "
              f"(by {sp['shift']:.3g} rad/s)")
    right = [f"j{sp['omega']:g}" for sp in p["sinusoid_poles"]
             if sp["half_plane"] == "right half-plane"]
    if right:
        print(f"  warning: the internal-model pole(s) at {', '.join(right)} moved into the right "
              "half-plane: this rational Cv1 is unstable on its own")
    print(f"  Cv = R̂ε^-1 · Cv1: a rational state space with {p['Cv_states']} states")
    if rep["pade_consistent"] is not None:
        _print_consistent(rep["pade_consistent"])


def _print_consistent(pc: dict[str, Any]) -> None:
    p = pc["pade"]
    print()
    print("Padé-consistent design: C0 re-solved with e^(-T̂d s) replaced by its "
          f"Padé({pc['order']}) approximant (sp.design.pade_consistent_design)")
    print(f"  C0(s) = ({poly_str(pc['C0']['num'])}) / ({poly_str(pc['C0']['den'])})")
    print(f"  poles of Cv1: {roots_str([complex(z['re'], z['im']) for z in p['Cv1_poles']])}")
    worst = max(abs(sp["pole"]["re"]) / sp["omega"] for sp in p["sinusoid_poles"])
    print(f"  internal-model poles on the axis (largest |Re|/ω = {worst:.2g}); same closed-loop "
          f"poles; Padé conditions met to {pc['interpolation_residual_max_relative']:.2e}")


def run(args: argparse.Namespace) -> int:
    setup = load_setup(args)
    rep = design_report(setup)
    if args.json:
        print_json(rep)
    else:
        _print(rep)
    return 0
