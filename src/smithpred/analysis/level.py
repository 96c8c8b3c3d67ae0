"""The largest uniform uncertainty level a controller tolerates (thesis 3.3,
``docs/math/robust-stability.md``).

For a level ρ, every parameter of the nominal arm is moved by ±ρ (one at a time, the thesis's
family of Fig. 3.10, or all ``2^p`` corners). :func:`stability_level` bisects ρ on
``[0, rho_max]`` for the largest level at which every member is *exactly* stable
(:func:`~smithpred.robust_stability`'s verdicts) and, separately, at which the small-gain
condition (3.6) holds for every member. Stability need not be monotonic in ρ: the result is a
level where the test passes with a failing level within ``tol`` above it (or ``rho_max``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .._checks import positive
from ..errors import InvalidParameterError
from .families import corners, one_at_a_time
from .uncertainty import robust_stability

__all__ = ["StabilityLevel", "stability_level"]


@dataclass(frozen=True)
class StabilityLevel:
    """Largest uniform relative uncertainty levels (bisection, see the module docstring).

    Attributes
    ----------
    exact : float
        Every member exactly stable up to this level.
    small_gain : float
        (3.6) holds for every member up to this level.
    """

    exact: float
    small_gain: float


def _bisect(test, rho_max: float, tol: float) -> float:
    if test(rho_max):
        return rho_max
    lo, hi = 0.0, rho_max
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if test(mid):
            lo = mid
        else:
            hi = mid
    return lo


def stability_level(controller: Any, nominal: Any, *, family: str = "one_at_a_time",
                    rho_max: float = 0.9, tol: float = 0.01) -> StabilityLevel:
    """Largest ρ for which ±ρ on every parameter keeps the loop stable (exactly, and by (3.6)).

    Parameters
    ----------
    controller, nominal
        As for :func:`smithpred.robust_stability`.
    family : {"one_at_a_time", "corners"}
    rho_max : float
        Upper end of the search, in (0, 1).
    tol : float
        Width of the final bracket.

    Examples
    --------
    >>> import smithpred as sp
    >>> arm = sp.FlexibleArm.thesis()
    >>> cv = sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0, modes_hat=arm)
    >>> lvl = sp.stability_level(cv, arm, tol=0.05)
    >>> 0.2 <= lvl.small_gain <= lvl.exact
    True
    """
    if family not in ("one_at_a_time", "corners"):
        raise InvalidParameterError("family", family, "one of 'one_at_a_time', 'corners'")
    rho_max = positive("rho_max", rho_max)
    if not rho_max < 1:
        raise InvalidParameterError("rho_max", rho_max, "must be < 1")
    tol = positive("tol", tol)
    make = one_at_a_time if family == "one_at_a_time" else corners
    cache: dict[float, Any] = {}

    def result(rho: float):
        if rho not in cache:
            cache[rho] = robust_stability(controller, nominal, make(nominal, rho), curves=False)
        return cache[rho]

    return StabilityLevel(exact=_bisect(lambda r: result(r).all_stable, rho_max, tol),
                          small_gain=_bisect(lambda r: result(r).robustly_stable, rho_max, tol))
