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

import multiprocessing
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ..errors import InvalidParameterError
from .context import ThesisContext
from .files import csv_text, markdown_table, render_figure, results_json, write_bytes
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


def write_report(items: tuple[Item, ...], out_dir: Path, *, quick: bool,
                 rendered: Mapping[str, tuple[bytes, bytes]] | None = None) -> tuple[Path, ...]:
    """Write every file of the report for ``items`` into ``out_dir``; return the paths.

    ``rendered`` maps item ids to already rendered (PNG, SVG) bytes; missing figures are
    rendered here.
    """
    rendered = dict(rendered or {})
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
            png, svg = rendered[it.id] if it.id in rendered else render_figure(it.figure)
            pngs[it.id] = png
            put(f"figures/{it.id}.png", png)
            put(f"figures/{it.id}.svg", svg)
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
              progress: Callable[[str], None] | None = None,
              workers: int = 1) -> ReproduceSummary:
    """Recompute every figure and table of thesis Chapters 2–3 and write the report.

    Parameters
    ----------
    out_dir : path
        Output folder (created; existing files of the same names are overwritten).
    quick : bool
        Coarser grids (same code paths), for CI.
    progress : callable, optional
        Receives one line per figure/table with its elapsed time, then one for the writing.
    workers : int
        Processes rendering the figures (PNG and SVG) while the next entries are computed
        (default 1: on a 2-core machine a second renderer only competes with the computation);
        0 renders in this process. The files are the same either way.

    Returns
    -------
    ReproduceSummary

    Raises
    ------
    InvalidParameterError
        If ``out_dir`` is an existing file or ``workers`` is not a non-negative integer.
    """
    if not isinstance(workers, int) or workers < 0:
        raise InvalidParameterError("workers", workers, "must be an integer >= 0")
    if Path(out_dir).exists() and not Path(out_dir).is_dir():
        raise InvalidParameterError("out_dir", str(out_dir), "must be a folder (or not exist yet)")
    start = time.perf_counter()
    futures: dict[str, Future] = {}
    if workers:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            ctx = ThesisContext(Settings(quick=quick))

            def submit(item: Item) -> None:
                if item.figure is not None:
                    futures[item.id] = pool.submit(render_figure, item.figure)

            items = build_items(ctx, progress, submit)
            rendered = {k: f.result() for k, f in futures.items()}
    else:
        items = build_items(ThesisContext(Settings(quick=quick)), progress)
        rendered = {}
    t_write = time.perf_counter()
    files = write_report(items, Path(out_dir), quick=quick, rendered=rendered)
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
