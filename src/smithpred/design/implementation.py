"""Rational (Padé) implementation of the Smith predictor controller, 2.4 and Table 2.1.

Inside Cv1 = (1/K̂) C0/(1 + C0 (1 − e^(−T̂d s))/s) (2.34) the delay is replaced by its (n, n) Padé
approximant P_n = N_n/D_n. Then (1 − P_n)/s = (D_n − N_n)/(s D_n) is rational of order n (no pole at
0: D_n − N_n is odd), and with C0 = n_c/d_c

    Cv1_pade = n_c D_n / (K̂ δ),   δ = d_c D_n + n_c (D_n − N_n)/s,

a rational function of degree deg C0 + n whose coefficients are formed directly from the two
low-order polynomials.

Which properties survive (``docs/math/pade.md``, checked here):

* Since P_n − e^(−T̂d s) = O(s^(2n+1)), F_pade = s + C0(1 − P_n) agrees with
  F = s + C0(1 − e^(−T̂d s)) up to s^(2n). A pole of Cv of order m0 at 0 (F has a zero of order
  m0 + 1) is therefore kept exactly for m0 ≤ 2n (type 1 and 2 already with n = 1), and the
  low-frequency gain (the residue lim s^m0 Cv1, or the DC gain for m0 = 0) is kept exactly for
  m0 + 1 ≤ 2n. (Type 2 is thus kept already for n = 1, but with a residue off by 0.08% for the 2.3.2
  example.)
* The poles at ±jω_i are only approximately kept: :attr:`PadeImplementation.sinusoid_poles`
  reports where they moved. For the 2.3.3 example of 3.1 (ω_d = 1.5, T̂d = 0.2) Padé(2) moves
  them by 2.6e-6 rad/s, to 2.56e-6 ± 1.5000006j (just right of the axis); Padé(1) by 1.7e-3,
  Padé(3) by 1.7e-9.

Static-gain compensation K1p (2.4): K1p = (low-frequency gain of the exact Cv1)/(that of the
Padé Cv1), the low-frequency gain being the DC gain for m0 = 0 and the residue lim s^m0 Cv1(s) at
the pole at 0 otherwise. Multiplying the Padé Cv1 by K1p restores the exact low-frequency
behaviour (the velocity-error constant of a type-1 loop). It equals 1 exactly whenever
m0 + 1 ≤ 2n — for every design of 2.3 with the thesis's n = 2 — and matters only for low orders
(n = 1 with a type-2 design, where it corrects the residue of the double pole).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from math import factorial
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import (
    IllConditionedError,
    InvalidParameterError,
    InvalidSystemError,
    ModellingAssumptionWarning,
)
from ..lti import DelayLTI, from_control, gain, pade_coefficients, series, tf
from .smith import SmithPredictor
from .velocity import (
    constant_ramp_rejection,
    constant_ramp_sinusoid_rejection,
    constant_rejection,
    constant_sinusoid_rejection,
)

if TYPE_CHECKING:  # python-control is imported lazily (it takes seconds to import)
    import control

__all__ = ["SinusoidPoleShift", "PadeImplementation", "pade_implementation", "Table21Row",
           "Table21", "table_2_1", "TABLE_2_1_PARAMETERS"]

_ZERO_TOL = 1e-9


@dataclass(frozen=True)
class SinusoidPoleShift:
    """Where a pole at jω of the exact Cv went in the Padé implementation.

    Attributes
    ----------
    omega : float
        The disturbance frequency ω (rad/s).
    pole : complex
        The nearest pole of the Padé Cv1 (upper half-plane).
    shift : float
        |pole − jω| (rad/s).
    """

    omega: float
    pole: complex
    shift: float

    @property
    def relative_shift(self) -> float:
        """shift/ω."""
        return self.shift / self.omega


@dataclass(frozen=True, eq=False)
class PadeImplementation:
    """A rational implementation of a Smith predictor controller (2.4).

    Attributes
    ----------
    order : int
        Padé order n.
    Cv1 : control.TransferFunction
        Padé Cv1 of (2.34), multiplied by K1p when ``compensated``.
    Cv : control.StateSpace
        Cv = R̂ε^(-1) · Cv1 (a state space: forming the full polynomial would need products).
    K1p : float
        Static-gain compensation (module docstring).
    compensated : bool
        Whether K1p is applied to Cv1 and Cv.
    system_type : int
        Poles of the exact and Padé Cv at 0.
    low_frequency_gain : float
        Of the exact Cv1: DC gain (type 0) or residue lim s^type Cv1(s).
    sinusoid_poles : tuple of SinusoidPoleShift
        For each sinusoid ω of the design, its multiplicity's worth of nearest Padé poles.
    """

    order: int
    Cv1: control.TransferFunction
    Cv: control.StateSpace
    K1p: float
    compensated: bool
    system_type: int
    low_frequency_gain: float
    sinusoid_poles: tuple[SinusoidPoleShift, ...] = field(default=())

    def __repr__(self) -> str:
        from .display import pade_text

        return pade_text(self)

    @property
    def system(self) -> DelayLTI:
        """The rational controller as one block, inputs ("r", "y"), output ("u",): u = Cv (r − y).

        With it (and the two paths) the implementation is a controller like
        :class:`~smithpred.design.smith.SmithPredictor`: :func:`velocity_loop` and the analysis
        functions accept it.
        """
        return series(gain([[1.0, -1.0]]), from_control(self.Cv)).with_names(("r", "y"), ("u",))

    @property
    def reference_path(self) -> DelayLTI:
        """``Cv`` as a DelayLTI (one-degree-of-freedom: the same as the feedback path)."""
        return from_control(self.Cv)

    @property
    def feedback_path(self) -> DelayLTI:
        """``Cv`` as a DelayLTI."""
        return from_control(self.Cv)


def _taylor0(poly: np.ndarray, order: int) -> np.ndarray:
    """Ascending coefficients 0..order of a descending polynomial."""
    asc = np.asarray(poly, float)[::-1]
    out = np.zeros(order + 1)
    out[: min(order + 1, asc.size)] = asc[: order + 1]
    return out


def _phi_taylor(num: np.ndarray, den: np.ndarray, tau: float, order: int) -> np.ndarray:
    """Ascending Taylor coefficients at 0 of Φ = s·den + num·(1 − e^(−tau s)) (exact)."""
    e = np.array([(-tau) ** k / factorial(k) for k in range(order + 1)])
    one_minus = -e
    one_minus[0] += 1.0
    sd = np.r_[0.0, _taylor0(den, order)[:order]]
    return sd + np.convolve(_taylor0(num, order), one_minus)[: order + 1]


def _exact_type(num: np.ndarray, den: np.ndarray, tau: float) -> int:
    """Poles of the exact Cv1 at 0: (zeros of Φ at 0) − 1."""
    phi = _phi_taylor(num, den, tau, 8)
    scale = max(1.0, float(np.max(np.abs(phi))))
    k = 1
    while k < phi.size and abs(phi[k]) <= _ZERO_TOL * scale:
        k += 1
    return k - 1


def pade_implementation(controller: SmithPredictor, order: int | None = None,
                        compensate: bool = True) -> PadeImplementation:
    """The Padé implementation of a Smith predictor's Cv1 (2.34) and Cv, (2.4).

    Parameters
    ----------
    controller : SmithPredictor
    order : int, optional
        Padé order n >= 1: by default the order a Padé-consistent design was solved for
        (:func:`~smithpred.design.velocity.pade_consistent_design`), else 2 (the thesis's).
    compensate : bool
        Multiply by the static-gain compensation K1p (2.4).

    Returns
    -------
    PadeImplementation

    Raises
    ------
    InvalidParameterError
        If ``order`` < 1, or the order is too low to keep the pole of order m0 at 0 (m0 > 2n).

    Examples
    --------
    >>> import smithpred as sp
    >>> d = sp.design.constant_sinusoid_rejection(a=1, e=2, f=3, omega_d=1.5, Td_hat=0.2)
    >>> impl = sp.design.pade_implementation(sp.SmithPredictor(d, K_hat=20.0))
    >>> impl.K1p, impl.system_type
    (1.0, 1)
    >>> impl.sinusoid_poles[0].shift < 1e-3
    True
    """
    if not isinstance(controller, SmithPredictor):
        raise InvalidSystemError(
            f"pade_implementation needs a SmithPredictor; got {type(controller).__name__}"
        )
    solved_for = controller.design.pade_order if controller.design is not None else None
    if order is None:
        order = solved_for or 2
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise InvalidParameterError("order", order, "the Padé order must be an integer >= 1")
    n = int(order)
    if solved_for is not None and solved_for != n:
        warnings.warn(
            f"the design was solved for Padé order {solved_for}, the implementation uses {n}: "
            "its internal-model poles are then only approximately on the axis",
            ModellingAssumptionWarning, stacklevel=2,
        )
    T, K = controller.Td_hat, controller.K_hat
    nc = np.asarray(controller.C0.num[0][0], float)
    dc = np.asarray(controller.C0.den[0][0], float)
    nc, dc = nc / dc[0], dc / dc[0]
    m0 = _exact_type(nc, dc, T)
    if m0 > 2 * n:
        raise InvalidParameterError(
            "order", order, f"a Padé order n keeps a pole of Cv of order <= 2n at 0; this Cv has "
            f"type {m0}: use order >= {(m0 + 1) // 2}",
        )
    if T > 0:
        Np, Dp = pade_coefficients(T, n)
        fn = (Dp - Np)[:-1]  # (D_n - N_n)/s: the constant term of D_n - N_n is exactly 0
    else:
        Dp, fn = np.ones(1), np.zeros(1)
    num = np.polymul(nc, Dp) / K
    delta = np.polyadd(np.polymul(dc, Dp), np.polymul(nc, fn))
    asc = delta[::-1].copy()
    if np.any(np.abs(asc[:m0]) > _ZERO_TOL * np.max(np.abs(delta))):
        raise IllConditionedError(
            f"the Padé denominator's {m0} lowest coefficients should vanish (type {m0}) but are "
            f"{asc[:m0].tolist()}; the coefficients are too ill-conditioned to trust"
        )
    asc[:m0] = 0.0  # exact zeros: the poles at 0 are kept exactly for m0 <= 2n
    delta = asc[::-1]
    phi = _phi_taylor(nc, dc, T, m0 + 1)
    exact_gain = nc[-1] / (K * phi[m0 + 1])
    K1p = float(exact_gain / (num[-1] / asc[m0]))
    gain = K1p if compensate else 1.0
    import control

    Cv1 = control.tf(gain * num, delta)
    Cv = series(tf(gain * num, delta), controller.inverse).to_control()
    poles = np.roots(delta)
    shifts = []
    sinusoids = controller.design.sinusoids if controller.design is not None else ()
    for omega, mult in sinusoids:
        dist = np.abs(poles - 1j * omega)
        for k in np.argsort(dist)[:mult]:
            shifts.append(SinusoidPoleShift(omega, complex(poles[k]), float(dist[k])))
    return PadeImplementation(
        order=n, Cv1=Cv1, Cv=Cv, K1p=K1p, compensated=bool(compensate),
        system_type=m0, low_frequency_gain=float(exact_gain), sinusoid_poles=tuple(shifts),
    )


@dataclass(frozen=True, eq=False)
class Table21Row:
    """One design of Table 2.1: its parameters and the Padé Cv1 = num/den (descending)."""

    design: str
    parameters: dict[str, float]
    numerator: np.ndarray
    denominator: np.ndarray
    K1p: float
    system_type: int
    sinusoid_poles: tuple[SinusoidPoleShift, ...]


@dataclass(frozen=True, eq=False)
class Table21:
    """Table 2.1: the Padé controllers Cv1 (2.34) of the designs of 2.3."""

    rows: tuple[Table21Row, ...]
    order: int
    K_hat: float
    Td_hat: float

    def to_markdown(self, digits: int = 4) -> str:
        """The table as Markdown (coefficients in descending powers of s)."""
        def fmt(v: np.ndarray) -> str:
            return ", ".join(f"{x:.{digits}g}" for x in v)

        lines = [
            f"Padé order {self.order}, K̂ = {self.K_hat:g}, T̂d = {self.Td_hat:g} s",
            "",
            "| design | parameters | Cv1 numerator | Cv1 denominator | K1p |",
            "|---|---|---|---|---|",
        ]
        for r in self.rows:
            params = ", ".join(f"{k} = {v:g}" for k, v in r.parameters.items())
            lines.append(f"| {r.design} | {params} | {fmt(r.numerator)} | {fmt(r.denominator)} "
                         f"| {r.K1p:.6g} |")
        return "\n".join(lines)


#: Parameters of Table 2.1: 2.3.1 as in 3.4, 2.3.2 and 2.3.3 as in 3.1; the thesis gives no
#: numbers for 2.3.4, so ours reuse 2.3.3's a, e, f, ω_d and add n = 1.
TABLE_2_1_PARAMETERS: dict[str, dict[str, float]] = {
    "2.3.1": {"a": 1.0},
    "2.3.2": {"a": 1.75, "e": 0.75},
    "2.3.3": {"a": 1.0, "e": 2.0, "f": 3.0, "omega_d": 1.5},
    "2.3.4": {"a": 1.0, "e": 2.0, "f": 3.0, "n": 1.0, "omega_d": 1.5},
}

_PRESETS: dict[str, Any] = {
    "2.3.1": constant_rejection,
    "2.3.2": constant_ramp_rejection,
    "2.3.3": constant_sinusoid_rejection,
    "2.3.4": constant_ramp_sinusoid_rejection,
}


def table_2_1(K_hat: float = 20.0, Td_hat: float = 0.2, order: int = 2) -> Table21:
    """Table 2.1: the Padé Cv1 of each design of 2.3 (parameters :data:`TABLE_2_1_PARAMETERS`).

    The thesis's printed table is not reproduced in its text; this is the table computed from
    the designs (K̂ = 20, T̂d = 0.2 s of (3.1) by default).
    """
    rows = []
    for name, params in TABLE_2_1_PARAMETERS.items():
        design = _PRESETS[name](**params, Td_hat=Td_hat)
        impl = pade_implementation(SmithPredictor(design, K_hat), order)
        rows.append(Table21Row(
            design=name, parameters=dict(params),
            numerator=np.asarray(impl.Cv1.num[0][0], float),
            denominator=np.asarray(impl.Cv1.den[0][0], float),
            K1p=impl.K1p, system_type=impl.system_type, sinusoid_poles=impl.sinusoid_poles,
        ))
    return Table21(rows=tuple(rows), order=int(order), K_hat=float(K_hat), Td_hat=float(Td_hat))
