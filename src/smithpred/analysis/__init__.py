"""Frequency-domain performance and robustness of delay loops (thesis 3.2.2, 3.3).

Margins of loops with delays (:func:`margins`), Nyquist data, the disturbance transfer
``T_yd``, exact stability verdicts (:func:`is_stable`) and characteristic roots
(:func:`rightmost_roots`) of systems with delays, the vector-margin map of Fig. 3.7, multiplicative
uncertainty and robust stability over parameter families (3.5)-(3.6), with every sweep able to run
on any ``concurrent.futures.Executor``.
"""

from .families import PlantFamily, arm_response, corners, monte_carlo, one_at_a_time
from .level import StabilityLevel, stability_level
from .loops import (
    complementary_sensitivity,
    disturbance_magnitude,
    disturbance_transfer,
    loop_gain,
)
from .margins import GainCrossover, Margins, PhaseCrossover, margins
from .nyquist import NyquistData, nyquist_data
from .plots import bode_plot, nyquist_plot
from .roots import rightmost_roots
from .stability import StabilityReport, is_stable, stability_report

# time-domain plant families (issue 14)
from .time_family import FamilyResponse, FamilyStepInfo, family_step_responses  # noqa: E402
from .uncertainty import (
    MultiplicativeUncertainty,
    RobustStability,
    multiplicative_uncertainty,
    robust_stability,
)
from .vmmap import VectorMarginMap, vector_margin_map
from .weight import uncertainty_envelope, uncertainty_weight

__all__ = [
    "GainCrossover",
    "Margins",
    "MultiplicativeUncertainty",
    "NyquistData",
    "PhaseCrossover",
    "PlantFamily",
    "RobustStability",
    "StabilityReport",
    "VectorMarginMap",
    "arm_response",
    "bode_plot",
    "complementary_sensitivity",
    "corners",
    "disturbance_magnitude",
    "disturbance_transfer",
    "is_stable",
    "loop_gain",
    "margins",
    "monte_carlo",
    "multiplicative_uncertainty",
    "nyquist_data",
    "nyquist_plot",
    "one_at_a_time",
    "rightmost_roots",
    "robust_stability",
    "stability_report",
    "vector_margin_map",
    # time-domain plant families (issue 14)
    "FamilyResponse",
    "FamilyStepInfo",
    "family_step_responses",
    "StabilityLevel",
    "stability_level",
    "uncertainty_envelope",
    "uncertainty_weight",
]
