"""The ``smithpred plant`` command and ``--version``, run as subprocesses."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import smithpred as sp

SCRIPT = Path(sys.executable).with_name("smithpred")


def run(*args: str, script: bool = False) -> subprocess.CompletedProcess:
    cmd = [str(SCRIPT)] if script else [sys.executable, "-m", "smithpred"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, timeout=120, check=False)


def test_plant_command_prints_thesis_plant():
    out = run("plant")
    assert out.returncode == 0, out.stderr
    assert "(3.1)-(3.2)" in out.stdout
    for token in ("K      = 20", "Td     = 0.2 s", "omega_tilde1 = 115", "omega1 = 125",
                  "omega0 = 95", "zeta0 = 0.15"):
        assert token in out.stdout


@pytest.mark.parametrize("script", [False, True])
def test_version(script):
    if script and not SCRIPT.exists():
        pytest.skip("the smithpred console script is not installed next to this interpreter")
    out = run("--version", script=script)
    assert out.returncode == 0
    assert out.stdout.strip() == f"smithpred {sp.__version__}"
