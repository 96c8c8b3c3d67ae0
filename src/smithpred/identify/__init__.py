"""System identification of the flexible arm (2.2) from measurements, with exact delays.

Experiments (:func:`multisine`), nonparametric estimates (:func:`frequency_response_from_data`)
and parametric fits of K, Td, the rigid mode and the flexible pairs to frequency-response data
(:func:`identify_frequency_response`) and to time records, open or closed loop
(:func:`identify_time_response`), each with standard deviations, confidence intervals and a
rational weight bounding the relative model error (:class:`Identification`).
"""

from .experiment import FrequencyResponseData, Multisine, frequency_response_from_data, multisine
from .frequency import identify_frequency_response
from .result import Identification, Interval
from .time import identify_time_response

__all__ = [
    "FrequencyResponseData",
    "Identification",
    "Interval",
    "Multisine",
    "frequency_response_from_data",
    "identify_frequency_response",
    "identify_time_response",
    "multisine",
]
