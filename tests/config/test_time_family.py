"""[analysis.time_family] (issue 14): parsing, and the analyze command's results for it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from smithpred.config import EXAMPLE_TOML, ConfigError, parse_config
from smithpred.config.analysis_report import _time_family, time_family_json
from smithpred.config.build import build
from smithpred.config.schema import TimeFamilySpec


def _quiet(label):
    return lambda done, total: None


def errors_of(text: str) -> list[str]:
    with pytest.raises(ConfigError) as info:
        parse_config(text, source="arm.toml")
    return [str(issue) for issue in info.value.issues]


def test_defaults_and_values():
    assert parse_config(EXAMPLE_TOML).analysis.time_family is None
    cfg = parse_config(EXAMPLE_TOML + "\n[analysis.time_family]\n")
    assert cfg.analysis.time_family == TimeFamilySpec("monte_carlo", 1000, 0, ("r",))
    cfg = parse_config(EXAMPLE_TOML + '\n[analysis.time_family]\nfamily = "corners"\nn = 5\n'
                       'seed = 3\nresponses = ["d", "r", "d"]\n')
    assert cfg.analysis.time_family == TimeFamilySpec("corners", 5, 3, ("d", "r"))


def test_errors_name_the_key():
    text = EXAMPLE_TOML + ('\n[analysis.time_family]\nfamily = "all"\nn = 0\n'
                           'responses = "r"\nsamples = 3\n')
    assert errors_of(text) == [
        'analysis.time_family.family = "all": must be one of "one_at_a_time", "corners", '
        '"monte_carlo"',
        "analysis.time_family.n = 0: must be in 1..1000000",
        'analysis.time_family.responses = "r": must be an array of "r", "d"',
        "analysis.time_family.samples: unknown key (known keys: family, n, responses, seed)",
    ]


def test_analyze_reports_percentiles_over_the_family():
    text = EXAMPLE_TOML + '\n[analysis.time_family]\nn = 6\nseed = 2\nresponses = ["r"]\n'
    setup = build(parse_config(text))
    tf = _time_family(setup, _quiet)
    fam = tf["responses"]["r"]
    assert fam.y.shape[0] == 6 and len(tf["family"]) == 6
    summary = json.loads(json.dumps(time_family_json(tf)))
    p = summary["responses"]["r"]["percentiles"]
    info = fam.step_info()
    np.testing.assert_allclose(p["settling_time"],
                               np.percentile(info.settling_time, [5, 50, 95]))
    assert summary["members"] == 6 and summary["family"] == "monte_carlo"
