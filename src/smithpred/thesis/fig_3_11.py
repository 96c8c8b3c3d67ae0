"""Fig. 3.11: unit position step, direct approach (2.6.1), p = 30, H with ω_h = 1 rad/s.

Thesis (Section 3.4): with the velocity design 2.3.1 (a = 1, C0v = (2.2s + 1)/(s − 0.2)) and
p = 30, C0p = (132s² + 2940s + 900)/(s³ + 62s² + 889s − 180). The thesis's own formula gives
C0p = (s + 1)²(60s + 900)/(s³ + 62s² + 889s − 180): the denominator agrees; the printed
numerator is T_p's numerator (60s + 900)(2.2s + 1) = 132s² + 2040s + 900 with 2940 for 2040
(design.position docstring).
"""

from __future__ import annotations

from .context import ThesisContext
from .position_common import position_item
from .result import Item

ID = "fig-3.11"
KIND = "figure"
TITLE = "Fig. 3.11: Unit step response for direct approach (p = 30)"


def build(ctx: ThesisContext) -> Item:
    """The direct-approach position step and the C0p comparison."""
    return position_item(ctx, "direct", ID, TITLE)
