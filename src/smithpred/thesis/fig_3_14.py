"""Fig. 3.14: position steps with the flexible-mode parameters perturbed by 20 %.

Thesis (Section 3.4): "While damping ratios are decreased by %20, damping frequencies are
increased by %20. It seen from Figure 3.14 that the results are not much different from nominal
case." Here ω0, ω̃1, ω1 are multiplied by 1.2 and ζ0, ζ̃1, ζ1 by 0.8 in the plant; the controllers
keep the nominal R̂0. "Not much different" is checked as: within 0.05 of the nominal response.
"""

from __future__ import annotations

from .context import ThesisContext
from .position_common import perturbed_item
from .result import Item

ID = "fig-3.14"
KIND = "figure"
TITLE = "Fig. 3.14: Unit step response for 20 % perturbation on the parameters of flexible modes"

FREQUENCIES = ("omega0", "omega_tilde1", "omega1")
DAMPINGS = ("zeta0", "zeta_tilde1", "zeta1")


def build(ctx: ThesisContext) -> Item:
    """Both approaches on the plant with frequencies × 1.2 and damping ratios × 0.8."""
    p = ctx.arm.parameters()
    changes = {k: 1.2 * p[k] for k in FREQUENCIES} | {k: 0.8 * p[k] for k in DAMPINGS}
    return perturbed_item(
        ctx, ID, TITLE, ctx.arm.with_parameters(**changes), "modes perturbed",
        "flexible_perturbed",
        ("§3.4/Fig. 3.14: with flexible modes perturbed by 20 % the responses are not much "
         "different from nominal", "not much different"),
        tolerance=0.05,
        detail="the flexible modes perturbed: frequencies ω0, ω̃1, ω1 +20 %, dampings ζ0, ζ̃1, "
               "ζ1 −20 %")
