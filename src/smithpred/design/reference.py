"""The reference filter H(s) = 1/(1 + s/ω_h) of 2.5 (two-degree-of-freedom tracking)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidParameterError, InvalidSystemError
from ..lti import DelayLTI, tf
from .velocity import VelocityDesign

__all__ = ["reference_filter", "default_cutoff"]


def default_cutoff(design: VelocityDesign) -> float:
    """ω_h cancelling the fastest negative real zero of T0 (2.5), i.e. −(most negative zero).

    Raises
    ------
    InvalidParameterError
        If T0 has no negative real zero (e.g. the 2.3.2 example of 3.1); then give ω_h.
    """
    if not isinstance(design, VelocityDesign):
        raise InvalidSystemError(f"design must be a VelocityDesign; got {type(design).__name__}")
    zeros = np.asarray(design.T0_real_zeros, float)
    negative = zeros[zeros < 0]
    if negative.size == 0:
        raise InvalidParameterError(
            "omega_h", None,
            f"T0 of this design ({design.name}) has no negative real zero to cancel (real zeros: "
            f"{zeros.tolist()}); give omega_h explicitly (the thesis uses 0.5 for 2.3.2)",
        )
    return float(-negative.min())


def reference_filter(omega_h: float | None = None,
                     design: VelocityDesign | None = None) -> DelayLTI:
    """H(s) = 1/(1 + s/ω_h), H(0) = 1, (2.5).

    Parameters
    ----------
    omega_h : float, optional
        Cut-off frequency (rad/s, > 0).
    design : VelocityDesign, optional
        Without ``omega_h``: ω_h is the fastest negative real zero of the design's T0
        (:func:`default_cutoff`). Give one of the two, not both.

    Examples
    --------
    >>> import smithpred as sp
    >>> d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)  # T0 zero at -1/2.2
    >>> H = sp.reference_filter(design=d)
    >>> round(abs(H.evaluate(0.0)), 12), round(float(-1 / H.poles_rational()[0].real), 6)
    (1.0, 2.2)
    """
    if omega_h is None and design is None:
        raise InvalidParameterError(
            "omega_h", None, "give omega_h (rad/s, > 0) or a design whose T0 zero sets it"
        )
    if omega_h is not None and design is not None:
        raise InvalidParameterError(
            "omega_h", omega_h, "give either omega_h or design, not both (design only sets the "
            "default omega_h)",
        )
    if omega_h is None:
        w = default_cutoff(design)
    else:
        try:
            w = float(omega_h)
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError("omega_h", omega_h, "must be a real number > 0") from exc
        if not math.isfinite(w) or w <= 0:
            raise InvalidParameterError("omega_h", omega_h, "must be finite and > 0 rad/s")
    return tf([1.0], [1.0 / w, 1.0])
