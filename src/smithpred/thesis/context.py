"""The shared, lazily computed state of the reproduction: plant, designs, controllers, loops.

Every registry entry reads what it needs from one :class:`ThesisContext`; each quantity is a
``cached_property``, so it is computed the first time an entry needs it and never again. Nothing
here is an algorithm: the properties call :mod:`smithpred.design`, :mod:`smithpred.simulate` and
:mod:`smithpred.analysis` with the thesis's parameters (Sections 3.1 and 3.4).

Parameters of the thesis examples
---------------------------------
* plant (3.1)-(3.2): :meth:`FlexibleArm.thesis`; controllers use K̂ = 20, T̂d = 0.2 s, the
  thesis arm's modes as R̂0 and ε = 1e-3 (the thesis's "ε → 0").
* 2.3.1: a = 1 (Section 3.4); 2.3.2: a = 1.75, e = 0.75, H with ω_h = 0.5 (Section 3.1);
  2.3.3: a = 1, e = 2, f = 3, ω_d = 1.5 rad/s, H cancelling the real zero of T0 (Section 3.1);
  2.3.4 (no example in the thesis; the design layer's Table 2.1 choice): a = 1, e = 2, f = 3,
  n = 1, ω_d = 1.5 rad/s.
* Matausek–Mićić: :func:`smithpred.design.benchmark.thesis_benchmark` (K̂ = 20, L = 0.2 s,
  Tr calibrated to the thesis's 13.12 s settling time, the design layer's default PD
  disturbance controller, the same R̂ε^(-1)); the thesis gives none of its parameters.
* Position control (Section 3.4): velocity design 2.3.1 (a = 1); direct p = 30, indirect p = 5,
  reference filter ω_h = 1 rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from .. import analysis, design
from ..design import position
from ..design.benchmark import thesis_benchmark
from ..design.implementation import TABLE_2_1_PARAMETERS
from ..plant import FlexibleArm
from ..simulate import simulate, step_info, step_response
from .settings import Settings

__all__ = [
    "ThesisContext",
    "DESIGN_IDS",
    "CONTROLLER_IDS",
    "SETPOINT_IDS",
    "K_HAT",
    "TD_HAT",
    "EPS",
    "DESIGN_PARAMETERS",
    "velocity_design",
    "SETPOINT_HORIZON",
]

DESIGN_IDS = ("2.3.1", "2.3.2", "2.3.3", "2.3.4")
CONTROLLER_IDS = DESIGN_IDS + ("matausek_micic",)
#: The controllers of Figs. 3.2-3.6, Table 3.1 and Fig. 3.10.
SETPOINT_IDS = ("2.3.2", "2.3.3", "matausek_micic")
K_HAT = 20.0
TD_HAT = 0.2
EPS = 1e-3
#: ω_h of H for 2.3.2, chosen "randomly" by the thesis (no real zero of T0 to cancel).
OMEGA_H_2_3_2 = 0.5
#: Horizon of the set-point responses (s).
SETPOINT_HORIZON = 20.0
#: Re-tuned controller of Section 3.3 (Figs. 3.8-3.9).
RETUNED_K_HAT = 28.5
RETUNED_TD_HAT = 0.28
#: Position control (Section 3.4).
POSITION_P = {"direct": 30.0, "indirect": 5.0}
POSITION_OMEGA_H = 1.0
POSITION_HORIZON = 12.0

#: Free parameters of the example designs (those of Table 2.1: 2.3.1 as in 3.4, 2.3.2 and 2.3.3
#: as in 3.1; 2.3.4 has no thesis example, the design layer's choice adds n = 1 to 2.3.3's).
DESIGN_PARAMETERS: dict[str, dict[str, float]] = TABLE_2_1_PARAMETERS

LABELS = {
    "2.3.1": "2.3.1 (constant)",
    "2.3.2": "2.3.2 (constant + ramp)",
    "2.3.3": "2.3.3 (constant + 1.5 rad/s sinusoid)",
    "2.3.4": "2.3.4 (constant + ramp + sinusoid)",
    "matausek_micic": "Matausek–Mićić",
    "retuned": "2.3.3 re-tuned (K̂ = 28.5, T̂d = 0.28)",
}


_PRESETS = {
    "2.3.1": design.constant_rejection,
    "2.3.2": design.constant_ramp_rejection,
    "2.3.3": design.constant_sinusoid_rejection,
    "2.3.4": design.constant_ramp_sinusoid_rejection,
}


def velocity_design(design_id: str, Td_hat: float = TD_HAT) -> Any:
    """A thesis example design (parameters :data:`DESIGN_PARAMETERS`) for a given T̂d."""
    return _PRESETS[design_id](**DESIGN_PARAMETERS[design_id], Td_hat=Td_hat)


@dataclass(frozen=True, eq=False)
class ThesisContext:
    """Lazily computed designs, controllers, loops and responses shared by all entries.

    Parameters
    ----------
    settings : Settings
        Grid resolutions (full or ``--quick``).
    """

    settings: Settings

    # ------------------------------------------------------------------ plant and designs
    @cached_property
    def arm(self) -> FlexibleArm:
        """The thesis plant (3.1)-(3.2)."""
        return FlexibleArm.thesis()

    @cached_property
    def designs(self) -> dict[str, Any]:
        """The velocity designs 2.3.1-2.3.4 with the example parameters, T̂d = 0.2."""
        return {i: velocity_design(i) for i in DESIGN_IDS}

    def smith(self, velocity_design: Any, K_hat: float = K_HAT,
              Td_hat: float = TD_HAT) -> Any:
        """The Smith predictor (2.3) of a design, with the thesis arm's modes as R̂0."""
        return design.SmithPredictor(velocity_design, K_hat=K_hat, Td_hat=Td_hat,
                                     modes_hat=self.arm, eps=EPS)

    @cached_property
    def controllers(self) -> dict[str, Any]:
        """Smith predictors of the four designs and the Matausek–Mićić benchmark."""
        out = {i: self.smith(d) for i, d in self.designs.items()}
        out["matausek_micic"] = thesis_benchmark(eps=EPS, modes_hat=self.arm)
        return out

    @cached_property
    def benchmark_proportional(self) -> Any:
        """The benchmark with the proportional disturbance controller K0 = 1/(e K̂ L) instead of
        the default PD one (for the robustness comparison of Fig. 3.10 only)."""
        return thesis_benchmark(eps=EPS, modes_hat=self.arm, disturbance_controller=None)

    @cached_property
    def omega_h(self) -> dict[str, float | None]:
        """ω_h of the reference filter per controller: the fastest real zero of T0 when there
        is one (2.5), 0.5 for 2.3.2 (Section 3.1), none for the benchmark."""
        out: dict[str, float | None] = {}
        for i, d in self.designs.items():
            has_zero = bool(np.any(np.asarray(d.T0_real_zeros, dtype=float) < 0))
            out[i] = design.default_cutoff(d) if has_zero else None
        out["2.3.2"] = OMEGA_H_2_3_2
        out["matausek_micic"] = None
        return out

    def reference_filter(self, controller_id: str) -> Any:
        """H(s) of a controller (``None`` when it has none)."""
        wh = self.omega_h[controller_id]
        return None if wh is None else design.reference_filter(wh)

    # ------------------------------------------------------------------ simulation
    def step(self, sys: Any, t: np.ndarray, input: str | int = 0) -> Any:
        """Unit step response (simulate.step_response with the settings' tolerance)."""
        return step_response(sys, t, input=input, tol=self.settings.sim_tol)

    def forced(self, sys: Any, t: np.ndarray, u: np.ndarray) -> Any:
        """Forced response from rest (simulate.simulate with the settings' tolerance)."""
        return simulate(sys, t, u, tol=self.settings.sim_tol)

    @staticmethod
    def unit_step_info(t: np.ndarray, y: np.ndarray) -> Any:
        """2 % step metrics of a unit-step response whose exact final value is 1 (every loop
        here has integral action), rather than the last sample."""
        return step_info(t, y, settling_band=0.02, steady_state=1.0)

    # ------------------------------------------------------------------ loops
    @cached_property
    def loops(self) -> dict[str, Any]:
        """Closed velocity loops (inputs r, d; outputs y, u) of every controller with its H."""
        return {i: design.velocity_loop(self.arm, c, H=self.reference_filter(i))
                for i, c in self.controllers.items()}

    @cached_property
    def setpoint_time(self) -> np.ndarray:
        """Output time grid of the set-point responses."""
        return self.settings.time(SETPOINT_HORIZON)

    @cached_property
    def setpoint(self) -> dict[str, Any]:
        """Unit set-point step responses (outputs y and u) of every controller."""
        t = self.setpoint_time
        return {i: self.step(loop, t, input="r") for i, loop in self.loops.items()}

    @cached_property
    def setpoint_info(self) -> dict[str, Any]:
        """2 % step metrics of every set-point response."""
        return {i: self.unit_step_info(r.t, r.y[0]) for i, r in self.setpoint.items()}

    # ------------------------------------------------------------------ frequency domain
    @cached_property
    def omega(self) -> np.ndarray:
        """Frequency grid of the |T_yd| and |Δm| plots (rad/s), refined around the disturbance
        frequency ω_d = 1.5 rad/s (where 2.3.3/2.3.4 have an exact notch) and containing it."""
        wd = DESIGN_PARAMETERS["2.3.3"]["omega_d"]
        offsets = np.geomspace(1e-5, 0.1, 40) * wd
        return np.unique(np.concatenate([self.settings.omega(1e-2, 1e3), [wd], wd - offsets,
                                         wd + offsets]))

    @cached_property
    def loop_gains(self) -> dict[str, Any]:
        """Loop gains G = P·Cv (3.3) broken at the plant input."""
        return {i: analysis.loop_gain(self.arm, c) for i, c in self.controllers.items()}

    @cached_property
    def margins(self) -> dict[str, Any]:
        """Stability margins (GM interval, PM, DM, VM) of every loop gain."""
        return {i: analysis.margins(g) for i, g in self.loop_gains.items()}

    @cached_property
    def disturbance(self) -> dict[str, Any]:
        """T_yd = P/(1 + P Cv) of every controller (Section 3.2.2)."""
        return {i: analysis.disturbance_transfer(self.arm, c)
                for i, c in self.controllers.items()}

    @cached_property
    def disturbance_magnitude(self) -> dict[str, np.ndarray]:
        """|T_yd(jω)| on :attr:`omega`."""
        return {i: np.abs(t.frequency_response(self.omega)) for i, t in self.disturbance.items()}

    # ------------------------------------------------------------------ re-tuning (3.3)
    @cached_property
    def retuned(self) -> Any:
        """The 2.3.3 controller re-tuned to K̂ = 28.5, T̂d = 0.28 with C0 redesigned for the new
        T̂d (the interpolation conditions (2.16), (2.23) depend on T̂d)."""
        return self.smith(velocity_design("2.3.3", RETUNED_TD_HAT), K_hat=RETUNED_K_HAT,
                          Td_hat=RETUNED_TD_HAT)

    @cached_property
    def retuned_kept_C0(self) -> Any:
        """The same re-tuning keeping the C0 designed for T̂d = 0.2 (for comparison only)."""
        return design.SmithPredictor(self.designs["2.3.3"].C0, K_hat=RETUNED_K_HAT,
                                     Td_hat=RETUNED_TD_HAT, modes_hat=self.arm, eps=EPS)

    @cached_property
    def retuned_omega_h(self) -> float:
        """ω_h cancelling the real zero of the re-tuned design's T0."""
        return design.default_cutoff(self.retuned.design)

    @cached_property
    def retuned_loop(self) -> Any:
        """Velocity loop of the re-tuned controller on the nominal plant, with its own H."""
        return design.velocity_loop(self.arm, self.retuned,
                                    H=design.reference_filter(self.retuned_omega_h))

    @cached_property
    def retuned_setpoint(self) -> Any:
        """Set-point step response of the re-tuned loop (same grid as :attr:`setpoint`)."""
        return self.step(self.retuned_loop, self.setpoint_time, input="r")

    @cached_property
    def retuned_margins(self) -> Any:
        """Margins of the re-tuned controller on the nominal plant."""
        return analysis.margins(analysis.loop_gain(self.arm, self.retuned))

    @cached_property
    def retuned_kept_C0_margins(self) -> Any:
        """Margins of the re-tuning that keeps the T̂d = 0.2 C0, on the nominal plant."""
        return analysis.margins(analysis.loop_gain(self.arm, self.retuned_kept_C0))

    # ------------------------------------------------------------------ position (3.4)
    @cached_property
    def position_designs(self) -> dict[str, Any]:
        """Direct (p = 30) and indirect (p = 5) position designs on velocity design 2.3.1."""
        vd = self.designs["2.3.1"]
        return {
            "direct": position.position_direct(vd, p=POSITION_P["direct"], Td_hat=TD_HAT),
            "indirect": position.position_indirect(vd, p=POSITION_P["indirect"], Td_hat=TD_HAT),
        }

    def position_response(self, approach: str, arm: FlexibleArm) -> Any:
        """Unit position step response (outputs position, velocity, torque) on ``arm``."""
        loop = position.position_loop(arm, self.controllers["2.3.1"],
                                    self.position_designs[approach],
                                    H=design.reference_filter(POSITION_OMEGA_H))
        return self.step(loop, self.position_time, input="r_p")

    @cached_property
    def position_time(self) -> np.ndarray:
        """Output time grid of the position responses."""
        return self.settings.time(POSITION_HORIZON)

    @cached_property
    def position_nominal(self) -> dict[str, Any]:
        """Nominal position step responses of both approaches (Figs. 3.11-3.12)."""
        return {a: self.position_response(a, self.arm) for a in POSITION_P}
