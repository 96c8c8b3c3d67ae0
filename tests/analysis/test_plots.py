"""Bode, Nyquist and vector-margin-map plots draw the exact data and the margins."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import smithpred as sp  # noqa: E402
from smithpred.errors import InvalidParameterError  # noqa: E402

K, L = 2.0, 0.3
G = K * sp.delay(L) * sp.tf([1], [1, 0])          # K e^(-Ls)/s


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_bode_draws_the_exact_magnitude_and_phase():
    w = np.logspace(-1, 1, 50)
    fig = sp.bode_plot(G, w)
    mag, phase = fig.axes[0].lines[0], fig.axes[1].lines[0]
    # |G| = K/ω, arg G = -90° - ωL·180/π (no wrapping)
    np.testing.assert_allclose(mag.get_ydata(), 20 * np.log10(K / w), atol=1e-10)
    np.testing.assert_allclose(phase.get_ydata(), -90 - np.degrees(w * L), atol=1e-9)


def test_bode_margins_are_labelled():
    fig = sp.bode_plot(G, margins=True)
    labels = fig.axes[0].get_legend_handles_labels()[1]
    # GM = π/(2 K L) = 2.618 at π/(2L) = 5.236 rad/s; PM = 90° - K L·180/π = 55.6° at K
    assert "GM upper 2.62 (8.36 dB) at 5.24 rad/s" in labels
    assert any(lab.startswith("PM 55.6° at 2 rad/s") for lab in labels)


def test_nyquist_compresses_the_branch_through_infinity_and_labels_circles():
    R = 4.0
    fig = sp.nyquist_plot(G, margins=True, max_magnitude=R)
    ax = fig.axes[0]
    radii = np.concatenate([np.abs(ln.get_xdata() + 1j * ln.get_ydata()) for ln in ax.lines
                            if len(ln.get_xdata())])
    assert np.nanmax(radii) <= 2 * R + 1e-9            # infinity lies on the circle 2R
    labels = ax.get_legend_handles_labels()[1]
    assert "unit circle |G| = 1" in labels and "critical point −1" in labels
    assert any(lab.startswith("|1 + G| = VM = 0.564") for lab in labels)
    assert len(ax.texts) >= 1 and any("rad/s" in t.get_text() for t in ax.texts)   # markers
    arrows = [c for c in ax.get_children() if type(c).__name__ == "Annotation"
              and c.arrow_patch is not None]
    assert len(arrows) >= 2


def test_nyquist_of_a_loop_with_a_pole_on_the_axis_closes_it_by_an_arc():
    # 1/(s^2 + 1) e^(-0.1s)·4: passes through infinity at ω = 1
    loop = sp.tf([4.0], [1.0, 0.0, 1.0]) * sp.delay(0.1)
    fig = sp.nyquist_plot(loop, np.linspace(0.01, 5, 2000), max_magnitude=4.0)
    dotted = [ln for ln in fig.axes[0].lines if ln.get_linestyle() == ":"]
    on_circle = [ln for ln in dotted
                 if np.allclose(np.hypot(ln.get_xdata(), ln.get_ydata()), 8.0)]
    assert len(on_circle) == 2                         # ω = 1 and its mirror image


def test_vector_margin_map_plot():
    cv = sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0)
    m = sp.vector_margin_map(cv, sp.tf([1], [1, 0]), K=np.linspace(5, 120, 8), Td=[0, 0.2, 0.4])
    fig = m.plot(nominal=(20.0, 0.2))
    assert fig.axes[0].get_title() == f"vector margin; {int(m.stable.sum())}/24 points stable"


def test_bad_arguments():
    with pytest.raises(InvalidParameterError):
        sp.bode_plot(G, [1.0])
    with pytest.raises(InvalidParameterError):
        sp.nyquist_plot(G, max_magnitude=0.5)
    with pytest.raises(InvalidParameterError):
        sp.bode_plot(G, margins="yes")


def test_bode_of_a_mimo_system_has_a_panel_pair_per_entry():
    sys = sp.hstack([G, sp.feedback(G)]).with_names(["r", "d"], ["y"])
    fig = sp.bode_plot(sys, np.logspace(-1, 1, 30))
    assert len(fig.axes) == 4
    assert [ax.get_title() for ax in fig.axes[:2]] == ["from r", "from d"]
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(),
                               20 * np.log10(K / np.logspace(-1, 1, 30)), atol=1e-10)
    with pytest.raises(InvalidParameterError, match="SISO"):
        sp.bode_plot(sys, margins=True)
