"""Reading a parsed TOML document with every problem collected and named by its TOML path.

A :class:`Table` wraps one TOML table together with its path (``"plant.modes[1]"``) and a shared
:class:`Issues` list. Its accessors return the value when it is valid and record an issue (and
return ``None``) when it is not, so one pass over a file reports every bad value, missing key,
wrong type and unknown key at once. Indices in paths count from 1, like the thesis's mode numbers
(``plant.modes[1]`` is the mode of ω̃1, ζ̃1, ω1, ζ1).
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from .._checks import MAX_PHYSICAL, real_number
from ..errors import InvalidParameterError, SmithPredError

__all__ = ["ConfigError", "Issue", "Issues", "Table", "Check", "format_value", "suggest"]


@dataclass(frozen=True)
class Issue:
    """One problem in a configuration file: where (TOML path), the value found, what is wrong."""

    path: str
    message: str
    value: str | None = None

    def __str__(self) -> str:
        where = self.path if self.value is None else f"{self.path} = {self.value}"
        return f"{where}: {self.message}" if where else self.message


class ConfigError(SmithPredError, ValueError):
    """A configuration file is malformed or holds invalid values.

    Parameters
    ----------
    source : str
        The file name (or ``"<string>"``) the configuration came from.
    issues : sequence of Issue
        Every problem found, in file order.
    """

    def __init__(self, source: str, issues: Sequence[Issue]) -> None:
        self.source = source
        self.issues = tuple(issues)
        count = len(self.issues)
        head = f"{source}: {count} problem{'s' if count != 1 else ''}"
        super().__init__("\n".join([head, *(f"  {issue}" for issue in self.issues)]))


class Issues:
    """The mutable list of problems shared by every :class:`Table` of one document."""

    def __init__(self) -> None:
        self.items: list[Issue] = []

    def add(self, path: str, message: str) -> None:
        self.items.append(Issue(path, message))

    def bad_value(self, path: str, value: Any, allowed: str) -> None:
        self.items.append(Issue(path, allowed, format_value(value)))

    def __bool__(self) -> bool:
        return bool(self.items)


@dataclass(frozen=True)
class Check:
    """A condition on a number and its description (``"must be in (0, 1)"``)."""

    test: Callable[[float], bool]
    allowed: str


def format_value(value: Any) -> str:
    """Format a TOML value the way it would be written in the file."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):  # JSON's escapes are TOML basic-string escapes (but for DEL)
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {format_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        text = "[" + ", ".join(format_value(v) for v in value[:20]) + "]"
        return text if len(text) <= 60 else text[:57] + "...]"
    if isinstance(value, int) and abs(value) >= 10**20:  # e.g. 1 followed by 400 zeros
        digits = len(str(abs(value)))
        return f"{'-' if value < 0 else ''}{str(abs(value))[:3]}... ({digits} digits)"
    return repr(value)


def suggest(key: str, allowed: Iterable[str]) -> str | None:
    """The allowed key closest to a misspelt ``key`` (case-insensitive first), or None."""
    allowed = list(allowed)
    for name in allowed:
        if name.lower() == key.lower():
            return name
    lowered = {name.lower(): name for name in allowed}
    close = difflib.get_close_matches(key.lower(), list(lowered), n=1, cutoff=0.6)
    return lowered[close[0]] if close else None


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return type(value).__name__


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


class Table:
    """One TOML table being read: typed accessors that record problems instead of raising.

    Parameters
    ----------
    data : dict
        The table as returned by :func:`tomllib.loads`.
    path : str
        Its TOML path (``""`` for the document root).
    issues : Issues
        Where problems are recorded.
    """

    def __init__(self, data: dict[str, Any], path: str, issues: Issues) -> None:
        self.data = data
        self.path = path
        self.issues = issues
        self._read: set[str] = set()

    def child_path(self, key: str) -> str:
        bare = key.replace("_", "").replace("-", "").isalnum()
        part = key if bare else format_value(key)
        return f"{self.path}.{part}" if self.path else part

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str) -> Any:
        """The value of ``key`` unchecked (None if absent); marks the key as known."""
        self._read.add(key)
        return self.data.get(key)

    def _missing(self, key: str, required: bool, allowed: str) -> None:
        if required:
            self.issues.add(self.child_path(key), f"missing (required: {allowed})")

    def number(
        self,
        key: str,
        *checks: Check,
        required: bool = True,
        default: float | None = None,
    ) -> float | None:
        """A finite real number satisfying every check, or ``default`` if absent."""
        allowed = "a number" + "".join(f", {c.allowed}" for c in checks)
        self._read.add(key)
        if key not in self.data:
            self._missing(key, required, allowed)
            return default
        return self.check_number(self.child_path(key), self.data[key], checks)

    def check_number(self, path: str, value: Any, checks: Sequence[Check]) -> float | None:
        """Validate a number found at ``path``; record an issue and return None if invalid."""
        wanted = "must be a finite number" + "".join(f", {c.allowed}" for c in checks)
        if not _is_number(value):
            self.issues.bad_value(path, value, wanted + f" (got {_type_name(value)})")
            return None
        try:  # the library's own rules: integers too large for a float, non-finite values
            real_number(path, value)
        except InvalidParameterError as exc:
            self.issues.bad_value(path, value, wanted if exc.allowed == "must be finite"
                                  else exc.allowed)
            return None
        for check in checks:
            if not check.test(float(value)):
                self.issues.bad_value(path, value, check.allowed)
                return None
        if abs(value) > MAX_PHYSICAL:
            self.issues.bad_value(path, value, f"must have magnitude <= {MAX_PHYSICAL:g}")
            return None
        return float(value)

    def integer(
        self,
        key: str,
        *checks: Check,
        required: bool = True,
        default: int | None = None,
    ) -> int | None:
        """An integer satisfying every check, or ``default`` if absent."""
        allowed = "an integer" + "".join(f", {c.allowed}" for c in checks)
        self._read.add(key)
        if key not in self.data:
            self._missing(key, required, allowed)
            return default
        value = self.data[key]
        if not isinstance(value, int) or isinstance(value, bool):
            got = f" (got {_type_name(value)})"
            self.issues.bad_value(self.child_path(key), value, f"must be {allowed}{got}")
            return None
        for check in checks:
            if not check.test(value):
                self.issues.bad_value(self.child_path(key), value, check.allowed)
                return None
        return value

    def string(
        self,
        key: str,
        *,
        required: bool = True,
        default: str | None = None,
        allowed: str = "a string",
    ) -> str | None:
        """A string, or ``default`` if absent."""
        self._read.add(key)
        if key not in self.data:
            self._missing(key, required, allowed)
            return default
        value = self.data[key]
        if not isinstance(value, str):
            self.issues.bad_value(self.child_path(key), value, f"must be {allowed}")
            return None
        return value

    def choice(
        self,
        key: str,
        choices: Sequence[str],
        *,
        required: bool = True,
        default: str | None = None,
    ) -> str | None:
        """One string out of ``choices``, or ``default`` if absent."""
        allowed = "one of " + ", ".join(format_value(c) for c in choices)
        value = self.string(key, required=required, default=default, allowed=allowed)
        if value is None or value in choices:
            return value
        self.issues.bad_value(self.child_path(key), value, _with_hint(allowed, value, choices))
        return None

    def table(self, key: str, *, required: bool = False, allowed: str = "a table") -> Table | None:
        """The sub-table ``key`` as a :class:`Table`, or None if absent or not a table."""
        self._read.add(key)
        if key not in self.data:
            self._missing(key, required, allowed)
            return None
        value = self.data[key]
        if not isinstance(value, dict):
            self.issues.bad_value(self.child_path(key), value, f"must be {allowed}")
            return None
        return Table(value, self.child_path(key), self.issues)

    def tables(self, key: str, *, required: bool = False, allowed: str) -> list[Table] | None:
        """The array of tables ``key`` (``[[key]]`` or ``key = [{...}, ...]``)."""
        self._read.add(key)
        if key not in self.data:
            self._missing(key, required, allowed)
            return None
        value = self.data[key]
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            self.issues.bad_value(self.child_path(key), value, f"must be {allowed}")
            return None
        base = self.child_path(key)
        return [Table(v, f"{base}[{i}]", self.issues) for i, v in enumerate(value, start=1)]

    def finish(self, not_applicable: dict[str, str] | None = None) -> None:
        """Report every key that no accessor read, with a did-you-mean where one is close.

        Parameters
        ----------
        not_applicable : dict, optional
            Keys that are valid elsewhere but not in this context, with the reason
            (e.g. ``{"f": "not used by design kind \\"constant\\" (uses a)"}``).
        """
        not_applicable = not_applicable or {}
        for key in self.data:
            if key in self._read:
                continue
            if key in not_applicable:
                self.issues.add(self.child_path(key), not_applicable[key])
                continue
            hint = suggest(key, self._read)
            known = ", ".join(sorted(self._read, key=str.lower))
            message = "unknown key"
            message += f"; did you mean {hint!r}?" if hint else f" (known keys: {known})"
            self.issues.add(self.child_path(key), message)


def _with_hint(allowed: str, value: str, choices: Sequence[str]) -> str:
    hint = suggest(value, choices)
    return f"must be {allowed}" + (f"; did you mean {format_value(hint)}?" if hint else "")


def greater(bound: float, strict: bool = True) -> Check:
    """The check ``> bound`` (or ``>= bound``)."""
    if strict:
        return Check(lambda v: v > bound, f"must be > {bound:g}")
    return Check(lambda v: v >= bound, f"must be >= {bound:g}")


def between(low: float, high: float) -> Check:
    """The check ``low < v < high`` (open interval)."""
    return Check(lambda v: low < v < high, f"must be in ({low:g}, {high:g})")


POSITIVE = greater(0.0)
NON_NEGATIVE = greater(0.0, strict=False)
OPEN_UNIT = between(0.0, 1.0)
