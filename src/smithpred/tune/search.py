"""Tuning of the free design parameters under margin and robustness constraints (thesis Ch. 4).

The thesis closes (Ch. 4): "optimization of these parameters for other performance and robustness
measures is possible". :func:`tune` does it for the designs of (2.3)::

    minimise J(x) over the box lower <= x <= upper
    subject to  VM(x) >= VM_min, DM(x) >= DM_min, GM_upper(x) >= GM_min,
                ‖Cv S‖∞(x) <= n_max, max_t |u(t)| <= u_max (setpoint step),
                every member of a family exactly stable ("robust"),
                max_i max_ω |Δm_i T0| < 1 over the family ((3.6), "robust_condition"),

where x are the free parameters of a kind (:mod:`.problem`), J an exact-delay simulation
(:mod:`.evaluate`): ``load_step_iae`` = ∫₀³⁰ |y| dt for a unit torque step at the plant input,
``load_sine_iae`` the same for d = sin(ω_d t), ``setpoint_settling`` the 2 % settling time of a
unit setpoint step through H of (2.5) (ω_h tuned too), or a callable ``f(loop) -> float`` of the
velocity loop (inputs r, d; outputs y, u).

Method. Differential evolution (``scipy.optimize.differential_evolution``, Sobol initial
population, deferred updating, seeded: the same seed gives the same result on any executor) on
the objective with a penalty ``10⁶ (1 + Σ violations)`` for violated constraints, then a bounded
Nelder–Mead polish from the best feasible point (at most ``min(15, 2·popsize)`` evaluations per
free parameter). Margins are not monotonic in the parameters
(Ms = 1/VM has a lightly damped mode above crossover), so nothing assumes monotonicity: every
candidate's margins are computed, refined around every near-best extremum. The expensive
constraints (exact nominal stability, exact stability of 256 corners, (3.6)) are checked only for
candidates that meet every cheap constraint *and* beat the best feasible value so far — the only
ones that can change the answer; members that made an earlier candidate unstable are tried first
(a failing member usually fails again), the full family only when they pass. The answer is then
re-verified with :func:`smithpred.margins` and :func:`smithpred.robust_stability`; if that
disagrees with the fast path, the next best verified candidate is taken. When no candidate is
feasible, :class:`~smithpred.errors.InfeasibleTuningError` names the binding constraint: the
worst-violated one at the candidate closest to feasibility.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution, minimize

from .. import limits as _limits
from .._frozen import FrozenMap
from ..analysis.loops import loop_gain
from ..analysis.margins import Margins, margins
from ..design import SmithPredictor, VelocityDesign
from ..errors import InfeasibleTuningError, InvalidParameterError
from .evaluate import (
    Candidate,
    cheap,
    controller_of,
    nominal_stable,
    robust_condition_peak,
    unstable_members,
    violation,
)
from .problem import CONSTRAINTS, Problem, make_problem

__all__ = ["ConstraintCheck", "Evaluation", "ParetoFront", "TuneResult", "tune"]

_PENALTY = 1e6


@dataclass(frozen=True)
class ConstraintCheck:
    """One constraint of the returned design, recomputed exactly.

    ``value`` is the margin or peak; for ``robust`` the number of unstable members (bound 0); for
    ``robust_condition`` the peak of ``|Δm T0|`` (bound 1, strict).
    """

    name: str
    value: float
    bound: float
    met: bool


@dataclass(frozen=True)
class Evaluation:
    """One evaluated candidate: parameters, objective, fast vector margin and status.

    ``cheap_feasible``: every cheap constraint met; ``verified``: the expensive constraints were
    checked (True: met, False: violated, None: not needed because it could not win).
    """

    parameters: Mapping[str, float]
    objective: float
    vector_margin: float
    cheap_feasible: bool
    verified: bool | None


@dataclass(frozen=True, eq=False)
class ParetoFront:
    """Non-dominated (lower objective, higher vector margin) evaluations among those meeting every
    cheap constraint other than the vector margin (robust constraints are not checked here)."""

    objective: np.ndarray
    vector_margin: np.ndarray
    parameters: tuple[Mapping[str, float], ...]


@dataclass(frozen=True, eq=False)
class TuneResult:
    """Result of :func:`tune`.

    Attributes
    ----------
    design : VelocityDesign
    controller : SmithPredictor
    omega_h : float or None
        The tuned reference-filter cutoff (``setpoint_settling``) or the fixed one, else None.
    parameters : mapping
        The free and fixed parameters of the design.
    objective : str
        The objective's name (``"callable"`` for a callable).
    objective_value : float
    margins : Margins
        :func:`smithpred.margins` of the returned loop.
    constraints : tuple of ConstraintCheck
    history : tuple of Evaluation
    pareto : ParetoFront
    evaluations : int
    time_s : float
    """

    design: VelocityDesign
    controller: SmithPredictor
    omega_h: float | None
    parameters: Mapping[str, float]
    objective: str
    objective_value: float
    margins: Margins
    constraints: tuple[ConstraintCheck, ...]
    history: tuple[Evaluation, ...]
    pareto: ParetoFront
    evaluations: int
    time_s: float


class _Search:
    """The penalised objective and the lazily checked expensive constraints (one per run)."""

    def __init__(self, problem: Problem, executor: Any, progress: Callable | None, total: int):
        self.problem = problem
        self.executor = executor
        self.progress = progress
        self.total = total
        self.history: list[tuple[Candidate, bool, bool | None]] = []
        self.best: tuple[float, Candidate] | None = None
        self.verified: list[tuple[float, Candidate]] = []
        self.killers: list[int] = []
        self.expensive = [k for k in problem.constraints if CONSTRAINTS[k] == "flag"]

    def cheap_violation(self, c: Candidate) -> float:
        return sum(violation(k, c.values[k], b) for k, b in self.problem.constraints.items()
                   if CONSTRAINTS[k] != "flag")

    def expensive_violation(self, c: Candidate) -> float:
        params = self.problem.parameters(np.asarray(c.x))
        _, cv, _ = controller_of(self.problem, params)
        if not nominal_stable(self.problem, cv):
            return 1.0
        total = 0.0
        if "robust" in self.problem.constraints:
            bad = unstable_members(self.problem, cv, self.killers) if self.killers else []
            if len(bad) == 0:
                bad = unstable_members(self.problem, cv)
            for j in bad:
                if int(j) not in self.killers:
                    self.killers.append(int(j))
            total += len(bad) / len(self.problem.family)
        if "robust_condition" in self.problem.constraints and total == 0:
            total += violation("robust_condition", robust_condition_peak(self.problem, cv), True)
        return total

    def __call__(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)  # (parameters, candidates)
        tasks = [(self.problem, tuple(map(float, X[:, j]))) for j in range(X.shape[1])]
        if self.executor is None:
            results = [cheap(t) for t in tasks]
        else:
            results = list(self.executor.map(cheap, tasks))
        out = np.empty(len(results))
        for j, c in enumerate(results):
            out[j] = self._value(c)
        if self.progress is not None:
            self.progress(min(len(self.history), self.total), self.total)
        return out

    def _value(self, c: Candidate) -> float:
        if c.error or not math.isfinite(c.objective):
            self.history.append((c, False, None))
            return 100 * _PENALTY
        v = self.cheap_violation(c)
        if v > 0:
            self.history.append((c, False, None))
            return _PENALTY * (1.0 + v)
        if self.best is not None and c.objective >= self.best[0]:
            self.history.append((c, True, None))
            return c.objective
        v = self.expensive_violation(c)
        self.history.append((c, True, v == 0))
        if v > 0:
            return _PENALTY * (1.0 + v)
        self.best = (c.objective, c)
        self.verified.append((c.objective, c))
        return c.objective


def _budget(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InvalidParameterError(name, value, f"must be an integer >= {minimum}")
    return int(value)


def tune(plant: Any, kind: str, *, fixed: Mapping[str, Any] | None = None,
         bounds: Mapping[str, tuple[float, float]] | None = None,
         objective: str | Callable = "load_step_iae",
         constraints: Mapping[str, float | bool] | None = None, family: Any = None,
         K_hat: float | None = None, Td_hat: float | None = None, eps: float = 1e-3,
         seed: int = 0, executor: Any = None, progress: Callable[[int, int], Any] | None = None,
         maxiter: int = 30, popsize: int = 8, limits: _limits.Limits | None = None,
         ) -> TuneResult:
    """Tune the free parameters of a velocity design under margin and robustness constraints.

    See the module docstring for the problem and the method.

    Parameters
    ----------
    plant : FlexibleArm
        The nominal plant (also the controller's model: R̂0 from its modes).
    kind : {"constant", "constant_ramp", "constant_sinusoid", "constant_ramp_sinusoid", "general"}
        The design family and its free parameters (:mod:`smithpred.tune.problem`).
    fixed : mapping, optional
        Fixed values: ``omega_d`` (sinusoid kinds), any free parameter to hold, and for
        ``general`` ``system_type`` and ``sinusoids``.
    bounds : mapping of name to (low, high), optional
        Search box per free parameter (defaults: a ∈ (0.2, 5), e ∈ (0.1, 10), f ∈ (0.1, 20),
        n ∈ (0.1, 10), σ ∈ (0.1, 10), ω ∈ (0, 10), ω_h ∈ (0.05, 20)).
    objective : {"load_step_iae", "load_sine_iae", "setpoint_settling"} or callable
    constraints : mapping, optional
        ``vector_margin``, ``delay_margin_s``, ``gain_margin_upper`` (minima),
        ``noise_to_torque``, ``peak_torque`` (maxima), ``robust``, ``robust_condition`` (True).
    family : PlantFamily, optional
        For the robust constraints, e.g. ``sp.corners(plant, 0.2)``.
    K_hat, Td_hat : float, optional
        The controller's estimates (default: the plant's K and Td).
    eps : float
        ε of R̂ε^(-1) (2.3).
    seed : int
        Seed of the optimiser (deterministic for a seed).
    executor : concurrent.futures.Executor, optional
        Runs the cheap stage of each generation.
    progress : callable(done, total), optional
        Called after each batch of evaluations.
    maxiter, popsize : int
        Differential-evolution budget: ``(maxiter + 1)`` generations of ``popsize · len(free)``
        candidates (rounded up to a power of 2, the Sobol initialisation), then the polish.
    limits : Limits, optional

    Returns
    -------
    TuneResult

    Raises
    ------
    InvalidParameterError, InvalidSystemError
        Bad kind, bounds (empty, or letting poles reach the right half-plane), objective,
        constraint names or values, or a family of another plant type.
    InfeasibleTuningError
        No evaluated candidate meets every constraint; names the binding one.

    Examples
    --------
    >>> import smithpred as sp
    >>> r = sp.tune(sp.FlexibleArm.thesis(), "constant", bounds={"a": (0.5, 2.0)},
    ...             constraints={"vector_margin": 0.6}, maxiter=1, popsize=2)
    >>> r.margins.vector_margin >= 0.6 and all(c.met for c in r.constraints)
    True
    """
    t0 = time.perf_counter()
    problem = make_problem(plant, kind, fixed, bounds, objective, constraints, family, K_hat,
                           Td_hat, eps)
    maxiter = _budget("maxiter", maxiter, 0)
    popsize = _budget("popsize", popsize, 2)
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise InvalidParameterError("seed", seed, "must be an integer")
    dim = len(problem.names)
    polish = min(15 * dim, 2 * popsize * dim)
    npop = 2 ** math.ceil(math.log2(popsize * dim))  # a Sobol population is a power of 2
    total = npop * (maxiter + 1) + polish
    lim = _limits.DEFAULT_LIMITS if limits is None else limits
    _limits.check_work("maxiter", maxiter, total * 4000, lim.max_grid_points,
                       "frequency points", "lower maxiter or popsize")
    search = _Search(problem, executor, progress, total)
    differential_evolution(
        lambda X: search(X), list(zip(problem.lower, problem.upper, strict=True)), seed=seed,
        popsize=popsize, maxiter=maxiter, init="sobol", polish=False, vectorized=True,
        updating="deferred", tol=1e-6)
    if search.best is not None:
        x0 = np.array(search.best[1].x)
        minimize(lambda x: search(x[:, None])[0], x0, method="Nelder-Mead",
                 bounds=list(zip(problem.lower, problem.upper, strict=True)),
                 options={"maxfev": polish, "xatol": 1e-4, "fatol": 1e-6})
    if progress is not None:
        progress(total, total)
    history = tuple(_evaluation(problem, c, ok, ver) for c, ok, ver in search.history)
    if not search.verified:
        raise _infeasible(search)
    for value, c in sorted(search.verified, key=lambda t: t[0]):
        result = _finish(problem, c, value, search.history, history, t0)
        if result is not None:
            return result
    raise _infeasible(search)


def _evaluation(problem: Problem, c: Candidate, ok: bool, ver: bool | None) -> Evaluation:
    return Evaluation(FrozenMap(problem.parameters(np.asarray(c.x))), c.objective,
                      c.values.get("vector_margin", math.nan), ok, ver)


def _finish(problem: Problem, c: Candidate, value: float, raw: list,
            history: tuple[Evaluation, ...], t0: float) -> TuneResult | None:
    """Re-verify a candidate with the library's exact functions; None when it fails."""
    params = problem.parameters(np.asarray(c.x))
    design, cv, omega_h = controller_of(problem, params)
    m = margins(loop_gain(problem.plant, cv))
    if not m.stable:
        return None
    exact = {"vector_margin": m.vector_margin, "delay_margin_s": m.delay_margin_s,
             "gain_margin_upper": math.inf if m.gain_margin_upper is None
             else m.gain_margin_upper}
    checks = []
    for name, bound in problem.constraints.items():
        if name == "robust":
            n = len(unstable_members(problem, cv))
            checks.append(ConstraintCheck(name, float(n), 0.0, n == 0))
        elif name == "robust_condition":
            peak = robust_condition_peak(problem, cv)
            checks.append(ConstraintCheck(name, peak, 1.0, peak < 1.0))
        else:
            v = exact.get(name, c.values[name])
            met = v >= bound if CONSTRAINTS[name] == "min" else v <= bound
            checks.append(ConstraintCheck(name, float(v), float(bound), bool(met)))
    if not all(k.met for k in checks):
        return None
    return TuneResult(
        design=design, controller=cv, omega_h=omega_h, parameters=FrozenMap(params),
        objective="callable" if callable(problem.objective) else str(problem.objective),
        objective_value=float(value), margins=m, constraints=tuple(checks), history=history,
        pareto=_pareto(problem, raw, history), evaluations=len(history),
        time_s=time.perf_counter() - t0)


def _pareto(problem: Problem, raw: list, history: tuple[Evaluation, ...]) -> ParetoFront:
    others = {k: b for k, b in problem.constraints.items()
              if CONSTRAINTS[k] in ("min", "max") and k != "vector_margin"}
    pts = [e for (c, _, _), e in zip(raw, history, strict=True)
           if math.isfinite(e.objective) and math.isfinite(e.vector_margin) and not c.error
           and all(violation(k, c.values[k], b) == 0 for k, b in others.items())]
    pts.sort(key=lambda e: (e.objective, -e.vector_margin))
    front, best_vm = [], -math.inf
    for e in pts:
        if e.vector_margin > best_vm:
            front.append(e)
            best_vm = e.vector_margin
    obj = np.array([e.objective for e in front])
    vm = np.array([e.vector_margin for e in front])
    for arr in (obj, vm):
        arr.setflags(write=False)
    return ParetoFront(obj, vm, tuple(e.parameters for e in front))


def _infeasible(search: _Search) -> InfeasibleTuningError:
    problem = search.problem
    best: tuple[float, str, float, float] | None = None
    for c, ok, ver in search.history:
        if c.error or not math.isfinite(c.objective):
            continue
        viol = {k: violation(k, c.values[k], b) for k, b in problem.constraints.items()
                if CONSTRAINTS[k] != "flag"}
        if ok and ver is False:
            name = next(iter(k for k in problem.constraints if CONSTRAINTS[k] == "flag"),
                        "nominal stability")
            viol = {name: 1.0}
        if not viol:
            continue
        total = sum(viol.values())
        name = max(viol, key=viol.get)
        if best is None or total < best[0]:
            bound = problem.constraints.get(name, True)
            best = (total, name, c.values.get(name, math.nan), float(bound))
    if best is None:
        return InfeasibleTuningError("every candidate", math.nan, math.nan,
                                     "no candidate gave a stable, simulatable design")
    _, name, value, bound = best
    return InfeasibleTuningError(name, value, bound, "the closest candidate to feasibility "
                                 "violates it most")
