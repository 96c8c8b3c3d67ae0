"""TimeResponse.plot, to_csv and to_pandas."""

import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import smithpred as sp  # noqa: E402
from smithpred.errors import UnsupportedOperationError  # noqa: E402

LOOP = sp.feedback(sp.tf([2.0], [1.0, 0.0]) * sp.delay(0.1)).with_names(["r"], ["y"])
T = np.linspace(0.0, 3.0, 31)


def _two_outputs():
    both = sp.vstack([sp.tf([1.0], [1.0, 1.0]), sp.tf([2.0], [1.0, 2.0])])
    return sp.step_response(both.with_names(["r"], ["y", "u"]), T)


def test_plot_has_one_panel_per_output_with_names_and_units():
    resp = _two_outputs()
    fig = resp.plot(units={"y": "rad/s", "u": "N·m"}, inputs=True)
    assert [ax.get_ylabel() for ax in fig.axes] == ["y [rad/s]", "u [N·m]", "r"]
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), 1 - np.exp(-T), atol=1e-9)
    assert fig.axes[-1].get_xlabel() == "time [s]"
    plt.close("all")


def test_csv_round_trip(tmp_path):
    resp = _two_outputs()
    path = resp.to_csv(tmp_path / "step.csv")
    assert path.read_text().splitlines()[0] == "t,y,u,r"
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, 0], T)
    np.testing.assert_array_equal(table[:, 1:3], np.asarray(resp.y).T)
    np.testing.assert_array_equal(table[:, 3], 1.0)


def test_clashing_names_are_kept_apart(tmp_path):
    resp = sp.step_response(sp.tf([1.0], [1.0, 1.0]), T)      # unnamed: y and u
    path = resp.to_csv(tmp_path / "a.csv")
    assert path.read_text().splitlines()[0] == "t,y,u"
    same = sp.step_response(sp.tf([1.0], [1.0, 1.0]).with_names(["x"], ["x"]), T)
    assert same.to_csv(tmp_path / "b.csv").read_text().splitlines()[0] == "t,x,input:x"


def test_to_pandas_without_pandas_is_a_typed_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(UnsupportedOperationError, match="pip install pandas"):
        sp.step_response(LOOP, T).to_pandas()


def test_to_pandas():
    pytest.importorskip("pandas")
    frame = sp.step_response(LOOP, T).to_pandas()
    assert list(frame.columns) == ["y", "r"] and frame.index.name == "t"
    np.testing.assert_array_equal(frame.index.to_numpy(), T)
