"""The registry of reproduced figures, tables and sections, in report order.

Each entry is a module of this package with ``ID``, ``KIND``, ``TITLE`` and a function
``build(ctx: ThesisContext) -> Item``. Shared computations (designs, controllers, loops,
responses, margins) live in the context and are computed once.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType

from .context import ThesisContext
from .result import Item

__all__ = ["ENTRY_MODULES", "Entry", "entries", "build_items"]

#: Modules (relative to this package) of the registry entries, in report order.
ENTRY_MODULES: tuple[str, ...] = (
    "sec_3_1",
    "fig_2_3",
    "table_2_1",
    "fig_2_4",
    "fig_3_2",
    "fig_3_3",
    "fig_3_4",
    "fig_3_5",
    "fig_3_6",
    "table_3_1",
    "fig_3_7",
    "fig_3_8",
    "fig_3_9",
    "fig_3_10",
    "fig_3_11",
    "fig_3_12",
    "fig_3_13",
    "fig_3_14",
    "fig_load_step",
    "fig_load_sine",
    "fig_digital",
    "fig_identify",
    "fig_family_time",
    "beyond_tune",
)


@dataclass(frozen=True)
class Entry:
    """One registry entry: its id, kind, title and builder."""

    id: str
    kind: str
    title: str
    build: Callable[[ThesisContext], Item]


def _entry(module: ModuleType) -> Entry:
    return Entry(module.ID, module.KIND, module.TITLE, module.build)


def entries() -> tuple[Entry, ...]:
    """All registry entries, in report order."""
    return tuple(_entry(importlib.import_module(f"{__package__}.{name}"))
                 for name in ENTRY_MODULES)


def build_items(ctx: ThesisContext, progress: Callable[[str], None] | None = None,
                on_item: Callable[[Item], None] | None = None) -> tuple[Item, ...]:
    """Build every entry with the shared context, reporting one line per entry.

    Parameters
    ----------
    ctx : ThesisContext
        The shared, lazily computed designs/controllers/responses.
    progress : callable, optional
        Called with one line per entry: id, title and the seconds it took (the first entry to
        need a shared computation pays for it).
    on_item : callable, optional
        Called with each item as soon as it is built (e.g. to start rendering its figure).
    """
    items = []
    start = time.perf_counter()
    for entry in entries():
        t0 = time.perf_counter()
        item = entry.build(ctx)
        now = time.perf_counter()
        if progress is not None:
            progress(f"{entry.id:<16} {now - t0:6.2f} s  (total {now - start:6.2f} s)  "
                     f"{entry.title}")
        items.append(item)
        if on_item is not None:
            on_item(item)
    return tuple(items)
