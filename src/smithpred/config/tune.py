"""The ``[tune]`` table of an arm file (``smithpred tune``), and the tuned arm file it writes.

::

    [tune]
    kind = "constant_sinusoid"     # default: design.kind
    objective = "load_step_iae"    # load_step_iae | load_sine_iae | setpoint_settling
    family = "corners"             # one_at_a_time | corners | monte_carlo, from plant.uncertainty
    seed = 0
    maxiter = 12
    popsize = 6
    [tune.bounds]                  # free parameters: [low, high]
    a = [0.5, 3.0]
    [tune.fixed]                   # held values (omega_d defaults to design.omega_d)
    [tune.constraints]
    vector_margin = 0.599
    delay_margin_s = 0.2
    robust = true

Every problem is reported with its TOML path through :class:`~smithpred.config.reader.Table`.
The library validates the combination again (:func:`smithpred.tune`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .._frozen import FrozenMap
from ..tune.problem import CONSTRAINTS, KINDS, OBJECTIVES
from .reader import NON_NEGATIVE, POSITIVE, Table, greater
from .schema import FAMILIES

__all__ = ["TuneSpec", "parse_tune", "tuned_design_text"]


@dataclass(frozen=True)
class TuneSpec:
    """The validated ``[tune]`` table (see the module docstring)."""

    kind: str | None
    objective: str
    family: str | None
    seed: int
    maxiter: int
    popsize: int
    bounds: Mapping[str, tuple[float, float]]
    fixed: Mapping[str, float]
    constraints: Mapping[str, float | bool]


def _pairs(table: Table | None) -> dict[str, tuple[float, float]]:
    out: dict[str, tuple[float, float]] = {}
    if table is None:
        return out
    for key in list(table.data):
        value = table.raw(key)
        path = table.child_path(key)
        if not (isinstance(value, list) and len(value) == 2):
            table.issues.bad_value(path, value, "must be an array [low, high]")
            continue
        lo = table.check_number(f"{path}[1]", value[0], ())
        hi = table.check_number(f"{path}[2]", value[1], ())
        if lo is not None and hi is not None:
            if not lo < hi:
                table.issues.bad_value(path, value, "is empty: low must be < high")
            else:
                out[key] = (lo, hi)
    return out


def _numbers(table: Table | None) -> dict[str, float]:
    out: dict[str, float] = {}
    if table is None:
        return out
    for key in list(table.data):
        v = table.number(key)
        if v is not None:
            out[key] = v
    return out


def _constraints(table: Table | None) -> dict[str, float | bool]:
    out: dict[str, float | bool] = {}
    if table is None:
        return out
    for key, sense in CONSTRAINTS.items():
        if not table.has(key):
            continue
        if sense == "flag":
            value = table.raw(key)
            if not isinstance(value, bool):
                table.issues.bad_value(table.child_path(key), value, "must be true or false")
            elif value:
                out[key] = True
        else:
            v = table.number(key, POSITIVE)
            if v is not None:
                out[key] = v
    table.finish()
    return out


def parse_tune(table: Table | None) -> TuneSpec | None:
    """Validate the ``[tune]`` table (None when the file has none)."""
    if table is None:
        return None
    kind = table.choice("kind", KINDS, required=False)
    objective = table.choice("objective", OBJECTIVES, required=False, default="load_step_iae")
    family = table.choice("family", FAMILIES, required=False)
    seed = table.integer("seed", NON_NEGATIVE, required=False, default=0)
    maxiter = table.integer("maxiter", NON_NEGATIVE, required=False, default=12)
    popsize = table.integer("popsize", greater(2, strict=False), required=False, default=6)
    bounds = _pairs(table.table("bounds"))
    fixed = _numbers(table.table("fixed"))
    constraints = _constraints(table.table("constraints"))
    table.finish()
    return TuneSpec(kind, objective or "load_step_iae", family, seed or 0,
                    12 if maxiter is None else maxiter, popsize or 6, FrozenMap(bounds),
                    FrozenMap(fixed), FrozenMap(constraints))


def _toml_number(x: float) -> str:
    return repr(float(x))


def tuned_design_text(text: str, kind: str, parameters: Mapping[str, Any],
                      omega_h: float | None) -> str:
    """``text`` (an arm file) with its ``[design]`` table replaced by the tuned design, and its
    ``[filter]`` by ``omega_h`` when that was tuned; every other line is kept."""
    design = ["[design]", f'kind = "{kind}"']
    if kind == "general":
        design.append(f"a = {_toml_number(parameters['a'])}")
        design.append(f"system_type = {int(parameters['system_type'])}")
        sins = ", ".join(f"{{omega = {_toml_number(w)}, multiplicity = {m}}}"
                         for w, m in parameters["sinusoids"])
        design.append(f"sinusoids = [{sins}]")
        poles = ", ".join(f"{{re = {_toml_number(p.real)}, im = {_toml_number(p.imag)}}}"
                          if p.imag > 0 else _toml_number(p.real)
                          for p in parameters["free_poles"] if p.imag >= 0)
        design.append(f"free_poles = [{poles}]")
    else:
        design += [f"{k} = {_toml_number(v)}" for k, v in parameters.items()]
    blocks = {"design": design}
    if omega_h is not None:
        blocks["filter"] = ["[filter]", f"omega_h = {_toml_number(omega_h)}"]
    return _replace_tables(text, blocks)


def _replace_tables(text: str, blocks: dict[str, list[str]]) -> str:
    """Replace the top-level tables ``[name]`` (their keys up to the next table header; the
    comments just above that header stay) by ``blocks``; append those the text lacks."""
    out: list[str] = []
    held: list[str] = []
    skipping = False
    seen: set[str] = set()
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            out.extend(held)
            held = []
            name = stripped.strip("[]").split("#")[0].strip()
            skipping = name in blocks and not stripped.startswith("[[")
            if skipping:
                seen.add(name)
                out.extend(blocks[name])
                continue
        if not skipping:
            out.append(line)
        elif not stripped or stripped.startswith("#"):
            held.append(line)
        else:
            held = []
    out.extend(held)
    for name, block in blocks.items():
        if name not in seen:
            out += ["", *block]
    return "\n".join(out) + "\n"
