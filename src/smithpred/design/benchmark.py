"""The Matausek–Mićić modified Smith predictor, the thesis's benchmark (Fig. 3.1).

The thesis gives neither the structure's equations nor its parameters; this is the
reconstruction of ``docs/math/benchmark.md`` (three tuning parameters: model velocity gain
``Kv = K̂``, dead time ``L``, set-point time constant ``Tr``; plus a disturbance controller):

.. math::

    u_r = K_r (r - \\hat y_0 - e),\\quad \\hat y_0 = \\frac{K_v}{s} u_r,\\quad
    e = y - e^{-Ls}\\hat y_0,\\quad u = u_r - C_d(s)\\, e,\\qquad K_r = \\frac{1}{K_v T_r}.

For the flexible arm the controller's output passes through ``R̂ε^(-1)`` before the plant, as
in Fig. 3.1. With the plant ``Kv e^(−Ls)/s`` the model error obeys ``e = Gm (d − C_d e)``,
``Gm = Kv e^(−Ls)/s``, so nominally

.. math::

    \\frac{y}{r} = \\frac{e^{-Ls}}{T_r s + 1},\\qquad
    \\frac{y}{d} = \\frac{P}{1 + C_d P}\\Bigl(1 - \\frac{e^{-Ls}}{T_r s + 1}\\Bigr),

so a constant load is rejected (``y/d(0) = 0``). Because the model error ``e`` also enters
``u_r``, the load response carries the set-point mode ``e^(−t/Tr)`` as well, with an amplitude
about ``1/K0`` for a unit step load (``C_d = K0``): a slow ``Tr`` makes load recovery slow. The
equivalent two-degree-of-freedom form,
valid for any true plant, is ``u = Csp (1 + C_d Gm) r − (C_d + Csp (1 + C_d Gm)) y`` with
``Csp = K_r s/(s + K_r K_v (1 − e^(−Ls)))``: these are :attr:`MatausekMicic.reference_path`
and :attr:`MatausekMicic.feedback_path`. Both contain the model integrator's pole at ``s = 0``
(the feedback path is what gives the loop its integral action), so a loop must be built from
the shared realisation :attr:`MatausekMicic.system`, not from two separate blocks.

Default disturbance controller. The error loop closes through ``1 + C_d Gm = 0``, i.e. the
inner characteristic equation ``s + Kv C_d(s) e^(−Ls) = 0``. For a proportional
``C_d = K0`` write ``k = Kv K0``; the roots are ``s = W_j(−kL)/L`` (Lambert W), the rightmost
on the principal branch. Its real part decreases with ``k`` while the roots are real and
increases again once they are complex, and is smallest when two real roots meet:
``f(s) = s + k e^(−Ls) = 0`` and ``f'(s) = 1 − kL e^(−Ls) = 0``: the second gives
``k e^(−Ls) = 1/L``, the first then ``s = −1/L``, and back in the second ``kL e = 1``, i.e.
``k = 1/(e L)``. So the default is

.. math::

    K_0 = \\frac{1}{e\\,K_v L},

which puts a double root at ``s = −1/L`` — the fastest non-oscillatory error decay a
proportional ``C_d`` can give (verified in ``tests/design/test_benchmark.py``).

Default set-point time constant (:data:`THESIS_BENCHMARK_TR`). The thesis reports a 2% settling
time of 13.12 s for its benchmark (§3.1) but not its ``Tr``. For ``y/r = e^(−Ls)/(Tr s + 1)``
the 2% settling time is ``L + Tr ln 50``, so with ``L = 0.2`` s the thesis's number gives
``Tr = (13.12 − 0.2)/ln 50 ≈ 3.303`` s; :func:`thesis_benchmark` uses it, with the PD
disturbance controller of :func:`pd_disturbance_controller` (see there for why).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import nonnegative as _nonnegative
from .._checks import positive as _positive
from ..errors import InvalidParameterError, InvalidSystemError
from ..lti import DelayLTI, as_delay_lti, connect, delay, gain, tf
from ..plant import FlexibleArm

__all__ = [
    "THESIS_BENCHMARK_SETTLING_TIME",
    "THESIS_BENCHMARK_TR",
    "MatausekMicic",
    "PDFilter",
    "default_disturbance_gain",
    "matausek_micic",
    "pd_disturbance_controller",
    "thesis_benchmark",
]

#: 2% settling time of the benchmark's set-point response reported in thesis §3.1 (s).
THESIS_BENCHMARK_SETTLING_TIME = 13.12
#: ``Tr`` reproducing that settling time with ``L = 0.2`` s: ``(13.12 − 0.2)/ln 50`` (s).
THESIS_BENCHMARK_TR = (THESIS_BENCHMARK_SETTLING_TIME - 0.2) / math.log(50.0)






@dataclass(frozen=True)
class PDFilter:
    """Filtered PD disturbance controller ``C_d(s) = K0 (1 + Td s)/(1 + Tf s)``.

    Parameters
    ----------
    K0 : float
        Proportional gain (> 0).
    Td : float
        Derivative time (>= 0); ``Td = 0`` is a proportional controller.
    Tf : float
        Filter time constant (>= 0); must be > 0 when ``Td > 0`` (a proper controller).

    Examples
    --------
    >>> round(float(PDFilter(K0=0.1, Td=0.05, Tf=0.005).system().dcgain()), 12)
    0.1
    """

    K0: float
    Td: float = 0.0
    Tf: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "K0", _positive("K0", self.K0))
        object.__setattr__(self, "Td", _nonnegative("Td", self.Td))
        object.__setattr__(self, "Tf", _nonnegative("Tf", self.Tf))
        if self.Td > 0 and self.Tf == 0:
            raise InvalidParameterError(
                "Tf", self.Tf, "must be > 0 when Td > 0 (the PD controller must be proper)"
            )

    def system(self) -> DelayLTI:
        """``C_d`` as a rational DelayLTI."""
        return tf([self.K0 * self.Td, self.K0], [self.Tf, 1.0])


def default_disturbance_gain(K_hat: float, L: float) -> float:
    """The default proportional disturbance gain ``K0 = 1/(e K̂ L)`` (module docstring).

    It gives ``s + K̂ K0 e^(−Ls) = 0`` a double root at ``s = −1/L``, the smallest spectral
    abscissa a proportional ``C_d`` can reach.

    Examples
    --------
    >>> round(default_disturbance_gain(20.0, 0.2), 6)
    0.09197
    """
    return 1.0 / (math.e * _positive("K_hat", K_hat) * _positive("L", L))


def pd_disturbance_controller(K_hat: float, L: float, filter_ratio: float = 0.1) -> PDFilter:
    """A PD disturbance controller by the same rule: a triple root, at ``s = −2/L``.

    For ``C_d = K0 (1 + Td s)`` (no filter) the inner equation
    ``f(s) = s + k (1 + Td s) e^(−Ls) = 0``, ``k = K̂ K0``, has a triple root where
    ``f = f' = f'' = 0``. With ``E = k e^(−Ls)``: ``f = 0`` gives ``E (1 + Td s) = −s``; then
    ``f' = 1 + E Td − L E (1 + Td s) = 0`` gives ``1 + Td s = −1/(Ls)``; and
    ``f'' = k L e^(−Ls) (L (1 + Td s) − 2 Td) = 0`` gives ``s = −1/(2 Td)``. Together
    ``Td = L/4``, ``s = −2/L`` and ``K0 = 4/(e² K̂ L)``: twice the decay rate of the
    proportional rule. The neutral root chain of this equation lies at
    ``Re s = ln(k Td)/L = −2/L`` as well (approached from the left), and no root lies to the
    right of ``−2/L`` (checked by the argument principle in the tests). A filter
    ``Tf = filter_ratio · Td`` (needed for a proper controller) moves the roots somewhat to the
    right (for ``filter_ratio = 0.1``, ``K̂ = 20``, ``L = 0.2``: about ``−7.5 ± 3.1j`` instead of
    ``−10``; the proportional rule gives ``−5``).

    Parameters
    ----------
    K_hat, L : float
        Model gain and dead time (> 0).
    filter_ratio : float
        ``Tf/Td`` (> 0).

    Returns
    -------
    PDFilter

    Examples
    --------
    >>> pd = pd_disturbance_controller(20.0, 0.2)
    >>> round(pd.K0, 6), pd.Td, round(pd.Tf, 6)
    (0.135335, 0.05, 0.005)
    """
    K_hat = _positive("K_hat", K_hat)
    L = _positive("L", L)
    ratio = _positive("filter_ratio", filter_ratio)
    Td = L / 4.0
    return PDFilter(K0=4.0 / (math.e**2 * K_hat * L), Td=Td, Tf=ratio * Td)


def _disturbance_system(value: Any, K_hat: float, L: float) -> DelayLTI:
    if value is None:
        if L == 0:
            raise InvalidParameterError(
                "L", L, "must be > 0 for the default disturbance controller 1/(e K_hat L); "
                "give disturbance_controller explicitly for a delay-free model"
            )
        return gain(default_disturbance_gain(K_hat, L))
    if isinstance(value, PDFilter):
        return value.system()
    if isinstance(value, bool):
        raise InvalidParameterError(
            "disturbance_controller", value, "must be None, a positive gain, a PDFilter or a "
            "SISO system"
        )
    if isinstance(value, (int, float, np.integer, np.floating)):
        return gain(_positive("disturbance_controller", value))
    try:
        sys = as_delay_lti(value)
    except InvalidSystemError as exc:
        raise InvalidSystemError(
            "disturbance_controller must be None, a positive gain, a PDFilter or a SISO "
            f"system; got {type(value).__name__}"
        ) from exc
    if not sys.is_siso:
        raise InvalidParameterError("disturbance_controller", value, "must be SISO")
    return sys


@dataclass(frozen=True, eq=False)
class MatausekMicic:
    """The Matausek–Mićić controller as a two-degree-of-freedom controller (Fig. 3.1).

    Build it with :func:`matausek_micic`. It satisfies the smithpred controller protocol
    (``u = reference_path·r − feedback_path·y``) and gives the shared realisation
    :attr:`system`.

    Attributes
    ----------
    K_hat : float
        Model velocity gain ``Kv``.
    L : float
        Model dead time (s).
    Tr : float
        Desired set-point time constant (s).
    Cd : DelayLTI
        The disturbance controller ``C_d(s)``.
    modes_hat : FlexibleArm or None
        Estimated arm whose ``R̂ε^(-1)`` precedes the plant (None: no inverse filter).
    eps : float
        Filter time constant of ``R̂ε^(-1)``.
    system : DelayLTI
        Inputs ``("r", "y")``, output ``("u",)``: the block diagram of the module docstring.
    """

    K_hat: float
    L: float
    Tr: float
    Cd: DelayLTI = field(repr=False)
    modes_hat: Any
    eps: float
    system: DelayLTI = field(repr=False)

    def __repr__(self) -> str:
        from .display import matausek_micic_text

        return matausek_micic_text(self)

    @property
    def Kr(self) -> float:
        """Set-point gain ``K_r = 1/(K̂ Tr)``."""
        return 1.0 / (self.K_hat * self.Tr)

    @property
    def reference_path(self) -> DelayLTI:
        """``R̂ε^(-1) Csp (1 + C_d Gm)``: from the reference ``r`` to ``u``."""
        return self.system[:, 0].with_names(("r",), ("u",))

    @property
    def feedback_path(self) -> DelayLTI:
        """``R̂ε^(-1) (C_d + Csp (1 + C_d Gm))``: from the measurement ``y`` to ``−u``.

        This is what enters the loop gain ``P · feedback_path`` (it has a pole at ``s = 0``).
        """
        return (-self.system[:, 1]).with_names(("y",), ("u",))


def _block_diagram(K_hat: float, L: float, Tr: float, Cd: DelayLTI,
                   inverse: DelayLTI | None) -> DelayLTI:
    Kr = 1.0 / (K_hat * Tr)
    blocks = [
        gain([[Kr, -Kr, -Kr]], ("r", "kr_model", "kr_error"), ("u_r",)),
        tf([K_hat], [1.0, 0.0]).with_names(("model_in",), ("y0",)),
        delay(L).with_names(("delay_in",), ("y0_delayed",)),
        gain([[1.0, -1.0]], ("y", "error_model"), ("e",)),
        Cd.with_names(("cd_in",), ("u_d",)),
        gain([[1.0, -1.0]], ("sum_r", "sum_d"), ("u_pre" if inverse is not None else "u",)),
    ]
    connections = [
        ("y0", "kr_model"), ("e", "kr_error"), ("u_r", "model_in"), ("y0", "delay_in"),
        ("y0_delayed", "error_model"), ("e", "cd_in"), ("u_r", "sum_r"), ("u_d", "sum_d"),
    ]
    if inverse is not None:
        blocks.append(inverse.with_names(("inverse_in",), ("u",)))
        connections.append(("u_pre", "inverse_in"))
    return connect(blocks, connections, inputs=("r", "y"), outputs=("u",))


def matausek_micic(K_hat: float, L: float, Tr: float, disturbance_controller: Any = None,
                   modes_hat: Any = None, eps: float = 1e-3) -> MatausekMicic:
    """The Matausek–Mićić modified Smith predictor (docs/math/benchmark.md, thesis Fig. 3.1).

    Parameters
    ----------
    K_hat : float
        Model velocity gain ``Kv`` (> 0); for the arm, the estimate of ``K``.
    L : float
        Model dead time (s, >= 0); for the arm, the estimate of ``Td``.
    Tr : float
        Desired time constant of the set-point response ``e^(−Ls)/(Tr s + 1)`` (s, > 0).
    disturbance_controller : None, float, PDFilter or system, optional
        ``C_d``. None (default): proportional ``K0 = 1/(e K̂ L)`` (double root of the error loop
        at ``−1/L``, see the module docstring); a number: that proportional gain; a
        :class:`PDFilter` (e.g. :func:`pd_disturbance_controller`, a triple root at ``−2/L``);
        or any SISO system.
    modes_hat : FlexibleArm, optional
        Estimated arm; its ``R̂ε^(-1) = approximate_inverse(eps)`` precedes the plant (Fig. 3.1).
    eps : float
        Filter time constant of ``R̂ε^(-1)`` (used only with ``modes_hat``).

    Returns
    -------
    MatausekMicic

    Raises
    ------
    InvalidParameterError
        ``K_hat <= 0``, ``L < 0``, ``Tr <= 0``, a non-positive proportional gain, a non-SISO
        ``C_d``, ``L = 0`` with the default ``C_d``, or ``eps`` outside ``(0, 1/omega_max)``.
    InvalidSystemError
        ``disturbance_controller`` or ``modes_hat`` of an unsupported type.

    Examples
    --------
    >>> import smithpred as sp
    >>> import numpy as np
    >>> mm = matausek_micic(20.0, 0.2, 2.0)
    >>> plant = (sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2)).with_names(["torque"], ["velocity"])
    >>> loop = sp.connect([mm.system, plant], [("u", "torque"), ("velocity", "y")], ["r"],
    ...                   ["velocity"])
    >>> s = 1j * 0.7
    >>> bool(abs(loop.evaluate(s) - np.exp(-0.2 * s) / (2.0 * s + 1)) < 1e-12)
    True
    """
    K_hat = _positive("K_hat", K_hat)
    L = _nonnegative("L", L)
    Tr = _positive("Tr", Tr)
    eps = _positive("eps", eps)
    Cd = _disturbance_system(disturbance_controller, K_hat, L)
    inverse = None
    if modes_hat is not None:
        approximate_inverse = getattr(modes_hat, "approximate_inverse", None)
        if approximate_inverse is None:
            raise InvalidSystemError(
                "modes_hat must be a FlexibleArm (the estimated arm whose R̂ε^(-1) precedes the "
                f"plant) or None; got {type(modes_hat).__name__}"
            )
        inverse = approximate_inverse(eps)
    system = _block_diagram(K_hat, L, Tr, Cd, inverse)
    return MatausekMicic(K_hat=K_hat, L=L, Tr=Tr, Cd=Cd, modes_hat=modes_hat, eps=eps,
                         system=system)


def thesis_benchmark(eps: float = 1e-3, modes_hat: Any = None,
                     disturbance_controller: Any = "pd") -> MatausekMicic:
    """The thesis's benchmark for the arm (3.1)-(3.2), as reconstructed here.

    ``K̂ = 20``, ``L = 0.2``, ``Tr = THESIS_BENCHMARK_TR``, ``R̂ε^(-1)`` of the thesis arm, and
    by default the PD disturbance controller of :func:`pd_disturbance_controller`.

    Why PD: the thesis attributes the benchmark's constant-load rejection to "derivative action"
    (§3.2.2) and reports it unstable for combined ±20% perturbations (§3.3, Fig. 3.10). The PD
    rule reproduces that (25 of the 256 ±20% corners of the 8 parameters give an unstable loop,
    e.g. K, Td, ω̃1, ζ̃1, ζ1, ζ0 −20% with ω1, ω0 +20%); the proportional rule does not (all 256
    stable). The set-point response, and so the 13.12 s settling time, does not depend on
    ``C_d`` for the nominal plant.

    Parameters
    ----------
    eps : float
        Filter time constant of ``R̂ε^(-1)``.
    modes_hat : FlexibleArm, optional
        Estimated arm; default ``FlexibleArm.thesis()``.
    disturbance_controller : "pd" or as for :func:`matausek_micic`
        ``"pd"`` (default): :func:`pd_disturbance_controller` with ``filter_ratio = 0.1``;
        ``None``: the proportional rule; or any value :func:`matausek_micic` accepts.
    """
    arm = FlexibleArm.thesis() if modes_hat is None else modes_hat
    if not isinstance(arm, FlexibleArm):
        raise InvalidSystemError(f"modes_hat must be a FlexibleArm or None; got "
                                 f"{type(arm).__name__}")
    if isinstance(disturbance_controller, str) and disturbance_controller == "pd":
        disturbance_controller = pd_disturbance_controller(arm.K, arm.Td)
    return matausek_micic(arm.K, arm.Td, THESIS_BENCHMARK_TR, disturbance_controller,
                          modes_hat=arm, eps=eps)
