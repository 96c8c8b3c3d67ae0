"""The Smith predictor velocity controller Cv (2.3), (2.34) and the velocity loop of Fig. 2.2.

    Cv(s) = R̂ε(s)^(-1)/K̂ · C0(s) / (1 + C0(s)(1 − e^(−T̂d s))/s),   R̂ε^(-1) = R̂0^(-1)/(1 + εs)².

The inner block (1 − e^(−T̂d s))/s is the moving integral over the last T̂d seconds (an FIR filter).
It is built here as the exact distributed-delay element :func:`smithpred.lti.moving_integral`
(a channel w(t) = ∫_{t−T̂d}^t z of the LFT form): no integrator, so no hidden root at s = 0, and
evaluated to full relative accuracy near s = 0. Consumers that only know point delays (the
simulator, the root finder) lower it to an integrator and a point delay
(:func:`smithpred.lti.lower_distributed`, exact from rest; ``docs/math/smith-predictor.md``).

Controller protocol
-------------------
Any object with ``reference_path`` and ``feedback_path`` (SISO DelayLTIs) is a velocity
controller: the torque demand is ``u = reference_path · r_f − feedback_path · y`` with
``r_f = H r``. A controller should also give ``system``, ONE realisation of that map with inputs
("r", "y") and output ("u",) and shared states: realising the two paths as separate blocks
leaves the poles they share (Cv's poles at 0 and ±jω_i, a model integrator) as uncancelled modes
driven by r. :func:`velocity_loop` uses ``system`` when present; otherwise it uses a single block
when both paths are the same object (u = C (r_f − y)) and two blocks only as a last resort.
:class:`SmithPredictor` is one-degree-of-freedom: ``system`` = Cv·[1, −1].
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from .._checks import MAX_PHYSICAL, nonnegative, positive
from ..errors import InvalidParameterError, InvalidSystemError, ModellingAssumptionWarning
from ..lti import DelayLTI, as_delay_lti, connect, feedback, gain, hstack, series
from ..lti import moving_integral as lti_moving_integral
from ..plant import FlexibleArm
from .velocity import VelocityDesign

if TYPE_CHECKING:  # python-control is imported lazily (it takes seconds to import)
    import control

__all__ = [
    "VelocityController", "SmithPredictor", "moving_integral", "controller_block", "plant_system",
    "velocity_loop",
]


@runtime_checkable
class VelocityController(Protocol):
    """A velocity controller: u = reference_path·r_f − feedback_path·y, realised once as
    ``system`` (inputs ("r", "y"), output ("u",)); see the module docstring."""

    @property
    def reference_path(self) -> DelayLTI: ...  # pragma: no cover - protocol

    @property
    def feedback_path(self) -> DelayLTI: ...  # pragma: no cover - protocol

    @property
    def system(self) -> DelayLTI: ...  # pragma: no cover - protocol


def moving_integral(T: float) -> DelayLTI:
    """(1 − e^(−T s))/s, the integral over the last T seconds: ``smithpred.lti.moving_integral``.

    An exact distributed-delay element (entire, value T at s = 0, no states and no hidden root);
    T = 0 gives the zero gain.
    """
    return lti_moving_integral(T)


def _c0_tf(value: Any) -> control.TransferFunction:
    import control

    if isinstance(value, control.TransferFunction):
        c0 = value
    elif isinstance(value, control.StateSpace):
        c0 = control.tf(value)
    elif isinstance(value, DelayLTI) and value.is_rational:
        c0 = value.to_tf()
    else:
        raise InvalidSystemError(
            "design_or_C0 must be a VelocityDesign or a rational SISO C0 (control.TransferFunction,"
            f" control.StateSpace or rational DelayLTI); got {type(value).__name__}"
        )
    if c0.ninputs != 1 or c0.noutputs != 1:
        raise InvalidSystemError(f"C0 must be SISO; got {c0.noutputs}x{c0.ninputs}")
    return c0


@dataclass(frozen=True)
class SmithPredictor:
    """Smith predictor velocity controller Cv of (2.3) (Fig. 2.2).

    Parameters
    ----------
    design_or_C0 : VelocityDesign or control.TransferFunction
        A design from :mod:`smithpred.design` or C0 itself (rational, SISO).
    K_hat : float
        Gain estimate K̂ (> 0).
    Td_hat : float, optional
        Delay estimate T̂d (>= 0) used in the predictor; defaults to the design's. Giving a value
        different from the design's warns, since the design's conditions then no longer hold.
    modes_hat : FlexibleArm, optional
        Estimated flexible modes: its ω0, ζ0 and modes give R̂0; ``None`` means no inverse
        (R̂ε^(-1) = 1, a rigid plant K/s e^(−Td s)).
    eps : float
        ε of R̂ε^(-1) = R̂0^(-1)/(1 + εs)², 0 < ε < 1/omega_max (only used with ``modes_hat``).

    Examples
    --------
    >>> import smithpred as sp
    >>> d = sp.design.constant_sinusoid_rejection(a=1, e=2, f=3, omega_d=1.5, Td_hat=0.2)
    >>> cv = sp.SmithPredictor(d, K_hat=20.0, modes_hat=sp.FlexibleArm.thesis())
    >>> cv.Cv.delays
    (0.2,)
    >>> abs(cv.Cv.evaluate(1.5j + 1e-7)) > 1e5  # a pole at j·omega_d
    True
    """

    design_or_C0: Any
    K_hat: float
    Td_hat: float | None = None
    modes_hat: FlexibleArm | None = None
    eps: float = 1e-3

    def __repr__(self) -> str:
        from .display import smith_predictor_text

        return smith_predictor_text(self)

    def __post_init__(self) -> None:
        design = self.design_or_C0 if isinstance(self.design_or_C0, VelocityDesign) else None
        if design is None:
            _c0_tf(self.design_or_C0)
        object.__setattr__(self, "K_hat", positive("K_hat", self.K_hat, max_abs=MAX_PHYSICAL))
        if self.Td_hat is None:
            if design is None:
                raise InvalidParameterError(
                    "Td_hat", None, "is required when C0 is given directly (no design has it)"
                )
            object.__setattr__(self, "Td_hat", design.Td_hat)
        td = nonnegative("Td_hat", self.Td_hat, "must be finite and >= 0 seconds",
                         max_abs=MAX_PHYSICAL)
        object.__setattr__(self, "Td_hat", td)
        if design is not None and abs(td - design.Td_hat) > 1e-12 * max(1.0, td):
            warnings.warn(
                f"Td_hat = {td:g} differs from the T̂d = {design.Td_hat:g} the design was solved "
                "for: its interpolation (disturbance-rejection) conditions no longer hold",
                ModellingAssumptionWarning, stacklevel=3,
            )
        if self.modes_hat is not None:
            if not isinstance(self.modes_hat, FlexibleArm):
                raise InvalidSystemError(
                    f"modes_hat must be a FlexibleArm or None; got {type(self.modes_hat).__name__}"
                )
            self.modes_hat.approximate_inverse(self.eps)  # validates eps

    @property
    def design(self) -> VelocityDesign | None:
        """The design C0 came from, or None when C0 was given directly."""
        return self.design_or_C0 if isinstance(self.design_or_C0, VelocityDesign) else None

    @property
    def C0(self) -> control.TransferFunction:
        """The free part C0 (Fig. 2.2)."""
        d = self.design
        return d.C0 if d is not None else _c0_tf(self.design_or_C0)

    @cached_property
    def Cv1(self) -> DelayLTI:
        """Cv1 = (1/K̂) · C0/(1 + C0 (1 − e^(−T̂d s))/s), (2.34): Cv without R̂ε^(-1)."""
        inner = feedback(DelayLTI.from_control(self.C0), moving_integral(self.Td_hat))
        return series(inner, 1.0 / self.K_hat)

    @cached_property
    def inverse(self) -> DelayLTI:
        """R̂ε^(-1) = R̂0^(-1)/(1 + εs)² of ``modes_hat`` (unit gain without modes_hat)."""
        if self.modes_hat is None:
            return gain(1.0)
        return self.modes_hat.approximate_inverse(self.eps)

    @cached_property
    def Cv(self) -> DelayLTI:
        """Cv = R̂ε^(-1) · Cv1, (2.3); input: velocity error, output: torque."""
        return series(self.Cv1, self.inverse)

    @cached_property
    def system(self) -> DelayLTI:
        """The controller as one block: inputs ("r", "y"), output ("u",), u = Cv (r − y)."""
        return series(gain([[1.0, -1.0]]), self.Cv).with_names(["r", "y"], ["u"])

    @property
    def reference_path(self) -> DelayLTI:
        """Cv (one degree of freedom)."""
        return self.Cv

    @property
    def feedback_path(self) -> DelayLTI:
        """Cv (one degree of freedom)."""
        return self.Cv


def plant_system(plant: Any) -> DelayLTI:
    """The plant as a SISO DelayLTI (a FlexibleArm gives its transfer function (2.2))."""
    if isinstance(plant, FlexibleArm):
        return plant.transfer_function()
    p = as_delay_lti(plant)
    if not p.is_siso:
        raise InvalidSystemError(f"the plant must be SISO (torque -> velocity); shape {p.shape}")
    return p


def controller_path(controller: Any, name: str) -> DelayLTI:
    """``controller.<name>`` (``reference_path`` or ``feedback_path``) as a SISO DelayLTI."""
    try:
        path = getattr(controller, name)
    except AttributeError as exc:
        raise InvalidSystemError(
            f"the controller ({type(controller).__name__}) has no {name!r}; a velocity controller "
            "exposes system (inputs r, y; output u) or reference_path and feedback_path"
        ) from exc
    path = as_delay_lti(path)
    if not path.is_siso:
        raise InvalidSystemError(f"controller.{name} must be SISO; shape {path.shape}")
    return path


def controller_block(controller: Any) -> DelayLTI:
    """The controller as one block u = C(r, y): inputs ("r", "y"), output ("u",).

    ``controller.system`` when present (shared states); else one copy of C acting on r − y when
    ``reference_path is feedback_path``; else ``[reference_path, −feedback_path]`` side by side;
    a plain SISO system (no controller attributes) acts on r − y.
    """
    system = getattr(controller, "system", None)
    if isinstance(system, DelayLTI):
        if system.shape != (1, 2):
            raise InvalidSystemError(
                f"controller.system must have inputs (r, y) and one output u; shape {system.shape}"
            )
        block = system
    elif not (hasattr(controller, "reference_path") or hasattr(controller, "feedback_path")):
        try:
            C = as_delay_lti(controller)
        except InvalidSystemError as exc:
            raise InvalidSystemError(
                f"the controller ({type(controller).__name__}) has no 'reference_path'; a "
                "velocity controller exposes system (inputs r, y; output u) or reference_path "
                "and feedback_path, or is a SISO system acting on r − y"
            ) from exc
        if not C.is_siso:
            raise InvalidSystemError(f"a controller given as a system must be SISO; {C.shape}")
        block = series(gain([[1.0, -1.0]]), C)
    else:
        ref = controller_path(controller, "reference_path")
        fb = controller_path(controller, "feedback_path")
        if ref is fb:
            block = series(gain([[1.0, -1.0]]), ref)
        else:
            block = hstack([ref, -fb])
    return block.with_names(["r", "y"], ["u"])


def velocity_loop(plant: Any, controller: Any, H: Any = None) -> DelayLTI:
    """The velocity loop of Fig. 2.2 with inputs (r, d) and outputs (y, u).

    ``y = P (u + d)``, ``u = reference_path · H · r − feedback_path · y``: r is the velocity
    reference (through the reference filter H, (2.5)), d a torque disturbance at the plant input
    (so y/d = P/(1 + P Cv) as in 3.2.2), y the measured velocity and u the torque demand.

    Parameters
    ----------
    plant : FlexibleArm or system-like
        The true plant, torque to velocity (SISO).
    controller : object with ``system`` or ``reference_path`` and ``feedback_path``
        E.g. :class:`SmithPredictor`, or a two-degree-of-freedom benchmark controller; see the
        controller protocol in the module docstring.
    H : system-like, optional
        Reference filter (default 1).

    Returns
    -------
    DelayLTI
        Inputs ("r", "d"), outputs ("y", "u"); exact delays.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    >>> loop = sp.velocity_loop(sp.tf([20], [1, 0]) * sp.delay(0.2), sp.SmithPredictor(d, 20.0))
    >>> s = 0.7j  # nominal: y/r = (2.2 s + 1)/(s + 1)² e^(-0.2 s), (2.11)
    >>> bool(abs(loop["y", "r"].evaluate(s) - (2.2*s + 1)/(s + 1)**2*np.exp(-0.2*s)) < 1e-12)
    True
    """
    P = plant_system(plant).with_names(["u_p"], ["y"])
    Hs = gain(1.0) if H is None else as_delay_lti(H)
    if not Hs.is_siso:
        raise InvalidSystemError(f"the reference filter H must be SISO; shape {Hs.shape}")
    C = controller_block(controller).with_names(["e_r", "e_y"], ["u"])
    loop = connect([P, Hs.with_names(["r"], ["r_f"]), C],
                   [("r_f", "e_r"), ("y", "e_y"), ("u", "u_p")],
                   inputs=["r", "u_p"], outputs=["y", "u"])
    return loop.with_names(["r", "d"], ["y", "u"])
