"""`smithpred reproduce`: wall time of the full run (goal <= 60 s) and of --quick (goal <= 20 s).

Also reports each registry entry's share (the first entry to need a shared computation pays for
it) and the figure-writing phase.
"""

from __future__ import annotations

import tempfile
import time

from smithpred.thesis import reproduce

GOALS = {True: 20.0, False: 60.0}


def _run(quick: bool) -> tuple[float, list[str]]:
    lines: list[str] = []
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        reproduce(out, quick=quick, progress=lines.append)
        return time.perf_counter() - t0, lines


def main() -> str:
    parts = ["## smithpred reproduce\n", "| mode | wall time (s) | goal (s) | within goal |",
             "|---|---|---|---|"]
    details = []
    for quick in (True, False):
        elapsed, lines = _run(quick)
        mode = "--quick" if quick else "full"
        parts.append(f"| {mode} | {elapsed:.1f} | {GOALS[quick]:.0f} | "
                     f"{'yes' if elapsed <= GOALS[quick] else 'no'} |")
        details.append(f"\n{mode}, per entry:\n\n```\n" + "\n".join(lines) + "\n```")
        print(f"{mode}: {elapsed:.1f} s (goal {GOALS[quick]:.0f} s)", flush=True)
    return "\n".join(parts + details) + "\n"


if __name__ == "__main__":
    print(main())
