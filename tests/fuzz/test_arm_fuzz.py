"""Fuzzing the arm-file commands in-process: mutated arm files (any key: type, range, size,
structure; the file's encoding) through ``design``, ``simulate`` and ``analyze``.

Every run must end in success (0), a user error naming the TOML key (2) or the documented
unstable-loop exit (3); never a traceback, a hang past the time limit, a partial or stray
output, NaN/inf in what is printed or written, or a numpy warning on stderr.
"""

from __future__ import annotations

import json
import re
import tempfile
import time
from pathlib import Path

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from .armfiles import arm_file_bytes, base_document, dumps
from .harness import (
    FUZZ,
    MEMORY_LIMIT,
    TIME_LIMIT,
    Hang,
    Outcome,
    cli,
    peak_memory,
    record,
    time_limit,
    timed,
)

_SECTIONS = ("plant", "design", "controller", "filter", "simulation", "analysis")
_FILE_LEVEL = ("not valid TOML", "not a UTF-8", "characters; an arm file", "unknown key",
               "has no [[simulation.runs]]", "cannot read")
_NON_FINITE = re.compile(r"(?<![A-Za-z_])(nan|-?inf|infinity)(?![A-Za-z_])", re.IGNORECASE)


def _names_a_key(stderr: str) -> bool:
    lines = [ln.strip() for ln in stderr.splitlines()[1:] if ln.strip()]
    if any(marker in stderr for marker in _FILE_LEVEL):
        return True
    return bool(lines) and all(ln.split(" ")[0].split(".")[0].split("[")[0].rstrip(":") in
                               _SECTIONS or ln.startswith(_SECTIONS) for ln in lines)


def _written_problem(command: str, out: Path) -> str:
    if command == "simulate":
        csvs = sorted(out.glob("*.csv"))
        if not csvs or len(list(out.glob("*.png"))) != len(csvs):
            return "partial write: missing CSV/PNG files"
        for path in csvs:
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
            if not np.all(np.isfinite(data)):
                return f"non-finite values written to {path.name}"
    if command == "analyze":
        names = {p.name for p in out.iterdir()}
        if not {"analysis.json", "margins.csv", "nyquist.png", "disturbance.png"} <= names:
            return f"partial write: {sorted(names)}"
        json.loads((out / "analysis.json").read_text(encoding="utf-8"),
                   parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
        for path in out.glob("*.csv"):
            if _NON_FINITE.search(path.read_text(encoding="utf-8")):
                return f"NaN/inf written to {path.name}"
    return ""


def check_arm_file(data: bytes, command: str) -> Outcome:
    """Run one command on one arm file in a fresh folder and classify the outcome."""
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        arm = root / "arm.toml"
        arm.write_bytes(data)
        out = root / "out" / "results"
        argv = [command, str(arm)] + (["--out", str(out)] if command != "design" else [])
        start = time.perf_counter()
        try:
            with time_limit(TIME_LIMIT):
                code, stdout, stderr, escaped = cli(argv)
        except Hang as exc:
            return Outcome(command, "hang", timed(start), f"hang: {exc}", data.decode(
                "utf-8", "replace")[:2000])
        seconds = timed(start)
        text = data.decode("utf-8", "replace")[:3000]
        kind = {0: "ok", 2: "user_error", 3: "unstable"}.get(code, f"exit {code}")
        problem = ""
        if escaped is not None:
            kind = "traceback"
            problem = f"traceback: {type(escaped).__name__}: {escaped}"
        elif code not in (0, 2, 3):
            problem = f"exit code {code}"
        elif "Traceback" in stderr or "Warning:" in stderr:
            problem = f"traceback or warning on stderr: {stderr[-500:]}"
        elif code == 2 and not _names_a_key(stderr):
            problem = f"error without a TOML key: {stderr[-500:]}"
        elif code in (0, 3) and _NON_FINITE.search(stdout):
            problem = f"NaN/inf printed: {stdout[-500:]}"
        strays = [p.name for p in root.rglob(".smithpred-*")]
        if not problem and strays:
            problem = f"partial write: temporary folders left {strays}"
        if not problem and command != "design":
            if code == 0 or (code == 3 and out.exists()):
                problem = _written_problem(command, out)
            elif out.exists() or (root / "out").exists():
                problem = f"partial write: output written on exit {code}"
        if not problem and peak_memory() > MEMORY_LIMIT:
            problem = f"memory: peak {peak_memory() / 2**30:.1f} GiB"
        return Outcome(command, kind, seconds, problem, text if problem else "")


@FUZZ
@given(data=arm_file_bytes(), command=st.sampled_from(["design", "simulate", "analyze"]))
def test_mutated_arm_files_end_cleanly(data, command):
    record(check_arm_file(data, command))


def test_the_base_document_runs_every_command():
    data = dumps(base_document()).encode()
    for command in ("design", "simulate", "analyze"):
        outcome = check_arm_file(data, command)
        assert (outcome.kind, outcome.problem) == ("ok", ""), outcome
