"""Parse and validate an arm file (TOML) into an :class:`~smithpred.config.schema.ArmConfig`.

Every problem is collected and reported at once in a :class:`~smithpred.config.reader.ConfigError`:
bad values with their TOML path and what is allowed (``plant.modes[1].zeta = 1.3: must be in
(0, 1)``), missing required keys, wrong types, unknown keys with a did-you-mean, and a malformed
file with the line tomllib names. The ordering 0 < ω0 < ω̃k < ωk of (2.2) is a modelling assumption,
not a rule: :class:`~smithpred.plant.FlexibleArm` only warns when it fails (the thesis's own ±20%
family breaks it), so it is not checked here.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from .._frozen import FrozenMap
from .reader import (
    NON_NEGATIVE,
    OPEN_UNIT,
    POSITIVE,
    Check,
    ConfigError,
    Issue,
    Issues,
    Table,
    format_value,
    greater,
)
from .schema import (
    DESIGN_KINDS,
    DESIGN_PARAMETERS,
    FAMILIES,
    SIGNAL_KINDS,
    AnalysisSpec,
    ArmConfig,
    ControllerSpec,
    DesignSpec,
    FilterSpec,
    FlexibleSpec,
    ModeSpec,
    PlantSpec,
    RunSpec,
    SignalSpec,
    SimulationSpec,
    SinusoidSpec,
    TimeFamilySpec,
    UncertaintySpec,
)
from .tune import parse_tune

__all__ = ["load_config", "parse_config"]

_MODE = "an array of tables [[...modes]] with omega_tilde, zeta_tilde, omega, zeta"
_RUN_NAME = re.compile(r"[A-Za-z0-9_-]+")
_RUN_NAME_MAX = 100
_MAX_SAMPLES = 2_000_000
_NEGATIVE = Check(lambda v: v < 0, "must be < 0")
_MAX_CHARACTERS = 1_000_000
_MAX_DEPTH = 100


def _too_deep(text: str) -> int:
    """The line where brackets first nest deeper than ``_MAX_DEPTH`` (strings and comments
    skipped; 1 if no such line is found)."""
    depth, line, quote, comment = 0, 1, "", False
    for ch in text:
        if ch == "\n":
            line, comment = line + 1, False
        elif comment:
            continue
        elif quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            comment = True
        elif ch in "[{":
            depth += 1
            if depth > _MAX_DEPTH:
                return line
        elif ch in "]}":
            depth -= 1
    return 1


def load_config(path: str | Path) -> ArmConfig:
    """Read and validate the arm file at ``path``.

    Raises
    ------
    ConfigError
        If the file cannot be read, is not valid TOML, or holds any invalid entry.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        issue = Issue("", f"cannot read the file ({exc.strerror})")
        raise ConfigError(str(path), [issue]) from None
    except UnicodeDecodeError:
        raise ConfigError(str(path), [Issue("", "not a UTF-8 text file")]) from None
    return parse_config(text, source=str(path))


def parse_config(text: str, source: str = "<string>") -> ArmConfig:
    """Validate the TOML document ``text``; see :func:`load_config`.

    Parameters
    ----------
    text : str
        The arm file's contents.
    source : str
        The name used in error messages.

    Returns
    -------
    ArmConfig

    Raises
    ------
    ConfigError
        Listing every problem (TOML path, value, what is allowed).

    Examples
    --------
    >>> from smithpred.config import EXAMPLE_TOML, ConfigError, parse_config
    >>> cfg = parse_config(EXAMPLE_TOML)
    >>> cfg.plant.K, cfg.design.kind, cfg.filter.omega_h
    (20.0, 'constant_sinusoid', 0.48)
    >>> try:
    ...     parse_config(EXAMPLE_TOML.replace("zeta = 0.06", "zeta = 1.3"), "arm.toml")
    ... except ConfigError as exc:
    ...     print(exc)
    arm.toml: 1 problem
      plant.modes[1].zeta = 1.3: must be in (0, 1)
    """
    text = text.removeprefix("\ufeff")  # a UTF-8 byte-order mark is not part of the document
    if len(text) > _MAX_CHARACTERS:
        raise ConfigError(source, [Issue("", f"the file has {len(text)} characters; an arm file "
                                         f"has at most {_MAX_CHARACTERS}")])
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(source, [Issue("", f"not valid TOML: {exc}")]) from None
    except RecursionError:
        line = _too_deep(text)
        raise ConfigError(source, [Issue("", f"not valid TOML for smithpred: arrays or tables "
                                         f"nested deeper than {_MAX_DEPTH} levels (at line "
                                         f"{line})")]) from None
    issues = Issues()
    root = Table(data, "", issues)
    plant_table = root.table("plant", required=True)
    plant = _plant(plant_table)
    true_plant = _true_plant(plant_table and plant_table.table("true"), plant)
    uncertainty = _uncertainty(plant_table, plant)
    design = _design(root.table("design", required=True))
    controller = _controller(root.table("controller"), plant, issues)
    filt = _filter(root.table("filter"))
    simulation = _simulation(root.table("simulation"), issues)
    analysis = _analysis(root.table("analysis"), issues)
    tune = parse_tune(root.table("tune"))
    root.finish()
    complete = plant and uncertainty and len(uncertainty.relative) == len(plant.parameter_names())
    if analysis and analysis.families and complete and not any(uncertainty.relative.values()):
        issues.add(
            "analysis.robustness.families",
            "the robustness families need parameter uncertainty: give plant.uncertainty.relative "
            "(or a parameter's own value) > 0",
        )
    parts = (plant, true_plant, uncertainty, design, controller, filt, simulation, analysis)
    if issues or None in parts:
        raise ConfigError(source, issues.items)
    return ArmConfig(
        plant=plant,
        true_plant=true_plant,
        uncertainty=uncertainty,
        design=design,
        controller=controller,
        filter=filt,
        simulation=simulation,
        analysis=analysis,
        source=source,
        tune=tune,
    )


# --------------------------------------------------------------------------------------- plant


def _modes(table: Table, key: str, *, required: bool) -> tuple[ModeSpec, ...] | None:
    rows = table.tables(key, required=required, allowed=_MODE)
    if rows is None:
        return None if required or table.has(key) else ()
    modes = []
    for row in rows:
        values = [
            row.number("omega_tilde", POSITIVE),
            row.number("zeta_tilde", OPEN_UNIT),
            row.number("omega", POSITIVE),
            row.number("zeta", OPEN_UNIT),
        ]
        row.finish()
        modes.append(None if None in values else ModeSpec(*values))
    return None if None in modes else tuple(modes)


def _plant(table: Table | None) -> PlantSpec | None:
    if table is None:
        return None
    K = table.number("K", POSITIVE)
    Td = table.number("Td", NON_NEGATIVE)
    omega0 = table.number("omega0", POSITIVE)
    zeta0 = table.number("zeta0", OPEN_UNIT)
    modes = _modes(table, "modes", required=False)
    table.raw("true")
    table.raw("uncertainty")
    table.finish()
    if None in (K, Td, omega0, zeta0, modes):
        return None
    return PlantSpec(K, Td, omega0, zeta0, modes)


def _true_plant(table: Table | None, plant: PlantSpec | None) -> PlantSpec | None:
    """[plant.true]: any of the [plant] keys; the missing ones are the model's values."""
    if plant is None:
        return None
    if table is None:
        return plant
    K = table.number("K", POSITIVE, required=False, default=plant.K)
    Td = table.number("Td", NON_NEGATIVE, required=False, default=plant.Td)
    omega0 = table.number("omega0", POSITIVE, required=False, default=plant.omega0)
    zeta0 = table.number("zeta0", OPEN_UNIT, required=False, default=plant.zeta0)
    modes = _modes(table, "modes", required=False) if table.has("modes") else plant.modes
    table.finish()
    if None in (K, Td, omega0, zeta0, modes):
        return None
    return PlantSpec(K, Td, omega0, zeta0, modes)


def _uncertainty(plant_table: Table | None, plant: PlantSpec | None) -> UncertaintySpec | None:
    """[plant.uncertainty]: ``relative`` for every parameter, overridden per parameter name."""
    if plant_table is None or plant is None:
        return None
    table = plant_table.table("uncertainty")
    rel_check = Check(lambda v: 0 <= v < 1, "must be in [0, 1) (a relative uncertainty)")
    if table is None:
        return UncertaintySpec(FrozenMap(dict.fromkeys(plant.parameter_names(), 0.0)))
    default = table.number("relative", rel_check, required=False, default=0.0)
    nominal = plant.parameter_values()
    relative = {}
    for name in plant.parameter_names():
        rel = table.number(name, rel_check, required=False, default=default)
        if rel is None:
            continue
        relative[name] = rel
        if name.startswith("zeta") and nominal[name] * (1 + rel) >= 1:
            where = table.child_path(name if table.has(name) else "relative")
            table.issues.bad_value(
                where, rel,
                f"{name} would reach {nominal[name] * (1 + rel):g}; damping must stay in (0, 1)",
            )
    table.finish()
    return UncertaintySpec(FrozenMap(relative))


# -------------------------------------------------------------------------------------- design


def _free_pole(table: Table, path: str, value: Any) -> complex | None:
    allowed = (
        "must be a real pole (a number < 0), a complex pair {re = ..., im = ...} or [re, im] "
        "with re < 0"
    )
    if isinstance(value, dict):
        sub = Table(value, path, table.issues)
        re_part = sub.number("re", _NEGATIVE)
        im_part = sub.number("im", NON_NEGATIVE)
        sub.finish()
        return None if None in (re_part, im_part) else complex(re_part, im_part)
    if isinstance(value, list) and len(value) == 2:
        re_part = table.check_number(f"{path}[1]", value[0], [_NEGATIVE])
        im_part = table.check_number(f"{path}[2]", value[1], [NON_NEGATIVE])
        return None if None in (re_part, im_part) else complex(re_part, im_part)
    if isinstance(value, int | float) and not isinstance(value, bool):
        re_part = table.check_number(path, value, [_NEGATIVE])
        return None if re_part is None else complex(re_part, 0.0)
    table.issues.bad_value(path, value, allowed)
    return None


def _general(table: Table, a: float | None) -> DesignSpec | None:
    system_type = table.integer(
        "system_type", greater(0, strict=False), required=False, default=1
    )
    sinusoids: list[SinusoidSpec | None] = []
    rows = table.tables(
        "sinusoids", allowed="an array of tables {omega = ..., multiplicity = ...}"
    ) or []
    for row in rows:
        omega = row.number("omega", POSITIVE)
        mult = row.integer("multiplicity", greater(1, strict=False), required=False, default=1)
        row.finish()
        sinusoids.append(None if None in (omega, mult) else SinusoidSpec(omega, mult))
    seen: dict[float, int] = {}
    for k, s in enumerate(sinusoids, start=1):
        if s is not None and s.omega in seen:
            table.issues.bad_value(
                f"{table.child_path('sinusoids')}[{k}].omega", s.omega,
                f"repeats sinusoids[{seen[s.omega]}]; raise its multiplicity instead",
            )
        elif s is not None:
            seen[s.omega] = k
    raw_poles = table.raw("free_poles")
    poles: list[complex | None] = []
    if raw_poles is None:
        raw_poles = []
    if not isinstance(raw_poles, list):
        table.issues.bad_value(table.child_path("free_poles"), raw_poles, "must be an array")
        raw_poles = []
    for k, value in enumerate(raw_poles, start=1):
        poles.append(_free_pole(table, f"{table.child_path('free_poles')}[{k}]", value))
    if None in sinusoids or None in poles or system_type is None or a is None:
        return None
    conditions = system_type + 2 * sum(s.multiplicity for s in sinusoids)
    spec = DesignSpec(
        kind="general", a=a, system_type=system_type, sinusoids=tuple(sinusoids),
        free_poles=tuple(poles),
    )
    if conditions == 0:
        table.issues.add(table.path, "nothing to reject: give system_type >= 1 or sinusoids")
        return None
    count = len(spec.all_free_poles())
    if count != conditions - 1:
        table.issues.bad_value(
            table.child_path("free_poles"), raw_poles,
            f"must place exactly {conditions - 1} pole(s) (system_type + 2·Σ multiplicity − 1 = "
            f"deg of Q's denominator; a complex entry counts twice), got {count}",
        )
        return None
    return spec


def _design(table: Table | None) -> DesignSpec | None:
    if table is None:
        return None
    kind = table.choice("kind", DESIGN_KINDS)
    if kind is None:
        for key in table.data:
            table.raw(key)
        return None
    a = table.number("a", POSITIVE)
    if kind == "general":
        spec = _general(table, a)
    else:
        names = DESIGN_PARAMETERS[kind][1:]
        values = {name: table.number(name, POSITIVE) for name in names}
        spec = None if a is None or None in values.values() else DesignSpec(kind, a, **values)
    every = {p for params in DESIGN_PARAMETERS.values() for p in params}
    uses = ", ".join(DESIGN_PARAMETERS[kind])
    table.finish({
        p: f"not used by design kind {format_value(kind)} (it uses {uses})" for p in every
    })
    return spec


# ---------------------------------------------------------------------------------- controller


def _controller(
    table: Table | None, plant: PlantSpec | None, issues: Issues
) -> ControllerSpec | None:
    if table is None:
        table = Table({}, "controller", issues)
    K_default = plant.K if plant else None
    Td_default = plant.Td if plant else None
    K_hat = table.number("K_hat", POSITIVE, required=False, default=K_default)
    Td_hat = table.number("Td_hat", NON_NEGATIVE, required=False, default=Td_default)
    eps = table.number("eps", POSITIVE, required=False, default=1e-3)
    pade_order = table.integer(
        "pade_order", Check(lambda v: 1 <= v <= 10, "must be in 1..10"), required=False, default=2
    )
    R0_hat = _R0_hat(table, plant)
    table.finish()
    if None in (K_hat, Td_hat, eps, pade_order) or R0_hat == "invalid":
        return None
    if R0_hat is not None:
        omega_max = max([R0_hat.omega0, *(max(m.omega_tilde, m.omega) for m in R0_hat.modes)])
        if not eps < 1.0 / omega_max:
            issues.bad_value(
                table.child_path("eps"), eps,
                f"must be < 1/omega_max = {1.0 / omega_max:.6g} s (omega_max = {omega_max:g} "
                "rad/s, the fastest frequency of R0_hat; thesis (2.3): 0 < eps << 1/omega_n)",
            )
            return None
    return ControllerSpec(K_hat, Td_hat, eps, R0_hat, pade_order)


def _R0_hat(table: Table, plant: PlantSpec | None) -> FlexibleSpec | None | str:
    allowed = '"plant" (the [plant] modes), "none" (no inverse) or a table [controller.R0_hat]'
    value = table.raw("R0_hat")
    if value is None or value == "plant":
        return plant.flexible if plant else "invalid"
    if value == "none":
        return None
    if not isinstance(value, dict):
        table.issues.bad_value(table.child_path("R0_hat"), value, f"must be {allowed}")
        return "invalid"
    sub = table.table("R0_hat")
    omega0 = sub.number("omega0", POSITIVE)
    zeta0 = sub.number("zeta0", OPEN_UNIT)
    modes = _modes(sub, "modes", required=False)
    sub.finish()
    if None in (omega0, zeta0, modes):
        return "invalid"
    return FlexibleSpec(omega0, zeta0, modes)


def _filter(table: Table | None) -> FilterSpec | None:
    if table is None:
        return FilterSpec("none")
    allowed = 'a number > 0 (rad/s), "auto" (cancel the fastest real zero of T0) or "none"'
    value = table.raw("omega_h")
    table.finish()
    if value is None or value == "none":
        return FilterSpec("none")
    if value == "auto":
        return FilterSpec("auto")
    if isinstance(value, str):
        table.issues.bad_value(table.child_path("omega_h"), value, f"must be {allowed}")
        return None
    omega_h = table.check_number(table.child_path("omega_h"), value, [POSITIVE])
    return None if omega_h is None else FilterSpec("value", omega_h)


# ---------------------------------------------------------------------------------- simulation


def _signal(run: Table, key: str) -> SignalSpec | None | str:
    sig = run.table(key, allowed='a table {kind = "step"|"ramp"|"sinusoid", amplitude = ...}')
    if sig is None:
        return "invalid" if run.has(key) else None
    kind = sig.choice("kind", SIGNAL_KINDS)
    amplitude = sig.number("amplitude", required=False, default=1.0)
    start = sig.number("start", NON_NEGATIVE, required=False, default=0.0)
    omega = sig.number("omega", POSITIVE) if kind == "sinusoid" else None
    sig.finish({"omega": f"only a sinusoid has a frequency (this is a {format_value(kind)})"})
    if None in (kind, amplitude, start) or (kind == "sinusoid" and omega is None):
        return "invalid"
    return SignalSpec(kind, amplitude, start, omega)


def _simulation(table: Table | None, issues: Issues) -> SimulationSpec | None:
    if table is None:
        return SimulationSpec(20.0, 0.01, ())
    horizon = table.number("horizon", POSITIVE, required=False, default=20.0)
    dt = table.number("dt", POSITIVE, required=False, default=0.01)
    if horizon is not None and dt is not None:
        if dt >= horizon:
            issues.bad_value(table.child_path("dt"), dt, f"must be < horizon = {horizon:g}")
        elif horizon / dt > _MAX_SAMPLES:
            issues.bad_value(
                table.child_path("dt"), dt,
                f"gives {horizon / dt:.0f} samples over the horizon; at most {_MAX_SAMPLES}",
            )
    runs: list[RunSpec | None] = []
    names: dict[str, int] = {}
    for k, run in enumerate(table.tables("runs", allowed="an array of tables [[simulation.runs]]")
                            or [], start=1):
        name = run.string("name", allowed="a string of letters, digits, _ and -")
        if name is not None and not _RUN_NAME.fullmatch(name):
            issues.bad_value(run.child_path("name"), name,
                             "must contain only letters, digits, _ and - (it names the files)")
            name = None
        elif name is not None and len(name) > _RUN_NAME_MAX:
            issues.bad_value(run.child_path("name"), name,
                             f"must have at most {_RUN_NAME_MAX} characters (it names the files)")
            name = None
        elif name is not None and name in names:
            issues.bad_value(
                run.child_path("name"), name, f"repeats simulation.runs[{names[name]}]"
            )
        elif name is not None:
            names[name] = k
        reference = _signal(run, "reference")
        load = _signal(run, "load")
        for key, sig in (("reference", reference), ("load", load)):
            if isinstance(sig, SignalSpec) and horizon is not None and sig.start >= horizon:
                issues.bad_value(f"{run.child_path(key)}.start", sig.start,
                                 f"must be < simulation.horizon = {horizon:g} (the signal would "
                                 "never start)")
        run.finish()
        if reference is None and load is None:
            issues.add(run.path, "needs a reference or a load signal (or both)")
        bad = name is None or "invalid" in (reference, load)
        runs.append(None if bad else RunSpec(name, reference, load))
    table.finish()
    if None in (horizon, dt) or None in runs:
        return None
    return SimulationSpec(horizon, dt, tuple(runs))


# ------------------------------------------------------------------------------------ analysis


def _grid(table: Table, key: str, low_check: Check, *, log: bool, required: bool,
          default: tuple[float, ...] | None) -> tuple[float, ...] | None:
    """A grid given as {min, max, points} (linear, or logarithmic if ``log``) or as an array."""
    allowed = "a table {min = ..., max = ..., points = ...} or an increasing array of numbers"
    value = table.raw(key)
    path = table.child_path(key)
    if value is None:
        if required:
            table.issues.add(path, f"missing (required: {allowed})")
        return default
    if isinstance(value, list) and value:
        numbers = [table.check_number(f"{path}[{i}]", v, [low_check])
                   for i, v in enumerate(value, start=1)]
        if None in numbers:
            return None
        if any(b <= a for a, b in zip(numbers, numbers[1:], strict=False)):
            table.issues.bad_value(path, value, "must be strictly increasing")
            return None
        return tuple(numbers)
    if not isinstance(value, dict):
        table.issues.bad_value(path, value, f"must be {allowed}")
        return None
    sub = Table(value, path, table.issues)
    low = sub.number("min", low_check)
    high = sub.number("max", low_check)
    points = sub.integer("points", Check(lambda v: 2 <= v <= 100_000, "must be in 2..100000"))
    sub.finish()
    if None in (low, high, points):
        return None
    if not high > low:
        table.issues.bad_value(f"{path}.max", high, f"must be > {path}.min = {low:g}")
        return None
    spaced = np.geomspace(low, high, points) if log else np.linspace(low, high, points)
    return tuple(float(v) for v in spaced)


def _analysis(table: Table | None, issues: Issues) -> AnalysisSpec | None:
    default_freq = tuple(float(w) for w in np.geomspace(1e-2, 1e3, 600))
    if table is None:
        return AnalysisSpec(default_freq, None, None, (), 200, 0)
    frequencies = _grid(table, "frequencies", POSITIVE, log=True, required=False,
                        default=default_freq)
    vm = table.table("vm_map")
    vm_K = vm_Td = None
    if vm is not None:
        vm_K = _grid(vm, "K", POSITIVE, log=False, required=True, default=None)
        vm_Td = _grid(vm, "Td", NON_NEGATIVE, log=False, required=True, default=None)
        vm.finish()
    rob = table.table("robustness")
    families: tuple[str, ...] = ()
    n, seed = 200, 0
    if rob is not None:
        raw = rob.raw("families")
        allowed = "an array of " + ", ".join(format_value(f) for f in FAMILIES)
        if raw is None:
            issues.add(rob.child_path("families"), f"missing (required: {allowed})")
        elif not isinstance(raw, list) or not all(isinstance(f, str) for f in raw):
            issues.bad_value(rob.child_path("families"), raw, f"must be {allowed}")
        else:
            for k, fam in enumerate(raw, start=1):
                if fam not in FAMILIES:
                    issues.bad_value(f"{rob.child_path('families')}[{k}]", fam,
                                     "must be one of " + ", ".join(map(format_value, FAMILIES)))
            families = tuple(dict.fromkeys(f for f in raw if f in FAMILIES))
        n = rob.integer("n", Check(lambda v: 1 <= v <= 100_000, "must be in 1..100000"),
                        required=False, default=200)
        seed = rob.integer("seed", greater(0, strict=False), required=False, default=0)
        rob.finish()
    time_family = _time_family(table.table("time_family"), issues)
    table.finish()
    bad = frequencies is None or n is None or seed is None
    bad = bad or (vm is not None and (vm_K is None or vm_Td is None))
    if bad or time_family is False:
        return None
    return AnalysisSpec(frequencies, vm_K, vm_Td, families, n, seed, time_family or None)


# [analysis.time_family] (issue 14): exact step responses over a plant family
TIME_FAMILY_RESPONSES = ("r", "d")


def _time_family(table: Table | None, issues: Issues) -> TimeFamilySpec | None | bool:
    """The time-domain family study; None when absent, False when invalid."""
    if table is None:
        return None
    family = table.raw("family")
    allowed = "one of " + ", ".join(map(format_value, FAMILIES))
    if family is None:
        family = "monte_carlo"
    elif family not in FAMILIES:
        issues.bad_value(table.child_path("family"), family, f"must be {allowed}")
        family = None
    n = table.integer("n", Check(lambda v: 1 <= v <= 1_000_000, "must be in 1..1000000"),
                      required=False, default=1000)
    seed = table.integer("seed", greater(0, strict=False), required=False, default=0)
    raw = table.raw("responses")
    responses: tuple[str, ...] | None = ("r",)
    inputs = "an array of " + ", ".join(map(format_value, TIME_FAMILY_RESPONSES))
    if raw is not None:
        if (not isinstance(raw, list) or not raw
                or not all(r in TIME_FAMILY_RESPONSES for r in raw)):
            issues.bad_value(table.child_path("responses"), raw, f"must be {inputs}")
            responses = None
        else:
            responses = tuple(dict.fromkeys(raw))
    table.finish()
    if None in (family, n, seed, responses):
        return False
    return TimeFamilySpec(family, n, seed, responses)
