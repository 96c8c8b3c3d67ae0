"""The values an arm file describes, as frozen dataclasses (one per TOML section).

Every field has been validated by :mod:`smithpred.config.parse`; nothing here computes anything.
Names follow the thesis: the plant (2.2) P(s) = K/s · e^(−Td s) · R0(s) with the rigid mode
(ω0, ζ0) and flexible pairs (ω̃k, ζ̃k, ωk, ζk); the controller (2.3) with K̂, T̂d, ε and the
estimate R̂0; the designs of 2.3.1-2.3.4 and the general internal-model design; the reference
filter (2.5) H(s) = 1/(1 + s/ω_h).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

__all__ = [
    "ArmConfig",
    "ControllerSpec",
    "DesignKind",
    "DesignSpec",
    "FilterSpec",
    "FlexibleSpec",
    "AnalysisSpec",
    "ModeSpec",
    "PlantSpec",
    "RunSpec",
    "SignalSpec",
    "SimulationSpec",
    "SinusoidSpec",
    "UncertaintySpec",
    "DESIGN_KINDS",
    "DESIGN_PARAMETERS",
    "FAMILIES",
    "SIGNAL_KINDS",
]

DesignKind = Literal[
    "constant", "constant_ramp", "constant_sinusoid", "constant_ramp_sinusoid", "general"
]

#: Free parameters of each thesis preset (sections 2.3.1-2.3.4) and of the general design.
DESIGN_PARAMETERS: dict[str, tuple[str, ...]] = {
    "constant": ("a",),
    "constant_ramp": ("a", "e"),
    "constant_sinusoid": ("a", "e", "f", "omega_d"),
    "constant_ramp_sinusoid": ("a", "e", "f", "n", "omega_d"),
    "general": ("a", "system_type", "sinusoids", "free_poles"),
}
DESIGN_KINDS: tuple[str, ...] = tuple(DESIGN_PARAMETERS)

#: Robustness families of smithpred.analysis that an arm file may ask for.
FAMILIES: tuple[str, ...] = ("one_at_a_time", "corners", "monte_carlo")

#: Input signal shapes of a simulation run.
SIGNAL_KINDS: tuple[str, ...] = ("step", "ramp", "sinusoid")


@dataclass(frozen=True)
class ModeSpec:
    """One flexible pair of R0(s) (2.2): anti-resonance (ω̃, ζ̃) and resonance (ω, ζ), rad/s."""

    omega_tilde: float
    zeta_tilde: float
    omega: float
    zeta: float


@dataclass(frozen=True)
class FlexibleSpec:
    """The flexible part R0(s) of (2.2): rigid mode (ω0, ζ0) and flexible pairs."""

    omega0: float
    zeta0: float
    modes: tuple[ModeSpec, ...]


@dataclass(frozen=True)
class PlantSpec:
    """The plant (2.2): gain K > 0, dead time Td >= 0 (s) and its flexible part."""

    K: float
    Td: float
    omega0: float
    zeta0: float
    modes: tuple[ModeSpec, ...]

    @property
    def flexible(self) -> FlexibleSpec:
        return FlexibleSpec(self.omega0, self.zeta0, self.modes)

    def parameter_names(self) -> tuple[str, ...]:
        """The scalar parameter names, as ``FlexibleArm.parameters()`` spells them."""
        names = ["K", "Td"]
        for k in range(1, len(self.modes) + 1):
            names += [f"omega_tilde{k}", f"zeta_tilde{k}", f"omega{k}", f"zeta{k}"]
        return (*names, "omega0", "zeta0")

    def parameter_values(self) -> dict[str, float]:
        """The scalar parameters by name (same order as :meth:`parameter_names`)."""
        values = {"K": self.K, "Td": self.Td}
        for k, m in enumerate(self.modes, start=1):
            values |= {
                f"omega_tilde{k}": m.omega_tilde,
                f"zeta_tilde{k}": m.zeta_tilde,
                f"omega{k}": m.omega,
                f"zeta{k}": m.zeta,
            }
        return values | {"omega0": self.omega0, "zeta0": self.zeta0}


@dataclass(frozen=True)
class UncertaintySpec:
    """Relative uncertainty of each plant parameter: the true value lies in nominal·(1 ± rel).

    ``relative`` maps every parameter name of the plant to its relative uncertainty in [0, 1)
    (read-only).
    """

    relative: Mapping[str, float]


@dataclass(frozen=True)
class SinusoidSpec:
    """A sinusoidal disturbance to reject: frequency ω (rad/s) and pole multiplicity in Cv."""

    omega: float
    multiplicity: int


@dataclass(frozen=True)
class DesignSpec:
    """The internal-model design of C0 (2.8): a thesis preset or the general design.

    Presets (fields not used by a kind are None): ``constant`` (2.3.1: a), ``constant_ramp``
    (2.3.2: a, e), ``constant_sinusoid`` (2.3.3: a, e, f, omega_d), ``constant_ramp_sinusoid``
    (2.3.4: a, e, f, n, omega_d). ``general``: a, ``system_type`` (poles of Cv at 0),
    ``sinusoids`` and ``free_poles`` (the roots of Q's denominator; each complex entry stands for
    itself and its conjugate).
    """

    kind: DesignKind
    a: float
    e: float | None = None
    f: float | None = None
    n: float | None = None
    omega_d: float | None = None
    system_type: int | None = None
    sinusoids: tuple[SinusoidSpec, ...] = ()
    free_poles: tuple[complex, ...] = ()

    def all_free_poles(self) -> tuple[complex, ...]:
        """The free poles with each complex entry followed by its conjugate."""
        out: list[complex] = []
        for p in self.free_poles:
            out.append(p)
            if p.imag != 0:
                out.append(p.conjugate())
        return tuple(out)


@dataclass(frozen=True)
class ControllerSpec:
    """The Smith predictor (2.3): estimates K̂, T̂d, the inverted R̂0 (None: no inverse), ε and
    the Padé order of its rational implementation (2.4)."""

    K_hat: float
    Td_hat: float
    eps: float
    R0_hat: FlexibleSpec | None
    pade_order: int


@dataclass(frozen=True)
class FilterSpec:
    """The reference filter (2.5): ``mode`` "value" (use omega_h), "auto" (cancel the fastest
    negative real zero of T0) or "none" (H = 1)."""

    mode: Literal["value", "auto", "none"]
    omega_h: float | None = None


@dataclass(frozen=True)
class SignalSpec:
    """An input signal switched on at ``start`` (s): step A, ramp A·(t − start) or sinusoid
    A·sin(ω (t − start))."""

    kind: Literal["step", "ramp", "sinusoid"]
    amplitude: float
    start: float = 0.0
    omega: float | None = None


@dataclass(frozen=True)
class RunSpec:
    """One simulation run: a reference r and/or a load disturbance d at the plant input."""

    name: str
    reference: SignalSpec | None
    load: SignalSpec | None


@dataclass(frozen=True)
class SimulationSpec:
    """Time horizon (s), output sample spacing dt (s) and the runs."""

    horizon: float
    dt: float
    runs: tuple[RunSpec, ...]


@dataclass(frozen=True)
class TimeFamilySpec:
    """``[analysis.time_family]``: exact step responses over a plant family (issue 14) —
    the family kind (one of FAMILIES), its Monte-Carlo size and seed, and the inputs stepped
    ("r" and/or "d"), over the [simulation] horizon and dt."""

    family: str
    n: int
    seed: int
    responses: tuple[str, ...]


@dataclass(frozen=True)
class AnalysisSpec:
    """Frequency grid (rad/s), the VM-map grids over the true K and Td (None: no map), the
    robustness families (with the Monte-Carlo sample count and seed) and the time-domain
    family study (None: none)."""

    frequencies: tuple[float, ...]
    vm_map_K: tuple[float, ...] | None
    vm_map_Td: tuple[float, ...] | None
    families: tuple[str, ...]
    monte_carlo_n: int
    seed: int
    time_family: TimeFamilySpec | None = None


@dataclass(frozen=True)
class ArmConfig:
    """A whole arm file: the model plant, the true plant, uncertainty, design, controller,
    filter, simulation and analysis settings, and the file it came from."""

    plant: PlantSpec
    true_plant: PlantSpec
    uncertainty: UncertaintySpec
    design: DesignSpec
    controller: ControllerSpec
    filter: FilterSpec
    simulation: SimulationSpec
    analysis: AnalysisSpec
    source: str
    tune: Any = None  # the [tune] table (config.tune.TuneSpec), None when absent
