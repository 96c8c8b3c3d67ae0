"""One candidate of a tuning problem: its design, objective and constraint values.

The *cheap* stage (every candidate; picklable, runs on any executor) builds the design, simulates
the objective exactly (:func:`smithpred.step_response` / :func:`smithpred.simulate` on
:func:`smithpred.velocity_loop`, horizon 30 s) and evaluates the margin constraints in closed form
with refined extrema (:mod:`.frequency`). The *expensive* stage (only where it can change the
answer, see :mod:`.search`) decides exact nominal stability (:func:`smithpred.is_stable`), exact
stability of every member of the family (:func:`smithpred.robust_stability`) and the
robust-stability condition (3.6) with its peak refined. The returned design is verified again
with :func:`smithpred.margins`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from ..analysis.families import PlantFamily, arm_response
from ..analysis.loops import loop_gain
from ..analysis.stability import is_stable
from ..analysis.uncertainty import robust_stability
from ..design import SmithPredictor, reference_filter, velocity_loop
from ..errors import SmithPredError
from ..lti import feedback
from ..simulate import iae, simulate, step_info, step_response
from .frequency import GRID, fast_margins, loop_response
from .problem import CONSTRAINTS, Problem

__all__ = ["Candidate", "HORIZON_S", "cheap", "controller_of", "robust_condition_peak",
           "violation"]

#: Simulation horizon of the objectives (s) and its output grid.
HORIZON_S = 30.0
TIME = np.linspace(0.0, HORIZON_S, 3001)


@dataclass(frozen=True)
class Candidate:
    """The cheap-stage values of one candidate.

    Attributes
    ----------
    x : tuple of float
        Free parameters (problem order).
    objective : float
        The objective (inf when the design or the simulation failed).
    values : dict
        Constraint name -> value for the cheap constraints (and the fast vector margin).
    error : str
        Why the design failed ("" when it did not).
    """

    x: tuple[float, ...]
    objective: float
    values: dict[str, float] = field(default_factory=dict)
    error: str = ""


def controller_of(problem: Problem, params: dict[str, float]):
    """(design, SmithPredictor, ω_h or None) of ``params``."""
    design = problem.design(params)
    cv = SmithPredictor(design, K_hat=problem.K_hat, Td_hat=problem.Td_hat,
                        modes_hat=problem.plant, eps=problem.eps)
    return design, cv, params.get("omega_h")


def _setpoint(problem: Problem, cv, omega_h):
    H = None if omega_h is None else reference_filter(omega_h)
    return step_response(velocity_loop(problem.plant, cv, H), TIME, input="r")


def objective_value(problem: Problem, cv, omega_h, setpoint=None) -> float:
    """The objective of the controller (exact-delay simulation, :data:`HORIZON_S`)."""
    obj = problem.objective
    if callable(obj):
        H = None if omega_h is None else reference_filter(omega_h)
        return float(obj(velocity_loop(problem.plant, cv, H)))
    if obj == "setpoint_settling":
        r = setpoint if setpoint is not None else _setpoint(problem, cv, omega_h)
        y = r.output("y")
        if not np.all(np.isfinite(y)):
            return math.inf
        ts = step_info(TIME, y, steady_state=1.0).settling_time
        return float(ts) if math.isfinite(ts) else math.inf
    loop = velocity_loop(problem.plant, cv)
    if obj == "load_step_iae":
        y = step_response(loop, TIME, input="d").output("y")
    else:
        u = np.zeros((2, TIME.size))
        u[1] = np.sin(problem.omega_d * TIME)
        y = simulate(loop, TIME, u).output("y")
    return float(iae(TIME, y)) if np.all(np.isfinite(y)) else math.inf


def cheap(task: tuple[Problem, tuple[float, ...]]) -> Candidate:
    """The cheap stage of one candidate (module level: runs in executor workers)."""
    problem, x = task
    params = problem.parameters(np.asarray(x))
    try:
        _, cv, omega_h = controller_of(problem, params)
    except SmithPredError as exc:
        return Candidate(tuple(x), math.inf, error=str(exc))
    fm = fast_margins(loop_response(problem.plant, cv.C0, problem.K_hat, problem.Td_hat,
                                    problem.plant, problem.eps))
    values = {"vector_margin": fm.vector_margin, "delay_margin_s": fm.delay_margin_s,
              "gain_margin_upper": fm.gain_margin_upper, "noise_to_torque": fm.noise_to_torque}
    setpoint = None
    if "peak_torque" in problem.constraints:
        setpoint = _setpoint(problem, cv, omega_h)
        u = setpoint.output("u")
        values["peak_torque"] = float(np.max(np.abs(u))) if np.all(np.isfinite(u)) else math.inf
    with np.errstate(over="ignore", invalid="ignore"):
        obj = objective_value(problem, cv, omega_h, setpoint)
    return Candidate(tuple(x), obj if np.isfinite(obj) else math.inf, values)


def violation(name: str, value: float, bound: float | bool) -> float:
    """Normalised violation of one constraint (0 when met)."""
    sense = CONSTRAINTS[name]
    if sense == "min":
        return max(0.0, (bound - value) / bound) if value == value else math.inf
    if sense == "max":
        return max(0.0, (value - bound) / bound) if value == value else math.inf
    if name == "robust":
        return float(value)  # fraction of unstable members
    return max(0.0, value - 1.0 + 1e-12)  # robust_condition: peak < 1


def robust_condition_peak(problem: Problem, cv) -> float:
    """``max_i max_ω |Δm_i(jω) T0(jω)|`` over the family, the worst member's peak refined."""
    fam = problem.family
    lr = loop_response(problem.plant, cv.C0, problem.K_hat, problem.Td_hat, problem.plant,
                       problem.eps)

    def grid(w: np.ndarray, rows=slice(None)) -> np.ndarray:
        L = lr.L(w)
        dm = arm_response(fam.names, fam.values[rows], 1j * w) / lr.P(w)[None, :] - 1.0
        return np.abs(dm * (L / (1.0 + L))[None, :])

    v = grid(GRID)
    i, k = np.unravel_index(int(np.argmax(v)), v.shape)
    lo, hi = math.log(GRID[max(k - 1, 0)]), math.log(GRID[min(k + 1, GRID.size - 1)])
    res = minimize_scalar(lambda t: -grid(np.array([math.exp(t)]), slice(i, i + 1))[0, 0],
                          bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
    return max(float(v[i, k]), float(-res.fun))


def nominal_stable(problem: Problem, cv) -> bool:
    """Exact stability of the nominal loop."""
    return is_stable(feedback(loop_gain(problem.plant, cv)))


def unstable_members(problem: Problem, cv, rows: np.ndarray | None = None) -> np.ndarray:
    """Indices (into the family) of members whose loop is exactly unstable."""
    fam = problem.family
    idx = np.arange(len(fam)) if rows is None else np.asarray(rows, dtype=int)
    sub = PlantFamily(fam.nominal, fam.names, fam.values[idx], tuple(fam.labels[j] for j in idx))
    rs = robust_stability(cv, problem.plant, sub, curves=False)
    return idx[~np.asarray(rs.stable)]
