"""The one validation layer for numbers and arrays, shared by every layer and the config reader.

Every check returns the value in its canonical type (``float``, ``int``, a fresh ``numpy``
array) or raises :class:`~smithpred.errors.InvalidParameterError` naming the parameter as the
caller wrote it, the value received and what is allowed. The rules, the same everywhere:

* a real number is a finite ``int``/``float`` (or numpy real scalar): booleans, strings,
  complex numbers (even with a zero imaginary part), one-element arrays and integers too large
  for a float are refused, never converted;
* an integer is an ``int`` (or numpy integer), never a float or a boolean;
* an array has exactly the dimensions asked for: nothing is reshaped, squeezed or broadcast
  silently, and complex entries are refused where real ones are meant;
* magnitudes can be bounded (``max_abs``) where larger values would overflow later.

Examples
--------
>>> from smithpred._checks import real_number, integer, real_array
>>> real_number("K", 20)
20.0
>>> try:
...     real_number("K", 10**400)
... except ValueError as exc:
...     print(exc)
K = 1000...: must be a real number (an integer too large for a float)
>>> integer("order", 3, minimum=1, maximum=20)
3
>>> real_array("t", [0, 1, 2], ndim=1).tolist()
[0.0, 1.0, 2.0]
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from .errors import InvalidParameterError
from .limits import DEFAULT_LIMITS, Limits, check_work

__all__ = [
    "MAX_PHYSICAL",
    "MAX_SIGNAL",
    "real_number",
    "positive",
    "nonnegative",
    "integer",
    "real_array",
    "complex_array",
    "complex_number",
    "grid",
    "count",
    "limits_of",
]


#: Largest magnitude of a physical parameter (gain, frequency in rad/s, delay in s, pole, design
#: parameter): beyond it the realisations and designs overflow double precision long before
#: they mean anything.
MAX_PHYSICAL = 1e12
#: Largest magnitude of a signal sample (an input of a simulation): responses of larger inputs
#: overflow double precision.
MAX_SIGNAL = 1e100


def _kind(value: Any) -> str | None:
    """Why ``value`` is not a real scalar (None when it is one)."""
    if isinstance(value, bool | np.bool_):
        return "not a boolean"
    if isinstance(value, str | bytes):
        return "not a string"
    if isinstance(value, complex | np.complexfloating):
        return "not a complex number"
    if isinstance(value, np.ndarray) and value.ndim > 0:
        return f"not an array of shape {value.shape}"
    if isinstance(value, list | tuple | dict | set):
        return f"not a {type(value).__name__}"
    return None


def _short_int(value: int) -> str:
    text = str(value)
    return text if len(text) <= 20 else text[:4] + "..."


def real_number(name: str, value: Any, *, max_abs: float | None = None) -> float:
    """``value`` as a finite float, else :class:`InvalidParameterError` naming ``name``.

    Parameters
    ----------
    name : str
        The parameter as the caller wrote it.
    value : object
        An ``int``, ``float`` or numpy real scalar (a 0-d real array is accepted too).
    max_abs : float, optional
        Largest magnitude allowed (for numbers that would overflow a later computation).
    """
    why = _kind(value)
    if why is not None:
        raise InvalidParameterError(name, value, f"must be a real number, {why}")
    if isinstance(value, np.ndarray) and value.dtype.kind not in "iuf":
        raise InvalidParameterError(name, value, "must be a real number")
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            x = float(value)
        except OverflowError:
            raise InvalidParameterError(
                name, _ShortInt(value), "must be a real number (an integer too large for a float)"
            ) from None
    elif isinstance(value, numbers.Real | np.ndarray | np.generic):
        try:
            x = float(value)
        except (TypeError, ValueError, OverflowError) as exc:
            raise InvalidParameterError(name, value, "must be a real number") from exc
    else:
        raise InvalidParameterError(
            name, value, f"must be a real number, not {type(value).__name__}"
        )
    if not math.isfinite(x):
        raise InvalidParameterError(name, value, "must be finite")
    if max_abs is not None and abs(x) > max_abs:
        raise InvalidParameterError(name, value, f"must have magnitude <= {max_abs:g}")
    return x


class _ShortInt(int):
    """An integer whose repr is shortened (for messages about 400-digit integers)."""

    def __repr__(self) -> str:
        return _short_int(int(self))


def positive(name: str, value: Any, allowed: str = "must be finite and > 0", *,
             max_abs: float | None = None) -> float:
    """A finite float > 0; ``allowed`` is the message when it is not positive."""
    x = real_number(name, value, max_abs=max_abs)
    if x <= 0:
        raise InvalidParameterError(name, value, allowed)
    return x


def nonnegative(name: str, value: Any, allowed: str = "must be finite and >= 0", *,
                max_abs: float | None = None) -> float:
    """A finite float >= 0; ``allowed`` is the message when it is negative."""
    x = real_number(name, value, max_abs=max_abs)
    if x < 0:
        raise InvalidParameterError(name, value, allowed)
    return x


def integer(name: str, value: Any, *, minimum: int | None = None, maximum: int | None = None,
            allowed: str | None = None) -> int:
    """An ``int`` (or numpy integer) in ``[minimum, maximum]``; floats and booleans are refused.

    ``allowed`` replaces the default description of the range in messages.
    """
    if minimum is not None and maximum is not None:
        default = f"must be an integer in {minimum}..{maximum}"
    elif minimum is not None:
        default = f"must be an integer >= {minimum}"
    elif maximum is not None:
        default = f"must be an integer <= {maximum}"
    else:
        default = "must be an integer"
    text = allowed or default
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        why = _kind(value) or f"not {type(value).__name__}"
        raise InvalidParameterError(name, value, f"{text} ({why})")
    n = int(value)
    if (minimum is not None and n < minimum) or (maximum is not None and n > maximum):
        raise InvalidParameterError(name, _ShortInt(n), text)
    return n


def _array(name: str, value: Any, dtype: type, what: str) -> np.ndarray:
    if isinstance(value, str | bytes):
        raise InvalidParameterError(name, value, f"must be {what}, not a string")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidParameterError(name, value, f"must be {what} (a rectangular array)") from exc
    kind = raw.dtype.kind
    if kind == "b":
        raise InvalidParameterError(name, value, f"must be {what}, not booleans")
    if kind == "c" and dtype is float:
        raise InvalidParameterError(name, value, f"must be {what}, not complex numbers")
    if kind == "O":  # mixed or huge Python ints: check every entry
        flat = raw.reshape(-1)
        check = complex_number if dtype is complex else real_number
        items = [check(f"{name}[{i}]", v) for i, v in enumerate(flat.tolist())]
        return np.array(items, dtype=dtype).reshape(raw.shape)
    if kind not in "iufc":
        raise InvalidParameterError(name, value, f"must be {what}")
    return np.array(raw, dtype=dtype, copy=True)


def _shaped(name: str, arr: np.ndarray, value: Any, ndim: int | tuple[int, ...] | None,
            shape: tuple[int | None, ...] | None, min_size: int,
            max_abs: float | None) -> np.ndarray:
    if ndim is not None:
        dims = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if arr.ndim not in dims:
            wanted = " or ".join(f"{d}-D" for d in dims)
            raise InvalidParameterError(
                name, value, f"must be a {wanted} array (got {arr.ndim}-D, shape {arr.shape}; "
                "nothing is reshaped)"
            )
    if shape is not None and (
        arr.ndim != len(shape)
        or any(want is not None and got != want for got, want in zip(arr.shape, shape, strict=True))
    ):
        wanted = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
        raise InvalidParameterError(name, value, f"must have shape {wanted} (got {arr.shape})")
    if arr.size < min_size:
        raise InvalidParameterError(name, value, f"must have at least {min_size} entries")
    finite = np.isfinite(arr)
    if not np.all(finite):
        bad = tuple(int(i) for i in np.argwhere(~finite)[0])
        raise InvalidParameterError(name, value, f"every entry must be finite (entry {bad} is "
                                    f"{arr[bad]!r})")
    if max_abs is not None and arr.size and float(np.max(np.abs(arr))) > max_abs:
        raise InvalidParameterError(name, value, f"every entry must have magnitude <= "
                                    f"{max_abs:g}")
    return arr


def real_array(name: str, value: Any, *, ndim: int | tuple[int, ...] | None = None,
               shape: tuple[int | None, ...] | None = None, min_size: int = 0,
               max_abs: float | None = None, what: str = "an array of real numbers") -> np.ndarray:
    """A fresh float array of finite entries with exactly the dimensions asked for.

    Parameters
    ----------
    name : str
        The parameter as the caller wrote it.
    value : array_like
        Real numbers (booleans, strings, complex numbers and ragged nestings are refused).
    ndim : int or tuple of int, optional
        Allowed numbers of dimensions (a scalar is 0-D).
    shape : tuple, optional
        The exact shape (``None`` entries match any length).
    min_size : int
        Fewest entries.
    max_abs : float, optional
        Largest magnitude allowed.
    what : str
        What the parameter is, for messages (``"a 1-D array of times"``).
    """
    return _shaped(name, _array(name, value, float, what), value, ndim,
                   shape, min_size, max_abs)


def complex_array(name: str, value: Any, *, ndim: int | tuple[int, ...] | None = None,
                  shape: tuple[int | None, ...] | None = None, min_size: int = 0,
                  max_abs: float | None = None) -> np.ndarray:
    """Like :func:`real_array`, for complex entries (real ones are accepted)."""
    return _shaped(name, _array(name, value, complex, "an array of numbers"), value, ndim,
                   shape, min_size, max_abs)


def complex_number(name: str, value: Any, *, max_abs: float | None = None) -> complex:
    """A finite complex number (real numbers are accepted; booleans and strings are not)."""
    if isinstance(value, complex | np.complexfloating):
        z = complex(value)
        if not (math.isfinite(z.real) and math.isfinite(z.imag)):
            raise InvalidParameterError(name, value, "must be finite")
        if max_abs is not None and abs(z) > max_abs:
            raise InvalidParameterError(name, value, f"must have magnitude <= {max_abs:g}")
        return z
    return complex(real_number(name, value, max_abs=max_abs))


def grid(name: str, value: Any, *, minimum: float = 0.0, strict: bool = True,
         limits: Limits | None = None, what: str = "frequencies") -> np.ndarray:
    """A non-empty 1-D grid (a scalar is one point) of finite values above ``minimum``.

    Its size is bounded by ``limits.max_grid_points`` (:class:`~smithpred.errors.WorkLimitError`)
    and its magnitudes by :data:`MAX_PHYSICAL`.
    """
    arr = np.atleast_1d(real_array(name, value, ndim=(0, 1), min_size=1, max_abs=MAX_PHYSICAL,
                                   what=f"an array of {what}"))
    bad = arr <= minimum if strict else arr < minimum
    if np.any(bad):
        word = ">" if strict else ">="
        raise InvalidParameterError(name, value, f"every entry must be {word} {minimum:g}")
    count(name, arr.size, "max_grid_points", "grid points", limits, "use fewer points")
    return arr


def count(name: str, size: float, field: str, unit: str, limits: Limits | None = None,
          hint: str = "") -> None:
    """Refuse (:class:`~smithpred.errors.WorkLimitError`) a ``size`` above ``limits.<field>``."""
    lim = limits_of(limits)
    check_work(name, size, size, getattr(lim, field), unit,
               hint + ("; " if hint else "") + f"or raise Limits.{field}")


def limits_of(limits: Any) -> Limits:
    """``limits`` itself, or the defaults for None; anything else is refused."""
    if limits is None:
        return DEFAULT_LIMITS
    if not isinstance(limits, Limits):
        raise InvalidParameterError("limits", limits, "must be a smithpred.Limits or None")
    return limits
