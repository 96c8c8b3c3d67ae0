"""The README's Python quickstart runs and prints what it says."""

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_quickstart_blocks_run_and_print_the_claimed_values():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 2
    out = io.StringIO()
    namespace: dict = {}
    with contextlib.redirect_stdout(out):
        for block in blocks:
            exec(compile(block, str(README), "exec"), namespace)  # noqa: S102
    text = out.getvalue()
    # 2.3.3 of §3.1: C0 = (5.117 s^3 + 5.356 s^2 + 8.6 s + 3)/(s^3 - 1.117 s^2 + 2.644 s - 0.6)
    assert "5.117" in text and "2.644" in text
    d = namespace["d"]
    assert abs(d.T0_real_zeros[0] + 0.41318) < 1e-4
    assert d.verify().max_relative < 1e-12
    loop = namespace["loop"]
    assert abs(loop["y", "d"].frequency_response([1.5])[0]) < 1e-10
