"""Which arm-file key caused a library error: every error raised while building or running an
arm file is reported as a :class:`~smithpred.config.reader.ConfigError` naming its TOML key.

The library names its parameters as its functions spell them (``a``, ``Td_hat``, ``omega1``,
``order``, ``K x Td``); each stage of an arm file (building the plant, the design, a simulation
run, the robustness families ...) knows which key feeds which parameter. An error whose
parameter is not one of them (or that names none, like an ill-conditioned solve) is reported
with every key the stage reads, so the message still says where to look.

Examples
--------
>>> from smithpred.config import EXAMPLE_TOML, parse_config
>>> from smithpred.config.keys import arm_keys
>>> from smithpred.errors import InvalidParameterError
>>> cfg = parse_config(EXAMPLE_TOML)
>>> try:
...     with arm_keys(cfg, "design"):
...         raise InvalidParameterError("a", 5.0, "must be < 4")
... except Exception as exc:
...     print(exc.issues[0])
design.a = 5.0: must be < 4
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager

from ..errors import InvalidParameterError, SmithPredError, WorkLimitError, _short
from .reader import ConfigError, Issue, format_value
from .schema import DESIGN_PARAMETERS, ArmConfig

__all__ = ["arm_keys", "key_for", "stage_keys"]

_MODE = re.compile(r"^(omega_tilde|zeta_tilde|omega|zeta)(\d+)$")
_SINUSOID = re.compile(r"^sinusoids\[(\d+)\]\.(omega|multiplicity)$")


def _plant_key(prefix: str, name: str, K: str | None = None, Td: str | None = None) -> str | None:
    if name in ("omega0", "zeta0"):
        return f"{prefix}.{name}"
    if name == "K":
        return K or f"{prefix}.K"
    if name == "Td":
        return Td or f"{prefix}.Td"
    mode = _MODE.match(name)
    if mode:
        return f"{prefix}.modes[{mode.group(2)}].{mode.group(1)}"
    if name.startswith("modes"):
        return f"{prefix}.modes"
    return None


def _design_key(name: str) -> str | None:
    every = {p for params in DESIGN_PARAMETERS.values() for p in params}
    if name in every:
        return f"design.{name}"
    if name == "Td_hat":
        return "controller.Td_hat"
    sinusoid = _SINUSOID.match(name)
    if sinusoid:
        return f"design.sinusoids[{int(sinusoid.group(1)) + 1}].{sinusoid.group(2)}"
    if name.startswith("system_type + "):
        return "design.sinusoids (multiplicity) / design.system_type"
    return None


def key_for(stage: str, name: str) -> str | None:
    """The arm-file key behind the library parameter ``name`` in ``stage`` (None if unknown).

    Stages: ``plant``, ``plant.true``, ``controller.R0_hat``, ``design``, ``controller``,
    ``filter``, ``pade``, ``simulation.runs[k]``, ``analysis.margins``, ``analysis.frequencies``,
    ``analysis.vm_map``, ``analysis.robustness``.
    """
    if stage in ("plant", "plant.true"):
        return _plant_key(stage, name)
    if stage == "controller.R0_hat":
        return _plant_key(stage, name, K="controller.K_hat", Td="controller.Td_hat")
    if stage == "design":
        return _design_key(name)
    if stage == "controller":
        return {"K_hat": "controller.K_hat", "Td_hat": "controller.Td_hat",
                "eps": "controller.eps"}.get(name) or _design_key(name)
    if stage == "filter":
        return "filter.omega_h" if name in ("omega_h", "design") else None
    if stage == "pade":
        return "controller.pade_order" if name.startswith("order") else None
    if stage.startswith("simulation.runs"):
        table = {"t": "simulation.horizon / simulation.dt", "horizon": "simulation.horizon",
                 "dt": "simulation.dt", "max_step": "simulation.dt",
                 "Td_hat": "controller.Td_hat", "delay": "plant.true.Td / controller.Td_hat",
                 "mode": "plant.true.modes / controller.eps", "u": stage, "u(t)": stage}
        return table.get(name)
    if stage == "analysis.vm_map":
        return {"K": "analysis.vm_map.K", "Td": "analysis.vm_map.Td",
                "K x Td": "analysis.vm_map"}.get(name)
    if stage == "analysis.robustness":
        return {"corners": "analysis.robustness.families (corners)",
                "n": "analysis.robustness.n", "seed": "analysis.robustness.seed",
                "family": "analysis.robustness.families", "omega": "analysis.frequencies",
                "rel": "plant.uncertainty"}.get(name) or (
            "plant.uncertainty" if name.startswith("rel") else None)
    if stage in ("analysis.frequencies", "analysis.margins"):
        return "analysis.frequencies" if name.startswith("omega") else None
    return None


def stage_keys(config: ArmConfig, stage: str) -> str:
    """Every key a stage reads, for errors that name no parameter."""
    if stage == "design":
        params = DESIGN_PARAMETERS[config.design.kind]
        return ", ".join([*(f"design.{p}" for p in params), "controller.Td_hat"])
    if stage == "controller":
        return "controller.K_hat, controller.Td_hat, controller.eps, controller.R0_hat, design"
    if stage == "pade":
        return "controller.pade_order, controller.Td_hat, design"
    if stage.startswith("simulation.runs"):
        return f"simulation.horizon, simulation.dt, controller.Td_hat, {stage}"
    if stage == "analysis.margins":
        return "plant.true, controller, design"
    if stage == "analysis.robustness":
        return "analysis.robustness, plant.uncertainty, analysis.frequencies"
    return stage


def _issue(config: ArmConfig, stage: str, exc: SmithPredError) -> Issue:
    name = getattr(exc, "name", None)
    key = key_for(stage, name) if isinstance(name, str) else None
    if key is None:
        return Issue(stage_keys(config, stage), str(exc))
    if isinstance(exc, InvalidParameterError):  # None: the library chose the value itself
        return Issue(key, exc.allowed, None if exc.value is None else format_value(exc.value))
    text = str(exc)
    head = f"{name} = {_short(exc.value)}: "
    if isinstance(exc, WorkLimitError) and text.startswith(head):
        return Issue(key, text[len(head):])
    return Issue(key, text)


@contextmanager
def arm_keys(config: ArmConfig, stage: str) -> Iterator[None]:
    """Report a library error raised inside the block as a ConfigError naming its key."""
    try:
        yield
    except ConfigError:
        raise
    except SmithPredError as exc:
        raise ConfigError(config.source, [_issue(config, stage, exc)]) from None
