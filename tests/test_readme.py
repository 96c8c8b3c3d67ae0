"""The README's Python blocks run as printed, and print exactly the output blocks shown.

Every ```python block of README.md runs in order in one namespace (in a scratch directory with
``docs/images``). A block that prints must be followed directly by a ```text block, which must
equal what it printed; so no printed value in the README can drift from the code.
"""

import contextlib
import io
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n", re.S | re.M)


def _blocks() -> list[tuple[str, str, int, int]]:
    text = README.read_text()
    return [(m.group(1), m.group(2), m.start(), m.end()) for m in FENCE.finditer(text)]


def test_python_blocks_print_what_the_readme_shows(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    monkeypatch.chdir(tmp_path)
    (tmp_path / "docs" / "images").mkdir(parents=True)
    text = README.read_text()
    blocks = _blocks()
    namespace: dict = {}
    ran = 0
    for k, (lang, code, _start, end) in enumerate(blocks):
        if lang != "python":
            continue
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"README.md block {k}", "exec"), namespace)  # noqa: S102
        ran += 1
        printed = out.getvalue()
        follows = blocks[k + 1] if k + 1 < len(blocks) else None
        shown = (follows is not None and follows[0] == "text"
                 and text[end:follows[2]].strip() == "")
        if printed:
            assert shown, f"README python block {k} prints but no ```text block follows it"
            assert printed == follows[1], f"README python block {k} prints:\n{printed}"
    plt.close("all")
    assert ran >= 2
    assert (tmp_path / "docs" / "images" / "quickstart_step.png").stat().st_size > 10_000
    # prose claims: the 1.5 rad/s sinusoid is rejected (y/d at j1.5 at rounding level)
    loop = namespace["loop"]
    assert abs(loop["y", "d"].frequency_response([1.5])[0]) < 1e-10


def test_readme_images_exist():
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README.read_text())
    assert "docs/images/quickstart_step.png" in images
    for path in images:
        assert (ROOT / path).is_file(), path
