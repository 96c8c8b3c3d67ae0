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
from .pade import pade_coefficients, pade_delay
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
    "pade_coefficients",
    "pade_delay",
    "parallel",
    "series",
    "ss",
    "tf",
    "vstack",
]
