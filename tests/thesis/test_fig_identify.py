"""The "from data to controller" report entry: identification goals and verification hold."""

from smithpred.thesis import fig_identify
from smithpred.thesis.context import ThesisContext
from smithpred.thesis.settings import Settings


def test_identified_design_is_verified_on_the_true_arm():
    item = fig_identify.build(ThesisContext(Settings(quick=True)))
    assert [row.status for row in item.comparison] == ["match", "match"]
    res = item.results["identification"]
    for name, p in res["parameters"].items():
        assert abs(p["relative_error"]) <= fig_identify._goal(name), name
    v = res["design_2_3_3_on_fit"]
    assert v["stable_on_true_arm"] and v["max_W_T0"] < 1
    # designed on a 0.2 %-accurate model, the margins on the true arm are the nominal ones
    assert abs(v["phase_margin_deg"] - v["nominal_phase_margin_deg"]) < 1.0
    assert abs(v["delay_margin_s"] / v["nominal_delay_margin_s"] - 1) < 0.02
    assert item.data.nrows == res["experiment"]["lines"]
