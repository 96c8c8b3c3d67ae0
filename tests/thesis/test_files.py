"""Deterministic report files (smithpred.thesis.files, page)."""

import json

import numpy as np
import pytest
from matplotlib.figure import Figure

from smithpred.errors import InvalidParameterError
from smithpred.thesis.files import (
    csv_text,
    figure_png,
    figure_svg,
    json_ready,
    markdown_table,
    merge_results,
    results_json,
)
from smithpred.thesis.page import report_html, report_markdown
from smithpred.thesis.result import ComparisonRow, DataTable, Item


def _figure():
    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    ax.plot([0, 1, 2], [0, 1, 4], label="x")
    ax.legend()
    return fig


def _item(item_id="fig-9.9"):
    return Item(
        id=item_id, kind="figure", title="Fig. 9.9: a test", explanation="Explained <here>.",
        data=DataTable.from_columns({"t": [0.0, 1.0], "y": [1.5, float("inf")]}),
        figure=_figure(),
        results={"block": {"value": np.float64(1.0 / 3.0), "missing": float("nan")}},
        comparison=(ComparisonRow("q | pipe", "1", "2", "differs", "why"),),
    )


def test_figures_are_valid_and_byte_identical_across_renders():
    fig = _figure()
    png1, png2 = figure_png(fig), figure_png(_figure())
    assert png1[:8] == b"\x89PNG\r\n\x1a\n"
    assert png1 == png2
    svg1, svg2 = figure_svg(fig), figure_svg(_figure())
    assert svg1.lstrip().startswith(b"<?xml") and b"<svg" in svg1
    assert svg1 == svg2
    assert b"<dc:date>" not in svg1


def test_csv_and_markdown():
    table = DataTable.from_columns({"t": [0.0, 0.1], "ok": [True, False], "name": ["a", "b"]})
    assert csv_text(table).splitlines() == ["t,ok,name", "0.0,true,a", "0.1,false,b"]
    md = markdown_table(table)
    assert md.splitlines()[2] == "| 0 | yes | a |"


def test_json_ready_rounds_and_nulls_non_finite_values():
    out = json_ready({"a": np.float64(1 / 3), "b": [np.inf, 2], "c": np.bool_(True)})
    assert out == {"a": 0.3333333333, "b": [None, 2], "c": True}
    with pytest.raises(InvalidParameterError):
        json_ready({"x": object()})


def test_merge_results_nests_and_refuses_duplicates():
    merged = merge_results([("i1", {"a": {"x": 1}}), ("i2", {"a": {"y": 2}, "b": 3})])
    assert merged == {"a": {"x": 1, "y": 2}, "b": 3}
    with pytest.raises(InvalidParameterError, match="a.x"):
        merge_results([("i1", {"a": {"x": 1}}), ("i2", {"a": {"x": 2}})])


def test_results_json_is_sorted_and_has_the_comparison():
    text = results_json([_item()], {"quick": True})
    data = json.loads(text)
    assert data["comparison"][0]["status"] == "differs"
    assert data["block"] == {"value": 0.3333333333, "missing": None}
    assert text == results_json([_item()], {"quick": True})
    assert list(data) == sorted(data)


def test_pages_escape_and_embed():
    html = report_html([_item()], {"quick": True, "version": "0"})
    assert "data:image/png;base64," in html and "Explained &lt;here&gt;." in html
    assert html.count('<tr class="differs"') == 2  # the full table and the item's own rows
    # the note of a differing row stands once, in the numbered list; the tables link to it
    assert '<ol class="differs"><li id="difference-1">' in html
    assert html.count("ours 2. why</li>") == 1 and "<td>why</td>" not in html
    assert html.count('see <a href="#difference-1">difference 1</a>') == 2
    assert 'width="288" src="data:image/png;base64,' in html  # 3 in at 96 CSS px per inch
    md = report_markdown([_item()], {"quick": False, "version": "0"})
    assert "q \\| pipe" in md and "figures/fig-9.9.png" in md
    assert md.count("ours 2. why") == 1 and "| why |" not in md
    assert md.count("see [difference 1](#difference-1)") == 2
