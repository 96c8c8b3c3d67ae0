"""``smithpred identify data.csv --n-modes N --out arm.toml``: an arm file from measurements.

Reads a CSV with a header row: columns ``t,u,y`` (time s, torque, velocity; fitted by
:func:`smithpred.identify_time_response`) or, with ``--frequency-response``, ``omega,re,im``
(rad/s and the complex torque-to-velocity response; fitted by
:func:`smithpred.identify_frequency_response`, weighted by an optional ``std`` column). Writes
the arm file (``[plant]`` = the fit, ``[plant.uncertainty]`` = the half-widths of the
confidence intervals relative to the values, the design of 2.3.3 to start from) and
``fit.png`` (data against model) next to it. Nothing is written when the data are refused.
Reading, fitting and the JSON are :mod:`smithpred.config.identify_report`'s, shared with the
web API.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..config.identify_report import (
    FREQUENCY_COLUMNS,
    TIME_COLUMNS,
    csv_columns,
    identified_arm_toml,
    identify_columns,
    identify_report,
    relative_uncertainty,
)
from ..errors import InvalidParameterError
from .armfile import print_json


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
    """The named numeric columns of a CSV file with a header row (:func:`csv_columns`)."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InvalidParameterError("data", str(path), f"cannot be read ({exc.strerror})") \
            from exc
    except UnicodeDecodeError as exc:
        raise InvalidParameterError("data", str(path), "must be a UTF-8 text CSV file") from exc
    return csv_columns(text, str(path), required, optional)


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


def run(args: argparse.Namespace) -> int:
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
    cols = read_columns(args.data, *(FREQUENCY_COLUMNS if args.frequency_response
                                     else TIME_COLUMNS))
    fit = identify_columns(cols, args.frequency_response, args.n_modes, args.periods)
    rel, capped = relative_uncertainty(fit, level)  # validates the level before any writing
    png = out.parent / "fit.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(identified_arm_toml(fit, rel, args.data.name, level), encoding="utf-8")
    if args.frequency_response:
        _plot_frequency(png, cols["omega"], cols["re"] + 1j * cols["im"], fit)
    else:
        _plot_time(png, cols["t"], cols["y"], fit)
    rep = identify_report(fit, rel, capped, level, {"arm": str(out), "figure": str(png)})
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
