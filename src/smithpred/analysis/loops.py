"""Loop transfer functions of the velocity loop (Fig. 2.2, thesis 3.2.2 and 3.3).

With the two-degree-of-freedom protocol ``u = reference_path·H·r − feedback_path·y`` and
``y = P (u + d)``:

- loop gain (3.3): ``G = P · feedback_path`` (``P·Cv`` for the Smith predictor);
- disturbance to output (3.2.2): ``T_yd = P/(1 + G)``;
- complementary sensitivity of the feedback loop: ``T = G/(1 + G)`` (``T0`` of (3.6) for the
  nominal plant).

All are exact DelayLTIs built in state space.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._checks import grid
from ..design.smith import controller_path, plant_system
from ..lti import DelayLTI, feedback, series

__all__ = [
    "complementary_sensitivity",
    "disturbance_magnitude",
    "disturbance_transfer",
    "feedback_path",
    "loop_gain",
    "plant_system",
]


def feedback_path(controller: Any) -> DelayLTI:
    """The controller's feedback path (SISO DelayLTI), or a typed error."""
    return controller_path(controller, "feedback_path")


def loop_gain(plant: Any, controller: Any) -> DelayLTI:
    """Loop gain at the plant, ``G = P · feedback_path`` ((3.3): ``P·Cv``).

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    >>> G = sp.loop_gain(sp.tf([20], [1, 0]) * sp.delay(0.2), sp.SmithPredictor(d, 20.0))
    >>> s = 0.5j   # nominal: G = C0 e^(-Td s)/(s + C0 (1 - e^(-Td s))), 3.3
    >>> c0 = (2.2 * s + 1) / (s - 0.2)
    >>> ref = c0 * np.exp(-0.2 * s) / (s + c0 * (1 - np.exp(-0.2 * s)))
    >>> bool(abs(G.evaluate(s) - ref) < 1e-12)
    True
    """
    return series(feedback_path(controller), plant_system(plant))


def complementary_sensitivity(plant: Any, controller: Any) -> DelayLTI:
    """``T = G/(1 + G)`` of the feedback loop (the ``T0`` of (3.6) for the nominal plant)."""
    return feedback(loop_gain(plant, controller))


def disturbance_transfer(plant: Any, controller: Any) -> DelayLTI:
    """``T_yd = P/(1 + P·feedback_path)``: torque disturbance at the plant input to velocity.

    The reference filter does not enter (2.5), so neither does ``reference_path``.
    """
    P = plant_system(plant)
    return feedback(P, feedback_path(controller))


def disturbance_magnitude(plant: Any, controller: Any, omega: Any) -> np.ndarray:
    """``|T_yd(jω)|`` of 3.2.2 at the frequencies ``omega`` (rad/s), exact.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    >>> m = sp.disturbance_magnitude(sp.tf([20], [1, 0]) * sp.delay(0.2),
    ...                              sp.SmithPredictor(d, 20.0), [1e-4, 1e-3])
    >>> round(float(m[1] / m[0]), 4)    # |T_yd| ~ ω: constant disturbances rejected (type 1)
    10.0
    """
    w = grid("omega", omega, strict=False)
    return np.abs(disturbance_transfer(plant, controller).frequency_response(w))
