"""Delay-aware LTI core: :class:`DelayLTI`, its constructors, algebra and Padé approximation."""

from .algebra import (
    append,
    connect,
    feedback,
    hstack,
    invert,
    parallel,
    series,
    vstack,
)
from .construct import as_delay_lti, delay, from_control, gain, ss, tf
from .distributed import lower_distributed, moving_integral
from .pade import pade_coefficients, pade_delay, pade_moving_integral
from .system import DelayLTI

__all__ = [
    "DelayLTI",
    "append",
    "as_delay_lti",
    "connect",
    "delay",
    "feedback",
    "from_control",
    "gain",
    "hstack",
    "invert",
    "lower_distributed",
    "moving_integral",
    "pade_coefficients",
    "pade_delay",
    "pade_moving_integral",
    "parallel",
    "series",
    "ss",
    "tf",
    "vstack",
]
