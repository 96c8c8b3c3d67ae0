"""Short printed summaries of designs and controllers (what is rejected, C0, poles).

Each design result and controller prints a few lines instead of its dataclass fields: what it
rejects, its C0 and the closed-loop poles it places; the Padé implementation says where its
internal-model poles went and whether any is in the right half-plane.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..lti.display import polynomial_text, roots_text

__all__ = ["tf_text", "rejects_text", "velocity_design_text", "smith_predictor_text",
           "pade_text", "half_plane", "position_design_text", "matausek_micic_text"]


def tf_text(tf: Any) -> str:
    """``(num) / (den)`` of a SISO ``control.TransferFunction`` (4 significant digits)."""
    num = np.asarray(tf.num[0][0], float)
    den = np.asarray(tf.den[0][0], float)
    num, den = num / den[0], den / den[0]
    n, d = polynomial_text(num), polynomial_text(den)
    return f"({n}) / ({d})" if d != "1" else n


def rejects_text(system_type: int, sinusoids: tuple) -> str:
    """``constants and ramps (type 2), sinusoids at 1.5 rad/s``."""
    kinds = {0: None, 1: "constants (type 1)", 2: "constants and ramps (type 2)"}
    parts = [kinds.get(system_type, f"polynomials of degree < {system_type} (type "
                                    f"{system_type})")]
    if sinusoids:
        waves = ", ".join(f"{w:.4g}" + (f" (x{m})" if m > 1 else "") for w, m in sinusoids)
        parts.append(f"sinusoids at {waves} rad/s")
    parts = [p for p in parts if p]
    return ", ".join(parts) if parts else "no disturbance model (type 0)"


def velocity_design_text(d: Any) -> str:
    """Summary of a :class:`~smithpred.design.velocity.VelocityDesign`."""
    zeros = ", ".join(f"{z:.4g}" for z in d.T0_real_zeros) or "none"
    return "\n".join([
        f"VelocityDesign {d.name} (a = {d.a:.4g}, T̂d = {d.Td_hat:.4g} s): rejects "
        + rejects_text(d.system_type, d.sinusoids),
        f"  C0(s) = {tf_text(d.C0)}",
        f"  closed-loop poles: {roots_text(d.closed_loop_poles)}; real zeros of T0: {zeros}",
    ])


def smith_predictor_text(c: Any) -> str:
    """Summary of a :class:`~smithpred.design.smith.SmithPredictor`."""
    inverse = ("no R̂ε^(-1) (rigid plant model)" if c.modes_hat is None
               else f"R̂ε^(-1) of {len(c.modes_hat.modes)} flexible mode(s), ε = {c.eps:.4g}")
    d = c.design
    what = (f"design {d.name}: rejects {rejects_text(d.system_type, d.sinusoids)}"
            if d is not None else "C0 given directly")
    return "\n".join([
        f"SmithPredictor Cv (2.3): K̂ = {c.K_hat:.4g}, T̂d = {c.Td_hat:.4g} s, {inverse}",
        f"  {what}",
        f"  C0(s) = {tf_text(c.C0)}",
    ])


def pade_text(p: Any) -> str:
    """Summary of a :class:`~smithpred.design.implementation.PadeImplementation`."""
    poles = np.roots(np.asarray(p.Cv1.den[0][0], float))
    lines = [
        f"PadeImplementation (order {p.order}, 2.4): Cv1 of degree {poles.size}, type "
        f"{p.system_type} kept; K1p = {p.K1p:.6g} "
        f"({'applied' if p.compensated else 'not applied'})",
        f"  poles of Cv1: {roots_text(poles, tol=1e-12)}",
    ]
    for shift in p.sinusoid_poles:
        z = shift.pole
        if half_plane(shift) == "on the axis":
            lines.append(f"  pole at j{shift.omega:.4g} kept on the axis (to rounding)")
            continue
        sign = "+" if z.imag >= 0 else "-"
        lines.append(f"  pole at j{shift.omega:.4g} moved to {z.real:.3g} {sign} "
                     f"{abs(z.imag):.6g}j (by {shift.shift:.3g} rad/s, {half_plane(shift)})")
    unstable = [s for s in p.sinusoid_poles if half_plane(s) == "right half-plane"]
    if unstable:
        lines.append(f"  warning: {len(unstable)} internal-model pole(s) in the right half-plane: "
                     "the rational Cv1 is unstable on its own;")
        lines.append("  sp.design.pade_consistent_design(design, order) keeps them on the axis")
    return "\n".join(lines)


def half_plane(shift: Any) -> str:
    """Where a moved internal-model pole lies: on the axis to rounding (|Re| <= 1e-10·ω),
    or in the right or left half-plane."""
    re = shift.pole.real
    if abs(re) <= 1e-10 * shift.omega:
        return "on the axis"
    return "right half-plane" if re > 0 else "left half-plane"


def position_design_text(p: Any) -> str:
    """Summary of a :class:`~smithpred.design.position.PositionDesign`."""
    q = "" if p.q is None else f", q = {p.q:.4g}"
    return "\n".join([
        f"PositionDesign ({p.approach}, 2.6): p = {p.p:.4g}{q}, T̂d = {p.Td_hat:.4g} s",
        f"  C0p(s) = {tf_text(p.C0p)}",
        f"  poles of Tp: {roots_text(p.poles)}",
    ])


def matausek_micic_text(m: Any) -> str:
    """Summary of a :class:`~smithpred.design.benchmark.MatausekMicic` controller."""
    inverse = "no R̂ε^(-1)" if m.modes_hat is None else f"R̂ε^(-1) with ε = {m.eps:.4g}"
    return (f"MatausekMicic (Fig. 3.1): K̂ = {m.K_hat:.4g}, L = {m.L:.4g} s, Tr = {m.Tr:.4g} s, "
            f"Kr = {m.Kr:.4g}, {inverse}; Cd = {m.Cd!r}")
