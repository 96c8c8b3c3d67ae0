"""The human-readable report: ``report.md`` and the self-contained ``index.html``.

Both list a summary, the full thesis-vs-smithpred comparison table, then every figure/table with
its explanation and its own comparison rows. The HTML page embeds the figures as base64 PNG, so
it is one file that opens anywhere.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence
from typing import Any

from .files import cell_text, figure_png, markdown_table
from .result import ComparisonRow, DataTable, Item

__all__ = ["report_markdown", "report_html"]

TITLE = "smithpred — reproduction of Taşdelen (2013), Chapters 2–3"
INTRO = (
    "Every figure and table of Chapters 2–3 of the thesis (Smith predictor based control of a "
    "flexible robot arm with time delay, Bilkent 2013), recomputed with exact delays by "
    "smithpred, with each number the thesis states next to ours. Where the thesis and the "
    "mathematics disagree, the row says why in one sentence."
)


def _counts(items: Sequence[Item]) -> tuple[int, int]:
    rows = [r for it in items for r in it.comparison]
    return sum(r.status == "match" for r in rows), sum(r.status == "differs" for r in rows)


def _differences(items: Sequence[Item]) -> list[ComparisonRow]:
    """The rows that differ, in report order; ``differences.index(row) + 1`` numbers them."""
    return [r for it in items for r in it.comparison if r.status == "differs"]


def _note_ref(r: ComparisonRow, differences: Sequence[ComparisonRow]) -> str | None:
    """The number of a differing row's note (its text stands once, in the list of
    differences); None for other rows, whose notes stay in the tables."""
    for k, d in enumerate(differences, start=1):
        if d is r:
            return f"difference {k}"
    return None


def _md_rows(rows: Sequence[ComparisonRow], differences: Sequence[ComparisonRow]) -> str:
    def esc(text: str) -> str:
        return text.replace("|", "\\|").replace("\n", " ")

    def note(r: ComparisonRow) -> str:
        ref = _note_ref(r, differences)
        return esc(r.note) if ref is None else f"see [{ref}](#{ref.replace(' ', '-')})"

    lines = ["| quantity | thesis | smithpred | status | note |", "|---|---|---|---|---|"]
    lines += [
        f"| {esc(r.quantity)} | {esc(r.thesis)} | {esc(r.smithpred)} | {r.status} | {note(r)} |"
        for r in rows
    ]
    return "\n".join(lines) + "\n"


def _file_links(item: Item) -> list[str]:
    links = []
    if item.figure is not None:
        links += [f"figures/{item.id}.png", f"figures/{item.id}.svg"]
    if item.data is not None:
        links.append(f"data/{item.id}.csv")
    if item.table is not None:
        links += [f"tables/{item.id}.csv", f"tables/{item.id}.md"]
    return links


def report_markdown(items: Sequence[Item], meta: Mapping[str, Any]) -> str:
    """``report.md``: summary, comparison table and one section per item."""
    match, differs = _counts(items)
    diffs = _differences(items)
    out = [f"# {TITLE}\n", INTRO + "\n",
           f"Mode: {'quick (coarse grids)' if meta.get('quick') else 'full'}; "
           f"smithpred {meta.get('version', '')}. "
           f"{len(items)} figures/tables/sections, comparison: {match} match, "
           f"{differs} differ.\n",
           "## Where the thesis and smithpred differ\n",
           "\n".join(f'{k}. <a id="difference-{k}"></a>**{r.quantity}**: thesis {r.thesis}, '
                     f"ours {r.smithpred}. {r.note}" for k, r in enumerate(diffs, start=1))
           + "\n",
           "## Comparison with the thesis\n",
           _md_rows([r for it in items for r in it.comparison], diffs)]
    for it in items:
        out.append(f"## {it.title}\n")
        out.append(it.explanation + "\n")
        if it.figure is not None:
            out.append(f"![{it.title}](figures/{it.id}.png)\n")
        if it.table is not None:
            out.append(markdown_table(it.table))
        if it.comparison:
            out.append(_md_rows(it.comparison, diffs))
        links = _file_links(it)
        if links:
            out.append("Files: " + ", ".join(f"[{p}]({p})" for p in links) + "\n")
    return "\n".join(out)


#: CSS pixels per inch: figures are shown at their own size (fonts at their point sizes) unless
#: the page is narrower.
CSS_PX_PER_INCH = 96

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#1b1b1b;line-height:1.45}
h1{font-size:1.6em;margin-bottom:.2em}h2{margin-top:2.2em;border-bottom:1px solid #ddd;
padding-bottom:.2em;font-size:1.25em}
table{border-collapse:collapse;margin:.8em 0;font-size:.88em;width:100%}
th,td{border:1px solid #d0d0d0;padding:.3em .5em;text-align:left;vertical-align:top}
th{background:#f3f3f3}tr.differs td{background:#fff4e5}
td.status{font-weight:600;white-space:nowrap}tr.match td.status{color:#1a7f37}
tr.differs td.status{color:#b35900}
img{max-width:100%;height:auto;border:1px solid #eee}
.files{font-size:.85em;color:#555}.summary{background:#f6f8fa;padding:.6em 1em;border-radius:6px}
nav ol{columns:2;column-gap:2.5em;font-size:.9em}nav li{break-inside:avoid;margin-bottom:.15em}
code{font-size:.9em}col.q{width:24%}col.t{width:17%}col.o{width:19%}col.s{width:6%}
tr.group td{background:#eef2f7;font-weight:600}ol.differs li{margin-bottom:.35em}
"""


def _h(text: str) -> str:
    return html.escape(text, quote=True)


def _html_row(r: ComparisonRow, differences: Sequence[ComparisonRow]) -> str:
    ref = _note_ref(r, differences)
    note = _h(r.note) if ref is None else f'see <a href="#{ref.replace(" ", "-")}">{ref}</a>'
    return (f'<tr class="{r.status}"><td>{_h(r.quantity)}</td><td>{_h(r.thesis)}</td>'
            f'<td>{_h(r.smithpred)}</td><td class="status">{r.status}</td>'
            f"<td>{note}</td></tr>")


def _html_table_of_rows(body: str) -> str:
    return ('<table><colgroup><col class="q"><col class="t"><col class="o"><col class="s">'
            "<col></colgroup><thead><tr><th>quantity</th><th>thesis</th><th>smithpred</th>"
            f"<th>status</th><th>note</th></tr></thead><tbody>{body}</tbody></table>")


def _html_rows(rows: Sequence[ComparisonRow], differences: Sequence[ComparisonRow]) -> str:
    return _html_table_of_rows("".join(_html_row(r, differences) for r in rows))


def _html_grouped(items: Sequence[Item]) -> str:
    body = []
    differences = _differences(items)
    for it in items:
        if it.comparison:
            body.append(f'<tr class="group"><td colspan="5"><a href="#{_h(it.id)}">'
                        f"{_h(it.title)}</a></td></tr>")
            body += [_html_row(r, differences) for r in it.comparison]
    return _html_table_of_rows("".join(body))


def _html_differences(items: Sequence[Item]) -> str:
    pairs = [(it, r) for it in items for r in it.comparison if r.status == "differs"]
    entries = [
        f'<li id="difference-{k}"><a href="#{_h(it.id)}">{_h(r.quantity)}</a>: thesis '
        f"{_h(r.thesis)}, ours {_h(r.smithpred)}. {_h(r.note)}</li>"
        for k, (it, r) in enumerate(pairs, start=1)
    ]
    if not entries:
        return "<p>No differences.</p>"
    return f'<ol class="differs">{"".join(entries)}</ol>'


def _html_table(table: DataTable) -> str:
    head = "".join(f"<th>{_h(c)}</th>" for c in table.columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{_h(cell_text(col[i]))}</td>" for col in table.values) + "</tr>"
        for i in range(table.nrows)
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def report_html(items: Sequence[Item], meta: Mapping[str, Any],
                pngs: Mapping[str, bytes] | None = None) -> str:
    """``index.html``: one self-contained page (figures embedded as base64 PNG).

    ``pngs`` maps item ids to already-rendered PNG bytes (rendered here when missing).
    """
    pngs = dict(pngs or {})
    match, differs = _counts(items)
    nav = "".join(f'<li><a href="#{_h(it.id)}">{_h(it.title)}</a></li>' for it in items)
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_h(TITLE)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{_h(TITLE)}</h1><p>{_h(INTRO)}</p>",
        f'<p class="summary">Mode: <b>{"quick (coarse grids)" if meta.get("quick") else "full"}'
        f"</b> · smithpred {_h(str(meta.get('version', '')))} · {len(items)} figures, tables "
        f"and sections · comparison: <b>{match}</b> match, <b>{differs}</b> differ "
        '(<a href="#comparison">table</a>). Files: <a href="report.md">report.md</a>, '
        '<a href="results.json">results.json</a>.</p>',
        f"<nav><ol>{nav}</ol></nav>",
        '<h2 id="differences">Where the thesis and smithpred differ</h2>',
        _html_differences(items),
        '<h2 id="comparison">Comparison with the thesis</h2>',
        "<p>Every number or claim the thesis states in Chapter 3 and its examples, next to ours. "
        "A printed number matches when ours rounds to it; numbers the thesis read off its own "
        "simulations match within the tolerance given in the note; qualitative claims state "
        "the criterion used.</p>",
        _html_grouped(items),
    ]
    for it in items:
        parts.append(f'<h2 id="{_h(it.id)}">{_h(it.title)}</h2><p>{_h(it.explanation)}</p>')
        if it.figure is not None:
            png = pngs.get(it.id) or figure_png(it.figure)
            data = base64.b64encode(png).decode("ascii")
            width = round(float(it.figure.get_size_inches()[0]) * CSS_PX_PER_INCH)
            parts.append(f'<img alt="{_h(it.title)}" width="{width}" '
                         f'src="data:image/png;base64,{data}">')
        if it.table is not None:
            parts.append(_html_table(it.table))
        if it.comparison:
            parts.append(_html_rows(it.comparison, _differences(items)))
        links = _file_links(it)
        if links:
            parts.append('<p class="files">Files: ' + ", ".join(
                f'<a href="{_h(p)}">{_h(p)}</a>' for p in links) + "</p>")
    parts.append("</body></html>\n")
    return "\n".join(parts)
