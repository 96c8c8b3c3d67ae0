"""The sampled-data controller of an arm and its C export: one code path for ``smithpred export
--json`` and the web API's ``/api/export`` and ``/api/export.zip``.

:func:`verified_export` samples the arm's Smith predictor at Ts (:func:`smithpred.discretise`)
and verifies it on the true plant with the exact sampled-data analysis
(:func:`smithpred.digital.verify`), refusing an unstable sampled loop; :func:`write_export`
writes the C controller, its test program and vectors (:func:`smithpred.digital.export_c`) and
``verification.json`` into a directory and returns that file's content (:func:`export_summary`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .analysis_report import margins_json
from .build import ArmSetup
from .jsonout import finite_json, number_json

__all__ = ["PRECISIONS", "VerifiedExport", "export_summary", "verified_export", "write_export"]

#: The C floating-point types of the export.
PRECISIONS = ("double", "float")


@dataclass(frozen=True)
class VerifiedExport:
    """A sampled controller (``controller``) and its verification on the true plant."""

    controller: Any
    verification: Any


def verified_export(setup: ArmSetup, Ts: float) -> VerifiedExport:
    """The arm's controller sampled at ``Ts`` and verified on its true plant over
    ``[simulation]``'s horizon and step.

    Raises
    ------
    InvalidParameterError
        Naming Ts, when Ts >= T̂d or the sampled loop with the true plant is unstable.

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, build, parse_config
    >>> run = verified_export(build(parse_config(EXAMPLE_TOML)), 0.01)
    >>> run.verification.stable, run.controller.N   # T̂d = 0.2 s: a 20-sample window
    (True, 20)
    """
    from ..digital import discretise, require_stable, verify

    dc = discretise(setup.controller, Ts, H=setup.H)
    sim = setup.config.simulation
    v = verify(setup.true_plant, dc, horizon=sim.horizon, dt=sim.dt)
    require_stable(v)
    return VerifiedExport(dc, v)


def export_summary(v: Any, dc: Any, export: Any, precision: str) -> dict[str, Any]:
    """The content of ``verification.json``: the sampled and continuous margins, the exact
    stability verdict of the sampled loop, load rejection, step deviation and the files."""
    return {
        "Ts": v.Ts,
        "precision": precision,
        "stable": bool(v.stable),
        "spectral_radius": v.spectral_radius,
        "window": {"N": dc.N, "f": dc.f, "fractional_delay_error": dc.fractional_delay_error},
        "margins": {"sampled": margins_json(v.margins), "continuous":
                    margins_json(v.continuous_margins)},
        "rejection": [{"frequency": r.frequency, "sampled_gain": number_json(r.sampled_gain),
                       "continuous_gain": number_json(r.continuous_gain)} for r in v.rejection],
        "step_deviation": {"max_abs": number_json(v.step_deviation), "horizon_s": v.horizon_s},
        "aliasing": {"warning": bool(v.aliasing), "nyquist_frequency": v.nyquist_frequency,
                     "fastest_inverse_mode": v.fastest_inverse_mode},
        "state_numbers": dc.state_size,
        "files": sorted(p.name for p in export.header.parent.iterdir()),
        "compile": "cc -std=c99 -Wall -Wextra -Werror -O2 -o test "
                   + " ".join(p.name for p in export.sources) + " -lm",
    }


def write_export(setup: ArmSetup, run: VerifiedExport, directory: Path,
                 precision: str = "double") -> dict[str, Any]:
    """Write the C export of ``run`` and ``verification.json`` into ``directory``; return the
    summary (what ``verification.json`` holds)."""
    from ..digital import export_c

    export = export_c(run.controller, directory, precision=precision, plant=setup.true_plant)
    summary = export_summary(run.verification, run.controller, export, precision)
    (Path(directory) / "verification.json").write_text(
        json.dumps(finite_json(summary), indent=2) + "\n", encoding="utf-8")
    return summary
