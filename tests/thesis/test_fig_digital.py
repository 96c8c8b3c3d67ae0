"""The report entry "Beyond the thesis: digital implementation"."""

import json

import numpy as np

from smithpred.thesis import fig_digital
from smithpred.thesis.context import ThesisContext
from smithpred.thesis.settings import Settings


def test_digital_entry_numbers():
    item = fig_digital.build(ThesisContext(Settings(quick=True)))
    res = item.results["digital"]
    json.dumps(res, allow_nan=False)
    assert res["step_deviation"]["1ms"] < 2e-3
    # deviations grow with Ts (the ZOH and the sampled inverse filter lag more)
    assert res["step_deviation"]["1ms"] < res["step_deviation"]["5ms"] < \
        res["step_deviation"]["10ms"]
    assert res["step_deviation"]["20ms"] is None  # unstable at 20 ms (listed in the sweep)
    sweep = {round(p["Ts"] * 1e3): p for p in res["sweep"]}
    assert not sweep[20]["stable"] and sweep[20]["spectral_radius"] > 1
    assert all(sweep[k]["stable"] and sweep[k]["VM"] >= 0.5 for k in range(1, 17))
    assert res["largest_Ts_with_VM_0.5_s"] == sweep[16]["Ts"]
    assert abs(sweep[1]["VM"] / res["continuous_VM"] - 1) < 0.05
    assert item.table.nrows == 20 and all(r.status == "match" for r in item.comparison)
    assert np.isnan(item.table.values[item.table.columns.index("VM")][-1])
