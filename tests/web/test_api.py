"""The designer's JSON API without a browser (FastAPI's TestClient): the same JSON as the CLI for
the same file, the CLI's path-named messages as HTTP 422, bounded requests."""

import copy
import json
import socket
import subprocess
import sys
import time
import tomllib
import urllib.request
from concurrent.futures import ThreadPoolExecutor

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("httpx2")

from fastapi.testclient import TestClient  # noqa: E402

from smithpred.cli import main  # noqa: E402
from smithpred.config import arm_toml  # noqa: E402
from smithpred.web.app import MAX_BODY_BYTES  # noqa: E402

JSON = {"Content-Type": "application/json"}


@pytest.fixture(scope="module")
def client(app):
    return TestClient(app)


@pytest.fixture
def small_document(example_document):
    """The example arm with a 3 x 3 VM map and one family (a quick ``analyze``)."""
    doc = copy.deepcopy(example_document)
    doc["analysis"]["vm_map"] = {"K": {"min": 10.0, "max": 30.0, "points": 3},
                                 "Td": {"min": 0.1, "max": 0.3, "points": 3}}
    doc["analysis"]["robustness"]["families"] = ["one_at_a_time"]
    doc["analysis"]["frequencies"]["points"] = 200
    return doc


def _cli_json(tmp_path, monkeypatch, capsys, doc, *command, code=0):
    """``smithpred COMMAND arm.toml ... --json`` on the file the API writes for ``doc``."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "arm.toml").write_text(arm_toml(doc), encoding="utf-8")
    capsys.readouterr()
    assert main([command[0], "arm.toml", *command[1:], "--json"]) == code
    return json.loads(capsys.readouterr().out)


def test_health(client):
    body = client.get("/api/health").json()
    assert body["status"] == "ok" and body["version"]


def test_start_document_is_the_given_arm(client, start_document):
    assert client.get("/api/arm").json() == {"arm": start_document}


def test_design_answer_is_the_cli_json(client, small_document, tmp_path, monkeypatch, capsys):
    small_document["design"]["a"] = 1.3
    api = client.post("/api/design", json={"arm": small_document})
    assert api.status_code == 200
    assert api.json() == _cli_json(tmp_path, monkeypatch, capsys, small_document, "design")
    assert api.json()["design"]["parameters"]["a"] == 1.3


def test_simulate_answer_is_the_cli_json(client, small_document, tmp_path, monkeypatch, capsys):
    small_document["simulation"]["horizon"] = 5.0
    api = client.post("/api/simulate", json={"arm": small_document}).json()
    cli = _cli_json(tmp_path, monkeypatch, capsys, small_document, "simulate", "--out", "out")
    assert cli.pop("out") == "out"
    assert api == cli
    assert set(api["runs"]) == {"reference_step", "load_step", "load_sinusoid"}


def test_analyze_answer_is_the_cli_json(client, small_document, tmp_path, monkeypatch, capsys):
    small_document["plant"]["true"]["K"] = 24.0  # true plant != model: both loops reported
    api = client.post("/api/analyze", json={"arm": small_document}).json()
    cli = _cli_json(tmp_path, monkeypatch, capsys, small_document, "analyze", "--out", "out")
    assert api == cli
    assert set(api["margins"]) == {"true", "model"} and api["vm_map"]["points"] == 9


def test_unstable_loop_and_time_family_answer_as_the_cli(client, small_document, tmp_path,
                                                          monkeypatch, capsys):
    small_document["plant"]["true"]["Td"] = 0.6  # three times the delay designed for
    small_document["analysis"]["robustness"]["families"] = []
    del small_document["analysis"]["vm_map"]
    small_document["simulation"]["horizon"] = 2.0
    small_document["analysis"]["time_family"] = {"family": "one_at_a_time"}
    api = client.post("/api/analyze", json={"arm": small_document}).json()
    cli = _cli_json(tmp_path, monkeypatch, capsys, small_document, "analyze", "--out", "out",
                    code=3)
    assert api == cli
    assert set(api["unstable"]) == {"true"}
    assert api["unstable"]["true"].startswith("closed loop UNSTABLE (exact verdict): rightmost")
    assert not api["margins"]["true"]["stable"] and not api["margins"]["true"]["meaningful"]
    assert api["margins"]["model"]["meaningful"]
    tf = api["time_family"]
    assert tf["family"] == "one_at_a_time" and tf["members"] == 16  # 8 parameters, 2 extremes
    sim = client.post("/api/simulate", json={"arm": small_document}).json()
    assert sim["stable"] is False


def test_design_answer_has_the_pade_consistent_design(client, small_document):
    rep = client.post("/api/design", json={"arm": small_document}).json()
    pc = rep["pade_consistent"]
    assert pc["order"] == rep["pade"]["order"] == small_document["controller"]["pade_order"]
    assert pc["interpolation_residual_max_relative"] < 1e-8
    # Padé(2) in the predictor moves the pole at j omega_d into the right half-plane (what
    # `smithpred design` warns of); the re-solved design keeps it on the axis
    assert [p["half_plane"] for p in rep["pade"]["sinusoid_poles"]] == ["right half-plane"]
    assert [p["half_plane"] for p in pc["pade"]["sinusoid_poles"]] == ["on the axis"]


def test_margins_are_analyze_without_the_sweeps(client, small_document):
    full = client.post("/api/analyze", json={"arm": small_document}).json()
    quick = client.post("/api/margins", json={"arm": small_document}).json()
    assert quick["margins"] == full["margins"] and quick["robustness"] == {}
    assert "vm_map" not in quick


def test_live_data_matches_the_simulation(client, small_document):
    live = client.post("/api/live", json={"arm": small_document}).json()
    sp = live["responses"]["setpoint"]
    assert sp["t"][0] == 0.0 and sp["t"][-1] == pytest.approx(20.0)
    assert abs(sp["y"][-1] - 1.0) < 1e-3  # type 1: the velocity settles at the reference
    assert abs(live["responses"]["load"]["u"][-1] + 1.0) < 1e-3  # torque cancels the unit load
    assert len(live["nyquist"]["re"]) == len(live["omega"]) == 200


def test_live_frequency_data_is_the_loop_gain_and_disturbance_transfer(client, small_document):
    """G(jω) and |T_yd(jω)| of ``/api/live`` (pointwise from P and Cv) against the state-space
    systems of :func:`smithpred.loop_gain` and :func:`smithpred.disturbance_magnitude`."""
    import numpy as np

    import smithpred as sp
    from smithpred.config import build, parse_document

    small_document["plant"]["true"]["K"] = 24.0
    live = client.post("/api/live", json={"arm": small_document}).json()
    setup = build(parse_document(small_document))
    w = np.array(live["omega"])
    g = sp.loop_gain(setup.true_plant, setup.controller).frequency_response(w)
    tyd = sp.disturbance_magnitude(setup.true_plant, setup.controller, w)
    got = np.array(live["nyquist"]["re"]) + 1j * np.array(live["nyquist"]["im"])
    np.testing.assert_allclose(got, g, rtol=1e-9, atol=0)
    np.testing.assert_allclose(live["disturbance"], tyd, rtol=1e-9, atol=0)
    loop = sp.velocity_loop(setup.true_plant, setup.controller, H=setup.H)
    t = np.array(live["responses"]["load"]["t"])
    ref = sp.step_response(loop, t, input="d")
    np.testing.assert_allclose(live["responses"]["load"]["y"], ref.output("y"), atol=1e-6)


def test_export_answer_and_zip_are_the_cli_export(client, small_document, tmp_path,
                                                  monkeypatch, capsys):
    import io
    import tempfile
    import zipfile

    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    body = {"arm": small_document, "Ts": 0.01, "precision": "float"}
    api = client.post("/api/export", json=body)
    assert api.status_code == 200
    cli = _cli_json(tmp_path, monkeypatch, capsys, small_document, "export", "--Ts", "0.01",
                    "--precision", "float", "--out", "c")
    assert api.json() == cli
    assert cli["stable"] and cli["margins"]["sampled"]["vector_margin"] > 0.5
    r = client.post("/api/export.zip", json=body)
    assert r.status_code == 200 and r.headers["content-type"] == "application/zip"
    assert 'filename="smithpred_controller.zip"' in r.headers["content-disposition"]
    archive = zipfile.ZipFile(io.BytesIO(r.content))
    assert sorted(archive.namelist()) == sorted([*cli["files"], "verification.json"])
    assert json.loads(archive.read("verification.json")) == cli
    for name in cli["files"]:
        assert archive.read(name) == (tmp_path / "c" / name).read_bytes(), name
    assert list(scratch.iterdir()) == []  # the server's temporary directory is gone


@pytest.mark.parametrize(("options", "text"), [
    ({}, "Ts: required: the sample time (s)"),
    ({"Ts": "abc"}, "Ts = abc: must be a real number, not a string"),
    ({"Ts": -0.01}, "Ts = -0.01: must be finite and > 0"),
    ({"Ts": 0.5}, "Ts = 0.5: must be below the predictor delay T̂d = 0.2 s"),
    ({"Ts": 0.01, "precision": "quad"}, "precision = quad: must be one of ['double', 'float']"),
    ({"Ts": 0.01, "N": 3}, 'the body must be {"arm": <arm document>, "Ts": ..., "precision"'),
])
def test_export_refusals_are_422_naming_the_option(client, example_document, options, text):
    r = client.post("/api/export", json={"arm": example_document, **options})
    assert r.status_code == 422
    assert any(i["text"].startswith(text) for i in r.json()["issues"]), r.json()


def _quick_tune(doc, **tune):
    doc["tune"] = {"objective": "load_step_iae", "maxiter": 1, "popsize": 3,
                   "constraints": {"vector_margin": 0.5}} | tune
    return doc


def test_tune_answer_is_the_cli_json(client, small_document, tmp_path, monkeypatch, capsys):
    doc = _quick_tune(small_document)
    lines = [json.loads(line) for line in
             client.post("/api/tune/stream", json={"arm": doc}).text.splitlines()]
    progress = [line for line in lines if "progress" in line]
    assert progress and all(0 < p["done"] <= p["total"] for p in progress)
    api = lines[-1]["result"]
    cli = _cli_json(tmp_path, monkeypatch, capsys, doc, "tune", "--out", "out")
    assert api.pop("time_s") > 0 and cli.pop("time_s") > 0  # the only difference: run time
    assert api == cli
    assert api["kind"] == "constant_sinusoid" and set(api["parameters"]) >= {"a", "e", "f"}
    tuned = tomllib.loads((tmp_path / "out" / "tuned.toml").read_text())
    assert tuned["design"] == {"kind": "constant_sinusoid"} | {
        k: api["parameters"][k] for k in ("a", "e", "f", "omega_d")}


def test_tune_budget_is_bounded(client, small_document):
    doc = _quick_tune(small_document, maxiter=30, family="corners")
    r = client.post("/api/tune/stream", json={"arm": doc})
    assert r.status_code == 422
    assert [i["path"] for i in r.json()["issues"]] == ["tune.maxiter", "tune.family"]
    assert r.json()["issues"][0]["text"].startswith("tune.maxiter = 30: must be <= 4 in the")
    del doc["tune"]
    r = client.post("/api/tune/stream", json={"arm": doc})
    assert r.status_code == 422
    assert r.json()["issues"][0]["text"] == "tune: missing: the [tune] table to run"


def _frequency_csv():
    """A measured frequency response of the thesis arm (1 % complex noise) as CSV text."""
    import numpy as np

    import smithpred as sp

    w = np.linspace(5.0, 250.0, 60)
    P = sp.FlexibleArm.thesis().transfer_function().frequency_response(w)
    noise = np.random.default_rng(3).standard_normal((2, w.size))
    H = P + 0.01 * np.abs(P) / np.sqrt(2) * (noise[0] + 1j * noise[1])
    return "omega,re,im\n" + "".join(f"{a},{b.real},{b.imag}\n"
                                      for a, b in zip(w.tolist(), H.tolist(), strict=True))


def test_identify_answer_is_the_cli_json(client, tmp_path, capsys):
    text = _frequency_csv()
    api = client.post("/api/identify", json={"csv": text, "name": "frf.csv",
                                             "frequency_response": True, "n_modes": 1})
    assert api.status_code == 200
    (tmp_path / "frf.csv").write_text(text)
    capsys.readouterr()
    assert main(["identify", str(tmp_path / "frf.csv"), "--frequency-response", "--out",
                 str(tmp_path / "arm.toml"), "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert set(cli.pop("files")) == {"arm", "figure"} and api.json().pop("files") == {}
    assert api.json() | {"files": {}} == cli | {"files": {}}
    assert cli["quality"] == "good"
    assert cli["parameters"]["Td"]["value"] == pytest.approx(0.2, rel=0.01)


@pytest.mark.parametrize(("body", "text"), [
    ({"csv": "a,b,c\n1,2,3\n"}, "data: data.csv header = 'a,b,c': must name the columns t,u,y"),
    ({"csv": "t,u,y\n0,1,2\n0.1,x,3\n", "name": "run.csv"},
     "data: run.csv row 3, column 'u' = 'x': must be a number"),
    ({"csv": "t,u,y\n0,1,2\n", "n_modes": "two"}, "n_modes = two: must be an integer"),
    ({"csv": 3}, 'the body must be {"csv": <CSV text>, "name": ...'),
])
def test_identify_refusals_are_422(client, body, text):
    r = client.post("/api/identify", json=body)
    assert r.status_code == 422
    assert [i["text"] for i in r.json()["issues"]][0].startswith(text), r.json()


def test_identify_upload_size_is_limited(client):
    from smithpred.web.app import MAX_UPLOAD_BYTES

    r = client.post("/api/identify", content=b"x" * (MAX_UPLOAD_BYTES + 1), headers=JSON)
    assert r.status_code == 413


def test_stream_reports_progress_then_the_analyze_answer(client, small_document):
    lines = [json.loads(line) for line in
             client.post("/api/analyze/stream", json={"arm": small_document}).text.splitlines()]
    progress = [line for line in lines if "progress" in line]
    assert {p["progress"] for p in progress} == {"VM map", "one_at_a_time"}
    assert all(0 < p["done"] <= p["total"] for p in progress)
    full = client.post("/api/analyze", json={"arm": small_document}).json()
    assert lines[-1] == {"result": full}


def test_arm_toml_download_is_the_document(client, small_document):
    r = client.post("/api/arm.toml", json={"arm": small_document})
    assert r.status_code == 200 and "attachment" in r.headers["content-disposition"]
    assert tomllib.loads(r.text) == small_document


@pytest.mark.parametrize("endpoint", ["design", "simulate", "analyze", "live", "arm.toml"])
def test_bad_value_is_422_with_the_cli_message(client, example_document, endpoint):
    doc = copy.deepcopy(example_document)
    doc["plant"]["modes"].append({"omega_tilde": 150.0, "zeta_tilde": 0.2, "omega": 160.0,
                                  "zeta": 1.3})
    r = client.post(f"/api/{endpoint}", json={"arm": doc})
    assert r.status_code == 422
    assert [i["text"] for i in r.json()["issues"]] == [
        "plant.modes[2].zeta = 1.3: must be in (0, 1)"]


@pytest.mark.parametrize(("body", "text"), [
    (b"not json", "the body is not valid JSON"),
    (b"[" * 100_000, "the body is not valid JSON"),
    (b'{"arm": {}, "extra": 1}', 'the body must be {"arm": <arm document>}'),
    (b'{"arm": [1]}', "an arm document must be a table"),
    (b'{"arm": {"plant": {"K": null}}}', "plant.K: null is not a value TOML can hold"),
    (b'{"arm": {"plant": {"K": "abc"}}}', 'plant.K = "abc": must be a finite number'),
])
def test_malformed_bodies_are_422_never_500(client, body, text):
    r = client.post("/api/design", content=body, headers=JSON)
    assert r.status_code == 422
    assert any(text in i["text"] for i in r.json()["issues"])


def test_work_is_bounded_as_in_the_cli(client, example_document):
    doc = copy.deepcopy(example_document)
    doc["simulation"]["horizon"] = 1e6
    r = client.post("/api/live", json={"arm": doc})
    assert r.status_code == 422
    assert r.json()["issues"][0]["path"] == "simulation.dt"


def test_sweeps_past_the_limits_are_refused_before_they_start(client, example_document):
    doc = copy.deepcopy(example_document)
    doc["analysis"]["vm_map"]["K"]["points"] = 10_000
    doc["analysis"]["vm_map"]["Td"]["points"] = 10_000
    r = client.post("/api/analyze", json={"arm": doc})
    assert r.status_code == 422
    (issue,) = r.json()["issues"]
    assert issue["text"] == ("analysis.vm_map: would need about 1e+08 map points, above the "
                             "limit of 1e+07 map points (smithpred.Limits); use fewer K or Td "
                             "values; or raise Limits.max_grid_points")
    doc = copy.deepcopy(example_document)
    del doc["analysis"]["vm_map"]
    doc["plant"]["modes"] *= 5  # 24 uncertain parameters: 2^24 corners
    r = client.post("/api/analyze/stream", json={"arm": doc})
    (issue,) = json.loads(r.text.splitlines()[-1])["issues"]
    assert issue["path"] == "analysis.robustness.families (corners)"
    assert "would need about 1.68e+07 plants, above the limit of 1e+06 plants" in issue["text"]


def test_request_size_is_limited(client):
    r = client.post("/api/design", content=b" " * (MAX_BODY_BYTES + 1), headers=JSON)
    assert r.status_code == 413


def test_only_json_bodies_are_read(client, example_document):
    body = json.dumps({"arm": example_document})
    r = client.post("/api/design", content=body, headers={"Content-Type": "text/plain"})
    assert r.status_code == 415


def test_loopback_server_answers_only_loopback_host_names(start_document):
    from smithpred.web.app import create_app

    local = TestClient(create_app(start_document, allowed_hosts=["127.0.0.1", "localhost"]))
    assert local.get("http://127.0.0.1/api/health").status_code == 200
    assert local.get("http://evil.example/api/health").status_code == 400


def test_only_the_fixed_assets_are_served(client):
    assert client.get("/static/plotly.min.js").status_code == 200
    assert client.get("/static/app.js").status_code == 200
    assert client.get("/static/ondemand.js").status_code == 200
    for path in ("/static/app.py", "/static/..%2fapp.py", "/static/index.html"):
        assert client.get(path).status_code == 404
    assert "<script src=\"/static/plotly.min.js\">" in client.get("/").text


def test_fifty_concurrent_requests_all_succeed(server, example_document):
    body = json.dumps({"arm": example_document}).encode()

    def ask(i):
        kind = ("design", "arm.toml")[i % 2]
        req = urllib.request.Request(f"{server}/api/{kind}", data=body,
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=120) as r:
            return r.status, len(r.read())

    with ThreadPoolExecutor(50) as pool:
        answers = list(pool.map(ask, range(50)))
    assert [status for status, _ in answers] == [200] * 50
    assert all(size > 0 for _, size in answers)


def test_serve_command_serves_the_given_file(tmp_path, start_document):
    """``smithpred serve FILE --no-browser`` on a free port answers with that file's arm."""
    path = tmp_path / "my_arm.toml"
    path.write_text(arm_toml(start_document), encoding="utf-8")
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "smithpred", "serve", str(path), "--port",
                             str(port), "--no-browser"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/arm", timeout=5) as r:
                    assert json.load(r) == {"arm": start_document}
                break
            except OSError:
                assert proc.poll() is None, proc.stderr.read()
                assert time.monotonic() < deadline, "smithpred serve did not start"
                time.sleep(0.2)
    finally:
        proc.terminate()
        out, _ = proc.communicate(timeout=30)
    assert f"smithpred designer at http://127.0.0.1:{port}/" in out


def test_serve_refuses_a_busy_port_and_a_bad_file(tmp_path, capsys):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["serve", "--port", str(port), "--no-browser"]) == 2
    assert "cannot listen on 127.0.0.1" in capsys.readouterr().err
    bad = tmp_path / "arm.toml"
    bad.write_text("[plant]\nK = -1\n", encoding="utf-8")
    assert main(["serve", str(bad), "--no-browser"]) == 2
    assert "plant.K = -1: must be > 0" in capsys.readouterr().err
    assert main(["serve", "--host", "0.0.0.0", "--port", "70000", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert "warning: listening on 0.0.0.0" in err and "--port 70000: must be in 1..65535" in err
