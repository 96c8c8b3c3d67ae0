"""Parsing and validation of arm files (smithpred.config): the example, variants and every kind
of error, with the exact messages a user sees."""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from smithpred.config import (
    EXAMPLE_TOML,
    ConfigError,
    DesignSpec,
    ModeSpec,
    load_config,
    parse_config,
)
from smithpred.config.reader import format_value


def errors_of(text: str) -> list[str]:
    with pytest.raises(ConfigError) as info:
        parse_config(text, source="arm.toml")
    return [str(issue) for issue in info.value.issues]


def edit(old: str, new: str, text: str = EXAMPLE_TOML) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def test_example_is_the_thesis_arm_and_design():
    cfg = parse_config(EXAMPLE_TOML)
    # thesis (3.1)-(3.2)
    assert (cfg.plant.K, cfg.plant.Td, cfg.plant.omega0, cfg.plant.zeta0) == (20, 0.2, 95, 0.15)
    assert cfg.plant.modes == (ModeSpec(115.0, 0.22, 125.0, 0.06),)
    assert cfg.true_plant == cfg.plant
    # thesis 3.1 item 2: design 2.3.3 with a = 1, e = 2, f = 3, omega_d = 1.5; H with 0.48
    assert cfg.design == DesignSpec("constant_sinusoid", a=1.0, e=2.0, f=3.0, omega_d=1.5)
    assert cfg.controller.K_hat == 20 and cfg.controller.Td_hat == 0.2
    assert cfg.controller.eps == 1e-3 and cfg.controller.pade_order == 2
    assert cfg.controller.R0_hat == cfg.plant.flexible
    assert cfg.filter.mode == "value" and cfg.filter.omega_h == 0.48
    assert cfg.simulation.horizon == 20 and cfg.simulation.dt == 0.01
    assert [r.name for r in cfg.simulation.runs] == ["reference_step", "load_step",
                                                     "load_sinusoid"]
    assert cfg.simulation.runs[2].load.omega == 1.5
    # thesis 3.3: +-20 % on the 8 parameters; VM map over K in [1, 60], Td in [0, 0.55]
    assert cfg.uncertainty.relative == dict.fromkeys(
        ["K", "Td", "omega_tilde1", "zeta_tilde1", "omega1", "zeta1", "omega0", "zeta0"], 0.2
    )
    assert cfg.analysis.vm_map_K[0] == 1 and cfg.analysis.vm_map_K[-1] == 60
    assert len(cfg.analysis.vm_map_K) == 30 and len(cfg.analysis.vm_map_Td) == 23
    np.testing.assert_allclose(np.diff(np.log(cfg.analysis.frequencies)),
                               np.log(1e5) / 599, rtol=1e-9)
    assert cfg.analysis.families == ("one_at_a_time", "corners")


def test_every_key_of_the_example_is_documented_by_a_comment():
    comments = " ".join(ln.split("#", 1)[1] for ln in EXAMPLE_TOML.splitlines() if "#" in ln)
    keys = set(re.findall(r"^(\w+) = ", EXAMPLE_TOML, flags=re.M))
    assert {"K", "omega_tilde", "kind", "R0_hat", "omega_h", "horizon", "families"} <= keys
    for key in keys:
        lines = EXAMPLE_TOML.splitlines()
        inline = [ln for ln in lines if ln.startswith(f"{key} = ") and "#" in ln]
        assert inline or re.search(rf"\b{key}\b", comments), key


def test_defaults_when_optional_sections_are_absent():
    cfg = parse_config(
        "[plant]\nK = 5\nTd = 0.1\nomega0 = 50\nzeta0 = 0.3\n[design]\nkind = 'constant'\na = 2\n"
    )
    assert cfg.plant.modes == ()
    assert cfg.controller.K_hat == 5 and cfg.controller.Td_hat == 0.1  # defaults: the model
    assert cfg.controller.eps == 1e-3
    assert cfg.filter.mode == "none"
    assert cfg.simulation.runs == () and cfg.analysis.vm_map_K is None
    assert cfg.analysis.families == ()
    assert set(cfg.uncertainty.relative.values()) == {0.0}


def test_two_modes_true_plant_uncertainty_overrides_and_general_design():
    text = """
[plant]
K = 12.0
Td = 0.15
omega0 = 60.0
zeta0 = 0.2
modes = [
  {omega_tilde = 80.0, zeta_tilde = 0.1, omega = 90.0, zeta = 0.05},
  {omega_tilde = 150.0, zeta_tilde = 0.2, omega = 170.0, zeta = 0.04},
]
[plant.true]
Td = 0.18
[plant.uncertainty]
relative = 0.1
Td = 0.3
zeta2 = 0.5
[design]
kind = "general"
a = 1.5
system_type = 1
sinusoids = [{omega = 1.0}, {omega = 3.0, multiplicity = 1}]
free_poles = [{re = -1.0, im = 1.0}, [-3.0, 2.0]]
[controller]
K_hat = 10.0
R0_hat = "none"
"""
    cfg = parse_config(text)
    assert len(cfg.plant.modes) == 2
    assert cfg.true_plant.Td == 0.18 and cfg.true_plant.K == 12.0
    assert cfg.true_plant.modes == cfg.plant.modes
    rel = cfg.uncertainty.relative
    assert rel["Td"] == 0.3 and rel["zeta2"] == 0.5 and rel["omega_tilde2"] == 0.1
    assert len(rel) == 2 + 4 * 2 + 2
    d = cfg.design
    assert d.system_type == 1 and [s.omega for s in d.sinusoids] == [1.0, 3.0]
    # 1 + 2*(1+1) = 5 conditions -> 4 free poles; complex entries stand for a pair
    assert d.all_free_poles() == (-1 + 1j, -1 - 1j, -3 + 2j, -3 - 2j)
    assert cfg.controller.R0_hat is None and cfg.controller.K_hat == 10.0
    assert cfg.controller.Td_hat == 0.15


def test_load_config_reads_a_file(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(EXAMPLE_TOML, encoding="utf-8")
    assert load_config(path).source == str(path)


# ------------------------------------------------------------------------------------ errors


def test_bad_value_names_the_path_and_what_is_allowed():
    assert errors_of(edit("zeta = 0.06", "zeta = 1.3")) == [
        "plant.modes[1].zeta = 1.3: must be in (0, 1)"
    ]


def test_all_errors_are_collected_in_file_order():
    text = edit("K = 20.0          #", "K = -1.0          #")
    text = edit("omega_d = 1.5", "omega_d = 0", text)
    text = edit("dt = 0.01 ", 'dt = "fast" ', text)
    assert errors_of(text) == [
        "plant.K = -1.0: must be > 0",
        "design.omega_d = 0: must be > 0",
        'simulation.dt = "fast": must be a finite number, must be > 0 (got a string)',
    ]


def test_unknown_key_gets_a_did_you_mean():
    assert errors_of(edit("zeta0 = 0.15 ", "zeta_0 = 0.15 ")) == [
        "plant.zeta0: missing (required: a number, must be in (0, 1))",
        "plant.zeta_0: unknown key; did you mean 'zeta0'?",
    ]
    assert errors_of(edit("[filter]\n", "[fliter]\n")) == [
        "fliter: unknown key; did you mean 'filter'?"
    ]
    assert errors_of(edit("K_hat = 20.0", "k_hat = 20.0")) == [
        "controller.k_hat: unknown key; did you mean 'K_hat'?"
    ]


def test_unknown_key_without_a_close_match_lists_the_known_ones():
    (msg,) = errors_of(edit("[filter]\n", "[filter]\nbandwidth = 3\n"))
    assert msg == "filter.bandwidth: unknown key (known keys: omega_h)"


def test_parameter_of_another_design_kind_is_reported_as_not_used():
    assert errors_of(edit('kind = "constant_sinusoid"', 'kind = "constant"')) == [
        'design.e: not used by design kind "constant" (it uses a)',
        'design.f: not used by design kind "constant" (it uses a)',
        'design.omega_d: not used by design kind "constant" (it uses a)',
    ]


def test_bad_choice_suggests_the_closest():
    assert errors_of(edit('kind = "constant_sinusoid"', 'kind = "constant_sinusiod"')) == [
        'design.kind = "constant_sinusiod": must be one of "constant", "constant_ramp", '
        '"constant_sinusoid", "constant_ramp_sinusoid", "general"; did you mean '
        '"constant_sinusoid"?'
    ]


def test_malformed_toml_names_the_line():
    text = edit("Td = 0.2          #", "Td = = 0.2        #")
    line = 1 + EXAMPLE_TOML[: EXAMPLE_TOML.index("Td = 0.2          #")].count("\n")
    (msg,) = errors_of(text)
    assert msg.startswith("not valid TOML: ")
    assert f"line {line}," in msg


def test_missing_required_key_and_section():
    assert errors_of(edit("K = 20.0          # velocity gain, > 0 (required)\n", "")) == [
        "plant.K: missing (required: a number, must be > 0)"
    ]
    no_plant = "[design]\nkind = 'constant'\na = 1\n"
    assert errors_of(no_plant) == ["plant: missing (required: a table)"]


def test_wrong_types():
    assert errors_of(edit("omega0 = 95.0 ", "omega0 = [95.0] ")) == [
        "plant.omega0 = [95.0]: must be a finite number, must be > 0 (got an array)"
    ]
    assert errors_of(edit("\n[[plant.modes]]\n", "\n[plant.modes]\n")) == [
        "plant.modes = {omega_tilde = 115.0, zeta_tilde = 0.22, omega = 125.0, zeta = 0.06}: "
        "must be an array of tables [[...modes]] with omega_tilde, zeta_tilde, omega, zeta"
    ]
    assert errors_of(edit("pade_order = 2", "pade_order = 2.5")) == [
        "controller.pade_order = 2.5: must be an integer, must be in 1..10 (got a number)"
    ]
    assert errors_of(edit("omega_h = 0.48", "omega_h = true")) == [
        "filter.omega_h = true: must be a finite number, must be > 0 (got a boolean)"
    ]


def test_general_design_pole_count_and_values():
    base = "[plant]\nK = 1\nTd = 0.1\nomega0 = 9\nzeta0 = 0.5\n[design]\nkind = 'general'\na = 1\n"
    # type 2 -> 2 conditions -> 1 free pole
    assert parse_config(base + "system_type = 2\nfree_poles = [-3]\n").design.free_poles == (-3,)
    assert errors_of(base + "system_type = 2\nfree_poles = [{re = -1, im = 1}]\n") == [
        "design.free_poles = [{re = -1, im = 1}]: must place exactly 1 pole(s) (system_type + "
        "2·Σ multiplicity − 1 = deg of Q's denominator; a complex entry counts twice), got 2"
    ]
    assert errors_of(base + "free_poles = [2.0]\nsystem_type = 1\n") == [
        "design.free_poles[1] = 2.0: must be < 0"
    ]
    assert errors_of(base + "system_type = 0\n") == [
        "design: nothing to reject: give system_type >= 1 or sinusoids"
    ]
    assert errors_of(
        base + "sinusoids = [{omega = 2.0}, {omega = 2.0}]\nfree_poles = [-1, -2, -3, -4]\n"
    ) == ["design.sinusoids[2].omega = 2.0: repeats sinusoids[1]; raise its multiplicity instead"]
    assert errors_of(base + "free_poles = ['x']\n") == [
        'design.free_poles[1] = "x": must be a real pole (a number < 0), a complex pair '
        "{re = ..., im = ...} or [re, im] with re < 0"
    ]


def test_eps_must_be_below_the_fastest_mode():
    assert errors_of(edit("eps = 1e-3 ", "eps = 0.01 ")) == [
        "controller.eps = 0.01: must be < 1/omega_max = 0.008 s (omega_max = 125 rad/s, the "
        "fastest frequency of R0_hat; thesis (2.3): 0 < eps << 1/omega_n)"
    ]


def test_uncertainty_may_not_push_damping_out_of_range():
    # 0.22 * 1.9 = 0.418 < 1: a large but valid relative uncertainty
    assert parse_config(edit("relative = 0.2 ", "relative = 0.9 ")).uncertainty.relative["K"] == 0.9
    text = edit("zeta_tilde = 0.22", "zeta_tilde = 0.9")
    assert errors_of(text) == [
        "plant.uncertainty.relative = 0.2: zeta_tilde1 would reach 1.08; damping must stay in "
        "(0, 1)"
    ]
    text = edit("relative = 0.2 ", "relative = 0.2\nzeta_tilde1 = 0.1 ", text)
    assert parse_config(text).uncertainty.relative["zeta_tilde1"] == 0.1
    assert errors_of(edit("relative = 0.2 ", "relative = 1.0 ")) == [
        "plant.uncertainty.relative = 1.0: must be in [0, 1) (a relative uncertainty)"
    ]
    assert errors_of(edit("relative = 0.2 ", "relative = 0.2\nomega3 = 0.1 ")) == [
        "plant.uncertainty.omega3: unknown key; did you mean 'omega1'?"
    ]


def test_robustness_families_need_some_uncertainty():
    text = edit("relative = 0.2 ", "relative = 0.0 ")
    assert errors_of(text) == [
        "analysis.robustness.families: the robustness families need parameter uncertainty: give "
        "plant.uncertainty.relative (or a parameter's own value) > 0"
    ]
    assert parse_config(edit("relative = 0.2 ", "relative = 0.0\nTd = 0.1 ")).uncertainty.relative[
        "Td"] == 0.1


def test_simulation_runs_and_grids():
    assert errors_of(edit('name = "load_step"', 'name = "reference_step"')) == [
        'simulation.runs[2].name = "reference_step": repeats simulation.runs[1]'
    ]
    assert errors_of(edit('name = "load_step"', 'name = "load step"')) == [
        'simulation.runs[2].name = "load step": must contain only letters, digits, _ and - '
        "(it names the files)"
    ]
    assert errors_of(edit("omega = 1.5}", "frequency = 1.5}")) == [
        "simulation.runs[3].load.omega: missing (required: a number, must be > 0)",
        "simulation.runs[3].load.frequency: unknown key (known keys: amplitude, kind, omega, "
        "start)",
    ]
    assert errors_of(edit("Td = {min = 0.0, max = 0.55", "Td = {min = 0.6, max = 0.55")) == [
        "analysis.vm_map.Td.max = 0.55: must be > analysis.vm_map.Td.min = 0.6"
    ]
    cfg = parse_config(edit("K = {min = 1.0, max = 60.0, points = 30}", "K = [10, 20, 40]"))
    assert cfg.analysis.vm_map_K == (10.0, 20.0, 40.0)
    assert errors_of(edit("K = {min = 1.0, max = 60.0, points = 30}", "K = [10, 5]")) == [
        "analysis.vm_map.K = [10, 5]: must be strictly increasing"
    ]
    assert errors_of(edit('families = ["one_at_a_time", "corners"]', 'families = ["corner"]')) == [
        'analysis.robustness.families[1] = "corner": must be one of "one_at_a_time", "corners", '
        '"monte_carlo"'
    ]
    assert errors_of(edit("dt = 0.01 ", "dt = 30.0 ")) == [
        "simulation.dt = 30.0: must be < horizon = 20"
    ]


def test_unreadable_file(tmp_path):
    with pytest.raises(ConfigError) as info:
        load_config(tmp_path / "missing.toml")
    assert str(info.value.issues[0]) == "cannot read the file (No such file or directory)"


@given(st.floats(allow_nan=True, allow_infinity=True, width=64))
def test_damping_is_accepted_exactly_inside_the_open_unit_interval(z):
    text = edit("zeta0 = 0.15 ", f"zeta0 = {_toml_float(z)} ")
    if 0 < z < 1 and z * 1.2 < 1:
        assert parse_config(text).plant.zeta0 == z
    elif 0 < z < 1:  # valid, but the example's ±20% uncertainty would push it to >= 1
        (msg,) = errors_of(text)
        assert msg.startswith("plant.uncertainty.relative = 0.2: zeta0 would reach ")
    else:
        (msg,) = errors_of(text)
        assert msg.startswith("plant.zeta0 = ")
        assert msg.endswith("must be in (0, 1)") or "finite" in msg


def _toml_float(x: float) -> str:
    if np.isnan(x):
        return "nan"
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


def test_true_plant_modes_replace_the_model_list_and_R0_hat_table():
    text = edit("[plant.true]\nK = 20.0\nTd = 0.2\n", """[plant.true]
K = 24.0
modes = [{omega_tilde = 110.0, zeta_tilde = 0.2, omega = 130.0, zeta = 0.05},
         {omega_tilde = 300.0, zeta_tilde = 0.1, omega = 320.0, zeta = 0.02}]
""")
    text = edit('R0_hat = "plant" ', "R0_hat = {omega0 = 90.0, zeta0 = 0.1, modes = []} ", text)
    cfg = parse_config(text)
    assert cfg.true_plant.K == 24.0 and cfg.true_plant.Td == 0.2  # Td from the model
    assert cfg.true_plant.modes == (ModeSpec(110.0, 0.2, 130.0, 0.05),
                                    ModeSpec(300.0, 0.1, 320.0, 0.02))
    assert cfg.plant.modes == (ModeSpec(115.0, 0.22, 125.0, 0.06),)
    assert (cfg.controller.R0_hat.omega0, cfg.controller.R0_hat.modes) == (90.0, ())
    bad = edit("zeta0 = 0.1,", "zeta0 = 1.1,", text)
    assert errors_of(bad) == ["controller.R0_hat.zeta0 = 1.1: must be in (0, 1)"]


def test_signal_kinds():
    text = edit('load = {kind = "step", amplitude = 1.0, start = 1.0}',
                'load = {kind = "ramp", amplitude = 0.1, start = 2.0}')
    load = parse_config(text).simulation.runs[1].load
    assert (load.kind, load.amplitude, load.start, load.omega) == ("ramp", 0.1, 2.0, None)
    with_omega = edit('"ramp", amplitude = 0.1', '"ramp", omega = 2.0, amplitude = 0.1', text)
    assert errors_of(with_omega) == [
        'simulation.runs[2].load.omega: only a sinusoid has a frequency (this is a "ramp")'
    ]
    assert errors_of(edit('reference = {kind = "step", amplitude = 1.0}', "")) == [
        "simulation.runs[1]: needs a reference or a load signal (or both)"
    ]


PLANT_KEYS = ("omega0", "zeta0", "modes", "uncertainty")


@given(st.sampled_from(PLANT_KEYS), st.data())
def test_a_transposed_key_suggests_the_intended_one(key, data):
    i = data.draw(st.integers(0, len(key) - 2))
    typo = key[:i] + key[i + 1] + key[i] + key[i + 2:]
    if typo == key:
        return
    text = edit(f"\n{key} = " if key in ("omega0", "zeta0") else f"[plant.{key}]",
                f"\n{typo} = " if key in ("omega0", "zeta0") else f"[plant.{typo}]")
    if key == "modes":
        text = EXAMPLE_TOML.replace("\n[[plant.modes]]\n", f"\n[[plant.{typo}]]\n", 1)
    messages = [m for m in errors_of(text) if "unknown key" in m]
    assert messages == [f"plant.{typo}: unknown key; did you mean {key!r}?"]


@given(st.one_of(st.text(), st.integers(-10**6, 10**6), st.booleans(),
                 st.floats(allow_nan=False, width=64)))
@example("tab\there, DEL \x7f, quote \" and backslash \\")
def test_values_are_quoted_as_they_would_be_written_in_toml(value):
    # format_value(v) is TOML that reads back as v (used in every "path = value: ..." message)
    assert tomllib.loads(f"x = {format_value(value)}")["x"] == value
