"""Counts of a long fuzz run's outcome log: ``python -m tests.fuzz.summary FILE``."""

from __future__ import annotations

import collections
import json
import sys


def main(path: str) -> int:
    rows = [json.loads(line) for line in open(path, encoding="utf-8")]
    kinds = collections.Counter((r["target"].split(":")[0], r["kind"]) for r in rows)
    problems = collections.Counter(r["problem"].split(":")[0] for r in rows if r["problem"])
    print(f"{len(rows)} examples")
    for (target, kind), n in sorted(kinds.items()):
        print(f"  {target:<10} {kind:<14} {n}")
    slowest = max((r["seconds"] for r in rows), default=0.0)
    print(f"slowest example: {slowest:.1f} s")
    print("problems:", dict(problems) if problems else "none")
    for r in [r for r in rows if r["problem"]][:20]:
        print(f"  {r['target']}: {r['problem']}\n    {r['detail'][:500]}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
