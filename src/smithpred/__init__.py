"""smithpred — Smith-predictor controllers for integrating plants with dead time and flexible modes.

The method of Taşdelen (Bilkent, 2013), with exact time delays: see README.md.
"""

import importlib.metadata as _metadata

from . import analysis, design, digital, errors, limits
from .analysis import *  # noqa: F403
from .design import SmithPredictor, position_loop, reference_filter, velocity_loop
from .digital import DiscreteController, SampledLoop, discretise, sampled_loop
from .identify import (
    FrequencyResponseData,
    Identification,
    Multisine,
    frequency_response_from_data,
    identify_frequency_response,
    identify_time_response,
    multisine,
)
from .limits import Limits
from .lti import (
    DelayLTI,
    append,
    as_delay_lti,
    connect,
    delay,
    feedback,
    from_control,
    gain,
    hstack,
    invert,
    moving_integral,
    parallel,
    series,
    ss,
    tf,
    vstack,
)
from .plant import FlexibleArm
from .simulate import (
    StepInfo,
    TimeResponse,
    iae,
    impulse_response,
    ise,
    itae,
    simulate,
    step_info,
    step_response,
)
from .tune import TuneResult, tune

try:
    __version__ = _metadata.version("smithpred")
except _metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = [
    "DelayLTI",
    "FlexibleArm",
    "Limits",
    "SmithPredictor",
    "StepInfo",
    "TimeResponse",
    "__version__",
    "append",
    "as_delay_lti",
    "connect",
    "delay",
    "design",
    "errors",
    "feedback",
    "from_control",
    "gain",
    "hstack",
    "iae",
    "limits",
    "impulse_response",
    "invert",
    "ise",
    "itae",
    "parallel",
    "position_loop",
    "reference_filter",
    "series",
    "simulate",
    "ss",
    "step_info",
    "step_response",
    "tf",
    "velocity_loop",
    "vstack",
]
__all__ += ["analysis", *analysis.__all__]
__all__ += ["digital", "DiscreteController", "SampledLoop", "discretise", "sampled_loop"]
__all__ += ["FrequencyResponseData", "Identification", "Multisine", "frequency_response_from_data",
            "identify_frequency_response", "identify_time_response", "multisine"]
__all__ += ["TuneResult", "tune"]
__all__ += ["moving_integral"]
