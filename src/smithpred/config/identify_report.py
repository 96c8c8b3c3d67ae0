"""Identification of an arm from measurements: one code path for ``smithpred identify --json``
and the web API's ``/api/identify``.

:func:`csv_columns` reads the CSV (a header row, then numbers: ``t,u,y`` or ``omega,re,im[,std]``)
from its text, naming the row and column of a bad cell; :func:`identify_columns` fits the arm
(:func:`smithpred.identify_time_response` or :func:`smithpred.identify_frequency_response`);
:func:`relative_uncertainty` turns the confidence intervals into ``[plant.uncertainty]`` values
an arm file accepts, :func:`identify_report` is the JSON of the fit and
:func:`identified_arm_toml` the arm file written from it.
"""

from __future__ import annotations

import csv
import io
import warnings
from typing import Any

import numpy as np

from ..errors import InvalidParameterError, PoorFitWarning
from .jsonout import number_json

__all__ = ["CAP", "FREQUENCY_COLUMNS", "TIME_COLUMNS", "csv_columns", "identified_arm_toml",
           "identify_columns", "identify_report", "relative_uncertainty"]

#: Largest relative uncertainty an arm file accepts is below 1; wider intervals are capped here.
CAP = 0.99

#: The columns of the two CSV kinds: (required, optional).
TIME_COLUMNS = (("t", "u", "y"), ())
FREQUENCY_COLUMNS = (("omega", "re", "im"), ("std",))


def csv_columns(text: str, source: str, required: tuple[str, ...],
                optional: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    r"""The named numeric columns of a CSV text with a header row; errors name ``source`` (the
    file), the row and the column.

    Examples
    --------
    >>> cols = csv_columns("t,u,y\n0,1,2\n0.1,1,3\n", "run.csv", ("t", "u", "y"))
    >>> cols["y"].tolist()
    [2.0, 3.0]
    """
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise InvalidParameterError("data", source, "is empty: expected a header row "
                                    f"{','.join(required)} and data rows")
    header = [c.strip().lower() for c in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise InvalidParameterError(
            f"{source} header", ",".join(rows[0]),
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
                    f"{source} row {i}, column {name!r}", cell, "must be a number") from exc
        out[name] = np.array(values)
    if len(rows) < 3:
        raise InvalidParameterError("data", source, "holds fewer than 2 data rows")
    return out


def identify_columns(cols: dict[str, np.ndarray], frequency_response: bool, n_modes: int,
                     periods: int | None = None) -> Any:
    """The :class:`smithpred.identify.IdentificationResult` of the columns of
    :func:`csv_columns` (a poor fit is said in its notes; other warnings pass through)."""
    import smithpred as sp

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PoorFitWarning)
        if frequency_response:
            H = cols["re"] + 1j * cols["im"]
            weights = 1.0 / cols["std"] if "std" in cols else None
            fit = sp.identify_frequency_response(cols["omega"], H, n_modes=n_modes,
                                                 weights=weights)
        else:
            fit = sp.identify_time_response(cols["t"], cols["u"], cols["y"], n_modes=n_modes,
                                            periods=periods)
    for w in caught:
        if not issubclass(w.category, PoorFitWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return fit


def relative_uncertainty(fit: Any, level: float) -> tuple[dict[str, float], list[str]]:
    """``[plant.uncertainty]`` values at the confidence ``level``, capped so that the arm file
    accepts them, and the names of those capped."""
    fit.ci(level)  # validates the level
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


def identified_arm_toml(fit: Any, rel: dict[str, float], source: str, level: float) -> str:
    """The arm file of a fit: ``[plant]`` the fit, ``[plant.uncertainty]`` ``rel``, the design
    of 2.3.3 to start from."""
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


def identify_report(fit: Any, rel: dict[str, float], capped: list[str], level: float,
                    files: dict[str, str]) -> dict[str, Any]:
    """Everything ``smithpred identify`` prints, as a JSON-ready dict (``files``: what it
    wrote)."""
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
