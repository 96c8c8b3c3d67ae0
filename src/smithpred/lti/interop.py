"""python-control's basics on a DelayLTI: poles, zeros and exact frequency-response data.

A rational DelayLTI has poles and zeros like any state space. A system with delays has
infinitely many characteristic roots: asking it for ``poles()`` is a typed error that points to
:func:`smithpred.rightmost_roots` and :func:`smithpred.is_stable`. :func:`to_frd` hands the
exact response to python-control as ``FrequencyResponseData``, so its ``bode_plot``,
``nyquist_plot`` and ``margin`` work on exact data.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidParameterError, UnsupportedOperationError

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .system import DelayLTI

__all__ = ["poles", "zeros", "to_frd"]


def _require_rational(sys: DelayLTI, what: str, instead: str) -> None:
    if not sys.is_rational:
        raise UnsupportedOperationError(
            f"{what}() needs a rational system; this one has the delay(s) {list(sys.delays)} s "
            f"and infinitely many roots: use smithpred.rightmost_roots(sys) for {instead}, "
            "smithpred.is_stable(sys) for a verdict, or sys.pade(order) for an approximation"
        )


def poles(sys: DelayLTI) -> np.ndarray:
    """Eigenvalues of ``A`` of a rational system (as python-control's ``poles``)."""
    _require_rational(sys, "poles", "the rightmost characteristic roots")
    return sys.poles_rational()


def zeros(sys: DelayLTI) -> np.ndarray:
    """Invariant zeros of a rational system (python-control's ``zeros``)."""
    _require_rational(sys, "zeros", "characteristic roots")
    return np.asarray(sys.to_control().zeros())


def to_frd(sys: DelayLTI, omega: Any):
    """``control.FrequencyResponseData`` of the exact response at ``omega`` (rad/s, >= 0),
    with the signal names as python-control labels."""
    import control

    w = np.atleast_1d(np.asarray(omega, dtype=float)).reshape(-1)
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise InvalidParameterError("omega", omega, "frequencies must be finite and >= 0")
    data = np.asarray(sys.frequency_response(w)).reshape(sys.noutputs, sys.ninputs, w.size)
    names = {}
    if sys.input_names:
        names["inputs"] = list(sys.input_names)
    if sys.output_names:
        names["outputs"] = list(sys.output_names)
    return control.frd(data, w, **names)
