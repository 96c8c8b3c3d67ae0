"""``smithpred identify data.csv --n-modes N --out arm.toml``: an arm file from measurements.

Reads a CSV with a header row: columns ``t,u,y`` (time s, torque, velocity; fitted by
:func:`smithpred.identify_time_response`) or, with ``--frequency-response``, ``omega,re,im``
(rad/s and the complex torque-to-velocity response; fitted by
:func:`smithpred.identify_frequency_response`, weighted by an optional ``std`` column). Writes
the arm file (``[plant]`` = the fit, ``[plant.uncertainty]`` = the half-widths of the
confidence intervals relative to the values, the design of 2.3.3 to start from) and
``fit.png`` (data against model) next to it. Nothing is written when the data are refused.
"""

from __future__ import annotations

import argparse
import csv
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidParameterError, PoorFitWarning
from .armfile import number_json, print_json

#: Largest relative uncertainty an arm file accepts is below 1; wider intervals are capped here.
CAP = 0.99


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "identify",
        help="identify the arm from measurements (CSV) and write an arm file with uncertainty",
        description="Fit K, Td, the rigid mode and N flexible pairs (exact delay) to a CSV of "
        "measurements and write an arm file whose [plant] is the fit and whose "
        "[plant.uncertainty] comes from the confidence intervals, plus fit.png next to it.",
    )
    p.add_argument("data", type=Path, help="CSV with header t,u,y (or omega,re,im[,std])")
    p.add_argument("--n-modes", type=int, default=1, help="number of flexible pairs (default 1)")
    p.add_argument("--out", type=Path, required=True, help="the arm file to write")
    p.add_argument("--frequency-response", action="store_true",
                   help="the CSV holds a frequency response: omega,re,im[,std]")
    p.add_argument("--periods", type=int, default=None,
                   help="time data: the number of periods of a periodic input (multisine)")
    p.add_argument("--level", type=float, default=0.95,
                   help="confidence level of [plant.uncertainty] (default 0.95)")
    p.add_argument("--force", action="store_true", help="overwrite the arm file if it exists")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def read_columns(path: Path, required: tuple[str, ...],
                 optional: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """The named numeric columns of a CSV with a header row; errors name the file, row, column."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise InvalidParameterError("data", str(path), f"cannot be read ({exc.strerror})") \
            from exc
    except UnicodeDecodeError as exc:
        raise InvalidParameterError("data", str(path), "must be a UTF-8 text CSV file") from exc
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise InvalidParameterError("data", str(path), "is empty: expected a header row "
                                    f"{','.join(required)} and data rows")
    header = [c.strip().lower() for c in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise InvalidParameterError(
            f"{path} header", ",".join(rows[0]),
            f"must name the columns {','.join(required)} (missing: {', '.join(missing)})")
    out: dict[str, np.ndarray] = {}
    for name in (*required, *(c for c in optional if c in header)):
        j = header.index(name)
        values = []
        for i, row in enumerate(rows[1:], start=2):
            try:
                values.append(float(row[j]))
            except (IndexError, ValueError) as exc:
                cell = row[j] if j < len(row) else "(missing)"
                raise InvalidParameterError(
                    f"{path} row {i}, column {name!r}", cell, "must be a number") from exc
        out[name] = np.array(values)
    if len(rows) < 3:
        raise InvalidParameterError("data", str(path), "holds fewer than 2 data rows")
    return out


def _arm_toml(fit: Any, rel: dict[str, float], source: str, level: float) -> str:
    arm = fit.arm
    eps = min(1e-3, 0.1 / arm.omega_max)
    lines = [
        f"# smithpred arm file identified from {source} (smithpred identify)",
        f"# fit {fit.fit_percent:.2f} %, quality {fit.quality}"
        + (f" ({'; '.join(fit.notes)})" if fit.notes else ""),
        "# [plant] is the fit; [plant.uncertainty] the half-widths of the "
        f"{100 * level:g} % confidence intervals relative to the values.",
        "# The design is the thesis's 2.3.3 (section 3.1) to start from: edit it, then run",
        "#   smithpred design / simulate / analyze on this file.",
        "",
        "[plant]",
        f"K = {arm.K!r}",
        f"Td = {arm.Td!r}",
        f"omega0 = {arm.omega0!r}",
        f"zeta0 = {arm.zeta0!r}",
    ]
    for m in arm.modes:
        lines += ["", "[[plant.modes]]", f"omega_tilde = {m.omega_tilde!r}",
                  f"zeta_tilde = {m.zeta_tilde!r}", f"omega = {m.omega!r}", f"zeta = {m.zeta!r}"]
    lines += ["", "[plant.uncertainty]"]
    lines += [f"{name} = {value!r}" for name, value in rel.items()]
    lines += [
        "", "[design]", 'kind = "constant_sinusoid"', "a = 1.0", "e = 2.0", "f = 3.0",
        "omega_d = 1.5",
        "", "[controller]", f"eps = {eps!r}", 'R0_hat = "plant"',
        "", "[filter]", 'omega_h = "auto"',
        "", "[analysis]",
        f"frequencies = {{min = 0.01, max = {10 * arm.omega_max:.6g}, points = 600}}",
        "", "[analysis.robustness]", 'families = ["one_at_a_time"]', "",
    ]
    return "\n".join(lines)


def _relative(fit: Any, level: float) -> tuple[dict[str, float], list[str]]:
    """``[plant.uncertainty]`` values, capped so that the arm file accepts them."""
    values = fit.arm.parameters()
    rel, capped = {}, []
    for name, r in fit.relative_uncertainty(level).items():
        cap = CAP
        if name.startswith("zeta"):
            cap = min(CAP, (1.0 - 1e-9) / values[name] - 1.0)
        if not r <= cap:
            capped.append(name)
            r = cap
        rel[name] = float(r)
    return rel, capped


def _plot_frequency(path: Path, omega: np.ndarray, H: np.ndarray, fit: Any) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w = np.geomspace(omega[0], omega[-1], 800)
    P = fit.arm.transfer_function().frequency_response(w)
    Pd = fit.arm.transfer_function().frequency_response(omega)
    # phase of the model: rational part's phase minus omega·Td (no unwrapping of samples)
    R = fit.arm.R0.frequency_response(w)
    ph = np.degrees(np.unwrap(np.angle(R)) - np.pi / 2 - w * fit.arm.Td)
    # data: the model's phase plus the exact angle of data/model (no unwrapping of the data)
    phd = np.interp(omega, w, ph) + np.degrees(np.angle(H / Pd))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    a1.loglog(omega, np.abs(H), ".", ms=3, label="data")
    a1.loglog(w, np.abs(P), "-", lw=1.2, label="fit")
    a1.set_ylabel("|P(jω)|")
    a1.legend()
    a1.set_title(f"identified arm: fit {fit.fit_percent:.1f} %, {fit.quality}")
    a2.semilogx(omega, phd, ".", ms=3)
    a2.semilogx(w, ph, "-", lw=1.2)
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel("ω (rad/s)")
    for ax in (a1, a2):
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_time(path: Path, t: np.ndarray, y: np.ndarray, fit: Any) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model = y - fit.residuals
    last = t >= t[-1] - min(2.0, 0.25 * (t[-1] - t[0]))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6))
    a1.plot(t[last], y[last], lw=0.8, label="data y")
    a1.plot(t[last], model[last], lw=1.0, label="model (with fitted offset and drift)")
    a1.set_ylabel("velocity")
    a1.set_xlabel("t (s), end of the record")
    a1.legend(loc="upper right")
    a1.set_title(f"identified arm: fit {fit.fit_percent:.1f} %, {fit.quality}")
    a2.plot(t, fit.residuals, lw=0.5, color="C3")
    a2.set_ylabel("residual (whole record)")
    a2.set_xlabel("t (s)")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(fit: Any, rel: dict[str, float], capped: list[str], level: float,
           files: dict[str, str]) -> dict[str, Any]:
    """Everything the command prints, as a JSON-ready dict."""
    ci = fit.ci(level)
    values = fit.arm.parameters()
    return {
        "parameters": {name: {"value": values[name], "std": number_json(fit.std[name]),
                              "ci": [ci[name].lower, ci[name].upper],
                              "relative_uncertainty": rel[name]} for name in values},
        "level": level,
        "fit_percent": fit.fit_percent,
        "noise_scale": fit.noise_scale,
        "quality": fit.quality,
        "notes": list(fit.notes),
        "capped": capped,
        "files": files,
    }


def run(args: argparse.Namespace) -> int:
    import smithpred as sp

    out: Path = args.out
    if out.is_dir():
        print(f"smithpred identify: error: --out {out} is a directory; give a file name",
              file=sys.stderr)
        return 2
    if out.exists() and not args.force:
        print(f"smithpred identify: error: {out} exists; use --force to overwrite it",
              file=sys.stderr)
        return 2
    level = float(args.level)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PoorFitWarning)
        if args.frequency_response:
            cols = read_columns(args.data, ("omega", "re", "im"), ("std",))
            H = cols["re"] + 1j * cols["im"]
            weights = 1.0 / cols["std"] if "std" in cols else None
            fit = sp.identify_frequency_response(cols["omega"], H, n_modes=args.n_modes,
                                                 weights=weights)
        else:
            cols = read_columns(args.data, ("t", "u", "y"))
            fit = sp.identify_time_response(cols["t"], cols["u"], cols["y"],
                                            n_modes=args.n_modes, periods=args.periods)
    for w in caught:
        if not issubclass(w.category, PoorFitWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    fit.ci(level)  # validates the level before anything is written
    rel, capped = _relative(fit, level)
    png = out.parent / "fit.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(_arm_toml(fit, rel, args.data.name, level), encoding="utf-8")
    if args.frequency_response:
        _plot_frequency(png, cols["omega"], H, fit)
    else:
        _plot_time(png, cols["t"], cols["y"], fit)
    rep = report(fit, rel, capped, level, {"arm": str(out), "figure": str(png)})
    if args.json:
        print_json(rep)
        return 0
    print(f"identified {args.data} with {args.n_modes} flexible pair(s): fit "
          f"{fit.fit_percent:.2f} %, quality {fit.quality}")
    for note in fit.notes:
        print(f"  poor fit: {note}")
    print(f"  {'parameter':<12} {'value':>12} {'std':>11}   {100 * level:g} % interval")
    for name, p in rep["parameters"].items():
        sd = "inf" if p["std"] is None else f"{p['std']:.4g}"
        print(f"  {name:<12} {p['value']:>12.6g} {sd:>11}   [{p['ci'][0]:.6g}, {p['ci'][1]:.6g}]")
    if capped:
        print(f"  intervals wider than the arm file accepts, capped: {', '.join(capped)}")
    print(f"wrote {out} and {png}; next: smithpred design {out}")
    return 0
