"""The designer in a real browser (Debian's Chromium through Playwright): the page loads
cleanly, its margins are the CLI's for the downloaded file, invalid values are shown where they
were typed, the download and the URL carry the session, the sweeps run on demand."""

import json
import tomllib

import pytest

from smithpred.cli import main

from .conftest import open_designer

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _fill(page, path, value):
    """Type ``value`` into the field of ``path`` and wait for the plots to be redrawn."""
    before = page.evaluate("window.smithpred.renders.length")
    page.fill(f'input[data-path="{path}"]', str(value))
    page.wait_for_function(f"window.smithpred.renders.length > {before}", timeout=60_000)


def _wait_margins(page, before):
    page.wait_for_function(
        f"window.smithpred.marginsUpdates > {before} && "
        "document.querySelector('#margins').dataset.state === 'fresh'", timeout=60_000)


def _download(page, tmp_path):
    with page.expect_download() as info:
        page.click("#download")
    path = tmp_path / "arm.toml"
    info.value.save_as(path)
    return path


def _cli(capsys, *argv):
    capsys.readouterr()
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_page_loads_with_every_view_and_no_console_error(page):
    # the four live plots: setpoint and load steps (velocity, torque), |T_yd|, Nyquist
    for subplot in ("xy", "xy2", "x2y3", "x2y4", "x3y5", "x4y6"):
        assert page.locator(f"#plot-live .cartesianlayer .subplot.{subplot}").count() == 1
    assert page.locator("#plot-live .scatterlayer .trace").count() == 9
    assert page.locator("#margins td[data-key=stable]").first.text_content() == "stable"
    assert page.errors == []


def test_margins_follow_a_parameter_and_equal_the_cli(page, tmp_path, monkeypatch, capsys):
    before = page.evaluate("window.smithpred.marginsUpdates")
    _fill(page, "controller.K_hat", 23.5)
    _wait_margins(page, before)
    cells = page.eval_on_selector_all(
        "#margins td", "tds => tds.map(td => [td.dataset.loop, td.dataset.key, td.dataset.value])")
    monkeypatch.chdir(tmp_path)
    path = _download(page, tmp_path)
    assert tomllib.loads(path.read_text())["controller"]["K_hat"] == 23.5
    cli = _cli(capsys, "analyze", str(path), "--out", str(tmp_path / "out"), "--json")
    assert {loop for loop, _, _ in cells} == set(cli["margins"]) == {"true"}
    for loop, key, text in cells:
        shown, expected = json.loads(text), cli["margins"][loop][key]
        if isinstance(expected, float):
            assert shown == pytest.approx(expected, rel=1e-9, abs=1e-12), key
        else:
            assert shown == expected, key
    assert page.errors == []


def test_invalid_value_is_shown_next_to_its_field_and_nothing_breaks(page):
    path = "plant.true.modes[1].zeta"
    page.fill(f'input[data-path="{path}"]', "1.3")
    message = page.locator(f'.msg[data-for="{path}"]')
    message.filter(has_text="must be").wait_for(timeout=60_000)
    assert message.text_content() == "plant.true.modes[1].zeta = 1.3: must be in (0, 1)"
    assert page.locator(f'input[data-path="{path}"].invalid').count() == 1
    _fill(page, path, 0.07)  # fixed: the message goes, the plots are redrawn
    assert message.text_content() == ""
    assert page.locator("input.invalid").count() == 0
    # the 422 answer is logged by Chromium as a failed resource; nothing else went wrong
    assert all("422" in e for e in page.errors), page.errors


def test_download_round_trips_through_smithpred_design(page, tmp_path, capsys):
    page.select_option("#kind", "constant_ramp")
    page.wait_for_selector('input[data-path="design.e"]')
    _fill(page, "design.a", 0.8)
    path = _download(page, tmp_path)
    document = page.evaluate("JSON.parse(JSON.stringify(doc))")
    assert tomllib.loads(path.read_text()) == document
    cli = _cli(capsys, "design", str(path), "--json")
    assert cli["design"]["kind"] == "constant_ramp"
    assert cli["design"]["parameters"] == {"a": 0.8, "e": 2.0}
    api = page.evaluate(
        "async () => (await fetch('/api/design', {method: 'POST', headers: "
        "{'Content-Type': 'application/json'}, body: JSON.stringify({arm: doc})})).json()")
    assert api == {**cli, "file": "arm.toml"}


def test_the_url_carries_the_design(page, browser):
    _fill(page, "plant.true.Td", 0.23)
    page.wait_for_function("location.hash === '#arm=' + encodeDoc(doc)", timeout=10_000)
    other = open_designer(browser, page.url, margins=False)
    try:
        assert other.input_value('input[data-path="plant.true.Td"]') == "0.23"
        assert other.evaluate("doc") == page.evaluate("doc")
        assert other.errors == []
    finally:
        other.context.close()


def test_vm_map_and_robustness_on_demand(page):
    page.fill("#vm-n", "5")
    page.click("#vm-run")
    page.wait_for_selector("#plot-vm[data-points='25']", timeout=60_000)
    assert page.locator("#plot-vm .heatmaplayer, #plot-vm .hm").count() > 0
    page.fill("#rob-rel", "10")
    page.click("#rob-run")
    page.wait_for_selector("#robustness[data-all-stable]", timeout=60_000)
    assert "one_at_a_time" in page.text_content("#robustness")
    assert page.get_attribute("#robustness", "data-all-stable") in ("true", "false")
    assert page.errors == []


def test_an_unstable_loop_shows_the_exact_verdict_and_meaningless_margins(page):
    before = page.evaluate("window.smithpred.marginsUpdates")
    _fill(page, "plant.true.Td", 0.6)  # three times the delay designed for
    _wait_margins(page, before)
    api = page.evaluate(
        "async () => (await fetch('/api/margins', {method: 'POST', headers: "
        "{'Content-Type': 'application/json'}, body: JSON.stringify({arm: doc})})).json()")
    assert not api["margins"]["true"]["meaningful"]
    verdict = page.locator("#unstable li[data-loop=true]")
    assert verdict.text_content() == "true plant: " + api["unstable"]["true"]
    assert verdict.text_content().startswith("true plant: closed loop UNSTABLE (exact verdict)")
    assert page.text_content("#margins td[data-key=stable]") == "UNSTABLE"
    marked = page.locator("#margins td.meaningless")
    assert marked.count() == 7 and marked.first.text_content().endswith(" !")
    assert "meaningless" in page.text_content("#meaningless")
    before = page.evaluate("window.smithpred.marginsUpdates")
    _fill(page, "plant.true.Td", 0.2)  # stable again: the marks go
    _wait_margins(page, before)
    assert page.locator("#unstable li, #margins td.meaningless").count() == 0
    assert page.text_content("#meaningless") == ""
    assert page.errors == []


def test_digital_controller_margins_and_c_download(page, tmp_path):
    import zipfile

    from smithpred.config import build, parse_document
    from smithpred.config.analysis_report import margins_json
    from smithpred.config.export_report import verified_export

    page.fill("#dig-ts", "0.5")
    page.click("#dig-run")
    message = page.locator('.msg[data-for="Ts"]')
    message.filter(has_text="below").wait_for(timeout=60_000)
    assert message.text_content() == "Ts = 0.5: must be below the predictor delay T̂d = 0.2 s"
    page.fill("#dig-ts", "0.01")
    page.click("#dig-run")
    page.wait_for_selector("#digital[data-state=fresh]:not([hidden])", timeout=60_000)
    assert message.text_content() == ""
    document = page.evaluate("JSON.parse(JSON.stringify(doc))")
    v = verified_export(build(parse_document(document)), 0.01).verification
    expected = {"sampled": margins_json(v.margins),
                "continuous": margins_json(v.continuous_margins)}
    cells = page.eval_on_selector_all(
        "#digital-margins td", "tds => tds.map(td => [td.dataset.loop, td.dataset.key, "
        "td.dataset.value])")
    assert len(cells) == 12
    for loop, key, text in cells:
        want = expected[loop][key]
        assert json.loads(text) == (pytest.approx(want, rel=1e-9) if want is not None else None)
    assert page.get_attribute("#digital-verdict", "data-stable") == "true"
    assert "sampled loop stable (exact" in page.text_content("#digital-verdict")
    with page.expect_download(timeout=60_000) as info:
        page.click("#dig-zip")
    assert info.value.suggested_filename == "smithpred_controller.zip"
    info.value.save_as(tmp_path / "c.zip")
    names = zipfile.ZipFile(tmp_path / "c.zip").namelist()
    assert {"smithpred_controller.c", "smithpred_controller.h", "verification.json"} <= set(names)
    assert all("422" in e for e in page.errors), page.errors


def test_identify_an_upload_and_use_it_as_the_true_plant(page, tmp_path):
    from .test_api import _frequency_csv

    data = tmp_path / "frf.csv"
    data.write_text(_frequency_csv())
    page.set_input_files("#id-file", str(data))
    page.select_option("#id-kind", "frequency")
    page.click("#id-run")
    page.wait_for_selector("#id-use:not([hidden])", timeout=60_000)
    fit = page.evaluate("identified")
    assert fit["quality"] == "good" and fit["files"] == {}
    assert "quality good" in page.text_content("#id-result")
    assert page.locator("#id-result tr[data-name]").count() == 8
    before = page.evaluate("window.smithpred.renders.length")
    page.click("#id-use")
    page.wait_for_function(f"window.smithpred.renders.length > {before}", timeout=60_000)
    p = {k: v["value"] for k, v in fit["parameters"].items()}
    assert page.evaluate("doc.plant.true") == {
        "K": p["K"], "Td": p["Td"], "omega0": p["omega0"], "zeta0": p["zeta0"],
        "modes": [{"omega_tilde": p["omega_tilde1"], "zeta_tilde": p["zeta_tilde1"],
                   "omega": p["omega1"], "zeta": p["zeta1"]}]}
    assert float(page.input_value('input[data-path="plant.true.Td"]')) == p["Td"]
    assert page.errors == []


def test_quick_tune_and_apply(page):
    page.fill("#tune-maxiter", "1")
    page.fill("#tune-popsize", "3")
    page.click("#tune-run")
    page.wait_for_selector("#tune-apply:not([hidden])", timeout=60_000)
    tuned = page.evaluate("tuned")
    assert page.evaluate("doc.tune.maxiter") == 1
    kind = page.evaluate("doc.design.kind")  # the kind the page's tests left
    keys = page.evaluate("DESIGN_PARAMS[doc.design.kind]")
    assert tuned["kind"] == kind != "general"
    assert all(c["met"] for c in tuned["constraints"])
    assert f"a = {tuned['parameters']['a']:.4g}" in page.text_content("#tune-result")
    before = page.evaluate("window.smithpred.renders.length")
    page.click("#tune-apply")
    page.wait_for_function(f"window.smithpred.renders.length > {before}", timeout=60_000)
    design = page.evaluate("doc.design")
    assert design == {"kind": kind, **{k: tuned["parameters"][k] for k in keys}}
    assert float(page.input_value('input[data-path="design.a"]')) == tuned["parameters"]["a"]
    assert page.errors == []
