"""The flexible robot arm P(s) = K/s · R0(s) · e^(−Td s) of (2.2); the thesis plant (3.1)-(3.2).

R0 is a rigid-body mode ω0²/(s² + 2ζ0ω0 s + ω0²) times one factor per flexible mode,

.. math::

    \\frac{(s/\\tilde\\omega_k)^2 + 2\\tilde\\zeta_k s/\\tilde\\omega_k + 1}
         {(s/\\omega_k)^2 + 2\\zeta_k s/\\omega_k + 1},

so R0(0) = 1. Everything is realised in state space as a series of second-order sections (never by
multiplying polynomials), and the delay is exact.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

from ._checks import MAX_PHYSICAL
from ._checks import positive as _checked_positive
from ._checks import real_number as _checked_real
from .errors import InvalidParameterError, ModellingAssumptionWarning
from .lti import DelayLTI, delay, series, tf

__all__ = ["FlexibleArm", "FlexibleMode"]


class FlexibleMode(NamedTuple):
    """One anti-resonance/resonance pair of R0 (2.2): ``(omega_tilde, zeta_tilde, omega, zeta)``."""

    omega_tilde: float
    zeta_tilde: float
    omega: float
    zeta: float






def _positive(name: str, value: Any) -> float:
    return _checked_positive(name, value, max_abs=MAX_PHYSICAL)


def _real(name: str, value: Any) -> float:
    return _checked_real(name, value, max_abs=MAX_PHYSICAL)


def _damping(name: str, value: Any) -> float:
    x = _real(name, value)
    if not 0 < x < 1:
        raise InvalidParameterError(name, value, "a damping ratio must lie in (0, 1)")
    return x


def _quadratic(omega: float, zeta: float) -> list[float]:
    """Coefficients of s² + 2ζω s + ω² (descending)."""
    return [1.0, 2.0 * zeta * omega, omega * omega]


@dataclass(frozen=True)
class FlexibleArm:
    """Torque-to-velocity model of a flexible robot arm joint, (2.2).

    ``P(s) = K/s · R0(s) · e^(−Td s)`` with R0 the rigid mode (ω0, ζ0) and the flexible modes.

    Parameters
    ----------
    K : float
        Gain (> 0), inversely proportional to the inertia.
    Td : float
        Time delay in seconds (>= 0).
    omega0, zeta0 : float
        Rigid-mode natural frequency (rad/s, > 0) and damping ratio in (0, 1).
    modes : sequence of (omega_tilde, zeta_tilde, omega, zeta)
        Flexible modes: anti-resonance ω̃k, ζ̃k and resonance ωk, ζk (frequencies > 0, damping in
        (0, 1)). Stored as a tuple of :class:`FlexibleMode`.

    Warns
    -----
    ModellingAssumptionWarning
        If the ordering 0 < ω0 < ω̃k < ωk of 2.2 does not hold. The model is still usable (the
        thesis's own ±20% robustness family contains ω̃1 = 138 > ω1 = 125), so this only warns.

    Examples
    --------
    >>> import smithpred as sp
    >>> arm = sp.FlexibleArm.thesis()
    >>> round(abs(arm.R0.evaluate(0.0)), 12)
    1.0
    >>> arm.with_parameters(K=24.0).K
    24.0
    """

    K: float
    Td: float
    omega0: float
    zeta0: float
    modes: tuple[FlexibleMode, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "K", _positive("K", self.K))
        td = _real("Td", self.Td)
        if td < 0:
            raise InvalidParameterError("Td", self.Td, "the delay must be >= 0 seconds")
        object.__setattr__(self, "Td", td)
        object.__setattr__(self, "omega0", _positive("omega0", self.omega0))
        object.__setattr__(self, "zeta0", _damping("zeta0", self.zeta0))
        try:
            raw = tuple(self.modes)
        except TypeError as exc:
            raise InvalidParameterError(
                "modes", self.modes, "must be a sequence of (omega_tilde, zeta_tilde, omega, zeta)"
            ) from exc
        modes = []
        for k, mode in enumerate(raw, start=1):
            try:
                wt, zt, w, z = mode
            except (TypeError, ValueError) as exc:
                raise InvalidParameterError(
                    f"modes[{k - 1}]", mode, "each mode is (omega_tilde, zeta_tilde, omega, zeta)"
                ) from exc
            modes.append(FlexibleMode(
                _positive(f"omega_tilde{k}", wt), _damping(f"zeta_tilde{k}", zt),
                _positive(f"omega{k}", w), _damping(f"zeta{k}", z),
            ))
        object.__setattr__(self, "modes", tuple(modes))
        for k, m in enumerate(self.modes, start=1):
            if not self.omega0 < m.omega_tilde < m.omega:
                warnings.warn(
                    f"mode {k}: the modelling assumption 0 < omega0 < omega_tilde{k} < omega{k} of "
                    f"(2.2) does not hold (omega0 = {self.omega0:g}, omega_tilde{k} = "
                    f"{m.omega_tilde:g}, omega{k} = {m.omega:g}); the model is used as given",
                    ModellingAssumptionWarning,
                    stacklevel=3,
                )

    @classmethod
    def thesis(cls) -> FlexibleArm:
        """The plant of (3.1)-(3.2): K = 20, Td = 0.2 s, ω0 = 95, ζ0 = 0.15, ω̃1 = 115,
        ζ̃1 = 0.22, ω1 = 125, ζ1 = 0.06."""
        return cls(K=20.0, Td=0.2, omega0=95.0, zeta0=0.15, modes=((115.0, 0.22, 125.0, 0.06),))

    # ------------------------------------------------------------------ parameters
    @property
    def omega_max(self) -> float:
        """The largest frequency of R0 (rad/s); the inverse filter needs ε < 1/omega_max."""
        return max([self.omega0] + [max(m.omega_tilde, m.omega) for m in self.modes])

    def parameters(self) -> dict[str, float]:
        """The scalar parameters by name: K, Td, omega_tilde{k}, zeta_tilde{k}, omega{k},
        zeta{k} (k = 1..n), omega0, zeta0 — the 8 parameters of 3.3 for the thesis plant."""
        out = {"K": self.K, "Td": self.Td}
        for k, m in enumerate(self.modes, start=1):
            out.update({f"omega_tilde{k}": m.omega_tilde, f"zeta_tilde{k}": m.zeta_tilde,
                        f"omega{k}": m.omega, f"zeta{k}": m.zeta})
        out.update({"omega0": self.omega0, "zeta0": self.zeta0})
        return out

    def with_parameters(self, **changes: float) -> FlexibleArm:
        """A copy with some parameters changed, by the names of :meth:`parameters`.

        Raises
        ------
        InvalidParameterError
            For a name that is not a parameter of this arm.
        """
        known = self.parameters()
        unknown = sorted(set(changes) - set(known))
        if unknown:
            raise InvalidParameterError(
                "parameter name", unknown[0], f"known parameters are {', '.join(known)}"
            )
        p = {**known, **changes}
        modes = tuple(
            (p[f"omega_tilde{k}"], p[f"zeta_tilde{k}"], p[f"omega{k}"], p[f"zeta{k}"])
            for k in range(1, len(self.modes) + 1)
        )
        return replace(self, K=p["K"], Td=p["Td"], omega0=p["omega0"], zeta0=p["zeta0"],
                       modes=modes)

    # ------------------------------------------------------------------ systems
    @property
    def R0(self) -> DelayLTI:
        """R0(s) of (2.2): rational, minimum phase, unit DC gain (series of 2nd-order sections)."""
        sections = [tf([self.omega0**2], _quadratic(self.omega0, self.zeta0))]
        for m in self.modes:
            k = (m.omega / m.omega_tilde) ** 2
            sections.append(tf([k * c for c in _quadratic(m.omega_tilde, m.zeta_tilde)],
                               _quadratic(m.omega, m.zeta)))
        return series(*sections)

    def transfer_function(self) -> DelayLTI:
        """P(s) = K/s · R0(s) · e^(−Td s), torque to velocity (exact delay), (2.2)."""
        return series(tf([self.K], [1.0, 0.0]), self.R0, delay(self.Td)).with_names(
            ["torque"], ["velocity"]
        )

    def approximate_inverse(self, eps: float) -> DelayLTI:
        """R̂ε^(-1)(s) = R0^(-1)(s)/(1 + εs)² of (2.3), with this arm's parameters as estimates.

        Realised as biproper second-order sections: the rigid mode's inverse over (1 + εs)², and
        each flexible mode's inverse (ω̃k²/ωk²)(s² + 2ζkωk s + ωk²)/(s² + 2ζ̃kω̃k s + ω̃k²).

        Parameters
        ----------
        eps : float
            Filter time constant; must satisfy 0 < ε < 1/omega_max (2.3: 0 < ε ≪ 1/ωn).

        Raises
        ------
        InvalidParameterError
            If ε is not in (0, 1/omega_max).
        """
        e = _real("eps", eps)
        bound = 1.0 / self.omega_max
        if not 0 < e < bound:
            raise InvalidParameterError(
                "eps", eps, f"must satisfy 0 < eps < 1/omega_max = {bound:.6g} s (omega_max = "
                f"{self.omega_max:g} rad/s); the thesis takes eps much smaller than that",
            )
        w0 = self.omega0
        sections = [tf([c / w0**2 for c in _quadratic(w0, self.zeta0)], [e * e, 2 * e, 1.0])]
        for m in self.modes:
            k = (m.omega_tilde / m.omega) ** 2
            sections.append(tf([k * c for c in _quadratic(m.omega, m.zeta)],
                               _quadratic(m.omega_tilde, m.zeta_tilde)))
        return series(*sections)

    def describe(self) -> str:
        """Multi-line description of the parameters and of P(s) (used by ``smithpred plant``)."""
        lines = [
            f"  K      = {self.K:g}  (gain)",
            f"  Td     = {self.Td:g} s  (time delay)",
            f"  omega0 = {self.omega0:g} rad/s, zeta0 = {self.zeta0:g}  (rigid mode)",
        ]
        for k, m in enumerate(self.modes, start=1):
            lines.append(
                f"  mode {k}: anti-resonance omega_tilde{k} = {m.omega_tilde:g} rad/s, "
                f"zeta_tilde{k} = {m.zeta_tilde:g}; resonance omega{k} = {m.omega:g} rad/s, "
                f"zeta{k} = {m.zeta:g}"
            )
        factors = [f"{self.omega0**2:g}/(s^2 + {2 * self.zeta0 * self.omega0:g} s + "
                   f"{self.omega0**2:g})"]
        for m in self.modes:
            factors.append(
                f"[(s/{m.omega_tilde:g})^2 + {2 * m.zeta_tilde / m.omega_tilde:.6g} s + 1]"
                f"/[(s/{m.omega:g})^2 + {2 * m.zeta / m.omega:.6g} s + 1]"
            )
        lines.append(f"  P(s)  = {self.K:g}/s · e^(-{self.Td:g} s) · R0(s)")
        lines.append(f"  R0(s) = {' · '.join(factors)}")
        lines.append(f"  states: {self.transfer_function().nstates}, R0(0) = 1")
        return "\n".join(lines)
