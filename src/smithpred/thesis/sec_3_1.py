"""Section 3.1 (and the velocity design of 3.4): the four velocity designs and their numbers.

Thesis values checked here: 2.3.1 (a = 1) C0 = (2.2s + 1)/(s − 0.2); 2.3.2 (a = 1.75, e = 0.75)
b = 3.68, c = 1.77, C0 = (5.433s² + 6.147s + 2.297)/(s² − 1.183s − 0.4594),
T0 = (5.433s² + 6.147s + 2.297)/((s + 1.75)²(s + 0.75)) with no real zero; 2.3.3 (a = 1, e = 2,
f = 3, ω_d = 1.5) C0 = (5.117s³ + 5.356s² + 8.6s + 3)/(s³ − 1.117s² + 2.644s − 0.6) and
T0 = (s + 0.48)(5.117s² + 2.88s + 7.217)/((s + 1)²(s² + 2s + 3)), ω_h = 0.48.

Thesis vs mathematics: the printed factorisation of the 2.3.3 T0 numerator is wrong. Its
constant term must be N_T(0) = a²f = 3 ((2.24): a·l3 with l3 = af), but
0.48 × 7.217 = 3.464; the real zero of N_T = 5.117s³ + 5.356s² + 8.6s + 3 is −0.4132
(numerically: N_T(−0.48) = −0.46 ≠ 0) and N_T = (s + 0.4132)(5.117s² + 3.241s + 7.261),
so ω_h = 0.4132 cancels it, not 0.48.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidParameterError
from .compare import (
    claim_row,
    fmt,
    format_poly,
    format_roots,
    number_row,
    poly_row,
    roots_json,
    tf_json,
    tf_polys,
)
from .context import DESIGN_IDS, DESIGN_PARAMETERS, ThesisContext
from .result import ComparisonRow, DataTable, Item

ID = "sec-3.1"
KIND = "section"
TITLE = "Section 3.1: the velocity designs 2.3.1–2.3.4 (C0, Q, T0)"

SOURCE = {"2.3.1": " (Section 3.4)", "2.3.2": " (Section 3.1)", "2.3.3": " (Section 3.1)",
          "2.3.4": " (ours; the thesis has no example)"}


def _parameters(design_id: str) -> str:
    names = {"omega_d": "ω_d"}
    return ", ".join(f"{names.get(k, k)} = {v:g}" for k, v in DESIGN_PARAMETERS[design_id].items()
                     ) + SOURCE[design_id]


def _quadratic_cofactor(numerator: np.ndarray, zero: float) -> np.ndarray:
    """N_T/(s − zero) for a known root (display of the factorisation only)."""
    quotient, remainder = np.polydiv(numerator, [1.0, -zero])
    if abs(remainder[-1]) > 1e-8 * np.max(np.abs(numerator)):
        raise InvalidParameterError("zero", zero, "must be a root of the T0 numerator")
    return quotient


def _coefficient_rows(ctx: ThesisContext) -> list[ComparisonRow]:
    d1, d2, d3 = (ctx.designs[i] for i in ("2.3.1", "2.3.2", "2.3.3"))
    n1, m1 = tf_polys(d1.C0)
    n2, m2 = tf_polys(d2.C0)
    n3, m3 = tf_polys(d3.C0)
    b, c = d2.coefficients["b"], d2.coefficients["c"]
    why_c0 = "(2.8) with the solved Q gives these coefficients; the thesis's printed ones differ."
    rows = [
        poly_row("2.3.1 (a = 1, §3.4): C0 numerator", "2.2s + 1", ["2.2", "1"], n1, why=why_c0),
        poly_row("2.3.1 (a = 1, §3.4): C0 denominator", "s − 0.2", ["1", "−0.2"], m1,
                 why=why_c0),
        number_row("2.3.2 (a = 1.75, e = 0.75): b of Q = (bs + c)/(s + e)", "3.68", b,
                   why="(2.16)-(2.18): b = Q'(0)e + c/e."),
        number_row("2.3.2: c of Q", "1.77", c, why="(2.18): c = Q(0)e = a(1 + aT̂d)e."),
        poly_row("2.3.2: C0 numerator", "5.433s² + 6.147s + 2.297", ["5.433", "6.147", "2.297"],
                 n2, why=why_c0),
        poly_row("2.3.2: C0 denominator", "s² − 1.183s − 0.4594", ["1", "−1.183", "−0.4594"],
                 m2, why=why_c0),
        poly_row("2.3.2: T0 numerator", "5.433s² + 6.147s + 2.297", ["5.433", "6.147", "2.297"],
                 d2.T0_numerator, why="(2.20): N_T = (a + b)s² + (al1 + c)s + al2."),
        claim_row("2.3.2: T0 poles", "(s + 1.75)²(s + 0.75)",
                  format_roots(d2.closed_loop_poles),
                  bool(np.allclose(np.sort(np.real(d2.closed_loop_poles)), [-1.75, -1.75, -0.75])
                       and np.allclose(np.imag(d2.closed_loop_poles), 0)),
                  why="The poles are −a (double) and the roots of s + e.",
                  note="The thesis prints T0 without its factor e^(−Td s)."),
        claim_row("2.3.2: T0 has no real zero", "no real zero",
                  "zeros " + format_roots(np.roots(d2.T0_numerator)),
                  np.asarray(d2.T0_real_zeros).size == 0,
                  why="N_T has a real root, so H could cancel it."),
        poly_row("2.3.3 (a = 1, e = 2, f = 3, ω_d = 1.5): C0 numerator",
                 "5.117s³ + 5.356s² + 8.6s + 3", ["5.117", "5.356", "8.6", "3"], n3, why=why_c0),
        poly_row("2.3.3: C0 denominator", "s³ − 1.117s² + 2.644s − 0.6",
                 ["1", "−1.117", "2.644", "−0.6"], m3, why=why_c0),
    ]
    rows += _factorisation_rows(ctx)
    rows += _structure_rows(ctx)
    return rows


def _structure_rows(ctx: ThesisContext) -> list[ComparisonRow]:
    """(2.9) and the T0/C0 zeros of Sections 2.3.1 and 2.5, for every design."""
    degrees, expected, same_zeros = [], [], []
    for i in DESIGN_IDS:
        d = ctx.designs[i]
        q_num, q_den = tf_polys(d.Q)
        degrees.append(max(len(q_num), len(q_den)) - 1)
        expected.append(d.system_type + 2 * sum(m for _, m in d.sinusoids) - 1)
        c_num, _ = tf_polys(d.C0)
        same_zeros.append(bool(np.allclose(c_num, d.T0_numerator, rtol=1e-12, atol=1e-12)))
    return [
        claim_row("(2.9): minimum degree of Q = number of (real) interpolation conditions − 1",
                  "deg Q = r − 1",
                  ", ".join(f"{i}: deg Q = {g} (r = {e + 1})"
                            for i, g, e in zip(DESIGN_IDS, degrees, expected, strict=True)),
                  degrees == expected,
                  why="A design's Q has a degree other than r − 1."),
        claim_row("§2.3.1/§2.5: the zeros of T0 are the zeros of C0", "same zeros",
                  "numerators equal for " + ", ".join(
                      i for i, same in zip(DESIGN_IDS, same_zeros, strict=True) if same),
                  all(same_zeros),
                  why="(as + a²)D + sN differs from the numerator of C0 for some design."),
    ]


def _factorisation_rows(ctx: ThesisContext) -> list[ComparisonRow]:
    d3 = ctx.designs["2.3.3"]
    nt = np.asarray(d3.T0_numerator, dtype=float)
    zeros = np.asarray(d3.T0_real_zeros, dtype=float)
    z = float(zeros[np.argmax(np.abs(zeros))])
    quad = _quadratic_cofactor(nt, z)
    printed = np.polymul([1.0, 0.48], [5.117, 2.88, 7.217])
    residual = float(np.polyval(nt, -0.48))
    why = (f"The printed factors multiply out to {format_poly(printed)}, whose constant term "
           f"0.48 × 7.217 = 3.464 is not N_T(0) = a²f = 3 of (2.24) (N_T(−0.48) = "
           f"{fmt(residual, 3)} ≠ 0); the real zero is {fmt(z)} and "
           f"N_T = (s + {fmt(-z)})({format_poly(quad)}).")
    return [
        poly_row("2.3.3: T0 numerator",
                 "(s + 0.48)(5.117s² + 2.88s + 7.217) = 5.117s³ + 5.336s² + 8.599s + 3.464",
                 ["5.117", "5.336", "8.599", "3.464"], nt, why=why),
        number_row("2.3.3: real zero of T0", "−0.48", z,
                   why=f"N_T(−0.48) = {fmt(residual, 3)} ≠ 0, so −0.48 is not a zero; the only "
                       f"real root of N_T = {format_poly(nt)} is {fmt(z)} (T0 numerator row)."),
        claim_row("2.3.3: T0 poles", "(s + 1)²(s² + 2s + 3)", format_roots(d3.closed_loop_poles),
                  bool(np.allclose(np.sort_complex(d3.closed_loop_poles),
                                   np.sort_complex(np.r_[-1.0, -1.0, np.roots([1, 2, 3])]))),
                  why="The poles are −a (double) and the roots of s² + es + f."),
        number_row("2.3.3: ω_h of H (cancels the real zero of T0)", "0.48",
                   ctx.omega_h["2.3.3"],
                   why=f"ω_h must equal the real zero's magnitude, {fmt(-z)} (see the T0 row)."),
    ]


def build(ctx: ThesisContext) -> Item:
    """The design examples: results ``designs.*`` and the coefficient comparison rows."""
    results: dict[str, dict] = {}
    table: dict[str, list[str]] = {k: [] for k in
                                   ("design", "parameters", "C0", "T0 poles", "T0 real zeros",
                                    "ω_h")}
    for i in DESIGN_IDS:
        d = ctx.designs[i]
        num, den = tf_polys(d.C0)
        results[i] = {
            "C0": tf_json(d.C0),
            "Q": tf_json(d.Q),
            "closed_loop_poles": roots_json(d.closed_loop_poles),
            "T0_numerator": np.asarray(d.T0_numerator, dtype=float).tolist(),
            "T0_real_zeros": sorted(float(z) for z in np.asarray(d.T0_real_zeros)),
            "a": float(d.a),
            "Td_hat": float(d.Td_hat),
            "parameters": dict(DESIGN_PARAMETERS[i]),
        }
        wh = ctx.omega_h[i]
        table["design"].append(i)
        table["parameters"].append(_parameters(i))
        table["C0"].append(f"({format_poly(num)})/({format_poly(den)})")
        table["T0 poles"].append(format_roots(d.closed_loop_poles))
        table["T0 real zeros"].append(format_roots(d.T0_real_zeros) or "none")
        table["ω_h"].append(fmt(wh) if wh is not None else "—")
    coeffs = ctx.designs["2.3.2"].coefficients
    results["2.3.2"].update({"b": float(coeffs["b"]), "c": float(coeffs["c"]),
                             "omega_h": ctx.omega_h["2.3.2"]})
    results["2.3.3"]["omega_h"] = ctx.omega_h["2.3.3"]
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "The internal controllers C0 = (as + a² + sQ)/(s + a − Q) of (2.8), with Q solved from "
            "the interpolation conditions (2.16)-(2.17), (2.23) for the thesis's free parameters "
            "(T̂d = 0.2 s). Nominally T0 = N_T/((s + a)²D) · e^(−Td s): the poles are −a (double) "
            "and the roots of D; the reference filter H = 1/(1 + s/ω_h) cancels the fastest real "
            "zero of T0 when there is one (2.5)."),
        table=DataTable.from_columns(table),
        results={"designs": results},
        comparison=tuple(_coefficient_rows(ctx)),
    )
