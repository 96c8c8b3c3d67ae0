"""The designed controller of an arm file as JSON: one code path for ``smithpred design --json``
and the web API's ``/api/design``."""

from __future__ import annotations

from typing import Any

from .build import ArmSetup
from .jsonout import complex_json, number_json, tf_json
from .keys import arm_keys

__all__ = ["design_report"]

_SECTIONS = {
    "constant": "2.3.1",
    "constant_ramp": "2.3.2",
    "constant_sinusoid": "2.3.3",
    "constant_ramp_sinusoid": "2.3.4",
    "general": "general internal-model design",
}


def _design_parameters(spec: Any) -> dict[str, Any]:
    if spec.kind == "general":
        return {
            "a": spec.a,
            "system_type": spec.system_type,
            "sinusoids": [{"omega": s.omega, "multiplicity": s.multiplicity}
                          for s in spec.sinusoids],
            "free_poles": complex_json(spec.all_free_poles()),
        }
    names = {"constant": ("a",), "constant_ramp": ("a", "e"),
             "constant_sinusoid": ("a", "e", "f", "omega_d"),
             "constant_ramp_sinusoid": ("a", "e", "f", "n", "omega_d")}[spec.kind]
    return {name: getattr(spec, name) for name in names}


def design_report(setup: ArmSetup) -> dict[str, Any]:
    """The designed controller of an arm: what ``smithpred design --json`` prints and the web
    API's ``/api/design`` returns.

    Parameters
    ----------
    setup : ArmSetup
        The built arm (:func:`smithpred.config.build`).

    Returns
    -------
    dict
        JSON-ready: the design (Q, C0, T0 of (2.8), closed-loop poles, interpolation residual),
        the controller Cv of (2.3), the reference filter (2.5), the Padé implementation (2.4)
        and, for a design with internal-model sinusoids, the Padé-consistent design
        (``pade_consistent``, None otherwise).

    Raises
    ------
    ConfigError
        If the Padé implementation is refused (naming ``controller.pade_order``).

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, build, parse_config
    >>> rep = design_report(build(parse_config(EXAMPLE_TOML, "arm.toml")))
    >>> rep["design"]["section"], rep["filter"]["omega_h"], rep["pade"]["order"]
    ('2.3.3', 0.48, 2)
    """
    from ..design import pade_implementation

    cfg = setup.config
    d = setup.design
    c = setup.controller
    with arm_keys(cfg, "pade"):
        pade = pade_implementation(c, order=cfg.controller.pade_order)
        consistent = _pade_consistent(c, cfg.controller.pade_order) if d.sinusoids else None
    residuals = d.verify()
    r0 = cfg.controller.R0_hat
    return {
        "file": cfg.source,
        "design": {
            "kind": cfg.design.kind,
            "section": _SECTIONS[cfg.design.kind],
            "parameters": _design_parameters(cfg.design),
            "Td_hat": d.Td_hat,
            "coefficients": {k: float(v) for k, v in d.coefficients.items()},
            "Q": tf_json(d.Q),
            "C0": tf_json(d.C0),
            "T0": {"num": [float(x) for x in d.T0_numerator],
                   "den": [float(x) for x in d.T0_denominator], "delay": d.Td_hat},
            "closed_loop_poles": complex_json(d.closed_loop_poles),
            "T0_real_zeros": [float(z) for z in d.T0_real_zeros],
            "interpolation_residual_max_relative": number_json(residuals.max_relative),
            "condition_number": number_json(d.condition_number),
        },
        "controller": {
            "K_hat": c.K_hat,
            "Td_hat": c.Td_hat,
            "eps": c.eps if r0 is not None else None,
            "R0_hat": None if r0 is None else {
                "omega0": r0.omega0, "zeta0": r0.zeta0,
                "modes": [vars(m) for m in r0.modes],
            },
            "Cv_states": c.Cv.nstates,
            "Cv_delays": list(c.Cv.delays),
        },
        "filter": {"omega_h": setup.omega_h},
        "pade": _pade_json(pade),
        "pade_consistent": consistent,
    }


def _pade_consistent(controller: Any, order: int) -> dict[str, Any]:
    """The design re-solved for the Padé predictor and its implementation (issue: 2.4 moves
    the internal-model poles off the axis)."""
    from dataclasses import replace

    from ..design import pade_consistent_design, pade_implementation

    d = pade_consistent_design(controller.design, order)
    impl = pade_implementation(replace(controller, design_or_C0=d), order=order)
    return {
        "order": order,
        "C0": tf_json(d.C0),
        "interpolation_residual_max_relative": number_json(d.verify().max_relative),
        "pade": _pade_json(impl),
    }


def _pade_json(pade: Any) -> dict[str, Any]:
    from ..design.display import half_plane

    return {
        "order": pade.order,
        "Cv1": tf_json(pade.Cv1),
        "Cv1_poles": complex_json(pade.Cv1.poles()),
        "Cv_states": int(pade.Cv.nstates),
        "static_gain_compensation": number_json(pade.K1p),
        "compensated": bool(pade.compensated),
        "system_type": int(pade.system_type),
        "sinusoid_poles": [
            {"omega": p.omega, "pole": complex_json([p.pole])[0], "shift": p.shift,
             "half_plane": half_plane(p)}
            for p in pade.sinusoid_poles
        ],
    }
