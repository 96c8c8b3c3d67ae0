"""Margins, vector-margin map and robustness verdicts of an arm file: one code path for
``smithpred analyze --json`` and the web API's ``/api/analyze``.

* Margins (3.3) of the loop gain G = P·Cv with the true plant (and with the model when they
  differ): gain-margin interval, phase, delay and vector margins, exact stability.
* The vector-margin map over the true (K, Td) with the controller fixed (Fig. 3.7): the true
  plant's flexible modes are kept and its gain and delay swept.
* Robust stability (3.5)-(3.6) over the parameter families of [analysis.robustness] built from
  [plant.uncertainty] around the model P0: the exact stability verdict of every member and the
  multiplicative test |Δm| < 1/|T0|.

Every number comes from :mod:`smithpred.analysis`.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

import numpy as np

from ..errors import SmithPredError, WorkLimitError
from ..limits import DEFAULT_LIMITS, Limits, check_work
from .build import ArmSetup
from .jsonout import number_json
from .reader import ConfigError, Issue

__all__ = ["ProgressExecutor", "analyse", "analysis_report", "margins_json",
           "robustness_json", "vm_map_json"]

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
        {"frequency": c.frequency, "phase_margin_deg": c.phase_margin_deg,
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


def _check_work(setup: ArmSetup, limits: Limits) -> None:
    """Refuse a VM map or a corner family past the limits before anything is computed."""
    cfg = setup.config
    try:
        if cfg.analysis.vm_map_K is not None:
            nK, nTd = len(cfg.analysis.vm_map_K), len(cfg.analysis.vm_map_Td)
            check_work("analysis.vm_map", f"{nK} x {nTd}", nK * nTd, limits.max_grid_points,
                       "grid points", "use fewer K or Td points")
        if "corners" in cfg.analysis.families:
            varied = sum(1 for v in cfg.uncertainty.relative.values() if v > 0)
            check_work("plant.uncertainty", f"{varied} uncertain parameters", 2.0**varied,
                       limits.max_family_size, "corner plants",
                       "give fewer parameters an uncertainty, or use monte_carlo")
    except WorkLimitError as exc:  # the error's text already reads "key = value: ..."
        head = f"{exc.name} = "
        text = str(exc)
        value, _, message = text[len(head):].partition(": ")
        raise ConfigError(cfg.source, [Issue(exc.name, message, value)]) from None


def analyse(setup: ArmSetup, progress: ProgressFactory | None = None, *,
            limits: Limits | None = None) -> dict[str, Any]:
    """Margins, Nyquist data, |T_yd|, the VM map and the robustness verdicts of an arm file
    (nothing written; arrays stay numpy arrays).

    Parameters
    ----------
    setup : ArmSetup
        The built arm.
    progress : callable, optional
        ``progress(label)`` returns a ``callback(done, total)`` told of each finished chunk of
        the VM map (label ``"VM map"``) and of each family's sweep (label: the family).
    limits : Limits, optional
        Bounds on the VM map's grid points and on the number of corner plants (default
        :data:`smithpred.limits.DEFAULT_LIMITS`).

    Raises
    ------
    ConfigError
        If the VM map or the corner family is over the limits (named by its arm-file key).

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, build, parse_config
    >>> text = EXAMPLE_TOML.split("[analysis.vm_map]")[0]      # margins only
    >>> result = analyse(build(parse_config(text)))
    >>> round(result["margins"]["true"].phase_margin_deg, 6), result["robustness"]
    (41.759754, {})
    """
    from .. import analysis as an

    _check_work(setup, DEFAULT_LIMITS if limits is None else limits)
    progress = progress or _silent
    cfg = setup.config
    omega = np.asarray(cfg.analysis.frequencies)
    loops = {"true": setup.true_plant}
    if cfg.true_plant != cfg.plant:
        loops["model"] = setup.model
    result: dict[str, Any] = {"file": cfg.source, "margins": {}, "nyquist": {}}
    for label, plant in loops.items():
        G = an.loop_gain(plant, setup.controller)
        result["margins"][label] = an.margins(G)
        result["nyquist"][label] = an.nyquist_data(G, omega=omega)
    result["disturbance"] = {
        "omega": omega,
        "magnitude": an.disturbance_magnitude(setup.true_plant, setup.controller, omega),
    }
    if cfg.analysis.vm_map_K is not None:
        result["vm_map"] = _vm_map(setup, progress)
    result["robustness"] = {
        family: _robustness(setup, family, omega, progress) for family in cfg.analysis.families
    }
    return result


def _vm_map(setup: ArmSetup, progress: ProgressFactory) -> Any:
    from ..analysis import vector_margin_map

    K = np.asarray(setup.config.analysis.vm_map_K)
    Td = np.asarray(setup.config.analysis.vm_map_Td)
    chunks = min(Td.size, 20)
    executor = ProgressExecutor(progress("VM map"), chunks)
    return vector_margin_map(setup.controller, setup.true_plant, K=K, Td=Td, executor=executor,
                                chunks=chunks)


def _family_members(setup: Any, family: str) -> Any:
    """The family built by :mod:`smithpred.analysis` from [plant.uncertainty]."""
    from .. import analysis as an

    cfg = setup.config
    values = set(cfg.uncertainty.relative.values())
    rel = values.pop() if len(values) == 1 else dict(cfg.uncertainty.relative)
    try:
        if family == "one_at_a_time":
            return an.one_at_a_time(setup.model, rel=rel)
        if family == "corners":
            return an.corners(setup.model, rel=rel)
        return an.monte_carlo(setup.model, rel=rel, n=cfg.analysis.monte_carlo_n,
                              seed=cfg.analysis.seed)
    except SmithPredError as exc:
        raise ConfigError(cfg.source, [Issue("plant.uncertainty", f"{family}: {exc}")]) from None


def _robustness(setup: ArmSetup, family: str, omega: np.ndarray,
                progress: ProgressFactory) -> Any:
    """The family and its :class:`smithpred.analysis.RobustStability` verdicts."""
    from .. import analysis as an

    members = _family_members(setup, family)
    chunks = min(len(members), 20)
    executor = ProgressExecutor(progress(family), chunks)
    verdicts = an.robust_stability(setup.controller, setup.model, members, omega=omega,
                                   executor=executor, chunks=chunks)
    return members, verdicts


def analysis_report(result: dict[str, Any]) -> dict[str, Any]:
    """The JSON of :func:`analyse`'s result: what ``smithpred analyze --json`` prints and the
    web API's ``/api/analyze`` returns."""
    summary: dict[str, Any] = {
        "file": result["file"],
        "margins": {label: margins_json(m) for label, m in result["margins"].items()},
    }
    if "vm_map" in result:
        summary["vm_map"] = vm_map_json(result["vm_map"])
    summary["robustness"] = {
        f: robustness_json(*pair) for f, pair in result["robustness"].items()
    }
    return summary
