"""The registry: one entry per reproduced figure/table, unique ids, the thesis's full list."""

from smithpred.thesis.registry import entries

THESIS_FIGURES = {"fig-2.3", "fig-2.4"} | {f"fig-3.{k}" for k in range(2, 15)}


def test_entries_cover_every_figure_and_table_once():
    ids = [e.id for e in entries()]
    assert len(ids) == len(set(ids))
    assert THESIS_FIGURES <= set(ids)
    assert {"table-2.1", "table-3.1", "sec-3.1", "fig-load-step", "fig-load-sine"} <= set(ids)
    for e in entries():
        assert e.kind in ("figure", "table", "section")
        assert e.kind == "figure" or not e.id.startswith("fig-")
        assert e.title and callable(e.build)
