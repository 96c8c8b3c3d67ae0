"""Exact-delay time-domain simulation of DelayLTI systems and step-response metrics.

:func:`simulate`, :func:`step_response` and :func:`impulse_response` integrate any DelayLTI with
its delays represented exactly (no Padé); :func:`step_info`, :func:`iae`, :func:`ise` and
:func:`itae` measure the responses.
"""

from .core import TimeResponse, impulse_response, simulate, step_response
from .metrics import StepInfo, iae, ise, itae, step_info

__all__ = [
    "StepInfo",
    "TimeResponse",
    "iae",
    "impulse_response",
    "ise",
    "itae",
    "simulate",
    "step_info",
    "step_response",
]
