"""``smithpred reproduce``: argument handling of the thin CLI adapter.

The reproduction itself is exercised end to end by tests/thesis/test_reproduce.py; here the
adapter's defaults, options, output and error path are checked.
"""

from pathlib import Path

import pytest

import smithpred.thesis
from smithpred.cli import build_parser, main
from smithpred.thesis.reproduce import ReproduceSummary


@pytest.fixture
def calls(monkeypatch):
    seen = []

    def fake(out_dir, *, quick, progress):
        seen.append((out_dir, quick))
        progress("fig-9.9   0.01 s  (total 0.01 s)  a line")
        return ReproduceSummary(Path(out_dir), (), (), 7, 2, 1.5)

    monkeypatch.setattr(smithpred.thesis, "reproduce", fake)
    return seen


def test_defaults_and_options(calls, capsys):
    assert main(["reproduce"]) == 0
    assert main(["reproduce", "--out", "somewhere", "--quick"]) == 0
    assert calls == [("report", False), ("somewhere", True)]
    out = capsys.readouterr().out
    assert "fig-9.9" in out
    assert "7 match, 2 differ" in out and str(Path("somewhere") / "index.html") in out


def test_help_lists_the_command():
    assert "reproduce" in build_parser().format_help()


def test_an_existing_file_as_output_folder_is_a_typed_error(tmp_path, capsys):
    target = tmp_path / "a_file"
    target.write_text("x")
    assert main(["reproduce", "--out", str(target), "--quick"]) == 2
    err = capsys.readouterr().err
    assert "out_dir" in err and "must be a folder" in err
