"""The package cites only documentation that is in the repository."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted((ROOT / "src" / "smithpred").rglob("*.py"))


def test_every_cited_docs_page_exists():
    cited = {m for p in SOURCES for m in re.findall(r"docs/[\w/.-]+\.md",
                                                     p.read_text(encoding="utf-8"))}
    assert len(cited) >= 8  # one page per topic the code relies on
    assert sorted(c for c in cited if not (ROOT / c).is_file()) == []


def test_nothing_cites_a_file_outside_the_repository():
    outside = re.compile(r"MATH\.md|MATH §|shared/design|shared/thesis|thesis\.md|\.\./")
    offenders = [f"{p.relative_to(ROOT)}:{n}" for p in SOURCES
                 for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
                 if outside.search(line)]
    assert offenders == []


def test_the_docs_index_lists_every_mathematics_page():
    pages = {p.stem for p in (ROOT / "docs" / "math").glob("*.md")} - {"index"}
    index = (ROOT / "docs" / "math" / "index.md").read_text(encoding="utf-8")
    assert sorted(p for p in pages if f"\n{p}\n" not in index) == []
