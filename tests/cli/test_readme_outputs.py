"""Every printed block of the README's command-line walkthrough is what the commands print.

The README's ``text`` blocks after ``smithpred design|simulate|analyze`` commands are compared
line by line with the output of those commands on the README's own arm files (the arm of step 2
and the broken file of step 6). A line ``...`` in a block stands for lines the README leaves out;
everything else must match exactly, except the rounding-level residual of the interpolation
conditions (its last digits depend on the machine's floating-point library), which must be below
1e-14 in both.
"""

import contextlib
import io
import os
import re
from pathlib import Path

import pytest

from smithpred.cli import main
from smithpred.config.example import EXAMPLE_TOML

README = Path(__file__).resolve().parents[2] / "README.md"
TEXT = README.read_text(encoding="utf-8")
RESIDUAL = re.compile(r"met to (\S+) \(relative\)")


def toml_after(marker: str) -> str:
    """The ``toml`` block following an HTML comment ``<!-- marker ...``."""
    start = TEXT.index(f"<!-- {marker}")
    return TEXT[start:].split("```toml\n", 1)[1].split("```", 1)[0]


def shown_after(command: str) -> str:
    """The ``text`` block that follows the ``bash`` block running ``command``."""
    start = TEXT.index(f"```bash\n{command}")
    return TEXT[start:].split("```text\n", 1)[1].split("```", 1)[0]


def run(args: list[str], cwd: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(args)
    finally:
        os.chdir(here)
    return code, out.getvalue(), err.getvalue()


def normalised(text: str) -> list[str]:
    for value in RESIDUAL.findall(text):
        assert float(value) < 1e-14, value
    return RESIDUAL.sub("met to <rounding> (relative)", text).splitlines()


def assert_shows(shown: str, printed: str) -> None:
    """``shown`` equals ``printed``, a line ``...`` standing for any run of left-out lines."""
    want, got = normalised(shown), normalised(printed)
    segments, current = [], []
    for line in want:
        if line == "...":
            segments.append(current)
            current = []
        else:
            current.append(line)
    segments.append(current)
    if len(segments) == 1:
        assert got == want
        return
    assert got[:len(segments[0])] == segments[0]
    assert not segments[-1] or got[len(got) - len(segments[-1]):] == segments[-1]
    pos = len(segments[0])
    for seg in segments[1:-1]:
        hits = [i for i in range(pos, len(got) - len(seg) + 1) if got[i:i + len(seg)] == seg]
        assert hits, f"README lines not printed (in this order): {seg}"
        pos = hits[0] + len(seg)


@pytest.fixture(scope="module")
def walkthrough(tmp_path_factory):
    """The README arm designed, simulated and analysed once (text output)."""
    folder = tmp_path_factory.mktemp("readme")
    (folder / "myarm.toml").write_text(toml_after("own-arm-example"), encoding="utf-8")
    return {name: run([name, "myarm.toml"] + (["--out", "results"] if name != "design" else []),
                      folder) for name in ("design", "simulate", "analyze")}


@pytest.mark.parametrize("command", ["design", "simulate", "analyze"])
def test_walkthrough_blocks_are_what_the_commands_print(walkthrough, command):
    code, out, _ = walkthrough[command]
    assert code == 0
    suffix = "          # or --json" if command == "design" else " --out results"
    assert_shows(shown_after(f"smithpred {command} myarm.toml{suffix}"), out)


def test_thesis_arm_excerpt_is_what_design_prints(tmp_path):
    (tmp_path / "arm.toml").write_text(EXAMPLE_TOML, encoding="utf-8")
    code, out, _ = run(["design", "arm.toml"], tmp_path)
    assert code == 0
    assert_shows(shown_after("smithpred init arm.toml\nsmithpred design arm.toml"), out)


def test_broken_file_gives_the_errors_the_readme_shows(tmp_path):
    (tmp_path / "broken.toml").write_text(toml_after("broken-arm-example"), encoding="utf-8")
    code, out, err = run(["design", "broken.toml"], tmp_path)
    shown = TEXT.split("$ smithpred design broken.toml\n", 1)[1].split("```", 1)[0]
    assert (code, out, err) == (2, "", shown)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.toml"]


def test_matcher_refuses_what_differs():
    with pytest.raises(AssertionError):
        assert_shows("a\nb\n", "a\nc\n")
    with pytest.raises(AssertionError):
        assert_shows("...\nb\na\n...\n", "a\nb\nc\n")  # out of order
    assert_shows("...\nb\n...\n", "a\nb\nc\n")
