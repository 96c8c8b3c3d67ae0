"""Velocity-loop designs: the general internal-model design and the thesis's 2.3.1-2.3.4.

``docs/math/internal-model-design.md``. The designer chooses a (closed-loop poles at −a, double),
the
disturbances to reject (type m0 for polynomial disturbances of degree < m0, sinusoids ω_i with
multiplicities m_i) and the other closed-loop poles (the roots of D). One linear solve gives
Q = N/D, C0 from (2.8) and the nominal closed loop

    T0(s) = ((a s + a²) D(s) + s N(s)) / ((s + a)² D(s)) · e^(−Td s).

The thesis's four designs are presets of this one (2.3.1 (2.10), 2.3.2 (2.16)-(2.20),
2.3.3 (2.21)-(2.24), 2.3.4 (2.25)-(2.33)); no cubic equation (2.30) is needed for 2.3.4.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import MAX_PHYSICAL, complex_array, integer, nonnegative, positive, real_array
from .._frozen import FrozenMap
from ..errors import IllConditionedError, InvalidParameterError
from ..limits import Limits
from ..lti import DelayLTI, delay, series, tf
from .interpolation import (
    RESIDUAL_LIMIT,
    ConditionResiduals,
    InterpolationCondition,
    condition_residuals,
    interpolation_conditions,
    number_of_equations,
    solve_numerator,
)
from .youla import c0_from_q, check_a

if TYPE_CHECKING:  # python-control is imported lazily (it takes seconds to import)
    import control

__all__ = [
    "VelocityDesign",
    "internal_model_design",
    "constant_rejection",
    "constant_ramp_rejection",
    "constant_sinusoid_rejection",
    "constant_ramp_sinusoid_rejection",
    "pade_consistent_design",
]


@dataclass(frozen=True, eq=False)
class VelocityDesign:
    """Result of an internal-model velocity design (docs/math/internal-model-design.md).

    Attributes
    ----------
    a : float
        Youla parameter; −a is a double closed-loop pole.
    Td_hat : float
        Delay estimate T̂d the conditions were solved for.
    system_type : int
        Number of poles of Cv at s = 0.
    sinusoids : tuple of (float, int)
        (ω_i, m_i): Cv has poles of multiplicity m_i at ±jω_i.
    free_poles : numpy.ndarray
        The roots of D (closed-loop poles besides −a).
    Q, C0 : control.TransferFunction
        Youla parameter Q = N/D and C0 = (a s + a² + s Q)/(s + a − Q), (2.8).
    closed_loop_poles : numpy.ndarray
        −a (twice) and the free poles: the poles of T0.
    T0_numerator : numpy.ndarray
        (a s + a²) D + s N, descending (equal to C0's numerator).
    T0_real_zeros : numpy.ndarray
        Real zeros of T0, ascending.
    conditions : tuple of InterpolationCondition
        The conditions solved for (re-checked by :meth:`verify`).
    condition_number : float
        Condition number of the (equilibrated) solved linear system.
    name : str
        The thesis section for presets ("2.3.1", ...), "general" otherwise.
    coefficients : mapping of str to float
        The thesis's named coefficients of the preset (e.g. b, c of (2.18)); empty for the
        general design. Read-only, like the arrays.
    pade_order : int or None
        None: the conditions hold for the exact predictor e^(−T̂d s). n: they were solved for
        the Padé(n)-approximated predictor (:func:`pade_consistent_design`), so the Padé
        implementation of order n has its internal-model poles exactly on the axis.
    """

    a: float
    Td_hat: float
    system_type: int
    sinusoids: tuple[tuple[float, int], ...]
    free_poles: np.ndarray
    Q: control.TransferFunction
    C0: control.TransferFunction
    closed_loop_poles: np.ndarray
    T0_numerator: np.ndarray
    T0_real_zeros: np.ndarray
    conditions: tuple[InterpolationCondition, ...]
    condition_number: float
    name: str = "general"
    coefficients: Mapping[str, float] = field(default_factory=dict)
    pade_order: int | None = None

    def __repr__(self) -> str:
        from .display import velocity_design_text

        return velocity_design_text(self)

    def __post_init__(self) -> None:
        if not isinstance(self.coefficients, Mapping):
            raise InvalidParameterError("coefficients", self.coefficients, "must be a mapping")
        object.__setattr__(self, "coefficients", FrozenMap(dict(self.coefficients)))
        for name in ("free_poles", "closed_loop_poles", "T0_numerator", "T0_real_zeros"):
            check = real_array if name.startswith("T0") else complex_array
            arr = check(name, getattr(self, name), ndim=1)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def verify(self) -> ConditionResiduals:
        """Residuals of every interpolation condition, evaluated with the exact exponential.

        Computed from C0's coefficients via Φ = s·den(C0) + num(C0)(1 − e^(−T̂d s)), not from the
        solved linear system.
        """
        return condition_residuals(
            self.Td_hat, np.asarray(self.C0.num[0][0], float), np.asarray(self.C0.den[0][0], float),
            self.conditions, self.pade_order,
        )

    @property
    def T0_denominator(self) -> np.ndarray:
        """(s + a)² D(s), descending (from the poles)."""
        return np.real(np.poly(self.closed_loop_poles))

    def nominal_T0(self, Td: float | None = None) -> DelayLTI:
        """T0(s) = C0/(s + C0) · e^(−Td s), the nominal closed loop (2.11)
        (``docs/math/smith-predictor.md``, ``docs/math/internal-model-design.md``).

        ``Td`` defaults to :attr:`Td_hat` (the nominal case Td = T̂d).
        """
        d = self.Td_hat if Td is None else Td
        return series(tf(self.T0_numerator, self.T0_denominator), delay(d))




def _check_td(Td_hat: Any) -> float:
    return nonnegative("Td_hat", Td_hat, "the delay estimate must be >= 0 seconds",
                       max_abs=MAX_PHYSICAL)


def _check_type(system_type: Any) -> int:
    return integer("system_type", system_type, minimum=0,
                   allowed="must be an integer >= 0 (the number of poles of Cv at 0)")


def _check_sinusoids(sinusoids: Any, name: str = "sinusoids") -> tuple[tuple[float, int], ...]:
    if isinstance(sinusoids, str | bytes | Mapping):
        raise InvalidParameterError(
            name, sinusoids, "must be a sequence of (omega, multiplicity) pairs"
        )
    try:
        items = list(sinusoids)
    except TypeError as exc:
        raise InvalidParameterError(
            "sinusoids", sinusoids, "must be a sequence of (omega, multiplicity) pairs"
        ) from exc
    out: list[tuple[float, int]] = []
    for i, item in enumerate(items):
        try:
            omega, mult = item
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError(
                f"sinusoids[{i}]", item, "each entry is a pair (omega, multiplicity), e.g. (1.5, 1)"
            ) from exc
        where = name if name != "sinusoids" else f"sinusoids[{i}].omega"
        w = positive(
            where, omega,
            "must be > 0 (a constant disturbance is handled by system_type, not a sinusoid)",
            max_abs=MAX_PHYSICAL,
        )
        mult = integer(f"sinusoids[{i}].multiplicity", mult, minimum=1)
        for j, (w_prev, _) in enumerate(out):
            if abs(w - w_prev) <= 1e-14 * max(w, w_prev):
                raise InvalidParameterError(
                    f"sinusoids[{i}].omega", omega,
                    f"repeats sinusoids[{j}].omega; give each frequency once and raise its "
                    "multiplicity instead",
                )
        out.append((w, int(mult)))
    return tuple(out)


def _check_free_poles(free_poles: Any, expected: int) -> np.ndarray:
    p = np.atleast_1d(complex_array("free_poles", free_poles, ndim=(0, 1), max_abs=MAX_PHYSICAL))
    if p.size != expected:
        raise InvalidParameterError(
            "free_poles", free_poles,
            f"this design has {expected + 1} real interpolation equation(s), so it needs exactly "
            f"{expected} free pole(s) (deg D = r - 1); got {p.size}",
        )
    if np.any(p.real >= 0):
        raise InvalidParameterError(
            "free_poles", free_poles, "every free pole must lie in the open left half-plane "
            "(Re < 0): they are closed-loop poles",
        )
    scale = max(1.0, float(np.max(np.abs(p)))) if p.size else 1.0
    tol = 1e-9 * scale
    unmatched = list(p[np.abs(p.imag) > tol])
    while unmatched:
        z = unmatched.pop(0)
        k = int(np.argmin([abs(np.conj(z) - w) for w in unmatched])) if unmatched else -1
        if k < 0 or abs(np.conj(z) - unmatched[k]) > tol:
            raise InvalidParameterError(
                "free_poles", free_poles,
                f"must be closed under conjugation (the pole {z:.6g} has no conjugate partner)",
            )
        unmatched.pop(k)
    return p


def _real_zeros(num: np.ndarray) -> np.ndarray:
    num = np.trim_zeros(num, "f")
    if num.size <= 1:
        return np.zeros(0)
    z = np.roots(num)
    real = z[np.abs(z.imag) <= 1e-9 * np.maximum(1.0, np.abs(z))].real
    return np.sort(real)


def _design(Td_hat: float, a: float, system_type: int, sinusoids: tuple[tuple[float, int], ...],
            D: np.ndarray, free_poles: np.ndarray, name: str,
            pade_order: int | None = None, limits: Limits | None = None) -> VelocityDesign:
    import control

    conditions = interpolation_conditions(system_type, sinusoids, limits=limits)
    overflow = IllConditionedError(
        f"the design overflows double precision (a = {a:g}, Td_hat = {Td_hat:g}, poles up to "
        f"{float(np.max(np.abs(free_poles), initial=a)):.3g}, frequencies up to "
        f"{max((w for w, _ in sinusoids), default=0.0):.3g} rad/s): a·Td_hat and the poles' "
        "and frequencies' magnitudes must stay moderate"
    )
    try:
        with np.errstate(all="ignore"):
            N, cond = solve_numerator(a, Td_hat, D, conditions, pade_order)
    except np.linalg.LinAlgError:
        raise overflow from None
    if not (np.all(np.isfinite(N)) and np.all(np.isfinite(D))):
        raise overflow
    Q = control.tf(N, D)
    C0 = c0_from_q(a, Q)
    design = VelocityDesign(
        a=a, Td_hat=Td_hat, system_type=system_type, sinusoids=sinusoids,
        free_poles=free_poles, Q=Q, C0=C0,
        closed_loop_poles=np.concatenate([[-a, -a], free_poles]).astype(complex),
        T0_numerator=np.asarray(C0.num[0][0], float),
        T0_real_zeros=_real_zeros(np.asarray(C0.num[0][0], float)),
        conditions=conditions, condition_number=cond, name=name, pade_order=pade_order,
    )
    with np.errstate(all="ignore"):
        worst = design.verify().max_relative
    if not worst <= RESIDUAL_LIMIT:
        raise IllConditionedError(
            f"the solved design misses its interpolation conditions (relative residual "
            f"{worst:.3g} > {RESIDUAL_LIMIT:g}); spread the poles and frequencies or lower the "
            "multiplicities"
        )
    return design


def internal_model_design(
    Td_hat: float,
    a: float,
    system_type: int = 1,
    sinusoids: Sequence[tuple[float, int]] = (),
    free_poles: Sequence[complex] = (),
    *,
    limits: Limits | None = None,
) -> VelocityDesign:
    """General internal-model design of C0 for the Smith predictor (2.3),
    ``docs/math/internal-model-design.md``.

    Parameters
    ----------
    Td_hat : float
        Delay estimate T̂d (s, >= 0).
    a : float
        Youla parameter (> 0): a double closed-loop pole at −a.
    system_type : int
        Poles of Cv at s = 0 (1: constant disturbances (2.10); 2: also ramps (2.14)-(2.15)).
    sinusoids : sequence of (omega, multiplicity)
        Sinusoidal disturbances to reject: Cv gets poles of that multiplicity at ±jω, (2.21).
        Frequencies > 0 and distinct.
    free_poles : sequence of complex
        The roots of D, closed under conjugation, Re < 0; exactly r − 1 of them, where
        r = system_type + 2·Σ multiplicities is the number of real equations (2.9).
        With r = 0 (type 0, no sinusoids) Q = 0 and C0 = a, kept unreduced as
        (a s + a²)/(s + a) so that T0's numerator and denominator keep their general form.
    limits : smithpred.Limits, optional
        ``max_design_order`` bounds r (default 40).

    Returns
    -------
    VelocityDesign

    Raises
    ------
    InvalidParameterError
        For a ≤ 0, T̂d < 0, a negative type, ω ≤ 0, repeated frequencies, non-Hurwitz or
        non-conjugate free poles, or the wrong number of free poles.
    IllConditionedError
        If the linear system is too ill-conditioned, or the conditions are not met after solving.

    Examples
    --------
    >>> d = internal_model_design(0.2, 1.0, system_type=1)  # 2.3.1: C0 = (2.2 s + 1)/(s - 0.2)
    >>> [round(float(x), 12) for x in d.C0.num[0][0]]
    [2.2, 1.0]
    >>> d = internal_model_design(0.2, 1.0, 1, sinusoids=[(1.5, 1)], free_poles=[-1+1.4142j,
    ...                           -1-1.4142j])
    >>> d.verify().max_relative < 1e-12
    True
    """
    a = check_a(a)
    Td_hat = _check_td(Td_hat)
    system_type = _check_type(system_type)
    sinusoids = _check_sinusoids(sinusoids)
    r = number_of_equations(interpolation_conditions(system_type, sinusoids, limits=limits))
    poles = _check_free_poles(free_poles, max(r - 1, 0))
    D = np.real(np.poly(poles)) if poles.size else np.array([1.0])
    return _design(Td_hat, a, system_type, sinusoids, D, poles, "general", limits=limits)




def pade_consistent_design(design: VelocityDesign, order: int = 2) -> VelocityDesign:
    """The same design re-solved for the Padé-approximated predictor of the implementation (2.4).

    The Padé implementation replaces e^(−T̂d s) in Cv1 by its (n, n) Padé approximant, which
    moves the ±jω poles of the internal model slightly (for 2.3.3 into the right half-plane,
    +2.6e-6 ± 1.5j). Here the interpolation conditions are solved with that approximant in place
    of the exponential, so the rational Cv1 of
    ``pade_implementation(SmithPredictor(result, K̂), order)`` has its poles at 0 and ±jω
    exactly, while the closed-loop poles −a, −a and the free poles are kept. The predictor then
    differs from the exact one by the Padé error, as any Padé implementation does.

    Parameters
    ----------
    design : VelocityDesign
        An exact-predictor design (any preset or :func:`internal_model_design`).
    order : int
        Padé order n >= 1 of the implementation it is for.

    Returns
    -------
    VelocityDesign
        With ``pade_order = order``; its :meth:`~VelocityDesign.verify` checks the Padé
        conditions.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> d = sp.design.constant_sinusoid_rejection(a=1, e=2, f=3, omega_d=1.5, Td_hat=0.2)
    >>> impl = sp.design.pade_implementation(sp.SmithPredictor(pade_consistent_design(d), 20.0))
    >>> abs(impl.sinusoid_poles[0].pole.real) < 1e-12
    True
    """
    if not isinstance(design, VelocityDesign):
        raise InvalidParameterError("design", design, "must be a VelocityDesign")
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise InvalidParameterError("order", order, "the Padé order must be an integer >= 1")
    if design.system_type > 2 * order:
        raise InvalidParameterError(
            "order", order, f"a Padé order n keeps a pole of order <= 2n at 0; this design has "
            f"type {design.system_type}: use order >= {(design.system_type + 1) // 2}",
        )
    free = np.asarray(design.free_poles, dtype=complex)
    D = np.real(np.poly(free)) if free.size else np.array([1.0])
    base = design.name.split(",")[0]
    return _design(design.Td_hat, design.a, design.system_type, design.sinusoids, D, free,
                   f"{base}, Padé({int(order)})-consistent", pade_order=int(order))


def _positive(name: str, value: Any) -> float:
    return positive(name, value, "must be > 0 (it places closed-loop poles)",
                    max_abs=MAX_PHYSICAL)


def _preset(Td_hat: Any, a: Any, system_type: int, sinusoids: Any, D: np.ndarray,
            name: str) -> VelocityDesign:
    a = check_a(a)
    Td_hat = _check_td(Td_hat)
    sinusoids = _check_sinusoids(sinusoids, "omega_d")
    return _design(Td_hat, a, system_type, sinusoids, D, np.roots(D).astype(complex), name)


def _padded(Q: control.TransferFunction, length: int) -> np.ndarray:
    """Q's numerator as exactly ``length`` descending coefficients (leading zeros kept)."""
    N = np.asarray(Q.num[0][0], float)
    return np.concatenate([np.zeros(length - N.size), N])


def constant_rejection(a: float, Td_hat: float) -> VelocityDesign:
    """2.3.1: Cv of type 1 (constant disturbances), Q = a(1 + a T̂d), (2.10)-(2.11).

    C0 = ((2a + a² T̂d) s + a²)/(s − a² T̂d). ``coefficients`` holds ``Q0``.

    Examples
    --------
    >>> d = constant_rejection(1.0, 0.2)  # 3.4: C0 = (2.2 s + 1)/(s - 0.2)
    >>> [round(float(x), 12) for x in d.C0.den[0][0]]
    [1.0, -0.2]
    """
    d = _preset(Td_hat, a, 1, (), np.array([1.0]), "2.3.1")
    return replace(d, coefficients={"Q0": float(_padded(d.Q, 1)[0])})


def constant_ramp_rejection(a: float, e: float, Td_hat: float) -> VelocityDesign:
    """2.3.2: Cv of type 2 (constant and ramp disturbances), Q = (b s + c)/(s + e), (2.16)-(2.20).

    ``coefficients`` holds ``b`` and ``c``. The thesis's example (3.1, a = 1.75, e = 0.75,
    T̂d = 0.2) gives b = 3.683, c = 1.772, C0 = (5.433 s² + 6.147 s + 2.297)/(s² − 1.183 s − 0.4594).
    """
    e = _positive("e", e)
    d = _preset(Td_hat, a, 2, (), np.array([1.0, e]), "2.3.2")
    N = _padded(d.Q, 2)
    return replace(d, coefficients={"b": float(N[0]), "c": float(N[1])})


def constant_sinusoid_rejection(a: float, e: float, f: float, omega_d: float,
                                Td_hat: float) -> VelocityDesign:
    """2.3.3: Cv of type 1 with poles at ±jω_d, Q = (b s² + c s + d)/(s² + e s + f), (2.21)-(2.24).

    ``coefficients`` holds ``b``, ``c``, ``d``. The thesis's example (3.1: a = 1, e = 2, f = 3,
    ω_d = 1.5, T̂d = 0.2) gives
    C0 = (5.117 s³ + 5.356 s² + 8.6 s + 3)/(s³ − 1.117 s² + 2.644 s − 0.6), as here.

    Thesis vs mathematics: the printed b, c formulas group (2.23) as
    ``jω + a − a e^(−jωT̂d)(jω + a)``; the correct factor is ``(jω + a − a e^(−jωT̂d))(jω + a)``
    (with it, they agree with this solve). The thesis's factorised T0 of 3.1,
    (s + 0.48)(5.117 s² + 2.88 s + 7.217), multiplies out to a constant term 3.464 ≠ 3 = a² f; the
    real zero of T0 is at −0.41318 (T0's numerator is C0's), so the thesis's ω_h = 0.48 does not
    cancel it.
    """
    e, f = _positive("e", e), _positive("f", f)
    d = _preset(Td_hat, a, 1, ((omega_d, 1),), np.array([1.0, e, f]), "2.3.3")
    N = _padded(d.Q, 3)
    return replace(d, coefficients={"b": float(N[0]), "c": float(N[1]), "d": float(N[2])})


def constant_ramp_sinusoid_rejection(a: float, e: float, f: float, n: float, omega_d: float,
                                     Td_hat: float) -> VelocityDesign:
    """2.3.4: Cv of type 2 with poles at ±jω_d, D = (s² + e s + f)(s + n), (2.25)-(2.33).

    The thesis writes N = (b s² + c s + d)(s + m) and finds m from the cubic (2.30); here N is
    the solution of the linear system, and ``coefficients`` gives its thesis form: ``b`` (leading
    coefficient), ``m`` (minus a real root of N: the one of largest real part when N has three
    real roots), ``c``, ``d`` of the remaining quadratic factor.

    Thesis vs mathematics (checked in the tests): with Dq(jω) = (fn − (e + n)ω²) +
    j((f + en)ω − ω³), (2.27) gives K3 = Re Q · Im Dq + Im Q · Re Dq and K4 = Re Q · Re Dq −
    Im Q · Im Dq; the printed K3, K4 lack the ``f n`` term and have ``ω`` for ``ω³``. (2.29)
    should read −m b ω² + K1 − c ω² = K4, and then the cubic (2.30) is right; "d = K1/K1 m" is
    d = K1/m; in (2.31) l1 = a + e + n (printed a(n + e + 1), equal only for a = 1), and the
    parameters go into (2.31), not (2.19).
    """
    e, f, n = _positive("e", e), _positive("f", f), _positive("n", n)
    D = np.polymul([1.0, e, f], [1.0, n])
    d = _preset(Td_hat, a, 2, ((omega_d, 1),), D, "2.3.4")
    N = _padded(d.Q, 4)
    roots = np.roots(N)
    imag = np.abs(roots.imag)
    real = roots.real[imag <= 1e-9 * np.maximum(1.0, np.abs(roots))]
    root = float(np.max(real)) if real.size else float(roots.real[np.argmin(imag)])
    quad = np.polydiv(N, [1.0, -root])[0]
    return replace(d, coefficients={"b": float(N[0]), "m": -root, "c": float(quad[-2]),
                                    "d": float(quad[-1])})
