"""Output of ``smithpred analyze``: the text progress bar, JSON summaries, CSV tables, figures.

Only formatting and drawing: the numbers come from :mod:`smithpred.analysis` results.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ..config.analysis_report import TIME_FAMILY_PERCENTILES
from .armfile import FIGURE_DPI


class Progress:
    """A text progress bar on a stream (stderr): ``VM map [#######.....] 14/23``."""

    def __init__(self, stream: TextIO, width: int = 30) -> None:
        self.stream = stream
        self.width = width

    def callback(self, label: str):
        """A ``callback(done, total)`` that redraws the bar for ``label``."""

        def update(done: int, total: int) -> None:
            filled = self.width if total <= 0 else int(self.width * done / total)
            bar = "#" * filled + "." * (self.width - filled)
            end = "\n" if done >= total else ""
            self.stream.write(f"\r{label:<14} [{bar}] {done}/{total}{end}")
            self.stream.flush()

        return update


def _write_time_family(out: Path, tf: dict[str, Any]) -> None:
    """``time_family_<input>.csv``: the step characteristics of every member."""
    for name, fam in tf["responses"].items():
        info = fam.step_info()
        fields = ("settling_time", "rise_time", "overshoot_pct", "peak", "peak_torque")
        rows = [",".join(["member", *fields])]
        for i, label in enumerate(fam.labels):
            rows.append(",".join([f'"{label}"', *(_cell(getattr(info, f)[i]) for f in fields)]))
        (out / f"time_family_{name}.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")


def _time_family_figure(plt: Any, path: Path, tf: dict[str, Any], setup: Any) -> None:
    """Per input: the 5-95 % band and median of y over the family, and a histogram of the
    settling time (step of r) or of the peak |y| (step of d)."""
    names = list(tf["responses"])
    fig, axes = plt.subplots(len(names), 2, figsize=(10, 3.6 * len(names)),
                             layout="constrained", squeeze=False)
    for row, name in zip(axes, names, strict=True):
        fam = tf["responses"][name]
        y = fam.output("y")
        lo, mid, hi = np.percentile(y, TIME_FAMILY_PERCENTILES, axis=0)
        row[0].fill_between(fam.t, lo, hi, alpha=0.3, label="5-95 % of the family")
        row[0].plot(fam.t, mid, lw=1.2, label="median")
        row[0].set_xlabel("time [s]")
        row[0].set_ylabel("velocity y")
        row[0].set_title(f"step of {name}: {len(fam.labels)} plants ({tf['spec'].family})")
        row[0].grid(True, alpha=0.3)
        row[0].legend(loc="best")
        info = fam.step_info()
        values = info.settling_time if name == "r" else info.peak
        values = values[np.isfinite(values)]
        row[1].hist(values, bins=40)
        row[1].set_xlabel("2 % settling time [s]" if name == "r" else "peak |y|")
        row[1].set_ylabel("plants")
        row[1].grid(True, alpha=0.3)
    fig.suptitle(f"{setup.config.source}: step responses over the plant family")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_tables(out: Path, result: dict[str, Any], setup: Any) -> None:
    """``margins.csv``, ``vm_map.csv`` and ``robustness_<family>.csv``."""
    lines = ["loop,stable,gain_margin_lower,gain_margin_upper,phase_margin_deg,"
             "crossover_frequency,delay_margin_s,vector_margin,vector_margin_frequency"]
    for label, m in result["margins"].items():
        cells = [label, str(bool(m.stable)).lower()] + [
            _cell(getattr(m, k)) for k in ("gain_margin_lower", "gain_margin_upper",
                                           "phase_margin_deg", "crossover_frequency",
                                           "delay_margin_s", "vector_margin",
                                           "vector_margin_frequency")
        ]
        lines.append(",".join(cells))
    (out / "margins.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    vm = result.get("vm_map")
    if vm is not None:
        rows = ["K,Td,vector_margin,stable"]
        values = np.asarray(vm.vm, dtype=float)
        stable = np.asarray(vm.stable, dtype=bool)
        for i, k in enumerate(vm.K):  # vm[i, j] belongs to K[i], Td[j]
            for j, td in enumerate(vm.Td):
                rows.append(f"{_cell(k)},{_cell(td)},{_cell(values[i, j])},"
                            f"{str(bool(stable[i, j])).lower()}")
        (out / "vm_map.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    for name, (family, rob) in result["robustness"].items():
        rows = [",".join(["member", *family.names, "peak_delta_T0", "small_gain", "stable"])]
        for i, label in enumerate(rob.labels):
            rows.append(",".join([
                f'"{label}"', *(_cell(v) for v in family.values[i]), _cell(rob.peak[i]),
                str(bool(rob.small_gain[i])).lower(), str(bool(rob.stable[i])).lower(),
            ]))
        (out / f"robustness_{name}.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    if "time_family" in result:
        _write_time_family(out, result["time_family"])


def _cell(value: Any) -> str:
    """A CSV cell: empty for none (absent, or not finite: NaN/inf are never written)."""
    if value is None:
        return ""
    x = float(value)
    return f"{x:.10g}" if math.isfinite(x) else ""


def write_figures(out: Path, result: dict[str, Any], setup: Any) -> None:
    """``nyquist.png``, ``disturbance.png`` and, when computed, ``vm_map.png`` and
    ``robustness.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    title = setup.config.source
    _nyquist_figure(plt, out / "nyquist.png", result, title)
    _disturbance_figure(plt, out / "disturbance.png", result["disturbance"], title)
    vm = result.get("vm_map")
    if vm is not None:
        _vm_map_figure(plt, out / "vm_map.png", vm, setup)
    if result["robustness"]:
        _robustness_figure(plt, out / "robustness.png", result["robustness"], setup)
    if "time_family" in result:
        _time_family_figure(plt, out / "time_family.png", result["time_family"], setup)


#: The window of the Nyquist plot (around −1).
NYQUIST_RE, NYQUIST_IM = (-3.0, 1.5), (-2.5, 2.5)
#: Frequency markers where |G| is below this are left out (they crowd the origin).
MARKER_MIN_GAIN = 0.15


def _nyquist_figure(plt: Any, path: Path, result: dict[str, Any], title: str) -> None:
    """G(jω) of the true (and model) loop near −1, frequency markers, unit and VM circles."""
    fig, ax = plt.subplots(figsize=(8.5, 6))
    fig.subplots_adjust(left=0.09, right=0.64, bottom=0.09, top=0.93)
    circle = np.exp(1j * np.linspace(0, 2 * np.pi, 200))
    ax.plot(circle.real, circle.imag, "k:", lw=0.8, label="unit circle |G| = 1")
    ax.plot([-1], [0], "r+", ms=12, mew=1.5, label="−1")
    vmv = result["margins"]["true"].vector_margin
    ax.plot(-1 + vmv * circle.real, vmv * circle.imag, "r--", lw=0.8,
            label=f"VM = {vmv:.3g} (true plant)")
    for k, (label, data) in enumerate(result["nyquist"].items()):
        # break the curve where it runs off to infinity (poles of Cv at 0 and ±jω of the design)
        g = np.where(data.magnitude < 1e3, data.response, np.nan)
        (line,) = ax.plot(g.real, g.imag, lw=1.2, label=f"G(jω), {label} plant")
        marks = result["nyquist_markers"][label]
        g0 = marks.response
        # in the window, and not in the knot of high frequencies at the origin
        seen = ((g0.real > NYQUIST_RE[0]) & (g0.real < NYQUIST_RE[1]) & (g0.imag > NYQUIST_IM[0])
                & (g0.imag < NYQUIST_IM[1]) & (np.abs(g0) > MARKER_MIN_GAIN))
        ax.plot(marks.response.real[seen], marks.response.imag[seen], "o", ms=4,
                color=line.get_color(), label=f"ω = 1, 2, 5 × 10ⁿ rad/s, {label}")
        if k == 0:  # frequencies written next to the true plant's markers only
            for w, g in zip(marks.omega[seen], g0[seen], strict=True):
                ax.annotate(f"{w:g}", (g.real, g.imag), xytext=(4, 3),
                            textcoords="offset points", fontsize=9, color=line.get_color())
    ax.set_xlim(*NYQUIST_RE)
    ax.set_ylim(*NYQUIST_IM)
    ax.set_aspect("equal")
    ax.set_xlabel("Re G(jω)")
    ax.set_ylabel("Im G(jω)")
    ax.set_title(f"{title}: Nyquist plot of G = P·Cv (numbers: ω in rad/s)", fontsize=10)
    ax.grid(True, alpha=0.3)
    fig.legend(loc="upper left", bbox_to_anchor=(0.66, 0.93), fontsize=9, frameon=False)
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _disturbance_figure(plt: Any, path: Path, dist: dict[str, Any], title: str) -> None:
    """|T_yd(jω)| with each rejected frequency on the grid and marked with its depth."""
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    magnitude = np.asarray(dist["magnitude"])
    ax.loglog(dist["omega"], np.where(magnitude > 0, magnitude, np.nan), lw=1.2,
              label="|T_yd(jω)|, true plant")
    for k, w in enumerate(dist["rejected"]):
        depth = float(magnitude[np.searchsorted(dist["omega"], w)])
        ax.axvline(w, color="tab:red", lw=0.8, ls="--",
                   label="rejected frequencies (poles of Cv)" if k == 0 else None)
        # an exact zero has no place on a log axis: its label goes to the bottom of the axes
        where, coords = (((w, depth), "data") if depth > 0
                         else ((w, 0.02), ("data", "axes fraction")))
        ax.annotate(f"ω = {w:g}: {depth:.1e}", where, xycoords=coords, xytext=(5, 0),
                    textcoords="offset points", fontsize=9, color="tab:red", va="bottom",
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.85, "pad": 1})
    ax.set_xlabel("ω [rad/s]")
    ax.set_ylabel("|T_yd(jω)| [(rad/s)/(N·m)]")
    ax.set_title(f"{title}: load disturbance to velocity (true plant)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _robustness_figure(plt: Any, path: Path, robustness: dict[str, Any], setup: Any) -> None:
    """|Δm(jω)| of every member against 1/|T0(jω)| per family (Fig. 3.10)."""
    fig, axes = plt.subplots(len(robustness), 1, figsize=(7, 3.2 * len(robustness)),
                             layout="constrained", squeeze=False)
    from matplotlib.collections import LineCollection

    for ax, (name, (_, rob)) in zip(axes[:, 0], robustness.items(), strict=True):
        ax.set_xscale("log")
        ax.set_yscale("log")
        delta = np.where(np.asarray(rob.delta) > 0, rob.delta, np.nan)  # log axes: drop zeros
        curves = np.stack([np.broadcast_to(rob.omega, delta.shape), delta], axis=-1)
        colors = ["tab:red" if stable else "k" for stable in rob.stable]
        members = LineCollection(curves, colors=colors, linewidths=0.6, alpha=0.5)
        members.set_in_layout(False)  # the layout need not measure thousands of curves
        ax.add_collection(members)
        ax.plot(rob.omega, rob.bound, color="tab:blue", lw=1.8, label="1/|T0(jω)|")
        ax.autoscale_view()
        ax.plot([], [], color="tab:red", lw=0.8, label="|Δm(jω)|, stable member")
        if not rob.all_stable:
            ax.plot([], [], color="k", lw=0.8, label="|Δm(jω)|, unstable member")
        ax.set_title(f"{setup.config.source}: {name} ({len(rob.labels)} plants)", fontsize=9)
        ax.set_ylabel("magnitude")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="lower right", fontsize=9)
    axes[-1, 0].set_xlabel("ω [rad/s]")
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _vm_map_figure(plt: Any, path: Path, vm: Any, setup: Any) -> None:
    """VM over (K, Td) with the unstable region blank and the stability boundary (Fig. 3.7)."""
    K, Td = np.asarray(vm.K), np.asarray(vm.Td)
    stable = np.asarray(vm.stable, dtype=bool)
    values = np.where(stable, np.asarray(vm.vm, dtype=float), np.nan)
    fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    if K.size >= 2 and Td.size >= 2:
        filled = ax.contourf(Td, K, values, levels=12, cmap="viridis")
        fig.colorbar(filled, ax=ax, label="vector margin")
        if stable.any() and not stable.all():
            ax.contour(Td, K, stable.astype(float), levels=[0.5], colors="r", linewidths=1.5)
    ax.plot([setup.model.Td], [setup.model.K], "w*", ms=14, mec="k", label="model")
    ax.plot([setup.true_plant.Td], [setup.true_plant.K], "o", mfc="none", mec="r", ms=10,
            label="true plant")
    ax.set_xlabel("true Td [s]")
    ax.set_ylabel("true K")
    ax.set_title(f"{setup.config.source}: vector margin, controller fixed (red: stability "
                 "boundary)", fontsize=9)
    ax.legend(loc="upper right")
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)
