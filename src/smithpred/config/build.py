"""Build the library objects an arm file describes: plants, design, controller and filter.

Nothing is computed here: every object comes from :mod:`smithpred.plant` and
:mod:`smithpred.design`. A library error (for example an ill-conditioned design) is reported as a
:class:`~smithpred.config.reader.ConfigError` naming the arm-file key it came from
(:mod:`smithpred.config.keys`), and modelling warnings
(:class:`~smithpred.errors.ModellingAssumptionWarning`) are collected as text for the command
line to print.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from ..errors import ModellingAssumptionWarning
from ..lti import DelayLTI
from ..plant import FlexibleArm
from .keys import arm_keys
from .schema import ArmConfig, DesignSpec, FlexibleSpec, PlantSpec

__all__ = ["ArmSetup", "build", "build_arm"]

T = TypeVar("T")


@dataclass(frozen=True, eq=False)
class ArmSetup:
    """The objects an arm file describes.

    Attributes
    ----------
    config : ArmConfig
        The validated file.
    model : FlexibleArm
        The plant model P0 ([plant]): the nominal plant of the robustness analysis.
    true_plant : FlexibleArm
        The plant used for responses and margins ([plant.true], default the model).
    design : VelocityDesign
        The internal-model design of C0 ([design], solved for T̂d).
    controller : SmithPredictor
        Cv of (2.3) ([controller]).
    H : DelayLTI or None
        The reference filter (2.5) ([filter]), None for H = 1.
    omega_h : float or None
        Its cut-off frequency (rad/s).
    warnings : tuple of str
        Modelling-assumption warnings raised while building.
    """

    config: ArmConfig
    model: FlexibleArm
    true_plant: FlexibleArm
    design: Any
    controller: Any
    H: DelayLTI | None
    omega_h: float | None
    warnings: tuple[str, ...]


def build_arm(spec: PlantSpec | FlexibleSpec, K: float | None = None,
              Td: float | None = None) -> FlexibleArm:
    """A :class:`FlexibleArm` from a [plant]-like spec (K, Td taken from ``spec`` if absent)."""
    modes = tuple((m.omega_tilde, m.zeta_tilde, m.omega, m.zeta) for m in spec.modes)
    return FlexibleArm(
        K=spec.K if K is None else K,
        Td=spec.Td if Td is None else Td,
        omega0=spec.omega0,
        zeta0=spec.zeta0,
        modes=modes,
    )


def _design(spec: DesignSpec, Td_hat: float) -> Any:
    from .. import design as d

    if spec.kind == "constant":
        return d.constant_rejection(spec.a, Td_hat)
    if spec.kind == "constant_ramp":
        return d.constant_ramp_rejection(spec.a, spec.e, Td_hat)
    if spec.kind == "constant_sinusoid":
        return d.constant_sinusoid_rejection(spec.a, spec.e, spec.f, spec.omega_d, Td_hat)
    if spec.kind == "constant_ramp_sinusoid":
        return d.constant_ramp_sinusoid_rejection(
            spec.a, spec.e, spec.f, spec.n, spec.omega_d, Td_hat
        )
    return d.internal_model_design(
        Td_hat,
        spec.a,
        system_type=spec.system_type,
        sinusoids=tuple((s.omega, s.multiplicity) for s in spec.sinusoids),
        free_poles=spec.all_free_poles(),
    )


def _in_section(config: ArmConfig, section: str, make: Callable[[], T]) -> T:
    with arm_keys(config, section):
        return make()


def build(config: ArmConfig) -> ArmSetup:
    """Build the model, true plant, design, controller and filter of ``config``.

    Raises
    ------
    ConfigError
        If the library refuses a value (the issue names the section: ``design``, ...).
    """
    from ..design import SmithPredictor
    from ..design.reference import reference_filter

    c = config.controller
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = _in_section(config, "plant", lambda: build_arm(config.plant))
        true_plant = _in_section(config, "plant.true", lambda: build_arm(config.true_plant))
        design = _in_section(config, "design", lambda: _design(config.design, c.Td_hat))
        modes_hat = None if c.R0_hat is None else _in_section(
            config, "controller.R0_hat",
            lambda: build_arm(c.R0_hat, K=c.K_hat, Td=c.Td_hat),
        )
        controller = _in_section(
            config, "controller",
            lambda: SmithPredictor(design, K_hat=c.K_hat, Td_hat=c.Td_hat, modes_hat=modes_hat,
                                   eps=c.eps),
        )
        f = config.filter
        omega_h = None
        H = None
        if f.mode != "none":
            omega_h = f.omega_h
            H = _in_section(
                config, "filter",
                lambda: reference_filter(omega_h=omega_h, design=None if omega_h else design),
            )
            if omega_h is None:  # "auto": the cut-off the library chose, read off H's pole
                omega_h = -float(H.poles_rational()[0].real)
    notes = tuple(dict.fromkeys(str(w.message) for w in caught
                                if issubclass(w.category, ModellingAssumptionWarning)))
    return ArmSetup(config, model, true_plant, design, controller, H, omega_h, notes)

