"""The tuning of an arm file's design by its ``[tune]`` table: one code path for ``smithpred tune
--json`` and the web API's ``/api/tune/stream``.

:func:`tune_arm` runs :func:`smithpred.tune` on the arm's model with the ``[tune]`` table
(:mod:`smithpred.config.tune`): the kind (default ``design.kind``), ω_d and a general design's
internal model held at the file's values unless ``[tune.fixed]`` says otherwise, the family from
``[plant.uncertainty]``, the controller's K̂, T̂d, ε. :func:`tune_report` is the JSON of the
result, :func:`tuned_parameters` the ``[design]`` values of the tuned arm file.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .analysis_report import _family_members
from .build import ArmSetup
from .jsonout import number_json
from .reader import ConfigError, Issue
from .schema import DESIGN_PARAMETERS

__all__ = ["TunedArm", "tune_arm", "tune_report", "tuned_parameters"]


@dataclass(frozen=True)
class TunedArm:
    """The :class:`smithpred.tune.TuneResult` of an arm file and the design kind tuned."""

    result: Any
    kind: str


def tune_arm(setup: ArmSetup, progress: Callable[[int, int], Any] | None = None) -> TunedArm:
    """Tune the design of ``setup`` as its ``[tune]`` table asks.

    Raises
    ------
    ConfigError
        When the file has no ``[tune]`` table, or (at ``tune``) when the library refuses the
        problem (bad bounds, infeasible constraints, work over the limits).
    """
    import smithpred as sp

    cfg = setup.config
    spec = cfg.tune
    if spec is None:
        raise ConfigError(cfg.source, [Issue("tune", "missing (required by `smithpred tune`: a "
                                             "[tune] table with bounds and constraints)")])
    kind = spec.kind or cfg.design.kind
    fixed = dict(spec.fixed)
    if kind.endswith("sinusoid") and "omega_d" not in fixed:
        w = getattr(cfg.design, "omega_d", None)
        if w is not None:
            fixed["omega_d"] = w
    if kind == "general" and cfg.design.kind == "general":
        fixed.setdefault("system_type", cfg.design.system_type)
        fixed.setdefault("sinusoids", [(s.omega, s.multiplicity) for s in cfg.design.sinusoids])
    c = cfg.controller
    try:
        family = None if spec.family is None else _family_members(setup, spec.family, None)
        result = sp.tune(setup.model, kind, fixed=fixed, bounds=dict(spec.bounds),
                         objective=spec.objective, constraints=dict(spec.constraints),
                         family=family, K_hat=c.K_hat, Td_hat=c.Td_hat,
                         eps=c.eps, seed=spec.seed, maxiter=spec.maxiter, popsize=spec.popsize,
                         progress=progress)
    except sp.errors.SmithPredError as exc:
        raise ConfigError(cfg.source, [Issue("tune", str(exc))]) from None
    return TunedArm(result, kind)


def tuned_parameters(kind: str, result: Any) -> dict[str, Any]:
    """The ``[design]`` values of the tuned design (a general design's internal model too)."""
    if kind == "general":
        d = result.design
        return {"a": d.a, "system_type": d.system_type, "sinusoids": d.sinusoids,
                "free_poles": d.free_poles}
    return {k: result.parameters[k] for k in DESIGN_PARAMETERS[kind]}


def tune_report(setup: ArmSetup, tuned: TunedArm) -> dict[str, Any]:
    """The JSON of a tuning (``tune.json``): parameters, objective, margins, constraints met,
    the evaluations spent and the Pareto front."""
    result = tuned.result
    m = result.margins
    return {
        "file": setup.config.source,
        "kind": tuned.kind,
        "objective": result.objective,
        "objective_value": number_json(result.objective_value),
        "parameters": {k: float(v) for k, v in result.parameters.items()},
        "omega_h": number_json(result.omega_h),
        "margins": {"vector_margin": number_json(m.vector_margin),
                    "delay_margin_s": number_json(m.delay_margin_s),
                    "phase_margin_deg": number_json(m.phase_margin_deg),
                    "gain_margin_upper": number_json(m.gain_margin_upper),
                    "stable": bool(m.stable)},
        "constraints": [{"name": c.name, "value": number_json(c.value),
                         "bound": number_json(c.bound), "met": bool(c.met)}
                        for c in result.constraints],
        "evaluations": result.evaluations,
        "expensive_checks": sum(e.verified is not None for e in result.history),
        "time_s": result.time_s,
        "pareto": {"objective": [float(x) for x in result.pareto.objective],
                   "vector_margin": [float(x) for x in result.pareto.vector_margin]},
    }
