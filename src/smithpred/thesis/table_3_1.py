"""Table 3.1: stability margins of the loop gains G = P0·Cv (3.3); results ``margins.<id>``.

The thesis's table itself is an image; its text states only "For the systems designed, VM is
equal to 0.60". Gain margins are an interval [lower, upper] (the loops with C0 poles in the right
half plane are conditionally stable: decreasing the gain also destabilises them); the delay margin
is min PM_i/ω_i over the gain crossovers; VM = min |1 + G(jω)| (3.4).
"""

from __future__ import annotations

from .compare import fmt, number_row
from .context import CONTROLLER_IDS, LABELS, SETPOINT_IDS, ThesisContext
from .result import DataTable, Item

ID = "table-3.1"
KIND = "table"
TITLE = "Table 3.1: Stability margins of the designs and the benchmark"

FIELDS = ("gain_margin_lower", "gain_margin_lower_frequency", "gain_margin_upper",
          "gain_margin_upper_frequency", "phase_margin_deg", "crossover_frequency",
          "delay_margin_s", "vector_margin", "vector_margin_frequency")


def _value(m: object, name: str) -> float | None:
    v = getattr(m, name)
    return None if v is None else float(v)


def build(ctx: ThesisContext) -> Item:
    """Margins of every controller (the thesis's table has 2.3.2, 2.3.3 and the benchmark)."""
    cols: dict[str, list] = {k: [] for k in (
        "controller", "GM lower", "GM upper", "PM (deg)", "ω_c (rad/s)", "DM (s)", "VM",
        "ω_VM (rad/s)")}
    results = {}
    for i in CONTROLLER_IDS:
        m = ctx.margins[i]
        results[i] = {name: _value(m, name) for name in FIELDS}
        cols["controller"].append(LABELS[i])
        cols["GM lower"].append(_text(m.gain_margin_lower, m.gain_margin_lower_frequency))
        cols["GM upper"].append(_text(m.gain_margin_upper, m.gain_margin_upper_frequency))
        cols["PM (deg)"].append(float(m.phase_margin_deg))
        cols["ω_c (rad/s)"].append(float(m.crossover_frequency))
        cols["DM (s)"].append(float(m.delay_margin_s))
        cols["VM"].append(float(m.vector_margin))
        cols["ω_VM (rad/s)"].append(float(m.vector_margin_frequency))
    rows = tuple(
        number_row(f"§3.3: VM of {LABELS[i]} ('for the systems designed, VM is equal to 0.60')",
                   "0.60", float(ctx.margins[i].vector_margin), digits=3,
                   why=f"VM = min_ω |1 + G(jω)| of (3.4) with the exact delays is "
                       f"{fmt(float(ctx.margins[i].vector_margin), 3)} at ω = "
                       f"{fmt(float(ctx.margins[i].vector_margin_frequency), 3)} rad/s; the "
                       "thesis gives one number for both designs.")
        for i in SETPOINT_IDS if i != "matausek_micic"
    )
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            "Margins of the loop gain at the plant input, G = P0·Cv of (3.3), on the nominal "
            "plant with exact delays, K̂ = K, T̂d = Td. GM lower/upper: the factors by which the "
            "loop gain can be decreased/increased before instability (with the frequencies of the "
            "phase crossovers, ∞ when there is none); PM at the gain crossover ω_c; DM = "
            "min PM/ω_c; VM = min |1 + G(jω)| = 1/M_s."),
        table=DataTable.from_columns(cols),
        results={"margins": results},
        comparison=rows,
    )


def _text(gm: float | None, w: float | None) -> str:
    if gm is None:
        return "none"
    return fmt(float(gm), 4) + ("" if w is None else f" (ω = {fmt(float(w), 3)})")
