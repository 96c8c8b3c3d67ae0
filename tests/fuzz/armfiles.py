"""Arm files for the fuzzers: a small valid base document, a TOML writer, and a Hypothesis
strategy that mutates any key (type, range, size, structure) or the file's bytes (encoding).

The base is the example arm file of ``smithpred init`` shrunk so that a valid file designs,
simulates and analyses in seconds (short horizon, coarse grids, small families).
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from typing import Any

from hypothesis import strategies as st

from smithpred.config import EXAMPLE_TOML


def base_document() -> dict[str, Any]:
    """The example arm file with a 2 s horizon, coarse grids and a 4-member family."""
    doc = tomllib.loads(EXAMPLE_TOML)
    doc["plant"]["uncertainty"] = {"relative": 0.0, "K": 0.2, "Td": 0.1}
    doc["simulation"] = {"horizon": 2.0, "dt": 0.02, "runs": [
        {"name": "step", "reference": {"kind": "step", "amplitude": 1.0}},
        {"name": "load", "load": {"kind": "sinusoid", "amplitude": 1.0, "omega": 1.5}},
    ]}
    doc["analysis"] = {
        "frequencies": {"min": 0.01, "max": 100.0, "points": 60},
        "vm_map": {"K": {"min": 10.0, "max": 30.0, "points": 2}, "Td": [0.1, 0.2]},
        "robustness": {"families": ["one_at_a_time"], "n": 5, "seed": 1},
    }
    return doc


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v).replace("\\u007f", "\\u007F")
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def _key(k: str) -> str:
    bare = k and all(c.isalnum() or c in "_-" for c in k) and k.isascii()
    return k if bare else json.dumps(k)


def dumps(doc: dict[str, Any]) -> str:
    """TOML text of ``doc``: scalars of the root first, then one ``[table]`` per root table
    with every value inline."""
    lines = [f"{_key(k)} = {_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"[{_key(k)}]")
            lines += [f"{_key(sk)} = {_value(sv)}" for sk, sv in v.items()]
    return "\n".join(lines) + "\n"


def paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key path (dict keys and list indices) of a document, tables included."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += paths(v, (*prefix, i))
    return out


_NUMBERS = st.one_of(
    st.sampled_from([0, -1, 1, 2, 10**400, -(10**400), 2**63, 0.0, -0.0, 1e-300, 1e300,
                     1e308, -1e308, 1e12, 1e13, 1e6, 100.0, 1e-9, 0.999999, 1.0, float("inf"),
                     float("-inf"), float("nan"), 100000, 100001, 10**6, 10**9]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
)
_SCALARS = st.one_of(
    _NUMBERS, st.booleans(),
    st.text(max_size=12), st.sampled_from(["", "a\n", "x" * 300, "auto", "none", "plant",
                                           "step", "corners", "monte_carlo", "general"]),
)
_VALUES = st.recursive(
    _SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.sampled_from(["min", "max", "points", "re", "im",
                                                             "kind", "x", "omega",
                                                             "multiplicity"]),
                                            inner, max_size=3)),
    max_leaves=6,
)


def _set(doc: Any, path: tuple, value: Any) -> None:
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _delete(doc: Any, path: tuple) -> None:
    node = doc
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


@st.composite
def mutated_document(draw: st.DrawFn) -> dict[str, Any]:
    """The base document with 1-3 mutations at any key path (a third of the documents get
    only plausible ones: numbers scaled, lists grown)."""
    doc = copy.deepcopy(base_document())
    if draw(st.booleans()):  # sometimes start from the general design or extra modes
        doc["design"] = draw(st.sampled_from([
            doc["design"],
            {"kind": "general", "a": 1.0, "system_type": 1,
             "sinusoids": [{"omega": 1.5, "multiplicity": 1}],
             "free_poles": [{"re": -1.0, "im": 1.0}]},
            {"kind": "constant", "a": 1.0},
            {"kind": "constant_ramp_sinusoid", "a": 1.0, "e": 2.0, "f": 3.0, "n": 1.0,
             "omega_d": 1.5},
        ]))
    gentle = draw(st.integers(0, 2)) == 0  # plausible changes only: files that mostly run
    actions = ["scale", "scale", "scale", "grow"] if gentle else [
        "value", "value", "scale", "scale", "delete", "unknown", "grow", "wrap"]
    for _ in range(draw(st.integers(1, 3))):
        every = paths(doc)
        path = draw(st.sampled_from(every))
        action = draw(st.sampled_from(actions))
        node = doc
        for p in path[:-1]:
            node = node[p]
        if action == "value":
            _set(doc, path, draw(_VALUES))
        elif action == "scale":  # a plausible change that keeps the file valid more often
            current = node[path[-1]]
            if isinstance(current, float):
                node[path[-1]] = current * draw(st.sampled_from([0.3, 0.8, 1.2, 2.0, 5.0, 20.0]))
        elif action == "delete":
            _delete(doc, path)
        elif action == "unknown":
            parent = node if isinstance(node, dict) else None
            if parent is not None:
                parent[draw(st.sampled_from(["Kk", "modes ", "extra", "ζ", "K_HAT"]))] = draw(
                    _VALUES)
        elif action == "grow":  # sizes: many modes, runs, poles, points
            current = node[path[-1]]
            if isinstance(current, list) and current:
                node[path[-1]] = current * draw(st.sampled_from([2, 8, 50]))
            elif isinstance(current, int | float) and not isinstance(current, bool):
                node[path[-1]] = current * draw(st.sampled_from([10, 1000, 10**6, -1]))
        else:  # structure: a value inside an array or a table
            current = node[path[-1]]
            node[path[-1]] = draw(st.sampled_from([[current], {"x": current}, [[current]]]))
    return doc


@st.composite
def arm_file_bytes(draw: st.DrawFn) -> bytes:
    """A mutated arm file as bytes, sometimes with an encoding mutation of the text."""
    text = dumps(draw(mutated_document()))
    kind = draw(st.sampled_from(["plain"] * 6 + ["bom", "latin1", "truncate", "nul", "deep",
                                                 "crlf", "garbage"]))
    data = text.encode("utf-8")
    if kind == "bom":
        data = b"\xef\xbb\xbf" + data
    elif kind == "latin1":
        data = data.replace(b"K", b"\xe9", 1)
    elif kind == "truncate":
        data = data[: draw(st.integers(0, max(len(data) - 1, 0)))]
    elif kind == "nul":
        data = data.replace(b"\n", b"\x00\n", 1)
    elif kind == "deep":
        depth = draw(st.sampled_from([50, 200, 5000, 100_000]))
        data += b"deep = " + b"[" * depth + b"]" * depth + b"\n"
    elif kind == "crlf":
        data = data.replace(b"\n", b"\r\n")
    elif kind == "garbage":
        data += draw(st.binary(max_size=20))
    return data
