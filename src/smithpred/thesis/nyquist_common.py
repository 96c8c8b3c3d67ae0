"""Nyquist figures 3.5-3.6 (shared by ``fig_3_5`` and ``fig_3_6``; not a registry entry)."""

from __future__ import annotations

import numpy as np

from .. import analysis
from .compare import claim_row, fmt
from .context import LABELS, ThesisContext
from .plotting import COLORS, new_figure, style_axes, thin
from .result import DataTable, Item

__all__ = ["nyquist_item"]

#: Plot window around the critical point.
XLIM = (-3.0, 1.5)
YLIM = (-2.5, 1.5)


def nyquist_item(ctx: ThesisContext, design_id: str, item_id: str, title: str) -> Item:
    """The Nyquist curve of G = P0·Cv (3.3) near −1, with the VM circle of Table 3.1."""
    data = analysis.nyquist_data(ctx.loop_gains[design_id])
    m = ctx.margins[design_id]
    g = data.response
    fig, axes = new_figure(width=6.5, height=5.2)
    ax = axes[0, 0]
    keep = thin(g.size, 4000)
    ax.plot(g.real[keep], g.imag[keep], color=COLORS[design_id], label="G(jω), ω > 0")
    ax.plot(g.real[keep], -g.imag[keep], color=COLORS[design_id], linestyle="--",
            linewidth=0.8, alpha=0.6, label="ω < 0")
    phi = np.linspace(0.0, 2.0 * np.pi, 361)
    vm = float(m.vector_margin)
    ax.plot(-1.0 + vm * np.cos(phi), vm * np.sin(phi), color="k", linewidth=0.8, linestyle=":",
            label=f"|1 + G| = VM = {fmt(vm, 3)}")
    g_vm = ctx.loop_gains[design_id].frequency_response(np.array([m.vector_margin_frequency]))[0]
    ax.plot([-1.0, g_vm.real], [0.0, g_vm.imag], color="k", linewidth=0.8)
    ax.plot([-1.0], [0.0], marker="+", color="k", markersize=12, mew=2)
    ax.set_xlim(*XLIM)
    ax.set_ylim(*YLIM)
    ax.set_aspect("equal")
    ax.set_title(LABELS[design_id])
    style_axes(ax, "Re G(jω)", "Im G(jω)")
    row = claim_row(f"Fig. {item_id[4:]}: the nominal loop of {design_id} is stable "
                    "(no encirclement of −1)", "stable",
                    "stable (exact argument principle)" if m.stable else "unstable", m.stable,
                    why="The exact stability test finds closed-loop roots in the right "
                        "half-plane.")
    return Item(
        id=item_id, kind="figure", title=title,
        explanation=(
            f"Nyquist curve of the loop gain G = P0·Cv of (3.3) for {LABELS[design_id]}, exact "
            "delays, on an adaptive frequency grid, zoomed to the critical point −1. The dotted "
            f"circle has radius VM = {fmt(vm, 3)} (closest approach at ω = "
            f"{fmt(float(m.vector_margin_frequency), 3)} rad/s). The curve starts at infinity "
            "(the integrators of Cv and the plant) and spirals to 0 (the delay)."
            + "".join(f" It also passes through infinity at ω = {fmt(w)} rad/s, where Cv has its "
                      f"internal-model poles ±{fmt(w)}j." for w, _ in
                      ctx.designs[design_id].sinusoids)),
        data=DataTable.from_columns({"omega": data.omega, "re_G": g.real, "im_G": g.imag}),
        figure=fig,
        comparison=(row,),
    )
