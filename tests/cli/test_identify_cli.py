"""``smithpred identify``: CSV of measurements -> arm file that design and analyze accept."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import smithpred as sp
from smithpred.cli import main
from smithpred.config.parse import load_config

ARM = sp.FlexibleArm.thesis()


@pytest.fixture(scope="module")
def frequency_csv(tmp_path_factory) -> Path:
    """A measured frequency response of the thesis arm (1 % complex noise), with its std."""
    w = np.linspace(5.0, 250.0, 100)
    rng = np.random.default_rng(3)
    P = ARM.transfer_function().frequency_response(w)
    std = 0.01 * np.abs(P)
    H = P + std / np.sqrt(2) * (rng.standard_normal(w.size) + 1j * rng.standard_normal(w.size))
    path = tmp_path_factory.mktemp("data") / "frf.csv"
    np.savetxt(path, np.c_[w, H.real, H.imag, std], delimiter=",", header="omega,re,im,std",
               comments="")
    return path


def test_frequency_csv_to_arm_file_that_design_and_analyze_accept(frequency_csv, tmp_path,
                                                                  capsys):
    out = tmp_path / "id" / "arm.toml"
    assert main(["identify", str(frequency_csv), "--frequency-response", "--n-modes", "1",
                 "--out", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["quality"] == "good"
    assert (tmp_path / "id" / "fit.png").stat().st_size > 10_000
    cfg = load_config(out)
    for name, value in ARM.parameters().items():
        p = rep["parameters"][name]
        assert p["ci"][0] <= value <= p["ci"][1], name              # 1 % noise: truth inside
        assert cfg.uncertainty.relative[name] == pytest.approx(p["relative_uncertainty"])
        assert cfg.uncertainty.relative[name] == pytest.approx(
            (p["ci"][1] - p["ci"][0]) / 2 / p["value"], rel=1e-12)
    assert cfg.plant.K == pytest.approx(rep["parameters"]["K"]["value"], rel=1e-15)
    assert main(["design", str(out), "--json"]) == 0
    design = json.loads(capsys.readouterr().out)
    assert design["design"]["Td_hat"] == pytest.approx(ARM.Td, rel=0.01)
    assert main(["analyze", str(out), "--out", str(tmp_path / "res"), "--json"]) == 0
    result = json.loads((tmp_path / "res" / "analysis.json").read_text())
    assert result["margins"]["true"]["stable"] is True


def test_time_csv_to_arm_file(tmp_path, capsys):
    ms = sp.multisine(5.0, 250.0, 10.0, 0.002)
    y = np.asarray(sp.simulate(ARM.transfer_function(), ms.t, ms.u).y)
    y = y + 0.01 * np.random.default_rng(0).standard_normal(y.size) + 1.0
    data = tmp_path / "run.csv"
    np.savetxt(data, np.c_[ms.t, ms.u, y], delimiter=",", header="t,u,y", comments="")
    out = tmp_path / "arm.toml"
    assert main(["identify", str(data), "--out", str(out), "--periods", str(ms.periods)]) == 0
    text = capsys.readouterr().out
    assert "quality good" in text and "omega1" in text
    cfg = load_config(out)
    assert cfg.plant.Td == pytest.approx(ARM.Td, rel=0.01)
    assert cfg.plant.modes[0].omega == pytest.approx(125.0, rel=0.01)
    assert (tmp_path / "fit.png").exists()
    # an existing arm file is not overwritten without --force
    assert main(["identify", str(data), "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err


@pytest.mark.parametrize(("content", "message"), [
    ("a,b,c\n1,2,3\n", "must name the columns t,u,y"),
    ("t,u,y\n0,1,2\n0.1,x,3\n", "row 3, column 'u'"),
    ("t,u,y\n0,1\n", "column 'y'"),
    ("", "is empty"),
    ("t,u,y\n0,0,0\n0.1,1,0\n0.3,0,1\n0.4,1,0\n", "uniformly"),
])
def test_bad_csv_exits_2_with_a_clear_message_and_writes_nothing(tmp_path, capsys, content,
                                                                 message):
    data = tmp_path / "bad.csv"
    data.write_text(content)
    out = tmp_path / "arm.toml"
    assert main(["identify", str(data), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("smithpred identify: error:") and message in err
    assert not out.exists() and not (tmp_path / "fit.png").exists()
