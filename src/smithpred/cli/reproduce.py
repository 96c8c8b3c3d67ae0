"""``smithpred reproduce``: recompute every figure and table of thesis Chapters 2–3."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "reproduce",
        help="recompute every figure and table of thesis Chapters 2-3 with the thesis's values "
        "side by side (writes index.html, report.md, results.json, figures/, data/, tables/)",
    )
    p.add_argument("--out", default="report", metavar="DIR",
                   help="output folder (default: report/)")
    p.add_argument("--quick", action="store_true",
                   help="coarser grids (same code paths), for CI")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..thesis import reproduce

    summary = reproduce(args.out, quick=args.quick, progress=lambda line: print(line, flush=True))
    print(f"comparison with the thesis: {summary.n_match} match, {summary.n_differs} differ; "
          f"report: {summary.out_dir / 'index.html'} ({summary.elapsed_s:.1f} s)")
    return 0
