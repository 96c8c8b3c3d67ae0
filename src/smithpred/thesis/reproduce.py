"""``reproduce``: build every registered figure/table and write the report folder.

Layout of the output folder::

    index.html            one self-contained page (figures embedded)
    report.md             the same in Markdown (figures linked)
    results.json          the numbers (see the keys in the registry modules) + comparison
    figures/<id>.png/.svg every figure
    data/<id>.csv         the numbers behind every figure
    tables/<id>.csv/.md   the tables (2.1, 3.1, and the design examples of Section 3.1)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .context import ThesisContext
from .files import csv_text, figure_png, figure_svg, markdown_table, results_json, write_bytes
from .page import report_html, report_markdown
from .registry import build_items
from .result import Item
from .settings import Settings

__all__ = ["ReproduceSummary", "reproduce", "write_report"]


@dataclass(frozen=True)
class ReproduceSummary:
    """What :func:`reproduce` wrote."""

    out_dir: Path
    items: tuple[Item, ...]
    files: tuple[Path, ...]
    n_match: int
    n_differs: int
    elapsed_s: float


def _meta(quick: bool) -> dict[str, object]:
    from .. import __version__

    return {"quick": quick, "version": __version__, "thesis": "Taşdelen, Bilkent 2013"}


def write_report(items: tuple[Item, ...], out_dir: Path, *, quick: bool) -> tuple[Path, ...]:
    """Write every file of the report for ``items`` into ``out_dir``; return the paths."""
    out_dir = Path(out_dir)
    meta = _meta(quick)
    written: list[Path] = []

    def put(rel: str, data: bytes | str) -> None:
        path = out_dir / rel
        write_bytes(path, data)
        written.append(path)

    pngs: dict[str, bytes] = {}
    for it in items:
        if it.figure is not None:
            pngs[it.id] = figure_png(it.figure)
            put(f"figures/{it.id}.png", pngs[it.id])
            put(f"figures/{it.id}.svg", figure_svg(it.figure))
        if it.data is not None:
            put(f"data/{it.id}.csv", csv_text(it.data))
        if it.table is not None:
            put(f"tables/{it.id}.csv", csv_text(it.table))
            put(f"tables/{it.id}.md", f"# {it.title}\n\n" + markdown_table(it.table))
    put("results.json", results_json(items, meta))
    put("report.md", report_markdown(items, meta))
    put("index.html", report_html(items, meta, pngs))
    return tuple(written)


def reproduce(out_dir: str | Path = "report", *, quick: bool = False,
              progress: Callable[[str], None] | None = None) -> ReproduceSummary:
    """Recompute every figure and table of thesis Chapters 2–3 and write the report.

    Parameters
    ----------
    out_dir : path
        Output folder (created; existing files of the same names are overwritten).
    quick : bool
        Coarser grids (same code paths), for CI.
    progress : callable, optional
        Receives one line per figure/table with its elapsed time, then one line per phase.

    Returns
    -------
    ReproduceSummary
    """
    start = time.perf_counter()
    ctx = ThesisContext(Settings(quick=quick))
    items = build_items(ctx, progress)
    t_write = time.perf_counter()
    files = write_report(items, Path(out_dir), quick=quick)
    end = time.perf_counter()
    if progress is not None:
        progress(f"{'write':<16} {end - t_write:6.2f} s  (total {end - start:6.2f} s)  "
                 f"{len(files)} files in {out_dir}")
    rows = [r for it in items for r in it.comparison]
    return ReproduceSummary(
        Path(out_dir), items, files,
        sum(r.status == "match" for r in rows), sum(r.status == "differs" for r in rows),
        end - start,
    )
