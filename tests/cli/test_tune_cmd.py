"""``smithpred tune``: the [tune] table, the files it writes, and that tuned.toml is an arm file
``design``, ``simulate`` and ``analyze`` accept unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import smithpred as sp
from smithpred.cli import main
from smithpred.config import EXAMPLE_TOML, ConfigError, parse_config

TUNE = """
[tune]
objective = "load_step_iae"
family = "one_at_a_time"
maxiter = 0
popsize = 2
[tune.bounds]
a = [0.8, 2.0]
e = [0.5, 3.0]
f = [1.0, 5.0]
[tune.constraints]
vector_margin = 0.599
robust = true
"""


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("tune")
    arm = root / "arm.toml"
    arm.write_text(EXAMPLE_TOML + TUNE)
    assert main(["tune", str(arm), "--out", str(root / "out"), "--json"]) == 0
    return root / "out"


def test_writes_its_files_and_verified_constraints(tuned: Path):
    for name in ("tuned.toml", "tune.json", "pareto.png", "comparison.png"):
        assert (tuned / name).stat().st_size > 0
    rep = json.loads((tuned / "tune.json").read_text())
    assert all(c["met"] for c in rep["constraints"])
    p = rep["parameters"]
    assert 0.8 <= p["a"] <= 2.0 and p["omega_d"] == 1.5
    # independent re-check of the written design
    cfg = parse_config((tuned / "tuned.toml").read_text())
    assert cfg.design.a == p["a"] and cfg.design.e == p["e"] and cfg.design.f == p["f"]
    arm = sp.FlexibleArm.thesis()
    d = sp.design.constant_sinusoid_rejection(cfg.design.a, cfg.design.e, cfg.design.f, 1.5, 0.2)
    m = sp.margins(sp.loop_gain(arm, sp.SmithPredictor(d, 20.0, modes_hat=arm)))
    assert m.stable and m.vector_margin >= 0.599
    assert m.vector_margin == pytest.approx(rep["margins"]["vector_margin"], rel=1e-12)


def test_tuned_file_runs_design_simulate_analyze(tuned: Path, tmp_path: Path):
    f = str(tuned / "tuned.toml")
    assert main(["design", f]) == 0
    assert main(["simulate", f, "--out", str(tmp_path / "sim")]) == 0
    assert main(["analyze", f, "--out", str(tmp_path / "an"), "--json"]) == 0
    # the rest of the file is kept: comments of later sections and the [tune] table
    text = (tuned / "tuned.toml").read_text()
    assert "# The Smith predictor (thesis (2.3)):" in text and "[tune]" in text


@pytest.mark.parametrize("change, path", [
    ('a = [0.8, 2.0]', "tune.bounds.a"),
    ('robust = true', "tune.constraints.robust"),
    ('vector_margin = 0.599', "tune.constraints.phase_margin"),
    ('objective = "load_step_iae"', "tune.objective"),
])
def test_bad_tune_tables_name_the_toml_path(change, path):
    bad = {"a = [0.8, 2.0]": "a = [2.0, 0.8]", "robust = true": 'robust = "yes"',
           "vector_margin = 0.599": "phase_margin = 40.0",
           'objective = "load_step_iae"': 'objective = "fastest"'}[change]
    with pytest.raises(ConfigError, match=path.replace(".", r"\.")):
        parse_config(EXAMPLE_TOML + TUNE.replace(change, bad))


def test_missing_tune_table_is_a_user_error(tmp_path: Path, capsys):
    arm = tmp_path / "arm.toml"
    arm.write_text(EXAMPLE_TOML)
    assert main(["tune", str(arm), "--out", str(tmp_path / "out")]) == 2
    assert "tune" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
