"""End-to-end: ``reproduce(quick=True)`` into a temporary folder, checked against independent
computations written here (closed forms of the thesis's formulas, direct polynomial evaluation).

The reproduction runs twice per session (module-scoped fixture): once with figure-rendering
worker processes, once without, and the two ``results.json`` must be byte-identical.
"""

import json
import struct

import numpy as np
import pytest
from matplotlib.text import Text

from smithpred.thesis import reproduce
from smithpred.thesis.registry import entries

TD = 0.2


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    lines: list[str] = []
    summary = reproduce(out, quick=True, progress=lines.append)
    again = tmp_path_factory.mktemp("report_again")
    reproduce(again, quick=True, workers=0)
    return summary, out, again, lines


@pytest.fixture(scope="module")
def results(run):
    return json.loads((run[1] / "results.json").read_text())


def _rows(results, text):
    return [r for r in results["comparison"] if text in r["quantity"]]


def test_every_figure_table_and_page_is_written(run):
    _, out, _, lines = run
    for n in ["2.3", "2.4"] + [f"3.{k}" for k in range(2, 15)]:
        png = out / "figures" / f"fig-{n}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", n
        svg = (out / "figures" / f"fig-{n}.svg").read_text()
        assert "<svg" in svg and svg.rstrip().endswith("</svg>"), n
        assert (out / "data" / f"fig-{n}.csv").read_text().count("\n") > 10, n
    for name in ("table-2.1", "table-3.1"):
        for ext in ("csv", "md"):
            assert (out / "tables" / f"{name}.{ext}").exists()
    html = (out / "index.html").read_text()
    assert html.count("data:image/png;base64,") == sum(e.kind == "figure" for e in entries())
    assert "Comparison with the thesis" in (out / "report.md").read_text()
    # one progress line per registry entry, with its elapsed time, then the writing
    assert len(lines) == len(entries()) + 1 and all(" s  (total" in line for line in lines)


def test_figures_read_at_the_page_width(run):
    """index.html shows each PNG at its own size (96 CSS px per inch) in a 1100 px column:
    every figure fits the column, no text is below 9 pt, and the PNG has 200 px per inch."""
    summary, out, _, _ = run
    figures = [it for it in summary.items if it.figure is not None]
    html = (out / "index.html").read_text()
    for it in figures:
        width, height = it.figure.get_size_inches()
        assert width * 96 <= 1100, it.id
        sizes = [t.get_fontsize() for t in it.figure.findobj(Text) if t.get_text().strip()]
        assert min(sizes) >= 9, (it.id, min(sizes))
        png = (out / "figures" / f"{it.id}.png").read_bytes()
        pixels = struct.unpack(">II", png[16:24])  # IHDR: width, height
        assert pixels == (round(width * 200), round(height * 200)), it.id
        assert f'width="{round(width * 96)}" src="data:image/png' in html, it.id


def test_output_is_deterministic(run):
    _, out, again, _ = run
    assert (out / "results.json").read_bytes() == (again / "results.json").read_bytes()
    for name in ("report.md", "index.html", "data/fig-3.2.csv", "figures/fig-3.2.svg",
                 "figures/fig-3.4.png"):
        assert (out / name).read_bytes() == (again / name).read_bytes(), name


def _monic(num, den):
    return np.asarray(num) / den[0], np.asarray(den) / den[0]


def test_designs_against_the_closed_forms(results):
    d = results["designs"]
    for key in ("2.3.1", "2.3.2", "2.3.3", "2.3.4"):
        assert {"C0", "Q", "closed_loop_poles", "T0_real_zeros"} <= set(d[key])
        assert d[key]["C0"]["den"][0] == 1.0
    # 2.3.1 (2.11): C0 = ((2a + a²T̂d)s + a²)/(s − a²T̂d), a = 1
    assert np.allclose(d["2.3.1"]["C0"]["num"], [2.2, 1.0])
    assert np.allclose(d["2.3.1"]["C0"]["den"], [1.0, -0.2])
    # 2.3.2 (2.16)-(2.19), a = 1.75, e = 0.75
    a, e = 1.75, 0.75
    q0 = a * (1 + a * TD)
    dq0 = 1 - (a - q0) * (1.5 * a + 0.5 * q0) / a**2
    c = q0 * e
    b = dq0 * e + c / e
    assert d["2.3.2"]["b"] == pytest.approx(b, rel=1e-9)
    assert d["2.3.2"]["c"] == pytest.approx(c, rel=1e-9)
    l1, l2 = a + e, a * e
    assert np.allclose(d["2.3.2"]["C0"]["num"], [a + b, a * l1 + c, a * l2], rtol=1e-9)
    assert np.allclose(d["2.3.2"]["C0"]["den"], [1.0, l1 - b, l2 - c], rtol=1e-9)
    assert d["2.3.2"]["T0_real_zeros"] == []
    # 2.3.3: the real zero of N_T = a(s + a)(s² + es + f) + s(bs² + cs + d), from (2.23)
    a, e, f, wd = 1.0, 2.0, 3.0, 1.5
    jw = 1j * wd
    qj = (jw + a - a * np.exp(-jw * TD)) * (jw + a) / (jw * np.exp(-jw * TD))
    dd = f * a * (1 + a * TD)
    rhs = qj * (jw**2 + e * jw + f) - dd
    bb, cc = rhs.real / -(wd**2), rhs.imag / wd
    nt = np.polyadd(a * np.polymul([1, a], [1, e, f]), [bb, cc, dd, 0.0])
    real = [r.real for r in np.roots(nt) if abs(r.imag) < 1e-9]
    assert d["2.3.3"]["T0_real_zeros"] == pytest.approx(real, rel=1e-9)
    assert d["2.3.3"]["omega_h"] == pytest.approx(-real[0], rel=1e-9)
    assert np.allclose(d["2.3.3"]["C0"]["num"], nt, rtol=1e-9)


def _poly(c, s):
    return np.polyval(c, s)


def _loop_gain(w, C0, K_ratio, Td, Td_hat):
    """G(jω) of (3.3) from polynomials, with the thesis arm's R0 and R̂ε^(-1) (ε = 1e-3)."""
    s = 1j * w
    r0 = (95**2 / _poly([1, 2 * 0.15 * 95, 95**2], s)
          * (125 / 115) ** 2 * _poly([1, 2 * 0.22 * 115, 115**2], s)
          / _poly([1, 2 * 0.06 * 125, 125**2], s))
    inv = 1 / r0 / (1e-3 * s + 1) ** 2
    c0 = _poly(C0["num"], s) / _poly(C0["den"], s)
    return K_ratio * r0 * inv * c0 * np.exp(-Td * s) / (s + c0 * (1 - np.exp(-Td_hat * s)))


def test_margins_against_a_direct_evaluation(results):
    w = np.geomspace(0.05, 300, 200001)
    for key in ("2.3.2", "2.3.3"):
        m = results["margins"][key]
        g = _loop_gain(w, results["designs"][key]["C0"], 1.0, TD, TD)
        assert m["vector_margin"] == pytest.approx(np.min(np.abs(1 + g)), abs=1e-4)
        # gain crossover and phase margin
        k = np.argmin(np.abs(np.abs(g) - 1) + (w < 0.5))
        assert m["crossover_frequency"] == pytest.approx(w[k], rel=1e-3)
        assert m["phase_margin_deg"] == pytest.approx(np.degrees(np.angle(-g[k])), abs=0.05)
        assert m["delay_margin_s"] == pytest.approx(np.radians(m["phase_margin_deg"])
                                                    / m["crossover_frequency"], rel=1e-6)
    assert set(results["margins"]) >= {"2.3.2", "2.3.3", "matausek_micic"}
    for key in ("2.3.2", "2.3.3", "matausek_micic"):
        assert {"gain_margin_lower", "gain_margin_upper", "phase_margin_deg", "delay_margin_s",
                "vector_margin"} <= set(results["margins"][key])


def test_vm_map_point_and_retuning(results):
    vm = results["vm_map"]
    w = np.geomspace(0.05, 300, 200001)
    g = _loop_gain(w, results["designs"]["2.3.3"]["C0"], 14 / 20, 0.12, TD)
    assert vm["point_K_ratio_0.7_dTd_-0.08"] == pytest.approx(np.min(np.abs(1 + g)), abs=1e-4)
    assert vm["retuned"]["C0_redesigned"] is True
    assert 0 < vm["retuned"]["vector_margin"] < 1


def test_setpoint_metrics(results):
    sp = results["setpoint"]
    for key in ("2.3.2", "2.3.3", "matausek_micic"):
        assert {"settling_time_s", "overshoot_pct", "peak_torque"} <= set(sp[key])
    # benchmark: nominally e^(-Ls)/(Tr s + 1), 2 % settling L + Tr ln 50 with Tr calibrated to
    # the thesis's 13.12 s (design.benchmark); the flexible modes change it very little
    assert sp["matausek_micic"]["settling_time_s"] == pytest.approx(13.12, abs=0.15)
    # 2.3.2 behind H = 1/(1 + s/0.5): cannot settle before ln(50)/0.5 ≈ 7.8 s
    assert sp["2.3.2"]["settling_time_s"] > np.log(50) / 0.5


def test_position_controllers_against_the_formulas(results):
    pos = results["position"]
    a, p = 1.0, 30.0
    num = np.polymul([1, 2 * a, a * a], [2 * p, p * p])
    den = [1, 2 * a + 2 * p, p * p + a * a - 2 * a * a * TD * p, -a * a * TD * p * p]
    assert np.allclose(pos["direct"]["C0p"]["num"], num, rtol=1e-9)
    assert np.allclose(pos["direct"]["C0p"]["den"], den, rtol=1e-9)
    p = 5.0
    assert np.allclose(pos["indirect"]["C0p"]["num"], [2 * p + p * p * TD, p * p])
    assert np.allclose(pos["indirect"]["C0p"]["den"], [1, -p * p * TD])
    for approach in ("direct", "indirect"):
        assert pos[approach]["settling_time_s"] > 0


def test_robust_stability_keys(results):
    for key in ("2.3.2", "2.3.3", "matausek_micic"):
        rs = results["robust_stability"][key]
        for name in ("one_at_a_time_robust", "corners_robust", "corners_closed_loop_stable"):
            assert isinstance(rs[name], bool)


#: Items of issue 7 that must each have a comparison row (substring of the quantity).
REQUIRED_ROWS = [
    "2.3.1 (a = 1, §3.4): C0 numerator", "2.3.1 (a = 1, §3.4): C0 denominator",
    "2.3.2 (a = 1.75, e = 0.75): b", "2.3.2: c of Q", "2.3.2: C0 numerator",
    "2.3.2: C0 denominator", "2.3.2: T0 numerator", "2.3.2: T0 has no real zero",
    "2.3.3 (a = 1, e = 2, f = 3, ω_d = 1.5): C0 numerator", "2.3.3: C0 denominator",
    "2.3.3: T0 numerator", "2.3.3: real zero of T0", "2.3.3: ω_h",
    "settling time, 5.1 s", "settling time, 8.46 s", "settling time of the Matausek",
    "VM of 2.3.2", "VM of 2.3.3", "K/K̂ = 0.7", "re-tuned to K̂ = 28.5",
    "direct (p = 30): C0p numerator", "direct (p = 30): C0p denominator",
    "indirect (p = 5): C0p numerator", "indirect (p = 5): C0p denominator",
    "one-at-a-time", "combined perturbations",
]


@pytest.mark.parametrize("text", REQUIRED_ROWS)
def test_comparison_has_a_row_for_each_listed_item(results, text):
    rows = _rows(results, text)
    assert rows, text
    for r in rows:
        assert r["status"] in ("match", "differs")
        assert r["status"] == "match" or r["note"]


def test_known_verdicts(results):
    def status(text):
        return [r["status"] for r in _rows(results, text)]

    # thesis vs mathematics, derived in sec_3_1 / position_common (see their docstrings)
    assert status("2.3.3: T0 numerator") == ["differs"]
    assert status("2.3.3: real zero of T0") == ["differs"]
    assert status("direct (p = 30): C0p numerator") == ["differs"]
    assert set(status("2.3.2 (a = 1.75, e = 0.75): b")) == {"match"}
    assert status("K/K̂ = 0.7") == ["match"]


def _settling_time(t, y, band=0.02):
    outside = np.flatnonzero(np.abs(y - 1.0) > band)
    return t[outside[-1] + 1]


def test_setpoint_settling_against_an_independent_rational_simulation(results):
    # nominal loop: T0·H = N_T/((s + a)²D) · ω_h/(s + ω_h) · e^(−0.2s) (2.20); the flexible modes
    # cancel against R̂ε^(-1) up to 1/(1 + εs)² (ε = 1e-3, a ~2 ms lag). scipy's rational step,
    # shifted by the delay, is independent of smithpred.simulate.
    from scipy import signal

    d = results["designs"]["2.3.2"]
    num = np.polymul(d["C0"]["num"], [0.5])
    den = np.polymul(np.poly([-1.75, -1.75, -0.75]), [1.0, 0.5])
    t = np.linspace(0, 20, 200001)
    _, y = signal.step((num, den), T=t)
    expected = _settling_time(t, y) + TD
    assert results["setpoint"]["2.3.2"]["settling_time_s"] == pytest.approx(expected, abs=0.02)


def test_reference_filter_example_closed_form(results):
    # Fig. 2.4 without filter: 5/(s² + s + 5), ζ = 1/(2√5): overshoot exp(−πζ/√(1 − ζ²))
    zeta = 1 / (2 * np.sqrt(5))
    over = 100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    ex = results["reference_filter_example"]
    assert ex["omega_h"][0] is None
    assert ex["overshoot_pct"][0] == pytest.approx(over, abs=0.05)


def test_exact_notch_of_2_3_3(results):
    # Cv has poles at ±1.5j, so T_yd = P/(1 + P Cv) vanishes there (internal model principle)
    assert results["disturbance"]["2.3.3"]["abs_Tyd_at_1.5"] < 1e-9
    assert results["disturbance"]["2.3.2"]["abs_Tyd_at_1.5"] > 1.0
