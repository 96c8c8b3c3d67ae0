"""A stable rational bound W(s) of the multiplicative uncertainty of a plant family (3.5).

For a family of true plants ``P_i = P0 (1 + Δm_i)`` the envelope ``ℓ(ω) = max_i |Δm_i(jω)|`` is
what the robust-stability test (3.6) and the robust design of Q (:mod:`smithpred.design.robust`)
need. :func:`uncertainty_weight` returns a stable, minimum-phase rational

    W(s) = k · Π_{i=1..n} (s/z_i + 1)/(s/p_i + 1),   z_i, p_i > 0,

with ``|W(jω)| >= ℓ(ω)`` on a dense grid and at ω → ∞ (``ℓ(∞)`` from the members' high-frequency
gains: ``|Δm_i|`` tends to a circle of radius ``|c_i|`` about −1, so ``ℓ(∞) = 1 + max |c_i|``
where the delays differ and ``|c_i − 1|`` where they do not).

Method: the corner frequencies ``log z_i, log p_i`` and ``log k`` minimise the mean of
``(log|W| − log ℓ)²`` subject to ``log|W| >= log ℓ`` on a 400-point fitting grid (SLSQP, started
from corners spread over the band where ℓ changes); then ``k`` is raised by the largest ratio
``ℓ/|W|`` on a 20 000-point grid over ``[10^-3, 10^5]`` rad/s (its largest local maxima zoomed
into, since the members' resonance peaks are narrow) and by the high-frequency requirement, so
the bound holds by construction, not only where it was fitted.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..errors import InvalidParameterError, InvalidSystemError
from ..plant import FlexibleArm
from .families import PlantFamily, arm_response

__all__ = ["uncertainty_envelope", "uncertainty_weight"]

#: The verification grid of the bound (rad/s).
CHECK_GRID = np.geomspace(1e-3, 1e5, 20000)


def _family(nominal: Any, family: Any) -> PlantFamily:
    if not isinstance(nominal, FlexibleArm):
        raise InvalidSystemError(f"nominal must be a FlexibleArm; got {type(nominal).__name__}")
    if not isinstance(family, PlantFamily):
        raise InvalidSystemError("family must be a PlantFamily (sp.one_at_a_time, sp.corners, "
                                 f"sp.monte_carlo); got {type(family).__name__}")
    if family.names != tuple(nominal.parameters()):
        raise InvalidParameterError("family", f"a family with parameters {family.names}",
                                    "must be a family of the nominal plant's type (parameters "
                                    f"{tuple(nominal.parameters())})")
    return family


def uncertainty_envelope(nominal: Any, family: Any, omega: Any) -> np.ndarray:
    """``max_i |Δm_i(jω)|`` over the members of ``family`` at the frequencies ``omega``."""
    fam = _family(nominal, family)
    w = np.asarray(omega, dtype=float).reshape(-1)
    p = nominal.parameters()
    P0 = arm_response(tuple(p), np.array([list(p.values())]), 1j * w)[0]
    env = np.zeros(w.size)
    for rows in np.array_split(np.arange(len(fam)), max(1, len(fam) // 64)):
        dm = arm_response(fam.names, fam.values[rows], 1j * w) / P0[None, :] - 1.0
        env = np.maximum(env, np.max(np.abs(dm), axis=0))
    return env


def _high_frequency(nominal: FlexibleArm, fam: PlantFamily) -> float:
    """``lim sup_{ω→∞} max_i |Δm_i(jω)|`` from the members' high-frequency gains."""
    def gain(values: np.ndarray) -> np.ndarray:
        col = {n: values[:, j] for j, n in enumerate(fam.names)}
        g = col["K"] * col["omega0"] ** 2
        k = 1
        while f"omega{k}" in col:
            g = g * (col[f"omega{k}"] / col[f"omega_tilde{k}"]) ** 2
            k += 1
        return g

    p = nominal.parameters()
    c = gain(fam.values) / gain(np.array([list(p.values())]))[0]
    same = np.abs(fam.values[:, fam.names.index("Td")] - p["Td"]) == 0
    return float(np.max(np.where(same, np.abs(c - 1.0), 1.0 + np.abs(c))))


def _log_mag(theta: np.ndarray, w: np.ndarray, n: int) -> np.ndarray:
    z, p = np.exp(theta[1:1 + n]), np.exp(theta[1 + n:])
    x = w[:, None]
    return theta[0] + 0.5 * np.sum(np.log1p((x / z) ** 2) - np.log1p((x / p) ** 2), axis=1)


def _worst_ratio(nominal: FlexibleArm, fam: PlantFamily, theta: np.ndarray, n: int) -> float:
    """``max_ω ℓ(ω)/|W(jω)|`` on :data:`CHECK_GRID`, its 16 largest local maxima zoomed into
    (4 rounds of 17 points: the resonance peaks of the members are narrow)."""
    def ratio(w: np.ndarray) -> np.ndarray:
        return uncertainty_envelope(nominal, fam, w) / np.exp(_log_mag(theta, w, n))

    w = CHECK_GRID
    r = ratio(w)
    i = np.flatnonzero((r[1:-1] >= r[:-2]) & (r[1:-1] >= r[2:])) + 1
    i = i[np.argsort(-r[i])[:16]]
    best = float(np.max(r))
    lo, hi = np.log(w[i - 1]), np.log(w[i + 1])
    t = np.linspace(0.0, 1.0, 17)
    for _ in range(4):
        x = lo[:, None] + (hi - lo)[:, None] * t[None, :]
        rx = ratio(np.exp(x).ravel()).reshape(x.shape)
        best = max(best, float(np.max(rx)))
        centre = x[np.arange(x.shape[0]), np.argmax(rx, axis=1)]
        step = (hi - lo) / 16
        lo, hi = centre - step, centre + step
    return best


def uncertainty_weight(nominal: Any, family: Any, order: int = 4):
    """A stable rational ``W(s)`` with ``|W(jω)| >= max_i |Δm_i(jω)|`` over ``family`` (3.5).

    Parameters
    ----------
    nominal : FlexibleArm
        The nominal plant ``P0``.
    family : PlantFamily
        E.g. :func:`smithpred.one_at_a_time` or :func:`smithpred.corners` of ``nominal``.
    order : int
        Number of lead/lag sections (the degree of W), 1 to 8.

    Returns
    -------
    control.TransferFunction
        Stable and minimum phase (see the module docstring for the form).

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> arm = sp.FlexibleArm.thesis()
    >>> W = sp.uncertainty_weight(arm, sp.one_at_a_time(arm, 0.2), order=3)
    >>> w = np.geomspace(1e-2, 1e4, 500)
    >>> env = sp.analysis.weight.uncertainty_envelope(arm, sp.one_at_a_time(arm, 0.2), w)
    >>> bool(np.all(np.abs(W(1j * w)) >= env))
    True
    """
    import control

    fam = _family(nominal, family)
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 1 <= order <= 8:
        raise InvalidParameterError("order", order, "must be an integer from 1 to 8")
    n = int(order)
    w = np.geomspace(1e-3, 1e5, 400)
    target = np.log(np.maximum(uncertainty_envelope(nominal, fam, w), 1e-12))
    hf = _high_frequency(nominal, fam)
    changing = w[np.abs(np.gradient(target, np.log(w))) > 0.05]
    lo, hi = (changing.min(), changing.max()) if changing.size else (1.0, 10.0)
    corners = np.geomspace(lo, hi, 2 * n + 2)[1:-1]
    theta0 = np.r_[target[0] + 1.0, np.log(corners[0::2]), np.log(corners[1::2])]
    res = minimize(
        lambda th: float(np.mean((_log_mag(th, w, n) - target) ** 2)), theta0, method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda th: _log_mag(th, w, n) - target},
                     {"type": "ineq",
                      "fun": lambda th: _log_mag(th, w[-1:] * 1e6, n) - np.log(hf)}],
        options={"maxiter": 300})
    theta = res.x if np.all(np.isfinite(res.x)) else theta0
    z, p = np.exp(theta[1:1 + n]), np.exp(theta[1 + n:])
    k_inf = float(np.exp(theta[0]) * np.prod(p / z))
    scale = max(1.0, _worst_ratio(nominal, fam, theta, n), hf / k_inf) * (1.0 + 1e-6)
    num, den = np.array([1.0]), np.array([1.0])
    for zi, pi in zip(z, p, strict=True):
        num = np.polymul(num, [1.0 / zi, 1.0])
        den = np.polymul(den, [1.0 / pi, 1.0])
    return control.tf(scale * np.exp(theta[0]) * num, den)
