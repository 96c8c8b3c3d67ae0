"""The arm-file commands under bad input: destinations checked first, no partial outputs,
every error naming its TOML key, unstable loops said loudly with exit code 3."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest

from smithpred.cli import main
from smithpred.config import EXAMPLE_TOML

SMALL = (EXAMPLE_TOML.replace("points = 30}", "points = 2}").replace("points = 23}", "points = 2}")
         .replace('families = ["one_at_a_time", "corners"]', "families = []")
         .replace("horizon = 20.0", "horizon = 2.0"))


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def arm(tmp_path: Path, text: str = SMALL, encoding_prefix: bytes = b"") -> str:
    path = tmp_path / "arm.toml"
    path.write_bytes(encoding_prefix + text.encode("utf-8"))
    return str(path)


@pytest.mark.parametrize("out", ["/dev/null/x", "/proc/no/such/dir", "a\nb", "x" * 300])
def test_a_bad_destination_is_refused_before_computing(tmp_path, out):
    code, _, err = run("simulate", arm(tmp_path), "--out", out)
    assert code == 2
    assert "--out" in err and "Traceback" not in err
    assert not any(p.name.startswith(".smithpred-") for p in tmp_path.iterdir())


@pytest.mark.parametrize(("old", "new", "key"), [
    ('name = "reference_step"', 'name = "a\\n"', "simulation.runs[1].name"),
    ('name = "reference_step"', f'name = "{"a" * 300}"', "simulation.runs[1].name"),
    ("K = 20.0          #", "K = 1" + "0" * 400 + " #", "plant.K"),
    ("Td_hat = 0.2 ", "Td_hat = 1e6 ", "controller.Td_hat"),
    ('load = {kind = "step", amplitude = 1.0, start = 1.0}',
     'load = {kind = "step", amplitude = 1.0, start = 30.0}',
     "simulation.runs[2].load.start"),
])
def test_every_error_names_its_key_and_nothing_is_written(tmp_path, old, new, key):
    assert old in SMALL
    code, _, err = run("simulate", arm(tmp_path, SMALL.replace(old, new, 1)), "--out",
                       str(tmp_path / "out"))
    assert code == 2, err
    assert any(line.startswith("  ") and key in line.split(": ")[0]
               for line in err.splitlines()[1:]), err
    assert not (tmp_path / "out").exists()


def test_a_pade_failure_names_the_pade_order(tmp_path):
    code, _, err = run("design", arm(tmp_path, SMALL.replace("Td_hat = 0.2 ", "Td_hat = 1e6 ")))
    assert code == 2
    assert "  controller.pade_order = 2: a Padé order n keeps a pole" in err


def test_a_byte_order_mark_is_accepted_and_deep_nesting_names_the_line(tmp_path):
    code, out, _ = run("design", arm(tmp_path, encoding_prefix=b"\xef\xbb\xbf"))
    assert code == 0 and "C0(s)" in out
    deep = SMALL + "\n[extra]\nx = " + "[" * 100_000 + "]" * 100_000 + "\n"
    code, _, err = run("design", arm(tmp_path, deep))
    assert code == 2
    assert "not valid TOML" in err and f"line {deep.count(chr(10))}" in err


def test_a_failure_while_writing_leaves_no_partial_outputs(tmp_path, monkeypatch):
    from smithpred.cli import simulate_cmd

    written = []

    def fail_second(out, res, title):
        if written:
            raise OSError("disk full")
        written.append(res.name)
        (out / f"{res.name}.csv").write_text("t\n")

    monkeypatch.setattr(simulate_cmd, "write_run", fail_second)
    with pytest.raises(OSError, match="disk full"):
        run("simulate", arm(tmp_path), "--out", str(tmp_path / "out"))
    assert written and not (tmp_path / "out").exists()
    assert not any(p.name.startswith(".smithpred-") for p in tmp_path.iterdir())


UNSTABLE = SMALL.replace("[plant.true]\nK = 20.0", "[plant.true]\nK = 200.0")


def test_simulate_refuses_an_unstable_loop_unless_allowed(tmp_path):
    out = tmp_path / "out"
    code, stdout, err = run("simulate", arm(tmp_path, UNSTABLE), "--out", str(out))
    assert code == 3
    assert "closed loop UNSTABLE (exact verdict): rightmost roots" in err
    assert not out.exists() and stdout == ""
    code, stdout, err = run("simulate", arm(tmp_path, UNSTABLE), "--out", str(out),
                            "--allow-unstable")
    assert code == 3
    assert "UNSTABLE" in err
    assert sorted(p.suffix for p in out.iterdir()) == [".csv"] * 3 + [".png"] * 3
    assert "nan" not in stdout.lower() and "inf " not in stdout.lower()


def test_analyze_says_unstable_first_and_marks_the_margins(tmp_path):
    code, stdout, err = run("analyze", arm(tmp_path, UNSTABLE), "--out", str(tmp_path / "o"))
    assert code == 3
    first = stdout.splitlines()[0]
    assert first.startswith("true plant: closed loop UNSTABLE (exact verdict): rightmost roots")
    assert "! meaningless: the loop with the true plant is UNSTABLE" in stdout
    assert "RuntimeWarning" not in err
    assert (tmp_path / "o" / "analysis.json").exists()
