"""Fig. 3.12: unit position step, indirect approach (2.6.2), p = 5, H with ω_h = 1 rad/s.

Thesis (Section 3.4): C0p = (15s + 25)/(s − 5) (the 2.3.1 formula with p for a). The thesis also
says the 2.3.1 structure gives Cp a pole at s = 0; in the indirect structure
(1 − P_p1 e^(−T̂d s))/s → 0 at s = 0 (P_p1(0) = 1 and P_p1'(0) = T̂d), so Cp(0) = C0p(0) = −1/T̂d is
finite. Tracking is unaffected, since the outer plant P_p1/s integrates.
"""

from __future__ import annotations

from .context import ThesisContext
from .position_common import position_item
from .result import Item

ID = "fig-3.12"
KIND = "figure"
TITLE = "Fig. 3.12: Unit step response for indirect approach (p = 5)"


def build(ctx: ThesisContext) -> Item:
    """The indirect-approach position step and the C0p comparison."""
    return position_item(ctx, "indirect", ID, TITLE)
