"""The tuning problem: kinds and their free parameters, bounds, objectives and constraints.

A *kind* names a family of designs of :mod:`smithpred.design.velocity` and its free parameters:

==========================  ==========================  ======================================
kind                        design                      free parameters (fixed: ``omega_d``)
==========================  ==========================  ======================================
``constant``                2.3.1 (2.10)                a
``constant_ramp``           2.3.2 (2.16)-(2.20)         a, e
``constant_sinusoid``       2.3.3 (2.21)-(2.24)         a, e, f
``constant_ramp_sinusoid``  2.3.4 (2.25)-(2.33)         a, e, f, n
``general``                 internal_model_design       a, sigma1, omega1, ... (poles −σ ± jω)
==========================  ==========================  ======================================

For ``general``, ``fixed`` gives ``system_type`` (default 1) and ``sinusoids`` (default none); the
r − 1 free poles come as pairs −σ_k ± jω_k (``sigma<k>`` > 0, ``omega<k>`` >= 0) and, when r − 1
is odd, one real pole −``sigma0``. Every lower bound of a, e, f, n and σ must be > 0, so every
candidate's closed-loop poles lie in the open left half-plane. The objective
``setpoint_settling`` also frees ``omega_h`` (the reference filter (2.5)).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import positive, real_number
from ..analysis.families import PlantFamily
from ..design import velocity as _v
from ..errors import InvalidParameterError, InvalidSystemError
from ..plant import FlexibleArm

__all__ = ["KINDS", "OBJECTIVES", "CONSTRAINTS", "Problem", "make_problem"]

KINDS = ("constant", "constant_ramp", "constant_sinusoid", "constant_ramp_sinusoid", "general")
OBJECTIVES = ("load_step_iae", "load_sine_iae", "setpoint_settling")
#: name -> "min" (a lower bound), "max" (an upper bound) or "flag" (True applies it).
CONSTRAINTS = {"vector_margin": "min", "delay_margin_s": "min", "gain_margin_upper": "min",
               "noise_to_torque": "max", "peak_torque": "max", "robust": "flag",
               "robust_condition": "flag"}
_PRESET = {"constant": ("a",), "constant_ramp": ("a", "e"), "constant_sinusoid": ("a", "e", "f"),
           "constant_ramp_sinusoid": ("a", "e", "f", "n")}
_DEFAULT_BOUNDS = {"a": (0.2, 5.0), "e": (0.1, 10.0), "f": (0.1, 20.0), "n": (0.1, 10.0),
                   "omega_h": (0.05, 20.0)}
_POSITIVE = ("a", "e", "f", "n", "omega_h")


@dataclass(frozen=True, eq=False)
class Problem:
    """A validated tuning problem (built by :func:`make_problem`).

    Attributes
    ----------
    plant : FlexibleArm
    kind : str
    names : tuple of str
        Free parameters, in the order of ``lower``/``upper``.
    lower, upper : numpy.ndarray
    fixed : mapping
        Parameters held fixed (``omega_d``, fixed design parameters, ``system_type``, ...).
    objective : str or callable
    constraints : mapping of str to float or bool
    family : PlantFamily or None
    K_hat, Td_hat, eps : float
    """

    plant: FlexibleArm
    kind: str
    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    fixed: Mapping[str, Any]
    objective: str | Callable
    constraints: Mapping[str, float | bool]
    family: PlantFamily | None
    K_hat: float
    Td_hat: float
    eps: float

    def parameters(self, x: np.ndarray) -> dict[str, float]:
        """Free parameters ``x`` (in ``names`` order) merged with the fixed numeric ones."""
        out = {k: v for k, v in self.fixed.items() if k not in ("system_type", "sinusoids")}
        out.update({n: float(v) for n, v in zip(self.names, x, strict=True)})
        return out

    def design(self, params: Mapping[str, float]) -> _v.VelocityDesign:
        """The design of ``kind`` at ``params``."""
        p, td = params, self.Td_hat
        if self.kind == "constant":
            return _v.constant_rejection(p["a"], td)
        if self.kind == "constant_ramp":
            return _v.constant_ramp_rejection(p["a"], p["e"], td)
        if self.kind == "constant_sinusoid":
            return _v.constant_sinusoid_rejection(p["a"], p["e"], p["f"], p["omega_d"], td)
        if self.kind == "constant_ramp_sinusoid":
            return _v.constant_ramp_sinusoid_rejection(p["a"], p["e"], p["f"], p["n"],
                                                       p["omega_d"], td)
        poles = []
        for k in range(1, _pairs(self.fixed) + 1):
            z = complex(-p[f"sigma{k}"], p[f"omega{k}"])
            poles += [z, z.conjugate()]
        if "sigma0" in p:
            poles.append(complex(-p["sigma0"], 0.0))
        return _v.internal_model_design(td, p["a"], self.fixed["system_type"],
                                        self.fixed["sinusoids"], poles)

    @property
    def omega_d(self) -> float | None:
        """The disturbance frequency of ``load_sine_iae`` (``fixed['omega_d']``)."""
        w = self.fixed.get("omega_d")
        return None if w is None else float(w)


def _pairs(fixed: Mapping[str, Any]) -> int:
    return _free_poles(fixed) // 2


def _free_poles(fixed: Mapping[str, Any]) -> int:
    r = fixed["system_type"] + 2 * sum(m for _, m in fixed["sinusoids"])
    return max(r - 1, 0)


def _general_names(fixed: Mapping[str, Any]) -> tuple[str, ...]:
    names = ["a"]
    for k in range(1, _pairs(fixed) + 1):
        names += [f"sigma{k}", f"omega{k}"]
    if _free_poles(fixed) % 2:
        names.append("sigma0")
    return tuple(names)


def _default_bound(name: str) -> tuple[float, float]:
    if name in _DEFAULT_BOUNDS:
        return _DEFAULT_BOUNDS[name]
    return (0.1, 10.0) if name.startswith("sigma") else (0.0, 10.0)


def _fixed(kind: str, fixed: Any) -> dict[str, Any]:
    if fixed is None:
        fixed = {}
    if not isinstance(fixed, Mapping):
        raise InvalidParameterError("fixed", fixed, "must be a mapping {name: value}")
    out: dict[str, Any] = {}
    for k, v in fixed.items():
        if k == "system_type":
            out[k] = _v._check_type(v)
        elif k == "sinusoids":
            out[k] = _v._check_sinusoids(v)
        else:
            out[k] = real_number(f"fixed[{k!r}]", v)
    if kind == "general":
        out.setdefault("system_type", 1)
        out.setdefault("sinusoids", ())
        if "omega_d" not in out and out["sinusoids"]:
            out["omega_d"] = out["sinusoids"][0][0]
    elif "system_type" in out or "sinusoids" in out:
        raise InvalidParameterError("fixed", dict(fixed), f"system_type and sinusoids belong to "
                                    f"kind 'general'; kind {kind!r} fixes them")
    if kind.endswith("sinusoid") and "omega_d" not in out:
        raise InvalidParameterError("fixed", dict(fixed), f"kind {kind!r} needs the disturbance "
                                    "frequency, e.g. fixed={'omega_d': 1.5}")
    if "omega_d" in out:
        out["omega_d"] = positive("fixed['omega_d']", out["omega_d"])
    return out


def _bounds(names: tuple[str, ...], bounds: Any) -> tuple[np.ndarray, np.ndarray]:
    if bounds is None:
        bounds = {}
    if not isinstance(bounds, Mapping):
        raise InvalidParameterError("bounds", bounds, "must be a mapping {name: (low, high)}")
    unknown = sorted(set(bounds) - set(names))
    if unknown:
        raise InvalidParameterError(f"bounds[{unknown[0]!r}]", bounds[unknown[0]],
                                    f"not a free parameter here; the free parameters are {names}")
    lo, hi = np.zeros(len(names)), np.zeros(len(names))
    for j, n in enumerate(names):
        b = bounds.get(n, _default_bound(n))
        try:
            low, high = b
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError(f"bounds[{n!r}]", b, "must be a pair (low, high)") from exc
        low, high = real_number(f"bounds[{n!r}][0]", low), real_number(f"bounds[{n!r}][1]", high)
        if not low < high:
            raise InvalidParameterError(f"bounds[{n!r}]", b, "is empty: low must be < high")
        if (n in _POSITIVE or n.startswith("sigma")) and low <= 0:
            raise InvalidParameterError(
                f"bounds[{n!r}]", b, "the lower bound must be > 0 (at or below 0 the design "
                "puts closed-loop poles on or right of the imaginary axis)")
        if n.startswith("omega") and n != "omega_h" and low < 0:
            raise InvalidParameterError(f"bounds[{n!r}]", b, "imaginary parts must be >= 0")
        lo[j], hi[j] = low, high
    return lo, hi


def _constraints(constraints: Any, plant: FlexibleArm, family: Any
                 ) -> tuple[dict[str, float | bool], PlantFamily | None]:
    if constraints is None:
        constraints = {}
    if not isinstance(constraints, Mapping):
        raise InvalidParameterError("constraints", constraints, "must be a mapping {name: bound}")
    out: dict[str, float | bool] = {}
    for k, v in constraints.items():
        if k not in CONSTRAINTS:
            raise InvalidParameterError("constraints", k,
                                        f"known constraints are {tuple(CONSTRAINTS)}")
        if CONSTRAINTS[k] == "flag":
            if not isinstance(v, (bool, np.bool_)):
                raise InvalidParameterError(f"constraints[{k!r}]", v, "must be True or False")
            if v:
                out[k] = True
        else:
            out[k] = positive(f"constraints[{k!r}]", v)
    needs = [k for k in out if CONSTRAINTS[k] == "flag"]
    if needs and family is None:
        raise InvalidParameterError("family", None, f"constraint {needs[0]!r} needs a plant "
                                    "family, e.g. family=sp.corners(plant, 0.2)")
    if family is not None:
        if not isinstance(family, PlantFamily):
            raise InvalidSystemError("family must be a PlantFamily (sp.corners, "
                                     f"sp.one_at_a_time, sp.monte_carlo); got "
                                     f"{type(family).__name__}")
        if family.names != tuple(plant.parameters()):
            raise InvalidParameterError(
                "family", f"a family of plants with parameters {family.names}",
                f"the family must be of the tuned plant's type (parameters "
                f"{tuple(plant.parameters())})")
    return out, family


def make_problem(plant: Any, kind: Any, fixed: Any, bounds: Any, objective: Any,
                 constraints: Any, family: Any, K_hat: Any, Td_hat: Any, eps: Any) -> Problem:
    """Validate the arguments of :func:`smithpred.tune` (see there) into a :class:`Problem`."""
    if not isinstance(plant, FlexibleArm):
        raise InvalidSystemError(f"plant must be a FlexibleArm; got {type(plant).__name__}")
    if kind not in KINDS:
        raise InvalidParameterError("kind", kind, f"known kinds are {KINDS}")
    if not (callable(objective) or objective in OBJECTIVES):
        raise InvalidParameterError("objective", objective,
                                    f"one of {OBJECTIVES} or a callable f(loop) -> float")
    fx = _fixed(kind, fixed)
    names = _PRESET[kind] if kind != "general" else _general_names(fx)
    if objective == "setpoint_settling":
        names = (*names, "omega_h")
    if objective == "load_sine_iae" and "omega_d" not in fx:
        raise InvalidParameterError("fixed", fixed, "objective 'load_sine_iae' needs "
                                    "fixed={'omega_d': ...}")
    names = tuple(n for n in names if n not in fx)
    if not names:
        raise InvalidParameterError("fixed", fixed, "fixes every parameter: nothing to tune")
    for n in fx:
        if n in _POSITIVE and fx[n] <= 0:
            raise InvalidParameterError(f"fixed[{n!r}]", fx[n], "must be > 0")
    lo, hi = _bounds(names, bounds)
    cons, fam = _constraints(constraints, plant, family)
    k_hat = positive("K_hat", plant.K if K_hat is None else K_hat)
    td_hat = real_number("Td_hat", plant.Td if Td_hat is None else Td_hat)
    if td_hat < 0:
        raise InvalidParameterError("Td_hat", Td_hat, "must be >= 0 seconds")
    e = positive("eps", eps)
    if not e < 1.0 / plant.omega_max:
        raise InvalidParameterError("eps", eps, f"must be < 1/omega_max = "
                                    f"{1.0 / plant.omega_max:.4g}")
    if not math.isfinite(e):
        raise InvalidParameterError("eps", eps, "must be finite")
    return Problem(plant, kind, names, lo, hi, fx, objective, cons, fam, k_hat, td_hat, e)
