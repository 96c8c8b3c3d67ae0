"""Smith-predictor position control around a closed velocity loop (thesis §2.6, Figs. 2.5–2.7).

The velocity loop designed in §2.3 is closed first; nominally it is
``T0(s) = P_p1(s) e^(−Td s)`` with the delay-free part (2.36)

.. math::

    P_{p1}(s) = \\frac{C_0(s)}{s + C_0(s)}
              = \\frac{(2a + a^2\\hat T_d)s + a^2}{(s + a)^2}\\quad(\\text{design 2.3.1}),

and position is the integral of velocity, so the outer plant is ``P_p1/s · e^(−Td s)`` (2.35).
Two Smith-predictor position controllers ``Cp`` (input: position error, output: velocity
demand ``r_v``) are built on it:

* **direct** (2.6.1): ``Cp = C0p/(1 + C0p P_p1 (1 − e^(−T̂d s))/s)`` with ``C0p`` from the
  Youla parametrisation (2.37)–(2.39) of ``P_p1/s``;
* **indirect** (2.6.2): ``Cp = C0p/(1 + C0p (1 − P_p1 e^(−T̂d s))/s)`` with ``C0p`` the 2.3.1
  controller for ``1/s`` with ``p`` in place of ``a``.

Both give a nominal position loop ``T_p`` whose poles are those of the velocity loop (−a double
for 2.3.1) and −p (double) (``docs/math/position-control.md``).

Derivation of (2.39), checked numerically in ``tests/design/test_position.py``. Write
``C0 = c_n/c_d`` for the velocity controller, so ``P_p1 = n/d`` with ``n = c_n`` and
``d = s c_d + c_n`` (``= (s + a)^2`` for 2.3.1). Coprime factors of ``P_p1/s`` are
``Np = P_p1/(s + p)``, ``Dp = s/(s + p)``; ``Np X + Dp Y = 1`` holds with ``X = p`` (because
``P_p1(0) = 1``) and ``Y = 1 + p (d − n)/(s d) = 1 + p c_d/d``. With a constant ``Q = q``,

.. math::

    C_{0p} = \\frac{X + D_p q}{Y - N_p q}
           = \\frac{(p(s + p) + q s)\\, d(s)}{(s + p)\\,(d(s) + p\\,c_d(s)) - q\\, n(s)},

and the nominal loop is ``T_p = Np (X + Dp q) e^(−Td s) = P_p1 (p(s+p) + q s)/(s+p)^2 e^(−Td s)``.
The position controller gets its pole at ``s = 0`` (2.40) iff ``C0p(0) = −1/T̂d``, i.e.
``q = p (1 + p (T̂d − P_p1'(0)))``; since every internal-model velocity design has
``C0(0) = −1/T̂d`` and hence ``P_p1'(0) = −1/C0(0) = T̂d``, this is ``q = p`` when the two
delay estimates agree, which is the thesis's choice. For 2.3.1 the formula gives the thesis's
general form ``C0p = (s + a)^2 (2ps + p^2)/(s^3 + (2a + 2p)s^2 + (p^2 + a^2 − 2a^2 T̂d p)s
− a^2 T̂d p^2)``.

Thesis vs mathematics (example of §3.4, a = 1, T̂d = 0.2, p = 30): the thesis prints
``C0p = (132 s^2 + 2940 s + 900)/(s^3 + 62 s^2 + 889 s − 180)``; its own formula gives the
numerator ``(s + 1)^2 (60 s + 900) = 60 s^3 + 1020 s^2 + 1860 s + 900`` (the denominator agrees).
The printed numerator is the numerator of ``T_p``, ``(60 s + 900)(2.2 s + 1)
= 132 s^2 + 2040 s + 900``, with a typo (2940 for 2040): with it the loop's poles are not at
−1, −1, −30, −30 (they are about −39.4, −23.0, −0.44 ± 2.55j, −0.38 ± 0.09j).

Two observations the thesis does not make:

* In the indirect approach ``(1 − P_p1(s) e^(−T̂d s))/s`` vanishes at ``s = 0`` (because
  ``P_p1'(0) = T̂d``), so ``Cp(0) = C0p(0) = −1/T̂d`` is finite: the 2.3.1 interpolation
  condition does not give ``Cp`` a pole at 0 here. Step tracking is unaffected (the outer plant
  has the integrator).
* Generalisation: both approaches are defined here for any internal-model velocity design
  (2.3.1–2.3.4, any :class:`~smithpred.design.velocity.VelocityDesign`), not only 2.3.1; the
  nominal ``T_p`` poles are then the velocity loop's poles and −p (double).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._checks import nonnegative as _nonnegative
from .._checks import positive as _positive
from ..errors import InvalidParameterError, InvalidSystemError
from ..lti import (
    DelayLTI,
    as_delay_lti,
    connect,
    delay,
    feedback,
    from_control,
    gain,
    series,
    tf,
)
from .smith import controller_block, moving_integral, plant_system

if TYPE_CHECKING:
    import control

__all__ = ["PositionDesign", "position_direct", "position_indirect", "position_loop"]

Approach = Literal["direct", "indirect"]


@dataclass(frozen=True, eq=False)
class PositionDesign:
    """A Smith-predictor position controller designed on a closed velocity loop (§2.6).

    Attributes
    ----------
    approach : {"direct", "indirect"}
        2.6.1 or 2.6.2.
    p : float
        Free parameter: the position loop's double pole at ``−p``.
    Td_hat : float
        Delay estimate used inside ``Cp``.
    velocity_design : object
        The velocity design whose nominal closed loop is the outer plant.
    Pp1 : control.TransferFunction
        Delay-free part of the nominal velocity loop, (2.36).
    C0p : control.TransferFunction
        Internal position controller: (2.39) with ``Q = q`` (direct) or the 2.3.1 form with
        ``p`` (indirect).
    q : float or None
        The constant Youla parameter of the direct approach (``p`` when the delay estimates of
        the two loops agree); ``None`` for the indirect approach.
    Cp : DelayLTI
        The position controller, input ``"e_p"`` (position error), output ``"r_v"``.
    poles : numpy.ndarray
        Poles of the nominal position loop ``T_p``: the velocity loop's poles, then ``−p, −p``.
    Tp_numerator, Tp_denominator : numpy.ndarray
        Delay-free nominal ``T_p`` (descending coefficients); ``T_p = num/den · e^(−Td s)``.
    outer_numerator : numpy.ndarray
        Numerator of ``T_p/(P_p1 e^(−Td s))``, whose denominator is ``(s + p)^2``:
        ``(p + q) s + p^2`` (direct) or ``(2p + p^2 T̂d) s + p^2`` (indirect).
    """

    approach: Approach
    p: float
    Td_hat: float
    velocity_design: Any = field(repr=False)
    Pp1: control.TransferFunction = field(repr=False)
    C0p: control.TransferFunction
    q: float | None
    Cp: DelayLTI = field(repr=False)
    poles: np.ndarray = field(repr=False)
    Tp_numerator: np.ndarray = field(repr=False)
    Tp_denominator: np.ndarray = field(repr=False)
    outer_numerator: np.ndarray = field(repr=False)

    def __repr__(self) -> str:
        from .display import position_design_text

        return position_design_text(self)

    def nominal_Tp(self, Td: float | None = None) -> DelayLTI:
        """Closed-form nominal position loop ``T_p = num/den · e^(−Td s)`` (2.6.1/2.6.2).

        Parameters
        ----------
        Td : float, optional
            The plant's delay; default ``Td_hat`` (the nominal case).
        """
        tau = self.Td_hat if Td is None else _nonnegative("Td", Td)
        return series(from_control(self.Pp1),
                      tf(self.outer_numerator, np.poly([-self.p, -self.p])),
                      delay(tau)).with_names(("r_p",), ("position",))

    def interpolation_residual(self) -> float:
        """``|C0p(0)·T̂d + 1|``: how well the interpolation condition (2.40) holds."""
        num, den = _tf_polys(self.C0p)
        return abs(num[-1] * self.Td_hat / den[-1] + 1.0)






def _tf_polys(sys: control.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    num = np.trim_zeros(np.atleast_1d(np.asarray(sys.num[0][0], float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(sys.den[0][0], float)), "f")
    return num, den


def _velocity_loop_polys(velocity_design: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``n``, ``d`` (monic), ``c_d`` (scaled alike) of ``P_p1 = C0/(s + C0)`` and ``Td_hat``."""
    import control

    C0 = getattr(velocity_design, "C0", None)
    Td_hat = getattr(velocity_design, "Td_hat", None)
    if not isinstance(C0, control.TransferFunction) or Td_hat is None:
        raise InvalidSystemError(
            "velocity_design must be a smithpred VelocityDesign (with .C0, a "
            f"control.TransferFunction, and .Td_hat); got {type(velocity_design).__name__}"
        )
    if C0.ninputs != 1 or C0.noutputs != 1:
        raise InvalidParameterError("velocity_design.C0", C0, "must be SISO")
    cn, cd = _tf_polys(C0)
    d = np.polyadd(np.polymul([1.0, 0.0], cd), cn)
    lead = d[0]
    n, d, cd = cn / lead, d / lead, cd / lead
    if len(n) >= len(d):
        raise InvalidParameterError(
            "velocity_design.C0", C0, "C0/(s + C0) must be strictly proper (C0 proper)"
        )
    roots = np.roots(d)
    if roots.size and np.max(roots.real) >= 0:
        raise InvalidParameterError(
            "velocity_design", velocity_design,
            f"the nominal velocity loop must be stable; its poles are {roots}",
        )
    if abs(n[-1] / d[-1] - 1.0) > 1e-9:
        raise InvalidParameterError(
            "velocity_design", velocity_design,
            "the nominal velocity loop must have unit DC gain (an internal-model design, §2.3)",
        )
    return n, d, cd, _nonnegative("velocity_design.Td_hat", Td_hat)


def _finish(approach: Approach, p: float, Td_hat: float, velocity_design: Any,
            n: np.ndarray, d: np.ndarray, C0p_num: np.ndarray, C0p_den: np.ndarray,
            q: float | None, outer_num: np.ndarray, inner: DelayLTI) -> PositionDesign:
    import control

    C0p = control.tf(C0p_num, C0p_den)
    Cp = feedback(from_control(C0p), inner).with_names(("e_p",), ("r_v",))
    known = getattr(velocity_design, "closed_loop_poles", None)
    inner_poles = np.roots(d)
    if known is not None and np.size(known) == inner_poles.size:
        inner_poles = np.asarray(known, dtype=complex)
        if np.all(inner_poles.imag == 0):
            inner_poles = inner_poles.real
    arrays = [np.concatenate([inner_poles, [-p, -p]]), np.polymul(n, outer_num),
              np.polymul(d, np.poly([-p, -p])), np.array(outer_num, dtype=float)]
    for a in arrays:
        a.setflags(write=False)
    poles, Tp_num, Tp_den, outer = arrays
    return PositionDesign(
        approach=approach, p=p, Td_hat=Td_hat, velocity_design=velocity_design,
        Pp1=control.tf(n, d), C0p=C0p, q=q, Cp=Cp, poles=poles, Tp_numerator=Tp_num,
        Tp_denominator=Tp_den, outer_numerator=outer,
    )


def position_direct(velocity_design: Any, p: float, Td_hat: float | None = None) -> PositionDesign:
    """Direct approach (thesis §2.6.1): ``C0p`` stabilises all of ``P_p1/s``, (2.37)–(2.39).

    Parameters
    ----------
    velocity_design : VelocityDesign
        The velocity design (2.3.1 in the thesis; any internal-model design is accepted).
    p : float
        Free parameter, > 0: the position loop gets a double pole at ``−p``.
    Td_hat : float, optional
        Delay estimate inside ``Cp``; default the velocity design's ``Td_hat``.

    Returns
    -------
    PositionDesign
        With ``C0p = (p(s+p) + q s) d/((s+p)(d + p c_d) − q n)`` and ``q`` chosen so that
        ``C0p(0) = −1/T̂d`` (2.40); ``q = p`` when both loops use the same ``T̂d``.

    Raises
    ------
    InvalidParameterError
        ``p <= 0``, ``Td_hat < 0``, or a velocity design whose nominal loop is unstable or not
        of unit DC gain.
    InvalidSystemError
        ``velocity_design`` is not a design.

    Notes
    -----
    The thesis's printed example numerator (§3.4, p = 30) does not follow from (2.39): see the
    module docstring.

    Examples
    --------
    >>> import smithpred as sp
    >>> D = sp.design.position_direct(sp.design.constant_rejection(a=1.0, Td_hat=0.2), p=30.0)
    >>> [round(float(c), 9) for c in D.C0p.den[0][0]]
    [1.0, 62.0, 889.0, -180.0]
    >>> sorted(round(float(x.real), 6) for x in D.poles)
    [-30.0, -30.0, -1.0, -1.0]
    """
    p = _positive("p", p)
    n, d, cd, Td_vel = _velocity_loop_polys(velocity_design)
    Td_hat = Td_vel if Td_hat is None else _nonnegative("Td_hat", Td_hat)
    n1 = n[-2] if len(n) > 1 else 0.0
    dPp1_0 = (n1 * d[-1] - n[-1] * d[-2]) / d[-1] ** 2
    q = p * (1.0 + p * (Td_hat - dPp1_0))
    outer_num = np.array([p + q, p * p])
    sp_ = np.array([1.0, p])
    C0p_num = np.polymul(outer_num, d)
    C0p_den = np.polysub(np.polymul(sp_, np.polyadd(d, p * cd)), q * n)
    Pp1 = tf(n, d)
    inner = series(moving_integral(Td_hat), Pp1)
    return _finish("direct", p, Td_hat, velocity_design, n, d, C0p_num, C0p_den, q, outer_num,
                   inner)


def position_indirect(velocity_design: Any, p: float,
                      Td_hat: float | None = None) -> PositionDesign:
    """Indirect approach (thesis §2.6.2): ``C0p`` stabilises only the integrator.

    ``C0p = ((2p + p²T̂d)s + p²)/(s − p²T̂d)`` (the 2.3.1 form with ``p``), inside
    ``Cp = C0p/(1 + C0p (1 − P_p1 e^(−T̂d s))/s)``; nominally
    ``T_p = C0p/(s + C0p) · P_p1 e^(−Td s)``, (2.41), with poles ``−p, −p`` and the velocity
    loop's.

    Parameters
    ----------
    velocity_design : VelocityDesign
        The velocity design (2.3.1 in the thesis; any internal-model design is accepted).
    p : float
        Free parameter, > 0.
    Td_hat : float, optional
        Delay estimate inside ``Cp``; default the velocity design's ``Td_hat``.

    Returns
    -------
    PositionDesign

    Raises
    ------
    InvalidParameterError, InvalidSystemError
        As :func:`position_direct`.

    Notes
    -----
    Thesis (2.41) writes the nominal delay as ``e^(−T̂d s)``; with the real plant it is
    ``e^(−Td s)`` (equal in the nominal case). ``Cp`` has no pole at 0 here (module docstring).
    """
    p = _positive("p", p)
    n, d, _, Td_vel = _velocity_loop_polys(velocity_design)
    Td_hat = Td_vel if Td_hat is None else _nonnegative("Td_hat", Td_hat)
    outer_num = np.array([2.0 * p + p * p * Td_hat, p * p])
    C0p_den = np.array([1.0, -p * p * Td_hat])
    Pp1 = tf(n, d)
    inner = tf([1.0], [1.0, 0.0]) * (1.0 - Pp1 * delay(Td_hat))
    return _finish("indirect", p, Td_hat, velocity_design, n, d, outer_num, C0p_den, None,
                   outer_num, inner)


def position_loop(plant: Any, velocity_controller: Any, position_design: PositionDesign,
                  H: Any = None) -> DelayLTI:
    """The hierarchical position loop of Fig. 2.5 with the real plant
    (``docs/math/position-control.md``).

    ``torque = velocity_controller(r_v, velocity)``, ``velocity = P (torque + d)``,
    ``position = ∫ velocity``, ``r_v = Cp (H r_p − position)``.

    Parameters
    ----------
    plant : FlexibleArm or system-like
        The true plant, torque to velocity.
    velocity_controller : controller
        A smithpred controller (``.system`` with inputs ``(r, y)``, or ``.Cv``, or
        ``reference_path``/``feedback_path``), or a SISO system ``C`` meaning
        ``u = C (r_v − velocity)``.
    position_design : PositionDesign
        From :func:`position_direct` or :func:`position_indirect`; its ``Cp`` is used.
    H : system-like, optional
        Position reference filter (e.g. ``reference_filter(1.0)``); default none.

    Returns
    -------
    DelayLTI
        Inputs ``("r_p", "d")`` (position demand, load torque at the plant input), outputs
        ``("position", "velocity", "torque")`` (``torque`` is the controller's output, without
        ``d``). Nominally ``position/r_p = H · position_design.nominal_Tp(Td)``.

    Raises
    ------
    InvalidSystemError, InvalidParameterError
        For arguments of the wrong kind or size.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> v = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    >>> D = sp.design.position_indirect(v, p=5.0)
    >>> T = sp.position_loop(sp.tf([20], [1, 0]) * sp.delay(0.2), sp.SmithPredictor(v, 20.0), D)
    >>> s = 0.7j  # nominal: T_p = (15 s + 25)(2.2 s + 1)/((s + 5)²(s + 1)²) e^(-0.2 s), 2.6.2
    >>> ref = (15*s + 25)*(2.2*s + 1)/((s + 5)**2*(s + 1)**2)*np.exp(-0.2*s)
    >>> bool(abs(T["position", "r_p"].evaluate(s) - ref) < 1e-12)
    True
    """
    if not isinstance(position_design, PositionDesign):
        raise InvalidSystemError(
            "position_design must be a PositionDesign (from position_direct or "
            f"position_indirect); got {type(position_design).__name__}"
        )
    P = plant_system(plant)
    C = controller_block(velocity_controller)
    Hs = gain(1.0) if H is None else as_delay_lti(H)
    if not Hs.is_siso:
        raise InvalidParameterError("H", H, "must be SISO")
    blocks = [
        Hs.with_names(("r_p",), ("r_pf",)),
        gain([[1.0, -1.0]], ("pos_ref", "pos_meas"), ("e_pos",)),
        position_design.Cp.with_names(("cp_in",), ("r_v",)),
        C.with_names(("vel_ref", "vel_meas"), ("torque",)),
        gain([[1.0, 1.0]], ("sum_u", "d"), ("plant_u",)),
        P.with_names(("plant_in",), ("velocity",)),
        tf([1.0], [1.0, 0.0]).with_names(("integrator_in",), ("position",)),
    ]
    connections = [
        ("r_pf", "pos_ref"), ("position", "pos_meas"), ("e_pos", "cp_in"), ("r_v", "vel_ref"),
        ("velocity", "vel_meas"), ("torque", "sum_u"), ("plant_u", "plant_in"),
        ("velocity", "integrator_in"),
    ]
    return connect(blocks, connections, inputs=("r_p", "d"),
                   outputs=("position", "velocity", "torque"))
