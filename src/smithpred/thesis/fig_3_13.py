"""Fig. 3.13: position steps of both approaches with the plant delay 20 % larger (Td = 0.24 s).

Thesis (Section 3.4): "The results show the effectiveness of the hierarchical structure and
designed controllers under time delay uncertainty" — checked as: every response settles and
stays within 0.1 (10 % of the step) of its nominal response.
"""

from __future__ import annotations

from .context import ThesisContext
from .position_common import perturbed_item
from .result import Item

ID = "fig-3.13"
KIND = "figure"
TITLE = "Fig. 3.13: Unit step response for 20 % deviation on time delay Td"


def build(ctx: ThesisContext) -> Item:
    """Both approaches with Td = 1.2 × 0.2 s in the plant (controllers unchanged)."""
    arm = ctx.arm.with_parameters(Td=1.2 * ctx.arm.Td)
    return perturbed_item(
        ctx, ID, TITLE, arm, "Td + 20 %", "Td_plus_20pct",
        ("§3.4/Fig. 3.13: the position loops stay effective with Td + 20 %", "effective"),
        tolerance=0.1)
