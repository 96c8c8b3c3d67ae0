"""Controller design for the velocity loop (2.3)-(2.5): Youla parametrisation, internal-model
interpolation designs, the Smith predictor, the reference filter and the Padé implementation."""

from .implementation import (
    PadeImplementation,
    SinusoidPoleShift,
    Table21,
    Table21Row,
    pade_implementation,
    table_2_1,
)
from .interpolation import ConditionResiduals, InterpolationCondition
from .reference import default_cutoff, reference_filter
from .smith import SmithPredictor, VelocityController, moving_integral, velocity_loop
from .velocity import (
    VelocityDesign,
    constant_ramp_rejection,
    constant_ramp_sinusoid_rejection,
    constant_rejection,
    constant_sinusoid_rejection,
    internal_model_design,
)
from .youla import YoulaFactors, c0_from_q, youla_factors

__all__ = [
    "ConditionResiduals",
    "InterpolationCondition",
    "PadeImplementation",
    "SinusoidPoleShift",
    "SmithPredictor",
    "Table21",
    "Table21Row",
    "VelocityController",
    "VelocityDesign",
    "YoulaFactors",
    "c0_from_q",
    "constant_ramp_rejection",
    "constant_ramp_sinusoid_rejection",
    "constant_rejection",
    "constant_sinusoid_rejection",
    "default_cutoff",
    "internal_model_design",
    "moving_integral",
    "pade_implementation",
    "reference_filter",
    "table_2_1",
    "velocity_loop",
    "youla_factors",
]
