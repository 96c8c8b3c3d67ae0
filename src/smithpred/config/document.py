"""Arm documents: an arm file as data (the tables of the TOML file as dicts, lists and scalars,
e.g. sent as JSON to the web API), written back as TOML text and validated like a file.

The writer emits the TOML subset an arm file uses: tables as ``[section]`` headers, lists of
tables as ``[[section]]`` (at the top two levels) or inline arrays of inline tables, small tables
such as grids ``{min, max, points}`` and run signals inline, strings, booleans, integers, floats
(``repr``, which round-trips every double exactly) and arrays. A value TOML cannot hold (``null``,
an integer beyond 64 bits, a lone surrogate in a string, nesting deeper than 32 levels) is an
:class:`~smithpred.config.reader.Issue` naming its path, so a document and the text written for
it always mean the same arm: :func:`parse_document` validates exactly the text that
``arm_toml`` returns, so a downloaded file reproduces the document in the CLI.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

from .parse import parse_config
from .reader import ConfigError, Issue
from .schema import ArmConfig

__all__ = ["arm_toml", "parse_document"]

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
_GRID_KEYS = frozenset({"min", "max", "points"})
_MAX_DEPTH = 32
_INT64 = (-(2**63), 2**63 - 1)
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f",
            "\r": "\\r"}


class _Unwritable(Exception):
    def __init__(self, path: str, message: str) -> None:
        super().__init__(message)
        self.issue = Issue(path, message)


def _key(key: Any, path: str) -> str:
    if not isinstance(key, str):
        raise _Unwritable(path, f"keys must be strings, not {type(key).__name__}")
    return key if _BARE_KEY.fullmatch(key) else _string(key, path)


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _string(text: str, path: str) -> str:
    out = []
    for ch in text:
        code = ord(ch)
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif 0xD800 <= code <= 0xDFFF:
            raise _Unwritable(path, "a string holds a lone surrogate, which TOML cannot hold")
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _value(value: Any, path: str, depth: int) -> str:
    if depth > _MAX_DEPTH:
        raise _Unwritable(path, f"nested deeper than {_MAX_DEPTH} levels")
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        if not _INT64[0] <= value <= _INT64[1]:
            raise _Unwritable(path, f"integer {value} does not fit in 64 bits (TOML's range)")
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _string(value, path)
    if isinstance(value, list | tuple):
        items = [_value(v, f"{path}[{i}]", depth + 1) for i, v in enumerate(value, start=1)]
        return "[" + ", ".join(items) + "]"
    if isinstance(value, Mapping):
        items = [f"{_key(k, path)} = {_value(v, _join(path, str(k)), depth + 1)}"
                 for k, v in value.items()]
        return "{" + ", ".join(items) + "}"
    if value is None:
        raise _Unwritable(path, "null is not a value TOML can hold; leave the key out")
    raise _Unwritable(path, f"a {type(value).__name__} is not a TOML value")


def _is_table_list(value: Any) -> bool:
    return isinstance(value, list | tuple) and bool(value) and all(
        isinstance(v, Mapping) for v in value)


def _inline_grid(value: Mapping) -> bool:
    return bool(value) and set(value) <= _GRID_KEYS


def _table(lines: list[str], keys: list[str], table: Mapping, path: str, *, element: bool,
           depth: int) -> None:
    """Write ``table`` at the header ``keys`` (``[[...]]`` when it is a list ``element``)."""
    if depth > _MAX_DEPTH:
        raise _Unwritable(path, f"nested deeper than {_MAX_DEPTH} levels")
    nested = depth >= 2 or element  # small tables and lists of tables below go inline
    simple, tables, lists = [], [], []
    for key, value in table.items():
        _key(key, path)
        sub = _join(path, key)
        if isinstance(value, Mapping) and not nested and not _inline_grid(value):
            tables.append((key, value, sub))
        elif _is_table_list(value) and not nested:
            lists.append((key, value, sub))
        else:
            simple.append(f"{_key(key, path)} = {_value(value, sub, depth + 1)}")
    if keys:
        header = ".".join(keys)
        lines.append("")
        lines.append(f"[[{header}]]" if element else f"[{header}]")
    lines.extend(simple)
    for key, value, sub in tables:
        _table(lines, [*keys, _key(key, path)], value, sub, element=False, depth=depth + 1)
    for key, rows, sub in lists:
        for i, row in enumerate(rows, start=1):
            _table(lines, [*keys, _key(key, path)], row, f"{sub}[{i}]", element=True,
                   depth=depth + 1)


def arm_toml(document: Any, source: str = "<document>") -> str:
    """The TOML text of an arm document (the tables of an arm file as dicts).

    Parameters
    ----------
    document : dict
        The arm document, e.g. ``tomllib.loads`` of an arm file or the ``"arm"`` of a web API
        request.
    source : str
        The name used in error messages.

    Raises
    ------
    ConfigError
        If the document is not a table or holds a value TOML cannot hold (the issue names its
        path). Whether the values make a valid arm is :func:`parse_document`'s business.

    Examples
    --------
    >>> print(arm_toml({"plant": {"K": 20.0, "modes": [{"omega": 125.0}]},
    ...                 "analysis": {"frequencies": {"min": 0.01, "max": 1e3, "points": 600}}}))
    [plant]
    K = 20.0
    <BLANKLINE>
    [[plant.modes]]
    omega = 125.0
    <BLANKLINE>
    [analysis]
    frequencies = {min = 0.01, max = 1000.0, points = 600}
    <BLANKLINE>
    """
    if not isinstance(document, Mapping):
        raise ConfigError(source, [Issue("", "an arm document must be a table (a JSON object) "
                                              f"of sections, not {type(document).__name__}")])
    lines: list[str] = []
    try:
        _table(lines, [], document, "", element=False, depth=0)
    except _Unwritable as exc:
        raise ConfigError(source, [exc.issue]) from None
    return "\n".join(lines).lstrip("\n") + "\n"


def parse_document(document: Any, source: str = "<document>") -> ArmConfig:
    """Validate an arm document exactly as the arm file :func:`arm_toml` writes for it.

    Raises
    ------
    ConfigError
        With the same path-named issues as for the file (``plant.modes[2].zeta = 1.3: must be
        in (0, 1)``).

    Examples
    --------
    >>> import tomllib
    >>> from smithpred.config import EXAMPLE_TOML
    >>> doc = tomllib.loads(EXAMPLE_TOML)
    >>> parse_document(doc).plant.K
    20.0
    >>> doc["plant"]["modes"][0]["zeta"] = 1.3
    >>> try:
    ...     parse_document(doc, "arm.toml")
    ... except ConfigError as exc:
    ...     print(exc.issues[0])
    plant.modes[1].zeta = 1.3: must be in (0, 1)
    """
    return parse_config(arm_toml(document, source), source=source)
