"""export_c: the generated C compiles cleanly and reproduces the Python reference."""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest

import smithpred as sp
from smithpred.errors import InvalidParameterError

CC = shutil.which("cc") or shutil.which("gcc")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"]
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def _build(export, tmp_path, name="t"):
    exe = tmp_path / name
    subprocess.run([CC, *FLAGS, "-o", str(exe), *map(str, export.sources), "-lm"], check=True,
                   capture_output=True, text=True)
    return exe


def _run(exe, *args):
    out = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=120)
    values = dict(re.findall(r"(\w+)=([-+0-9.eEinfa]+)", out.stdout))
    return out.returncode, {k: float(v) for k, v in values.items()}


@pytest.fixture(scope="module")
def double_build(dc_1ms, tmp_path_factory):
    out = tmp_path_factory.mktemp("c_double")
    ex = dc_1ms.export_c(out)
    return ex, _build(ex, out)


def test_double_matches_the_python_reference_over_1e5_steps(double_build, dc_1ms):
    ex, exe = double_build
    assert ex.header.read_text().count("malloc") == 0
    assert "#include <" not in ex.source.read_text()  # the controller needs no library at all
    rows = np.loadtxt(ex.vectors, delimiter=",", skiprows=1)
    assert rows.shape == (100_000, 5)
    for mode in ("vectors", "loop"):
        code, m = _run(exe, mode, str(ex.vectors))
        assert code == 0 and m["steps"] == 100_000
        assert m["max_abs_error"] <= 1e-12 * m["max_abs_u"]
    coeffs = json.loads((ex.header.parent / "coefficients.json").read_text())
    assert coeffs["window"]["N"] == dc_1ms.N


def test_1e7_closed_loop_steps_stay_bounded_without_drift(double_build):
    _, exe = double_build
    code, m = _run(exe, "closed", "10000000")
    assert code == 0 and m["steps"] == 1e7
    # the output equals the long-double recomputation fed the same measurements, and the
    # difference does not grow (first and last 10^6 steps)
    assert m["err_last"] <= 1e-12 * m["max_abs_u"]
    assert m["err_last"] <= 10 * m["err_first"] + 1e-15
    assert m["window_sum_error"] <= 1e-12
    assert 0 < m["state_max"] < 1e4
    assert abs(m["y_mean_last"] - 1.0) < 1e-4  # regulated to r = 1 despite the 0.3 load bias


def test_float_code_within_1e5_and_without_drift(dc_1ms, tmp_path):
    ex = dc_1ms.export_c(tmp_path, name="ctl_f", precision="float", n_vectors=30_000)
    assert "typedef float ctl_f_real;" in ex.header.read_text()
    assert ex.tolerance == (1e-5, 1e-5) == sp.digital.export.TOLERANCES["float"]
    exe = _build(ex, tmp_path)
    code, m = _run(exe, "vectors", str(ex.vectors))
    # plain float code errs by 2.6e-5 here; double-float where float fails: 3.7e-7
    assert code == 0 and m["max_abs_error"] <= 1e-6 * m["max_abs_u"]
    code, m = _run(exe, "loop", str(ex.vectors))
    assert code == 0 and m["max_abs_error"] <= 1e-5 * m["max_abs_u"]
    code, m = _run(exe, "closed", "2000000")
    assert code == 0 and 0 < m["state_max"] < 1e4 and abs(m["y_mean_last"] - 1.0) < 1e-4
    # against the long-double twin fed the same float measurements: small and not growing
    # (float coefficients and increments upstream of the internal model made it grow linearly,
    # 2e-6 -> 2e-5 between 10^6 and 10^7 steps)
    assert m["err_last"] <= 1e-6 * m["max_abs_u"]
    assert m["err_last"] <= 2 * m["err_first"]
    assert m["window_sum_error"] <= 1e-9
    code, m = _run(exe, "closed", "2000000", "0")  # no noise: no rounding to average out
    assert code == 0 and m["err_last"] <= 1e-6 * m["max_abs_u"]
    assert m["err_last"] <= 2 * m["err_first"]


def test_float_fractional_window_without_h(thesis, tmp_path):
    dc = sp.discretise(thesis["cv"], 0.003, computation_delay=1)  # f = 2/3, no H
    ex = dc.export_c(tmp_path, name="frac_f", precision="float", n_vectors=3000)
    exe = _build(ex, tmp_path)
    for mode in ("vectors", "loop"):
        code, m = _run(exe, mode, str(ex.vectors))
        assert code == 0 and m["max_abs_error"] <= 1e-6 * m["max_abs_u"]


def test_fractional_window_with_computation_delay_is_bit_identical(thesis, tmp_path):
    dc = sp.discretise(thesis["cv"], 0.003, computation_delay=1)
    ex = dc.export_c(tmp_path, name="frac", n_vectors=3000)
    code, m = _run(_build(ex, tmp_path), "vectors", str(ex.vectors))
    assert code == 0 and m["max_abs_error"] <= 1e-12 * m["max_abs_u"]


def test_bad_export_options(dc_1ms, thesis, tmp_path):
    with pytest.raises(InvalidParameterError, match="precision"):
        dc_1ms.export_c(tmp_path, precision="half")
    with pytest.raises(InvalidParameterError, match="name"):
        dc_1ms.export_c(tmp_path, name="my-controller")
    unstable = sp.discretise(thesis["cv"], 0.001, method="zoh")  # see test_sampled
    with pytest.raises(InvalidParameterError, match="Ts.*unstable"):
        unstable.export_c(tmp_path / "c", plant=thesis["arm"])
    assert not any(tmp_path.iterdir())
