"""Fig. 3.6: Nyquist graph of the loop gain G = P0·Cv (3.3) for the design of Section 2.3.3."""

from __future__ import annotations

from .context import ThesisContext
from .nyquist_common import nyquist_item
from .result import Item

ID = "fig-3.6"
KIND = "figure"
TITLE = "Fig. 3.6: Nyquist graph for the design in Section 2.3.3"


def build(ctx: ThesisContext) -> Item:
    """Nyquist curve near −1 with the vector-margin circle."""
    return nyquist_item(ctx, "2.3.3", ID, TITLE)
