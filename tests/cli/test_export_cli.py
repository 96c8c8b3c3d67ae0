"""``smithpred export``: files, verification.json, refusals (in-process)."""

import json

import pytest

from smithpred.cli import main


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "arm.toml"
    assert main(["init", str(path)]) == 0
    return path


def test_export_writes_verified_c_files(arm, tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["export", str(arm), "--Ts", "0.002", "--out", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    data = json.loads((out / "verification.json").read_text())
    assert printed == data
    assert data["stable"] and data["spectral_radius"] < 1 and data["window"]["N"] == 100
    vm_s, vm_c = (data["margins"][k]["vector_margin"] for k in ("sampled", "continuous"))
    assert abs(vm_s / vm_c - 1) < 0.02
    rej = {r["frequency"]: r["sampled_gain"] for r in data["rejection"]}
    assert rej[1.5] < 1e-9  # the sinusoid of the arm file's design is rejected exactly
    assert data["step_deviation"]["max_abs"] < 1e-3
    assert not data["aliasing"]["warning"]
    for name in ("smithpred_controller.h", "smithpred_controller.c",
                 "smithpred_controller_test.c", "smithpred_controller_vectors.csv"):
        assert (out / name).is_file()


def test_export_refuses_bad_sample_times(arm, tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["export", str(arm), "--Ts", "0.2", "--out", str(out)]) == 2
    assert "Ts" in capsys.readouterr().err and not out.exists()
    assert main(["export", str(arm), "--Ts", "0.02", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "unstable" in err and "spectral radius" in err and not out.exists()


def test_export_warns_about_aliasing(arm, tmp_path, capsys):
    assert main(["export", str(arm), "--Ts", "0.005", "--out", str(tmp_path / "c"),
                 "--precision", "float"]) == 0
    captured = capsys.readouterr()
    assert "aliases" in captured.err and "sampled controller at Ts = 0.005 s (float)" in \
        captured.out
