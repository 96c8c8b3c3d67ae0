"""Typed results of the reproduced figures and tables (what every registry entry returns).

An :class:`Item` is a pure value: the numbers behind a figure or table (written to CSV), the
matplotlib figure itself, a short explanation, the entries it contributes to ``results.json`` and
the rows it contributes to the thesis-vs-smithpred comparison table.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from matplotlib.figure import Figure

from ..errors import DimensionMismatchError, InvalidParameterError

__all__ = ["Status", "ItemKind", "ComparisonRow", "DataTable", "Item"]

#: Verdict of one comparison row.
Status = Literal["match", "differs"]
#: What a registry entry reproduces.
ItemKind = Literal["figure", "table", "section"]


@dataclass(frozen=True)
class ComparisonRow:
    """One number or claim of the thesis next to ours.

    Parameters
    ----------
    quantity : str
        What is compared, with the thesis's section/equation/figure (e.g. ``"2.3.2: b"``).
    thesis : str
        The thesis's value or claim exactly as printed.
    smithpred : str
        Our value or verdict, formatted.
    status : {"match", "differs"}
        ``"match"`` when ours agrees to the precision the thesis prints (or the claim holds).
    note : str
        For ``"differs"``: one derived sentence saying why; optional otherwise.
    """

    quantity: str
    thesis: str
    smithpred: str
    status: Status
    note: str = ""

    def __post_init__(self) -> None:
        if self.status not in ("match", "differs"):
            raise InvalidParameterError("status", self.status, "must be 'match' or 'differs'")
        if self.status == "differs" and not self.note:
            raise InvalidParameterError(
                "note", self.note, f"a 'differs' row ({self.quantity!r}) must say why"
            )

    def to_json(self) -> dict[str, str]:
        """The row as the ``comparison`` entry of ``results.json``."""
        return {
            "quantity": self.quantity,
            "thesis": self.thesis,
            "smithpred": self.smithpred,
            "status": self.status,
            "note": self.note,
        }


@dataclass(frozen=True)
class DataTable:
    """Equal-length named columns (numbers or strings): the CSV behind a figure or a table."""

    columns: tuple[str, ...]
    values: tuple[np.ndarray, ...]

    def __post_init__(self) -> None:
        if len(self.columns) != len(self.values):
            raise DimensionMismatchError(
                f"{len(self.columns)} column names for {len(self.values)} columns"
            )
        lengths = {len(v) for v in self.values}
        if len(lengths) > 1:
            raise DimensionMismatchError(
                f"columns of a DataTable must have equal lengths; got {sorted(lengths)}"
            )

    @classmethod
    def from_columns(cls, columns: Mapping[str, Any]) -> DataTable:
        """Build from a mapping name -> 1-D sequence (insertion order is column order)."""
        return cls(tuple(columns), tuple(np.asarray(v).ravel() for v in columns.values()))

    @property
    def nrows(self) -> int:
        """Number of rows."""
        return len(self.values[0]) if self.values else 0


@dataclass(frozen=True)
class Item:
    """A reproduced figure, table or section of the thesis.

    Parameters
    ----------
    id : str
        ``"fig-3.2"``, ``"table-3.1"``, ``"sec-3.1"``, ... (also the output file stem).
    kind : {"figure", "table", "section"}
        A figure has ``figure``; a table has ``table``; a section has neither (only results
        and comparison rows, e.g. the design examples of Section 3.1).
    title : str
        The thesis's caption (or ours for figures beyond the thesis).
    explanation : str
        A short paragraph for the report: what is shown, how it was computed, what to see.
    data : DataTable or None
        The numbers behind the figure (``data/<id>.csv``).
    figure : matplotlib.figure.Figure or None
        The figure (``figures/<id>.png`` and ``.svg``).
    table : DataTable or None
        The table (``tables/<id>.csv`` and ``.md``).
    results : dict
        Nested entries merged into ``results.json`` (JSON-ready: numbers, strings, lists).
    comparison : tuple of ComparisonRow
        This item's rows of the comparison table.
    """

    id: str
    kind: ItemKind
    title: str
    explanation: str
    data: DataTable | None = None
    figure: Figure | None = None
    table: DataTable | None = None
    results: dict[str, Any] = field(default_factory=dict)
    comparison: tuple[ComparisonRow, ...] = ()

    def __post_init__(self) -> None:
        if self.kind == "figure" and self.figure is None:
            raise InvalidParameterError("figure", None, f"item {self.id!r} is a figure")
        if self.kind == "table" and self.table is None:
            raise InvalidParameterError("table", None, f"item {self.id!r} is a table")
