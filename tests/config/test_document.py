"""Arm documents: the TOML writer round-trips through tomllib, and a document is validated with
the same path-named messages as the file it writes."""

import math
import tomllib

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from smithpred.config import EXAMPLE_TOML, ConfigError, arm_toml, parse_config, parse_document

keys = st.text(min_size=1, max_size=8)
scalars = (st.booleans() | st.integers(-(2**63), 2**63 - 1)
           | st.floats(allow_nan=False) | st.text(max_size=12).filter(
               lambda s: not any(0xD800 <= ord(c) <= 0xDFFF for c in s)))
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(keys, inner, max_size=3), max_leaves=12)
documents = st.dictionaries(keys, st.dictionaries(keys, values, max_size=4), max_size=4)


@settings(max_examples=150, deadline=None)
@given(documents)
@example({"0": {"0\n": {}, "0": False}})  # a key ending in a newline is not a bare key
@example({"a b": {"c.d": [{"e": 1}], "": {"f": [1, "x"]}}})
def test_any_document_round_trips_through_tomllib(doc):
    assert tomllib.loads(arm_toml(doc)) == doc


def test_example_file_round_trips_and_parses_identically():
    doc = tomllib.loads(EXAMPLE_TOML)
    text = arm_toml(doc)
    assert tomllib.loads(text) == doc
    assert parse_config(text, "arm.toml") == parse_config(EXAMPLE_TOML, "arm.toml")
    assert "[[simulation.runs]]" in text and "[plant.true]" in text
    assert "frequencies = {min = 0.01, max = 1000.0, points = 600}" in text


def test_floats_are_written_exactly():
    x = 0.1 + 0.2  # 0.30000000000000004: repr keeps every bit
    out = tomllib.loads(arm_toml({"a": {"x": x, "y": 1e-300, "z": -math.inf}}))
    assert out["a"]["x"] == x and out["a"]["y"] == 1e-300 and out["a"]["z"] == -math.inf


@pytest.mark.parametrize(("doc", "path", "text"), [
    ({"plant": {"K": None}}, "plant.K", "null"),
    ({"plant": {"modes": [{"zeta": 2**64}]}}, "plant.modes[1].zeta", "64 bits"),
    ({"run": {"name": "a\ud800"}}, "run.name", "surrogate"),
])
def test_unwritable_values_are_named_by_path(doc, path, text):
    with pytest.raises(ConfigError) as info:
        arm_toml(doc, "api")
    (issue,) = info.value.issues
    assert issue.path == path and text in issue.message


def test_non_table_document_is_refused():
    with pytest.raises(ConfigError, match="must be a table"):
        arm_toml([1, 2])


def test_document_errors_match_the_file_errors():
    doc = tomllib.loads(EXAMPLE_TOML)
    doc["plant"]["modes"].append({"omega_tilde": 150.0, "zeta_tilde": 0.2, "omega": 160.0,
                                  "zeta": 1.3})
    with pytest.raises(ConfigError) as info:
        parse_document(doc, "arm.toml")
    assert [str(i) for i in info.value.issues] == ["plant.modes[2].zeta = 1.3: must be in (0, 1)"]
