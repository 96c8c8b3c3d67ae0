"""The report's family entry (fig-family-time): percentiles against the family's own members."""

from __future__ import annotations

import numpy as np

import smithpred as sp
from smithpred.thesis import fig_family_time
from smithpred.thesis.context import ThesisContext
from smithpred.thesis.settings import Settings


def test_family_entry_percentiles_and_claim(monkeypatch):
    monkeypatch.setattr(fig_family_time, "members", lambda ctx: 6)
    ctx = ThesisContext(Settings(quick=True))
    item = fig_family_time.build(ctx)
    table = dict(zip(item.table.columns, item.table.values, strict=True))
    assert list(table["design"]) == [d for d in ("2.3.1", "2.3.2", "2.3.3", "2.3.4")
                                     for _ in range(3)]
    # independent: the same six plants one by one through velocity_loop + step_response
    fam = sp.monte_carlo(ctx.arm, 0.2, n=6, seed=0)
    t = ctx.setpoint_time
    settle = [sp.step_info(t, sp.step_response(
        sp.velocity_loop(fam.member(k), ctx.controllers["2.3.3"], ctx.reference_filter("2.3.3")),
        t, tol=ctx.settings.sim_tol).y[0], steady_state=1.0).settling_time for k in range(6)]
    row = 6  # 2.3.3, settling time
    assert table["quantity"][row].startswith("2 % settling")
    np.testing.assert_allclose([table["p5"][row], table["p50"][row], table["p95"][row]],
                               np.percentile(settle, [5, 50, 95]), rtol=0, atol=1e-6)
    assert table["nominal"][row] == ctx.setpoint_info["2.3.3"].settling_time
    assert item.comparison[0].status == "match"
    assert item.results["time_family"]["designs"]["2.3.3"]["unsettled"] == 0
