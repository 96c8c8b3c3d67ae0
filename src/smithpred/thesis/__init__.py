"""Reproduction of the figures and tables of thesis Chapters 2–3 (``smithpred reproduce``).

No algorithms live here: every number comes from :mod:`smithpred.design`,
:mod:`smithpred.simulate` and :mod:`smithpred.analysis`; this package arranges them into figures,
tables, ``results.json`` and the thesis-vs-smithpred comparison.
"""

from .reproduce import ReproduceSummary, reproduce, write_report
from .result import ComparisonRow, DataTable, Item

__all__ = ["ComparisonRow", "DataTable", "Item", "ReproduceSummary", "reproduce", "write_report"]
