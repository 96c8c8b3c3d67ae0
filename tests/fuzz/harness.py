"""Shared machinery of the fuzzers: the Hypothesis settings, a per-example time limit, the
in-process CLI runner and the outcome log of long runs (``make fuzz``).

``SMITHPRED_FUZZ_EXAMPLES`` sets the number of examples (CI default: small). With
``SMITHPRED_FUZZ_LOG=FILE`` every example's outcome is appended to FILE as a JSON line and
bad outcomes are logged instead of failing the test, so a long run counts them all
(``python -m tests.fuzz.summary FILE`` prints the counts).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import resource
import signal
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass

from hypothesis import HealthCheck, settings

EXAMPLES = int(os.environ.get("SMITHPRED_FUZZ_EXAMPLES", "12"))
LOG = os.environ.get("SMITHPRED_FUZZ_LOG")
#: Wall-clock limit of one example (s): a run past it counts as a hang.
TIME_LIMIT = float(os.environ.get("SMITHPRED_FUZZ_TIME_LIMIT", "120"))
#: Peak resident memory the test process may reach (bytes).
MEMORY_LIMIT = 6 * 1024**3

FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None,
                suppress_health_check=list(HealthCheck), derandomize=LOG is None)


class Hang(BaseException):
    """Raised by the alarm when an example runs past :data:`TIME_LIMIT`."""


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    def alarm(signum, frame):  # noqa: ARG001
        raise Hang(f"still running after {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@dataclass
class Outcome:
    """One fuzz example: what ran, how it ended (``kind``) and why it is bad (``problem``)."""

    target: str
    kind: str
    seconds: float
    problem: str = ""
    detail: str = ""


def peak_memory() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def cli(argv: Sequence[str]) -> tuple[int | None, str, str, BaseException | None]:
    """Run ``smithpred.cli.main(argv)`` in-process: exit code, stdout, stderr, escaped error."""
    from smithpred.cli import main

    out, err = io.StringIO(), io.StringIO()
    code: int | None = None
    escaped: BaseException | None = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse
            code = int(exc.code or 0)
        except Hang:
            raise
        except BaseException as exc:  # a traceback the user would see
            escaped = exc
    return code, out.getvalue(), err.getvalue(), escaped


def record(outcome: Outcome) -> None:
    """Log the outcome (long runs) or fail the test on a bad one (CI)."""
    if LOG:
        with open(LOG, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(asdict(outcome)) + "\n")
        return
    assert not outcome.problem, f"{outcome.target}: {outcome.problem}\n{outcome.detail}"


def timed(start: float) -> float:
    return round(time.perf_counter() - start, 3)
