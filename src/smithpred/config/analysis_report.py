"""Margins, vector-margin map and robustness verdicts of an arm file: one code path for
``smithpred analyze --json`` and the web API's ``/api/analyze``.

* Margins (3.3) of the loop gain G = P·Cv with the true plant (and with the model when they
  differ): gain-margin interval, phase, delay and vector margins, exact stability.
* The vector-margin map over the true (K, Td) with the controller fixed (Fig. 3.7): the true
  plant's flexible modes are kept and its gain and delay swept.
* Robust stability (3.5)-(3.6) over the parameter families of [analysis.robustness] built from
  [plant.uncertainty] around the model P0: the exact stability verdict of every member and the
  multiplicative test |Δm| < 1/|T0|.
* [analysis.time_family]: exact step responses over a plant family and the percentiles of
  their step characteristics.

An unstable closed loop (exact verdict) is reported under ``unstable`` ("closed loop UNSTABLE
(exact verdict): rightmost roots ...") and its margins are marked not meaningful. Every number
comes from :mod:`smithpred.analysis`; a library error is a ConfigError naming its arm-file key.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

import numpy as np

from ..errors import SmithPredError
from ..limits import Limits
from .build import ArmSetup
from .jsonout import number_json
from .keys import arm_keys
from .textout import roots_str

__all__ = ["TIME_FAMILY_PERCENTILES", "ProgressExecutor", "analyse", "analysis_report",
           "disturbance_grid", "margins_json", "nyquist_marker_frequencies", "robustness_json",
           "time_family_json", "unstable_message", "vm_map_json"]

#: ``progress(label)`` returns the ``callback(done, total)`` of one sweep.
ProgressFactory = Callable[[str], Callable[[int, int], None]]


def _silent(label: str) -> Callable[[int, int], None]:
    return lambda done, total: None


class ProgressExecutor:
    """A ``concurrent.futures``-style executor that runs each submitted chunk at once, in the
    calling process, and advances a progress bar: the library's sweeps take any executor, so
    this reports their progress without changing them."""

    def __init__(self, update, total: int) -> None:
        self.update = update
        self.total = total
        self.done = 0

    def submit(self, func, *args: Any, **kwargs: Any) -> Future:
        future: Future = Future()
        try:
            future.set_result(func(*args, **kwargs))
        except BaseException as exc:  # handed back through Future.result(), as executors do
            future.set_exception(exc)
        self.done += 1
        self.update(self.done, self.total)
        return future


def margins_json(m: Any) -> dict[str, Any]:
    """The scalar margins of a :class:`smithpred.analysis.Margins` (None where absent)."""
    keys = ("gain_margin_lower", "gain_margin_lower_frequency", "gain_margin_upper",
            "gain_margin_upper_frequency", "phase_margin_deg", "crossover_frequency",
            "delay_margin_s", "vector_margin", "vector_margin_frequency")
    out: dict[str, Any] = {"stable": bool(m.stable)}
    out |= {k: number_json(getattr(m, k)) for k in keys}
    out["crossovers"] = [
        {"frequency": number_json(c.frequency), "phase_margin_deg": number_json(c.phase_margin_deg),
         "delay_margin_s": number_json(c.delay_margin_s)} for c in m.crossovers
    ]
    return out


def vm_map_json(vm: Any) -> dict[str, Any]:
    stable = np.asarray(vm.stable, dtype=bool)
    values = np.asarray(vm.vm, dtype=float)
    return {
        "K": [float(k) for k in vm.K],
        "Td": [float(t) for t in vm.Td],
        "vm": [[number_json(v) if s else None for v, s in zip(row, srow, strict=True)]
               for row, srow in zip(values, stable, strict=True)],
        "points": int(stable.size),
        "stable_points": int(stable.sum()),
    }


def robustness_json(family: Any, rob: Any) -> dict[str, Any]:
    """Counts and the worst member of a :class:`smithpred.analysis.RobustStability`."""
    stable = np.asarray(rob.stable, dtype=bool)
    peak = np.asarray(rob.peak, dtype=float)
    worst = int(np.argmax(peak))
    return {
        "members": int(stable.size),
        "parameters": list(family.names),
        "stable": int(stable.sum()),
        "small_gain": int(np.asarray(rob.small_gain, dtype=bool).sum()),
        "all_stable": bool(rob.all_stable),
        "robustly_stable_by_3_6": bool(rob.robustly_stable),
        "worst_peak": number_json(peak[worst]),
        "worst_member": rob.labels[worst],
        "unstable_members": [label for label, s in zip(rob.labels, stable, strict=True) if not s],
    }


def analyse(setup: ArmSetup, progress: ProgressFactory | None = None, *,
            limits: Limits | None = None) -> dict[str, Any]:
    """Margins, Nyquist data, |T_yd|, the VM map, the robustness verdicts and the time family
    of an arm file (nothing written; arrays stay numpy arrays).

    Parameters
    ----------
    setup : ArmSetup
        The built arm.
    progress : callable, optional
        ``progress(label)`` returns a ``callback(done, total)`` told of each finished chunk of
        the VM map (label ``"VM map"``), of each family's sweep (label: the family) and of the
        time family (label ``"time family, step of r"`` ...).
    limits : Limits, optional
        Bounds on the VM map's points, the families' sizes and the work of the sweeps (default
        :data:`smithpred.limits.DEFAULT_LIMITS`), checked by :mod:`smithpred.analysis` before
        anything is computed.

    Raises
    ------
    ConfigError
        If a computation is refused, e.g. a VM map or a corner family over the limits (named
        by its arm-file key).

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, build, parse_config
    >>> text = EXAMPLE_TOML.split("[analysis.vm_map]")[0]      # margins only
    >>> result = analyse(build(parse_config(text)))
    >>> round(result["margins"]["true"].phase_margin_deg, 6), result["robustness"]
    (41.759754, {})
    >>> result["unstable"]
    {}
    """
    from .. import analysis as an

    progress = progress or _silent
    cfg = setup.config
    omega = np.asarray(cfg.analysis.frequencies)
    loops = {"true": setup.true_plant}
    if cfg.true_plant != cfg.plant:
        loops["model"] = setup.model
    markers = nyquist_marker_frequencies(omega)
    result: dict[str, Any] = {"file": cfg.source, "margins": {}, "nyquist": {},
                              "nyquist_markers": {}, "unstable": {}}
    for label, plant in loops.items():
        with arm_keys(cfg, "analysis.margins"):
            G = an.loop_gain(plant, setup.controller)
            result["margins"][label] = an.margins(G)
            if not result["margins"][label].stable:
                result["unstable"][label] = unstable_message(
                    an.complementary_sensitivity(plant, setup.controller))
        with arm_keys(cfg, "analysis.frequencies"):
            result["nyquist"][label] = an.nyquist_data(G, omega=omega)
            result["nyquist_markers"][label] = an.nyquist_data(G, omega=markers)
    rejected = tuple(w for w, _ in setup.design.sinusoids)
    with arm_keys(cfg, "analysis.frequencies"):
        w_dist = disturbance_grid(omega, rejected)
        result["disturbance"] = {
            "omega": w_dist,
            "magnitude": an.disturbance_magnitude(setup.true_plant, setup.controller, w_dist),
            "rejected": rejected,
        }
    if cfg.analysis.vm_map_K is not None:
        with arm_keys(cfg, "analysis.vm_map"):
            result["vm_map"] = _vm_map(setup, progress, limits)
    with arm_keys(cfg, "analysis.robustness"):
        result["robustness"] = {
            family: _robustness(setup, family, omega, progress, limits)
            for family in cfg.analysis.families
        }
    if cfg.analysis.time_family is not None:
        result["time_family"] = _time_family(setup, progress, limits)
    return result


def unstable_message(closed_loop: Any) -> str:
    """``closed loop UNSTABLE (exact verdict): rightmost roots ...`` of a closed loop."""
    from ..analysis import rightmost_roots

    try:
        roots = rightmost_roots(closed_loop, n=4)
        where = f"rightmost roots {roots_str(roots)}" if roots.size else "roots not located"
    except SmithPredError as exc:
        where = f"roots not located ({exc})"
    return f"closed loop UNSTABLE (exact verdict): {where}"


def disturbance_grid(omega: np.ndarray, rejected: tuple[float, ...]) -> np.ndarray:
    """The plot grid with every rejected frequency ω_i on it, and points at ω_i (1 ± 10^-k),
    k = 1..6, so that the notch of |T_yd| is drawn to its true depth.

    Examples
    --------
    >>> w = disturbance_grid(np.array([0.1, 10.0]), (1.5,))
    >>> bool(1.5 in w), w.size
    (True, 15)
    """
    near = [w * (1 + sign * 10.0**-k) for w in rejected for k in range(1, 7) for sign in (-1, 1)]
    grid = np.unique(np.concatenate([omega, rejected, near]))
    return grid[(grid >= omega.min()) & (grid <= omega.max())]


def nyquist_marker_frequencies(omega: np.ndarray) -> np.ndarray:
    """Frequencies marked on the Nyquist plot: 1, 2 and 5 times each decade in the range.

    Examples
    --------
    >>> nyquist_marker_frequencies(np.array([0.3, 30.0])).tolist()
    [0.5, 1.0, 2.0, 5.0, 10.0, 20.0]
    """
    lo, hi = float(np.min(omega)), float(np.max(omega))
    decades = range(int(np.floor(np.log10(lo))), int(np.ceil(np.log10(hi))) + 1)
    w = np.array([m * 10.0**e for e in decades for m in (1.0, 2.0, 5.0)])
    return w[(w >= lo) & (w <= hi)]


def _time_family(setup: ArmSetup, progress: ProgressFactory,
                 limits: Limits | None = None) -> dict[str, Any]:
    """[analysis.time_family]: exact step responses over the family, per input stepped."""
    from .. import analysis as an

    cfg = setup.config
    spec = cfg.analysis.time_family
    members = _family_members(setup, spec.family, limits, spec.n, spec.seed)
    n = int(round(cfg.simulation.horizon / cfg.simulation.dt))
    t = np.linspace(0.0, n * cfg.simulation.dt, n + 1)
    out = {"spec": spec, "family": members, "responses": {}}
    for name in spec.responses:
        out["responses"][name] = an.family_step_responses(
            setup.controller, members, t, H=setup.H, input=name,
            progress=progress(f"time family, step of {name}"), limits=limits)
    return out


def _vm_map(setup: ArmSetup, progress: ProgressFactory, limits: Limits | None) -> Any:
    from ..analysis import vector_margin_map

    K = np.asarray(setup.config.analysis.vm_map_K)
    Td = np.asarray(setup.config.analysis.vm_map_Td)
    chunks = min(Td.size, 20)
    executor = ProgressExecutor(progress("VM map"), chunks)
    return vector_margin_map(setup.controller, setup.true_plant, K=K, Td=Td, executor=executor,
                             chunks=chunks, limits=limits)


def _family_members(setup: ArmSetup, family: str, limits: Limits | None,
                    n: int | None = None, seed: int | None = None) -> Any:
    """The family built by :mod:`smithpred.analysis` from [plant.uncertainty] (Monte-Carlo
    size and seed of [analysis.robustness] unless given)."""
    from .. import analysis as an

    cfg = setup.config
    values = set(cfg.uncertainty.relative.values())
    rel = values.pop() if len(values) == 1 else dict(cfg.uncertainty.relative)
    if family == "one_at_a_time":
        return an.one_at_a_time(setup.model, rel=rel)
    if family == "corners":
        return an.corners(setup.model, rel=rel, limits=limits)
    return an.monte_carlo(setup.model, rel=rel,
                          n=cfg.analysis.monte_carlo_n if n is None else n,
                          seed=cfg.analysis.seed if seed is None else seed, limits=limits)


def _robustness(setup: ArmSetup, family: str, omega: np.ndarray, progress: ProgressFactory,
                limits: Limits | None) -> Any:
    """The family and its :class:`smithpred.analysis.RobustStability` verdicts."""
    from .. import analysis as an

    members = _family_members(setup, family, limits)
    chunks = min(len(members), 20)
    executor = ProgressExecutor(progress(family), chunks)
    verdicts = an.robust_stability(setup.controller, setup.model, members, omega=omega,
                                   executor=executor, chunks=chunks, limits=limits)
    return members, verdicts


#: Percentiles of the time-domain family study reported in analysis.json and the figure.
TIME_FAMILY_PERCENTILES = (5.0, 50.0, 95.0)


def time_family_json(tf: dict[str, Any]) -> dict[str, Any]:
    """[analysis.time_family]: the family and per input the percentiles of the step
    characteristics (settling time, rise time, overshoot, peak, peak torque)."""
    spec = tf["spec"]
    out: dict[str, Any] = {"family": spec.family, "members": len(tf["family"]),
                           "seed": spec.seed, "percentiles": list(TIME_FAMILY_PERCENTILES),
                           "responses": {}}
    for name, fam in tf["responses"].items():
        p = fam.percentiles(TIME_FAMILY_PERCENTILES).as_dict()
        out["responses"][name] = {"percentiles": {k: [number_json(v) for v in vals]
                                                  for k, vals in p.items()}}
    return out


def analysis_report(result: dict[str, Any]) -> dict[str, Any]:
    """The JSON of :func:`analyse`'s result: what ``smithpred analyze --json`` prints and the
    web API's ``/api/analyze`` returns (the unstable verdicts first, then the margins, each
    marked ``meaningful`` only when its loop is stable)."""
    summary: dict[str, Any] = {
        "file": result["file"],
        "unstable": dict(result["unstable"]),
        "margins": {label: margins_json(m) | {"meaningful": label not in result["unstable"]}
                    for label, m in result["margins"].items()},
    }
    if "vm_map" in result:
        summary["vm_map"] = vm_map_json(result["vm_map"])
    summary["robustness"] = {
        f: robustness_json(*pair) for f, pair in result["robustness"].items()
    }
    if "time_family" in result:
        summary["time_family"] = time_family_json(result["time_family"])
    return summary
