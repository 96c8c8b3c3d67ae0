"""A read-only mapping that pickles: the mapping fields of frozen results (design coefficients,
tuned parameters, identified uncertainties). ``types.MappingProxyType`` is read-only too but
cannot be pickled, so results holding one could not cross a process pool or be saved."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any


class FrozenMap(Mapping):
    """An immutable mapping over a private copy of ``data``.

    Examples
    --------
    >>> import pickle
    >>> m = FrozenMap({"a": 1.0})
    >>> m["a"], dict(m), pickle.loads(pickle.dumps(m)) == m
    (1.0, {'a': 1.0}, True)
    >>> m["b"] = 2.0
    Traceback (most recent call last):
    ...
    TypeError: 'FrozenMap' object does not support item assignment
    """

    __slots__ = ("_data",)

    def __init__(self, data: Mapping[Any, Any] | Any = ()) -> None:
        self._data = dict(data)

    def __getitem__(self, key: Any) -> Any:
        return self._data[key]

    def __iter__(self) -> Iterator[Any]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f"FrozenMap({self._data!r})"

    def __reduce__(self) -> tuple[type, tuple[dict]]:
        return FrozenMap, (self._data,)
