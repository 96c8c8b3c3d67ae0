"""Parameter families of the flexible arm for robustness studies (thesis 3.3,
``docs/math/robust-stability.md``).

A :class:`PlantFamily` holds a nominal :class:`~smithpred.FlexibleArm` and a table of parameter
values (one row per member, one column per parameter name of
:meth:`~smithpred.FlexibleArm.parameters`). The thesis varies each of the 8 parameters of
(3.1)-(3.2) by ±20% (:func:`one_at_a_time`); :func:`corners` takes all ``2^8`` combined corners of
that box and :func:`monte_carlo` uniform samples of it. ±20% moves ω̃1 = 115 above ω1 = 125 and
ω0 = 95 above ω̃1, against the modelling assumption of (2.2): the members are still valid plants,
and the :class:`~smithpred.errors.ModellingAssumptionWarning` this raises is expected and not
shown when members are built here.

:func:`arm_response` evaluates ``P(s) = K/s · R0(s) · e^(−Td s)`` of (2.2) for all members at once
(the closed form of each second-order section), which the sweeps use instead of building one
DelayLTI per member.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import complex_array, count, integer, real_array, real_number
from ..errors import InvalidParameterError, InvalidSystemError, ModellingAssumptionWarning
from ..limits import Limits, check_memory
from ..plant import FlexibleArm

__all__ = ["PlantFamily", "arm_response", "corners", "monte_carlo", "one_at_a_time"]


@dataclass(frozen=True, eq=False)
class PlantFamily:
    """Members of a parametric family of flexible arms.

    Attributes
    ----------
    nominal : FlexibleArm
    names : tuple of str
        Parameter names (columns of ``values``), as in :meth:`FlexibleArm.parameters`.
    values : numpy.ndarray
        ``(members, parameters)`` table.
    labels : tuple of str
        One label per member (e.g. ``"K +20%"``).
    """

    nominal: FlexibleArm
    names: tuple[str, ...]
    values: np.ndarray
    labels: tuple[str, ...]

    def __repr__(self) -> str:
        from .._summary import compact_repr

        return compact_repr(self)

    def __len__(self) -> int:
        return self.values.shape[0]

    def member(self, i: int) -> FlexibleArm:
        """Member ``i`` as a FlexibleArm (the expected modelling-assumption warning silenced)."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ModellingAssumptionWarning)
            return self.nominal.with_parameters(**dict(zip(self.names, map(float, self.values[i]),
                                                           strict=True)))

    def plants(self) -> list[FlexibleArm]:
        """All members as FlexibleArms."""
        return [self.member(i) for i in range(len(self))]


def _nominal(nominal: Any) -> tuple[FlexibleArm, tuple[str, ...], np.ndarray]:
    if not isinstance(nominal, FlexibleArm):
        raise InvalidSystemError(
            f"a parameter family needs a FlexibleArm nominal plant; got {type(nominal).__name__}"
        )
    params = nominal.parameters()
    return nominal, tuple(params), np.array(list(params.values()), dtype=float)


def _rels(rel: Any, names: tuple[str, ...]) -> np.ndarray:
    """Relative variation per parameter: one number for all, or a mapping by name (missing
    names and 0 hold the parameter at its nominal value)."""
    if isinstance(rel, Mapping):
        unknown = sorted(set(rel) - set(names))
        if unknown:
            raise InvalidParameterError("rel", unknown[0], f"known parameters are {names}")
        out = np.array([_number(f"rel[{n!r}]", rel.get(n, 0.0), 0.0) for n in names])
        if not np.any(out > 0):
            raise InvalidParameterError("rel", dict(rel), "at least one variation must be > 0")
        return out
    return np.full(len(names), _number("rel", rel, None))


def _number(name: str, value: Any, zero: float | None) -> float:
    r = real_number(name, value)
    if not ((r > 0 if zero is None else r >= 0) and r < 1):
        lo = "(0" if zero is None else "[0"
        raise InvalidParameterError(name, value, f"the relative variation must be in {lo}, 1)")
    return r


def _family(nominal: FlexibleArm, names, values: np.ndarray, labels) -> PlantFamily:
    values = np.array(values, dtype=float)
    for j, name in enumerate(names):
        col = values[:, j]
        if name.startswith("zeta"):
            bad = ~((col > 0) & (col < 1))
            allowed = "dampings must stay in (0, 1): reduce rel"
        elif name == "Td":
            bad = ~(col >= 0)
            allowed = "the delay must stay >= 0"
        else:
            bad = ~(col > 0)
            allowed = "gains and frequencies must stay > 0"
        if np.any(bad):
            raise InvalidParameterError(name, float(col[np.argmax(bad)]), allowed)
    values.setflags(write=False)
    return PlantFamily(nominal, tuple(names), values, tuple(labels))


def one_at_a_time(nominal: Any, rel: float | Mapping[str, float] = 0.2) -> PlantFamily:
    """Each varied parameter alone at ``(1 ± rel)`` times nominal (thesis 3.3, Fig. 3.10).

    ``rel`` is one number for every parameter or a mapping ``{name: rel}`` (names of
    :meth:`FlexibleArm.parameters`; missing names and 0 are not varied).

    Examples
    --------
    >>> import smithpred as sp
    >>> fam = sp.one_at_a_time(sp.FlexibleArm.thesis())
    >>> len(fam), fam.labels[:2]
    (16, ('K -20%', 'K +20%'))
    >>> len(sp.one_at_a_time(sp.FlexibleArm.thesis(), {"K": 0.5, "Td": 0.1}))
    4
    """
    arm, names, base = _nominal(nominal)
    r = _rels(rel, names)
    rows, labels = [], []
    for j, name in enumerate(names):
        if r[j] == 0:
            continue
        for sign in (-1.0, 1.0):
            row = base.copy()
            row[j] *= 1.0 + sign * r[j]
            rows.append(row)
            labels.append(f"{name} {'+' if sign > 0 else '-'}{100 * r[j]:g}%")
    return _family(arm, names, rows, labels)


def corners(nominal: Any, rel: float | Mapping[str, float] = 0.2, *,
            limits: Limits | None = None) -> PlantFamily:
    """All corners of the box ``nominal·(1 ± rel)`` over the varied parameters (``2^8`` for the
    thesis arm with one ``rel``); labels give the signs of the varied parameters in order.

    ``limits.max_family_size`` bounds the ``2^p`` corners (checked before anything is built)."""
    arm, names, base = _nominal(nominal)
    r = _rels(rel, names)
    varied = np.flatnonzero(r > 0)
    count("corners", 2.0 ** varied.size, "max_family_size", "plants", limits,
          f"vary fewer of the {varied.size} parameters (rel = 0 holds one fixed) or use "
          "monte_carlo")
    signs = np.zeros((2 ** varied.size, len(names)))
    signs[:, varied] = np.array(list(itertools.product((-1.0, 1.0), repeat=varied.size)))
    labels = ["".join("+" if s > 0 else "-" for s in row[varied]) for row in signs]
    return _family(arm, names, base * (1.0 + r * signs), labels)


def monte_carlo(nominal: Any, rel: float | Mapping[str, float] = 0.2, n: int = 1000,
                seed: int = 0, *, limits: Limits | None = None) -> PlantFamily:
    """``n`` samples uniform in the box ``nominal·(1 ± rel)`` (numpy ``default_rng(seed)``);
    ``limits.max_family_size`` bounds ``n``."""
    arm, names, base = _nominal(nominal)
    r = _rels(rel, names)
    n = integer("n", n, minimum=1)
    count("n", n, "max_family_size", "plants", limits, "draw fewer samples")
    rng = np.random.default_rng(integer("seed", seed, minimum=0))
    values = base * (1.0 + r * rng.uniform(-1.0, 1.0, size=(int(n), len(names))))
    return _family(arm, names, values, [f"sample {i}" for i in range(int(n))])


def arm_response(names: tuple[str, ...], values: np.ndarray, s: np.ndarray,
                 pairwise: bool = False) -> np.ndarray:
    """``P(s) = K/s · R0(s) · e^(−Td s)`` of (2.2) for every row of ``values``: ``(m, len(s))``.

    ``R0 = ω0²/(s² + 2ζ0ω0 s + ω0²) · Π_k (s²/ω̃k² + 2ζ̃k s/ω̃k + 1)/(s²/ωk² + 2ζk s/ωk + 1)``.
    With ``pairwise``, row ``i`` is evaluated at ``s[i]`` only: shape ``(m,)``.
    """
    if isinstance(names, str) or not isinstance(names, tuple | list) or not all(
            isinstance(n, str) for n in names):
        raise InvalidParameterError("names", names, "must be a tuple of parameter names")
    needed = {"K", "Td", "omega0", "zeta0"}
    if not needed <= set(names):
        raise InvalidParameterError("names", names, f"must include {sorted(needed)}")
    values = real_array("values", values, shape=(None, len(names)))
    s = complex_array("s", s, ndim=1)
    if pairwise and s.size != values.shape[0]:
        raise InvalidParameterError("s", s, f"pairwise: needs one point per row of values "
                                    f"({values.shape[0]})")
    check_memory("s", f"{s.size} points", 64.0 * s.size * (1 if pairwise else values.shape[0]))
    if pairwise:
        col = {name: values[:, j] for j, name in enumerate(names)}
    else:
        col = {name: values[:, j][:, None] for j, name in enumerate(names)}
        s = s[None, :]
    s2 = s * s
    w0, z0 = col["omega0"], col["zeta0"]
    num = (col["K"] * w0 * w0) * np.exp(-col["Td"] * s)
    den = s * (s2 + (2 * z0 * w0) * s + w0 * w0)
    k = 1
    while f"omega{k}" in col:
        wt, zt, w, z = (col[f"omega_tilde{k}"], col[f"zeta_tilde{k}"], col[f"omega{k}"],
                        col[f"zeta{k}"])
        num = num * ((s2 + (2 * zt * wt) * s + wt * wt) * (w * w / (wt * wt)))
        den = den * (s2 + (2 * z * w) * s + w * w)
        k += 1
    return num / den
