"""Fig. 3.7: vector margin of the 2.3.3 controller (K̂ = 20, T̂d = 0.2 fixed) over true plants
K ∈ [1, 60], Td ∈ [0, 0.55] s, with the stability boundary from exact verdicts.

Thesis (Section 3.3): the map shows the stability boundary (VM = 0); moving from the nominal
point along K/K̂ and along Td − T̂d until instability gives the gain and delay margins; at
K/K̂ = 0.7, Td − T̂d = −0.08 the VM is 0.794. VM is meaningless where the loop is unstable, so
the map colours VM only where the exact verdict of analysis.vector_margin_map is "stable". The
point value and the gain/delay-margin lines are computed exactly (not read off the grid).
"""

from __future__ import annotations

import numpy as np

from ..analysis.vmmap import vector_margin_map
from .compare import claim_row, fmt, number_row
from .context import K_HAT, TD_HAT, ThesisContext
from .plotting import new_figure, style_axes
from .result import DataTable, Item

ID = "fig-3.7"
KIND = "figure"
TITLE = "Fig. 3.7: Vector margin for different K and Td (design 2.3.3)"

K_RANGE = (1.0, 60.0)
TD_RANGE = (0.0, 0.55)
POINT = (0.7, -0.08)
#: Points of the exact 1-D scans along K/K̂ (at Td = T̂d) and Td − T̂d (at K = K̂).
LINE_POINTS = 41


def _grid(vmm) -> tuple[np.ndarray, np.ndarray]:
    """VM and stability as (len(Td), len(K)) arrays (the map stores ``[K index, Td index]``)."""
    return np.asarray(vmm.vm, dtype=float).T, np.asarray(vmm.stable, dtype=bool).T


def _bracket(x: np.ndarray, stable: np.ndarray, start: float) -> tuple[float, float]:
    """Last stable and first unstable x moving up from ``start`` (inf when none is unstable)."""
    up = x >= start - 1e-12
    xs, st = x[up], stable[up]
    bad = np.flatnonzero(~st)
    if bad.size == 0:
        return float(xs[-1]), float("inf")
    k = bad[0]
    return (float(xs[k - 1]) if k else float("nan")), float(xs[k])


def build(ctx: ThesisContext) -> Item:
    """The VM map, its stability boundary, the thesis's point and the margin consistency."""
    n_k, n_td = ctx.settings.vm_map_shape
    K = np.linspace(*K_RANGE, n_k)
    Td = np.linspace(*TD_RANGE, n_td)
    ctrl = ctx.controllers["2.3.3"]
    vm, stable = _grid(vector_margin_map(ctrl, ctx.arm, K=K, Td=Td))
    # exact point of the thesis and exact scans through the nominal point
    kp, tp = POINT[0] * K_HAT, TD_HAT + POINT[1]
    point = vector_margin_map(ctrl, ctx.arm, K=np.array([kp]), Td=np.array([tp]))
    vm_point = float(np.asarray(point.vm).ravel()[0])
    stable_point = bool(np.asarray(point.stable).ravel()[0])
    k_line = K_HAT * np.linspace(1.0, 4.0, LINE_POINTS)
    td_line = TD_HAT + np.linspace(0.0, 0.35, LINE_POINTS)
    on_k = vector_margin_map(ctrl, ctx.arm, K=k_line, Td=np.array([TD_HAT]))
    on_td = vector_margin_map(ctrl, ctx.arm, K=np.array([K_HAT]), Td=td_line)
    k_stable = np.asarray(on_k.stable, dtype=bool).ravel()
    td_stable = np.asarray(on_td.stable, dtype=bool).ravel()
    k_lo, k_hi = _bracket(k_line / K_HAT, k_stable, 1.0)
    d_lo, d_hi = _bracket(td_line - TD_HAT, td_stable, 0.0)
    m = ctx.margins["2.3.3"]
    gm, dm = float(m.gain_margin_upper), float(m.delay_margin_s)

    fig, axes = new_figure(width=8.0, height=5.2)
    ax = axes[0, 0]
    x, y = K / K_HAT, Td - TD_HAT
    shown = np.where(stable, vm, 0.0)
    top = max(1.0, float(np.ceil(10 * np.max(shown)) / 10))
    cs = ax.contourf(x, y, shown, levels=np.linspace(0.0, top, int(round(20 * top)) + 1),
                     cmap="viridis")
    fig.colorbar(cs, ax=ax, label="vector margin (0 where unstable)",
                 ticks=np.linspace(0.0, top, int(round(10 * top)) + 1))
    ax.contourf(x, y, (~stable).astype(float), levels=[0.5, 1.5], colors="none",
                hatches=["///"])
    ax.contour(x, y, stable.astype(float), levels=[0.5], colors="red", linewidths=1.5)
    ax.plot([1.0], [0.0], "ko", label="nominal point (K = K̂, Td = T̂d)")
    ax.plot([POINT[0]], [POINT[1]], "w*", markersize=12, markeredgecolor="k",
            label=f"K/K̂ = 0.7, Td − T̂d = −0.08: VM = {fmt(vm_point, 3)}")
    ax.plot([], [], color="red", label="stability boundary (exact verdicts)")
    ax.set_title("controller 2.3.3 with K̂ = 20, T̂d = 0.2 s; hatched: unstable", fontsize="medium")
    style_axes(ax, "K/K̂", "Td − T̂d (s)")

    rows = (
        number_row("Fig. 3.7/§3.3: VM at K/K̂ = 0.7, Td − T̂d = −0.08 (controller fixed, plant "
                   "K = 14, Td = 0.12)", "0.794", vm_point, digits=4,
                   why="VM = min |1 + G(jω)| of (3.4) at that plant, exact delays."),
        claim_row("Fig. 3.7/§3.3: moving along K/K̂ from the nominal point, the first unstable "
                  "point gives the gain margin", "boundary at K/K̂ = GM",
                  f"boundary in ({fmt(k_lo, 3)}, {fmt(k_hi, 3)}], GM upper = {fmt(gm, 4)}",
                  k_lo <= gm <= k_hi,
                  why="The exact stability boundary along K does not bracket the gain margin."),
        claim_row("Fig. 3.7/§3.3: moving along Td − T̂d from the nominal point, the first "
                  "unstable point gives the delay margin", "boundary at Td − T̂d = DM",
                  f"boundary in ({fmt(d_lo, 3)}, {fmt(d_hi, 3)}] s, DM = {fmt(dm, 4)} s",
                  d_lo <= dm <= d_hi,
                  why="The exact stability boundary along Td does not bracket the delay margin."),
    )
    kk, tt = np.meshgrid(K, Td)
    return Item(
        id=ID, kind=KIND, title=TITLE,
        explanation=(
            f"The controller is fixed (2.3.3, K̂ = 20, T̂d = 0.2 s, R̂0 nominal) and the true "
            f"plant's K and Td vary on a {n_k} × {n_td} grid. Colours: VM = min |1 + G(jω)| where "
            "the exact stability verdict says stable, 0 elsewhere; hatched: unstable; red: the "
            "stability "
            "boundary (the thesis's VM = 0 line). The point value and the margin brackets come "
            f"from exact computations at those plants (scans of {LINE_POINTS} points), not from "
            "the grid."),
        data=DataTable.from_columns({"K": kk.ravel(), "Td": tt.ravel(),
                                     "K_ratio": kk.ravel() / K_HAT,
                                     "dTd": tt.ravel() - TD_HAT, "vm": vm.ravel(),
                                     "stable": stable.ravel()}),
        figure=fig,
        results={"vm_map": {
            "point_K_ratio_0.7_dTd_-0.08": vm_point,
            "point_stable": stable_point,
            "K": K.tolist(),
            "Td": Td.tolist(),
            "stable_fraction": float(np.mean(stable)),
            "gain_margin_bracket": [k_lo, k_hi],
            "delay_margin_bracket_s": [d_lo, d_hi],
        }},
        comparison=rows,
    )
