"""Table 2.1: the Padé(2) controllers Cv1 (2.34) of the four designs (from design.table_2_1).

The thesis's printed table is an image not reproduced in its text, so only its claims can be
compared: the static gain is compensated by K1p, and "the overall controllers include the poles
at desired locations". The second claim holds exactly for the poles at s = 0 (the rational
(1 − Padé(s))/s equals T̂d at 0, keeping type 1 and, for order ≥ 2, type 2) but only
approximately for the ±jω_d poles of 2.3.3/2.3.4: (1 − Padé(jω_d))/(jω_d) ≠
(1 − e^(−jω_d T̂d))/(jω_d), so those poles move (docs/math/pade.md).
"""

from __future__ import annotations

import numpy as np

from .. import design
from .compare import claim_row, fmt, format_poly
from .context import K_HAT, TD_HAT, ThesisContext
from .result import DataTable, Item

ID = "table-2.1"
KIND = "table"
TITLE = "Table 2.1: Padé(2) implementations Cv1 of the designs (K̂ = 20, T̂d = 0.2 s)"
#: A pole within this fraction of ω_d of ±jω_d counts as "at the desired location".
NEAR = 1e-3


def build(ctx: ThesisContext) -> Item:
    """Table 2.1 with the static-gain compensation and the sinusoid-pole shifts."""
    table = design.table_2_1(K_hat=K_HAT, Td_hat=TD_HAT, order=2)
    cols: dict[str, list] = {k: [] for k in ("design", "Cv1 numerator", "Cv1 denominator", "K1p",
                                             "poles at 0", "±jω_d pole shift")}
    results = {}
    shifts = []
    for row in table.rows:
        lead = row.denominator[0]
        num, den = row.numerator / lead, row.denominator / lead
        shift = [p.shift for p in row.sinusoid_poles]
        shifts += [(row.design, p) for p in row.sinusoid_poles]
        cols["design"].append(row.design)
        cols["Cv1 numerator"].append(format_poly(num))
        cols["Cv1 denominator"].append(format_poly(den))
        cols["K1p"].append(float(row.K1p))
        cols["poles at 0"].append(int(row.system_type))
        cols["±jω_d pole shift"].append(", ".join(
            f"{fmt(p.shift, 3)} rad/s (pole {fmt(p.pole.real, 4)} ± {fmt(abs(p.pole.imag), 5)}j)"
            for p in row.sinusoid_poles) or "—")
        results[row.design] = {
            "Cv1": {"num": num.tolist(), "den": den.tolist()},
            "K1p": float(row.K1p),
            "system_type": int(row.system_type),
            "sinusoid_pole_shift": shift,
        }
    consistent = _consistent_shifts(ctx, table)
    for name, shift in consistent.items():
        results[name]["pade_consistent_sinusoid_pole_shift"] = shift
    best = max((x for v in consistent.values() for x in v), default=0.0)
    types_ok = all(int(r.system_type) == ctx.designs[r.design].system_type for r in table.rows)
    worst = max(shifts, key=lambda dp: dp[1].shift)
    k1p = [float(r.K1p) for r in table.rows]
    rows = (
        claim_row("§2.4: the static gains of the exact and Padé controllers are matched via K1p",
                  "compensated via K1p",
                  "K1p = " + ", ".join(f"{fmt(k, 6)} ({r.design})"
                                       for k, r in zip(k1p, table.rows, strict=True)),
                  all(np.isfinite(k1p)),
                  why="K1p could not be computed for some design.",
                  note="K1p = 1 to rounding: the (n, n) Padé approximant matches e^(−T̂d s) to "
                       "order 2n at s = 0, so (1 − Padé(s))/s already has the exact low-frequency "
                       "behaviour and the compensation changes nothing."
                  if np.allclose(k1p, 1.0, atol=1e-9) else ""),
        claim_row("§2.4: the Padé controllers keep the poles at s = 0 (type of each design)",
                  "poles at desired locations",
                  ", ".join(f"{r.design}: {int(r.system_type)}" for r in table.rows), types_ok,
                  why="(1 − Padé(s))/s equals T̂d at s = 0 only to the Padé order, which is too "
                      "low for this type."),
        claim_row("§2.4: the Padé controllers keep the ±jω_d poles (2.3.3, 2.3.4)",
                  "poles at desired locations",
                  f"largest shift {fmt(worst[1].shift, 3)} rad/s ({worst[0]}: pole at "
                  f"{fmt(worst[1].pole.real, 4)} ± {fmt(abs(worst[1].pole.imag), 5)}j instead "
                  f"of ±{fmt(worst[1].omega, 3)}j"
                  + (", in the right half-plane: Cv1 unstable on its own)"
                     if any(p.pole.real > 0 for _, p in shifts) else ")"),
                  worst[1].shift <= NEAR * worst[1].omega,
                  note="Approximately: the (2, 2) Padé phase error at ω_d T̂d = 0.3 rad is "
                       "O(10⁻⁵), so the poles move by that order and a 1.5 rad/s load is "
                       "attenuated by a deep notch rather than removed exactly. The "
                       "Padé-consistent design (C0 solved for the Padé predictor, "
                       "design.pade_consistent_design) keeps them: largest shift "
                       f"{fmt(best, 2)} rad/s.",
                  why="(1 − Padé(jω_d))/(jω_d) ≠ (1 − e^(−jω_d T̂d))/(jω_d), so the interpolation "
                      "condition (2.21) holds only approximately and the poles of Cv1 move off "
                      "±jω_d (a sinusoid is then attenuated, not rejected exactly)."),
    )
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Cv1 = (1/K̂)·C0/(1 + C0(1 − e^(−T̂d s))/s) of (2.34) with e^(−T̂d s) replaced by its "
            "(2, 2) Padé approximant and multiplied by K1p, which restores the exact controller's "
            "static gain (or low-frequency residue for type ≥ 1). Coefficients in descending "
            "powers of s, denominators monic."),
        table=DataTable.from_columns(cols),
        results={"table_2_1": results},
        comparison=rows,
    )


def _consistent_shifts(ctx: ThesisContext, table) -> dict[str, list[float]]:
    """|pole − jω_d| of the Padé(2) Cv1 of each sinusoid design re-solved for the Padé predictor."""
    out = {}
    for row in table.rows:
        d = ctx.designs[row.design]
        if not d.sinusoids:
            continue
        dp = design.pade_consistent_design(d, order=2)
        impl = design.pade_implementation(design.SmithPredictor(dp, K_HAT), order=2)
        out[row.design] = [float(p.shift) for p in impl.sinusoid_poles]
    return out
