"""``smithpred init|design|simulate|analyze`` on real arm files, run as subprocesses.

Valid files: the ``init`` output (the thesis arm, design 2.3.3) and a modified arm (other K and
Td, two flexible modes, a general design rejecting two sinusoids). Invalid files: each kind of
error gives exit code 2, the message, no traceback and no files written.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smithpred.cli import main
from smithpred.config import EXAMPLE_TOML

MODIFIED_ARM = """\
# a different arm: lighter, slower delay, two flexible modes
[plant]
K = 12.0
Td = 0.15
omega0 = 60.0
zeta0 = 0.2

[[plant.modes]]
omega_tilde = 80.0
zeta_tilde = 0.1
omega = 90.0
zeta = 0.05

[[plant.modes]]
omega_tilde = 150.0
zeta_tilde = 0.2
omega = 170.0
zeta = 0.04

[plant.true]
K = 13.0

[plant.uncertainty]
relative = 0.1
Td = 0.2

[design]
kind = "general"
a = 1.5
system_type = 1
sinusoids = [{omega = 1.0}, {omega = 3.0}]
free_poles = [{re = -2.0, im = 1.0}, [-2.5, 0.5]]

[controller]
K_hat = 12.0
Td_hat = 0.15
eps = 1e-3

[filter]
omega_h = "auto"

[simulation]
horizon = 25.0
dt = 0.01

[[simulation.runs]]
name = "setpoint"
reference = {kind = "step", amplitude = 2.0}

[[simulation.runs]]
name = "vibration"
load = {kind = "sinusoid", amplitude = 0.5, omega = 3.0, start = 1.0}

[analysis]
frequencies = {min = 0.01, max = 1000.0, points = 300}

[analysis.vm_map]
K = {min = 4.0, max = 40.0, points = 5}
Td = [0.05, 0.15, 0.3]

[analysis.robustness]
families = ["one_at_a_time", "monte_carlo"]
n = 10
seed = 7
"""


def smithpred(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "smithpred", *args], capture_output=True, text=True, cwd=cwd,
        timeout=300, check=False,
    )


def assert_user_error(out: subprocess.CompletedProcess, *messages: str) -> None:
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert "Traceback" not in out.stderr
    for message in messages:
        assert message in out.stderr, out.stderr


@pytest.fixture
def thesis_arm(tmp_path: Path) -> Path:
    """``smithpred init arm.toml`` (in-process: `test_init_...` runs it as a subprocess)."""
    assert main(["init", str(tmp_path / "arm.toml")]) == 0
    return tmp_path / "arm.toml"


@pytest.fixture
def modified_arm(tmp_path: Path) -> Path:
    path = tmp_path / "modified.toml"
    path.write_text(MODIFIED_ARM, encoding="utf-8")
    return path


# ---------------------------------------------------------------------------------------- init


def test_init_writes_the_example_and_refuses_to_overwrite(tmp_path: Path, capsys):
    out = smithpred("init", "arm.toml", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("wrote arm.toml (the thesis arm)")
    arm = tmp_path / "arm.toml"
    assert arm.read_text(encoding="utf-8") == EXAMPLE_TOML
    arm.write_text("# edited\n", encoding="utf-8")
    assert main(["init", str(arm)]) == 2
    assert f"{arm} exists; use --force to overwrite it" in capsys.readouterr().err
    assert arm.read_text(encoding="utf-8") == "# edited\n"
    assert main(["init", str(arm), "--force"]) == 0
    assert arm.read_text(encoding="utf-8") == EXAMPLE_TOML


# -------------------------------------------------------------------------------------- design


def test_design_of_the_thesis_arm_matches_section_3_1(thesis_arm: Path):
    out = smithpred("design", "arm.toml", "--json", cwd=thesis_arm.parent)
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    d = rep["design"]
    # thesis 3.1 item 2: C0 = (5.117 s^3 + 5.356 s^2 + 8.6 s + 3)/(s^3 - 1.117 s^2 + 2.644 s - 0.6)
    np.testing.assert_allclose(d["C0"]["num"], [5.117, 5.356, 8.6, 3.0], atol=6e-4)
    np.testing.assert_allclose(d["C0"]["den"], [1.0, -1.117, 2.644, -0.6], atol=6e-4)
    # poles -a = -1 (double) and the roots of s^2 + 2 s + 3
    poles = np.sort_complex([complex(p["re"], p["im"]) for p in d["closed_loop_poles"]])
    expected = np.sort_complex([-1, -1, -1 + 1j * np.sqrt(2), -1 - 1j * np.sqrt(2)])
    np.testing.assert_allclose(poles, expected, atol=1e-9)
    assert rep["controller"]["Cv_delays"] == [0.2]
    assert rep["filter"]["omega_h"] == 0.48
    assert rep["pade"]["order"] == 2 and rep["pade"]["system_type"] == 1
    # the Padé Cv1 keeps a pole at 0 (type 1): its denominator has no constant term
    assert rep["pade"]["Cv1"]["den"][-1] == 0.0



def test_design_text_output(thesis_arm: Path, capsys):
    assert main(["design", str(thesis_arm)]) == 0
    text = capsys.readouterr().out
    c0 = "C0(s) = (5.11696 s^3 + 5.35572 s^2 + 8.6 s + 3) / (s^3 - 1.11696 s^2 + 2.64428 s - 0.6)"
    assert c0 in text
    assert "closed-loop poles: -1 ± 1.41421j, -1 (x2)" in text
    assert "reference filter: H(s) = 1/(1 + s/0.48)" in text


def test_design_of_a_modified_arm_meets_its_interpolation_conditions(modified_arm: Path, capsys):
    assert main(["design", str(modified_arm), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["design"]
    num, den = np.array(d["C0"]["num"]), np.array(d["C0"]["den"])
    Td_hat = 0.15

    def F(s: complex) -> complex:
        # F(s) = s·den(C0) + num(C0)(1 - e^(-T̂d s)): Cv has a pole wherever F vanishes
        # (docs/math/internal-model-design.md)
        return s * np.polyval(den, s) + np.polyval(num, s) * (1 - np.exp(-Td_hat * s))

    scale = np.max(np.abs(num))
    for omega in (1.0, 3.0):  # the two rejected sinusoids
        assert abs(F(1j * omega)) < 1e-9 * scale
    h = 1e-4  # type 1: F has a double zero at 0, F'(0) = 0 (central difference)
    assert abs((F(h) - F(-h)) / (2 * h)) < 1e-6 * scale
    assert abs(F(0.7j)) > 1e-3  # and not everywhere
    poles = np.sort_complex([complex(p["re"], p["im"]) for p in d["closed_loop_poles"]])
    expected = np.sort_complex([-1.5, -1.5, -2 + 1j, -2 - 1j, -2.5 + 0.5j, -2.5 - 0.5j])
    np.testing.assert_allclose(poles, expected, atol=1e-9)


# ------------------------------------------------------------------------------ invalid files

#: The line of ``a = 1.0`` in the example (1-based), where the malformed case breaks it.
A_LINE = EXAMPLE_TOML.splitlines().index("a = 1.0") + 1

INVALID = {
    "bad_value": (
        ("zeta = 0.06", "zeta = 1.3"),
        "plant.modes[1].zeta = 1.3: must be in (0, 1)",
    ),
    "unknown_key": (
        ("pade_order = 2 ", "pade_ordre = 2 "),
        "controller.pade_ordre: unknown key; did you mean 'pade_order'?",
    ),
    "malformed": (
        ("\na = 1.0\n", "\na = 1.0 1.0\n"),
        f"not valid TOML: Expected newline or end of document after a statement (at line {A_LINE}, "
        "column 9)",
    ),
    "missing": (
        ("omega0 = 95.0     # rigid-mode natural frequency [rad/s], > 0 (required)\n", ""),
        "plant.omega0: missing (required: a number, must be > 0)",
    ),
    "wrong_type": (
        ("horizon = 20.0 ", 'horizon = "20 s" '),
        'simulation.horizon = "20 s": must be a finite number, must be > 0 (got a string)',
    ),
}


# every command shares the validation: each kind with `design`, one kind with the others
CASES = [(kind, "design") for kind in sorted(INVALID)] + [("bad_value", "analyze")]


@pytest.mark.parametrize(("kind", "command"), CASES)
def test_invalid_files_exit_2_with_the_message_and_write_nothing(tmp_path, kind, command):
    (old, new), message = INVALID[kind]
    assert old in EXAMPLE_TOML
    path = tmp_path / "arm.toml"
    path.write_text(EXAMPLE_TOML.replace(old, new, 1), encoding="utf-8")
    args = [command, "arm.toml"] + (["--out", "results"] if command != "design" else [])
    out = smithpred(*args, cwd=tmp_path)
    assert_user_error(out, f"smithpred {command}: error: arm.toml: 1 problem", message)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm.toml"]
    assert out.stdout == ""


def test_several_errors_are_reported_together(tmp_path, capsys):
    text = EXAMPLE_TOML.replace("K = 20.0          #", "K = 0.0          #", 1)
    text = text.replace("zeta_tilde = 0.22", "zeta_tilde = 0", 1)
    text = text.replace("\n[filter]\n", "\n[filtre]\n", 1)
    (tmp_path / "arm.toml").write_text(text, encoding="utf-8")
    assert main(["design", str(tmp_path / "arm.toml")]) == 2
    assert capsys.readouterr().err == (
        f"smithpred design: error: {tmp_path / 'arm.toml'}: 3 problems\n"
        "  plant.K = 0.0: must be > 0\n"
        "  plant.modes[1].zeta_tilde = 0: must be in (0, 1)\n"
        "  filtre: unknown key; did you mean 'filter'?\n"
    )


def test_a_design_the_library_refuses_is_a_user_error(tmp_path):
    # omega_h = "auto" for design 2.3.2 of thesis 3.1: its T0 has no negative real zero
    text = EXAMPLE_TOML.replace('kind = "constant_sinusoid"', 'kind = "constant_ramp"', 1)
    text = text.replace("a = 1.0\ne = 2.0\nf = 3.0\n", "a = 1.75\ne = 0.75\n", 1)
    text = text.replace("omega_d = 1.5     # the load frequency to reject [rad/s]\n", "", 1)
    text = text.replace("omega_h = 0.48 ", 'omega_h = "auto" ', 1)
    (tmp_path / "arm.toml").write_text(text, encoding="utf-8")
    out = smithpred("simulate", "arm.toml", "--out", "results", cwd=tmp_path)
    assert_user_error(out, "filter.omega_h: T0 of this design (2.3.2) has no negative "
                      "real zero")
    assert not (tmp_path / "results").exists()


def test_missing_file_and_bad_out_are_user_errors(tmp_path, capsys):
    assert main(["design", str(tmp_path / "nothere.toml")]) == 2
    assert "nothere.toml: 1 problem\n  cannot read the file" in capsys.readouterr().err
    (tmp_path / "arm.toml").write_text(EXAMPLE_TOML, encoding="utf-8")
    (tmp_path / "taken").write_text("", encoding="utf-8")
    assert main(["simulate", str(tmp_path / "arm.toml"), "--out", str(tmp_path / "taken")]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err


# ---------------------------------------------------------------------- simulate and analyze

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_arm() -> str:
    """The arm file of the README walkthrough ("Use it on your own arm", step 2)."""
    text = README.read_text(encoding="utf-8")
    start = text.index("<!-- own-arm-example")
    return text[start:].split("```toml\n", 1)[1].split("```", 1)[0]


def loop_gain_reference(rep: dict, plant: dict, omega: np.ndarray) -> np.ndarray:
    """G(jω) of (3.3) from the printed C0 and the plant parameters, written out independently:
    G = (K/K̂) R0 R̂0^-1/(1 + εs)^2 · C0 e^(-Td s)/(s + C0 (1 - e^(-T̂d s)))."""
    s = 1j * omega
    c = rep["controller"]
    num, den = rep["design"]["C0"]["num"], rep["design"]["C0"]["den"]
    c0 = np.polyval(num, s) / np.polyval(den, s)

    def r0(p: dict) -> np.ndarray:
        out = p["omega0"] ** 2 / (s**2 + 2 * p["zeta0"] * p["omega0"] * s + p["omega0"] ** 2)
        for m in p["modes"]:
            wt, zt, w, z = m["omega_tilde"], m["zeta_tilde"], m["omega"], m["zeta"]
            out = out * ((s / wt) ** 2 + 2 * zt * s / wt + 1) / ((s / w) ** 2 + 2 * z * s / w + 1)
        return out

    inverse = 1.0 / (r0(c["R0_hat"]) * (1 + c["eps"] * s) ** 2)
    smith = c0 * np.exp(-plant["Td"] * s) / (s + c0 * (1 - np.exp(-c["Td_hat"] * s)))
    return plant["K"] / c["K_hat"] * r0(plant) * inverse * smith


def test_readme_walkthrough_designs_simulates_and_analyses_the_modified_arm(tmp_path):
    (tmp_path / "myarm.toml").write_text(readme_arm(), encoding="utf-8")

    out = smithpred("design", "myarm.toml", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    poles = np.sort_complex([complex(p["re"], p["im"]) for p in rep["design"]["closed_loop_poles"]])
    np.testing.assert_allclose(poles, np.sort_complex([-0.8, -0.8, -1 + 1j, -1 - 1j, -1 + 2j,
                                                       -1 - 2j]), atol=1e-9)
    assert rep["filter"]["omega_h"] == pytest.approx(-rep["design"]["T0_real_zeros"][0])

    out = smithpred("simulate", "myarm.toml", "--out", "results", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    metrics = json.loads(out.stdout)["runs"]
    for name in ("setpoint", "vibration"):
        assert (tmp_path / "results" / f"{name}.png").stat().st_size > 10_000
        with open(tmp_path / "results" / f"{name}.csv", encoding="utf-8") as f:
            assert f.readline().strip() == "t,r,d,y,u"
    t, r, d, y, u = np.loadtxt(tmp_path / "results" / "setpoint.csv", delimiter=",",
                               skiprows=1).T
    assert t[-1] == pytest.approx(25.0) and np.all(r == 2.0) and np.all(d == 0)
    assert y[-1] == pytest.approx(2.0, abs=2e-3)  # type 1: the step is tracked (true plant)
    assert metrics["setpoint"]["peak_abs_torque"] == pytest.approx(np.max(np.abs(u)))
    t, r, d, y, u = np.loadtxt(tmp_path / "results" / "vibration.csv", delimiter=",",
                               skiprows=1).T
    # load 0.5 sin(3 (t - 1)) from t = 1 s: Cv has poles at ±3j, so y -> 0 (internal model)
    np.testing.assert_allclose(d, np.where(t >= 1, 0.5 * np.sin(3 * (t - 1)), 0), atol=1e-12)
    assert np.max(np.abs(y[t > 22])) < 0.02 * np.max(np.abs(y))

    out = smithpred("analyze", "myarm.toml", "--out", "results", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert summary == json.loads((tmp_path / "results" / "analysis.json").read_text())
    true = {"K": 13.0, "Td": 0.17, "omega0": 60.0, "zeta0": 0.2,
            "modes": rep["controller"]["R0_hat"]["modes"]}
    omega = np.geomspace(0.05, 200, 200_001)
    vm_reference = np.min(np.abs(1 + loop_gain_reference(rep, true, omega)))
    m = summary["margins"]["true"]
    assert m["stable"]
    assert m["vector_margin"] == pytest.approx(vm_reference, abs=1e-5)
    assert summary["margins"]["model"]["vector_margin"] > m["vector_margin"]
    vm = summary["vm_map"]
    assert len(vm["K"]) == 20 and len(vm["Td"]) == 19 and 0 < vm["stable_points"] < 380
    for family, n in (("one_at_a_time", 24), ("monte_carlo", 200)):
        rob = summary["robustness"][family]
        assert rob["members"] == n
        rows = (tmp_path / "results" / f"robustness_{family}.csv").read_text().splitlines()
        assert len(rows) == n + 1
    for name in ("nyquist", "disturbance", "vm_map", "robustness"):
        assert (tmp_path / "results" / f"{name}.png").stat().st_size > 10_000


def test_simulate_and_analyze_the_init_file(tmp_path: Path):
    assert smithpred("init", "arm.toml", cwd=tmp_path).returncode == 0
    out = smithpred("simulate", "arm.toml", "--out", "results", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "run reference_step:\n  2% settling time" in out.stdout
    data = {name: np.loadtxt(tmp_path / "results" / f"{name}.csv", delimiter=",", skiprows=1).T
            for name in ("reference_step", "load_step", "load_sinusoid")}
    t, r, d, y, u = data["reference_step"]
    assert y[-1] == pytest.approx(1.0, abs=1e-3)
    for name in ("load_step", "load_sinusoid"):  # type 1 and poles at ±1.5j (design 2.3.3)
        t, r, d, y, u = data[name]
        tail = t > 17
        assert np.max(np.abs(y[tail])) < 1e-3 * np.max(np.abs(y))
        # at steady state the torque cancels the load at the plant input: u = -d
        assert np.max(np.abs(u[tail] + d[tail])) < 1e-3

    out = smithpred("analyze", "arm.toml", "--out", "results", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    # thesis 3.3: "For the systems designed, VM is equal to 0.60"
    assert round(summary["margins"]["true"]["vector_margin"], 2) == 0.60
    # thesis Fig. 3.10: every ±20% member satisfies (3.6) (and is stable)
    for family, n in (("one_at_a_time", 16), ("corners", 256)):
        rob = summary["robustness"][family]
        assert (rob["members"], rob["stable"], rob["small_gain"]) == (n, n, n)
    # the thesis's nominal point (K = 20, Td = 0.2) lies inside the stable region of Fig. 3.7
    vm = summary["vm_map"]
    i = int(np.argmin(np.abs(np.array(vm["K"]) - 20)))
    j = vm["Td"].index(0.2)
    assert vm["vm"][i][j] is not None and vm["vm"][i][j] > 0.5
    assert "VM map" in out.stderr and "[##############################] 20/20" in out.stderr


def test_modelling_warnings_are_printed_and_the_file_is_used(tmp_path, capsys):
    # omega_tilde above omega breaks 0 < omega0 < omega_tilde < omega of (2.2): a warning only
    text = EXAMPLE_TOML.replace("omega_tilde = 115.0", "omega_tilde = 130.0", 1)
    (tmp_path / "arm.toml").write_text(text, encoding="utf-8")
    assert main(["design", str(tmp_path / "arm.toml")]) == 0
    out = capsys.readouterr()
    assert out.err.startswith("smithpred design: warning: mode 1: the modelling assumption "
                              "0 < omega0 < omega_tilde1 < omega1 of (2.2) does not hold")
    assert "C0(s) = (5.11696 s^3" in out.out


def test_simulate_without_runs_is_a_user_error(tmp_path, capsys):
    text = EXAMPLE_TOML.split("\n[[simulation.runs]]\n", 1)[0] + "\n"
    (tmp_path / "arm.toml").write_text(text, encoding="utf-8")
    assert main(["simulate", str(tmp_path / "arm.toml"), "--out", str(tmp_path / "out")]) == 2
    assert "has no [[simulation.runs]]" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
