"""``smithpred plant``: print the thesis plant (3.1)-(3.2)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plant", help="print the thesis plant P0(s) of (3.1)-(3.2)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..plant import FlexibleArm

    arm = FlexibleArm.thesis()
    print("Thesis plant (3.1)-(3.2): P0(s) = K/s · R0(s) · e^(-Td s)")
    print(arm.describe())
    return 0
