"""Multiplicative uncertainty and robust stability of parameter families (thesis (3.5)-(3.6)).

A true plant ``P = P0 (1 + Δm)`` (3.5) has ``Δm(jω) = P(jω)/P0(jω) − 1``
(``docs/math/robust-stability.md``). The
nominal controller keeps it stable if ``|Δm(jω)| < 1/|T0(jω)|`` for all ω (3.6), ``T0`` the
nominal complementary sensitivity ``G0/(1 + G0)`` of the feedback loop (3.3); (3.6) is a
sufficient condition (the small-gain theorem, for stable ``Δm`` with the same unstable poles).
:func:`robust_stability` checks (3.6) on a frequency grid **and** gives each member's exact
closed-loop verdict, which needs no such condition: the Nyquist count of ``L_m = P_m · C`` along
one indented path shared by the whole family (:mod:`.encirclement`), every member's response from
the closed form of (2.2) (:func:`.families.arm_response`). A member whose curve the shared path
does not resolve (an argument step above 0.5 rad where ``|L_m| ≥ 1/2``, or ``|L_m| ≥ 1/2`` at the
path's end) is decided by :func:`.stability.stability_report` on its own loop instead. Members
are split in chunks that run on any ``concurrent.futures.Executor`` (:mod:`.sweep`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import count, grid, limits_of
from ..errors import InvalidSystemError
from ..limits import Limits, check_memory
from ..lti import DelayLTI, feedback, series
from ..plant import FlexibleArm
from .encirclement import LoopPath, crossing_table, loop_path, unstable_counts
from .families import PlantFamily, arm_response
from .loops import complementary_sensitivity, feedback_path, loop_gain, plant_system
from .stability import stability_report
from .sweep import chunk_slices, run_chunks

__all__ = [
    "MultiplicativeUncertainty",
    "RobustStability",
    "multiplicative_uncertainty",
    "robust_stability",
]


@dataclass(frozen=True)
class MultiplicativeUncertainty:
    """``Δm = P/P0 − 1`` of (3.5), evaluated exactly (a delay mismatch ``Td < Td0`` would make it
    non-causal, so it is kept as a pair of systems rather than one DelayLTI).

    Attributes
    ----------
    nominal, true : DelayLTI
        ``P0`` and ``P``.
    """

    nominal: DelayLTI
    true: DelayLTI

    def __repr__(self) -> str:
        from .._summary import compact_repr

        return compact_repr(self)

    def frequency_response(self, omega: Any) -> np.ndarray:
        """``Δm(jω)`` at the frequencies ``omega`` (rad/s)."""
        w = _omega(omega)
        return self.true.frequency_response(w) / self.nominal.frequency_response(w) - 1.0

    def magnitude(self, omega: Any) -> np.ndarray:
        """``|Δm(jω)|``."""
        return np.abs(self.frequency_response(omega))


def _omega(omega: Any) -> np.ndarray:
    return grid("omega", omega)


def multiplicative_uncertainty(plant_nominal: Any, plant_true: Any) -> MultiplicativeUncertainty:
    """The multiplicative uncertainty ``Δm = P/P0 − 1`` of a true plant (3.5).

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> arm = sp.FlexibleArm.thesis()
    >>> dm = sp.multiplicative_uncertainty(arm, arm.with_parameters(K=24.0))
    >>> bool(np.allclose(dm.frequency_response([0.1, 10.0]), 0.2))   # a gain error only
    True
    """
    return MultiplicativeUncertainty(plant_system(plant_nominal), plant_system(plant_true))


@dataclass(frozen=True)
class RobustStability:
    """Per-member verdicts of the robust-stability test (3.6) and of exact stability.

    Attributes
    ----------
    labels : tuple of str
        Member labels.
    omega : numpy.ndarray
        Frequency grid of the test (3.6), rad/s.
    bound : numpy.ndarray
        ``1/|T0(jω)|`` on the grid (blue line of Fig. 3.10).
    delta : numpy.ndarray or None
        ``|Δm(jω)|`` per member, ``(members, len(omega))`` (red lines of Fig. 3.10); None when
        not kept.
    peak : numpy.ndarray
        ``max_ω |Δm(jω) T0(jω)|`` per member; (3.6) holds on the grid iff ``peak < 1``.
    small_gain : numpy.ndarray
        ``peak < 1`` (bool per member).
    stable : numpy.ndarray
        Exact closed-loop stability of each member (bool).
    """

    labels: tuple[str, ...]
    omega: np.ndarray
    bound: np.ndarray
    delta: np.ndarray | None
    peak: np.ndarray
    small_gain: np.ndarray
    stable: np.ndarray

    def __repr__(self) -> str:
        from .._summary import compact_repr

        return compact_repr(self)

    @property
    def robustly_stable(self) -> bool:
        """(3.6) holds for every member."""
        return bool(np.all(self.small_gain))

    @property
    def all_stable(self) -> bool:
        """Every member is exactly stable."""
        return bool(np.all(self.stable))


def _as_family(nominal: FlexibleArm, family: Any) -> PlantFamily:
    if isinstance(family, PlantFamily):
        return family
    if isinstance(family, Sequence) and family and all(isinstance(p, FlexibleArm)
                                                       for p in family):
        names = tuple(nominal.parameters())
        rows = []
        for p in family:
            params = p.parameters()
            if tuple(params) != names:
                raise InvalidSystemError("every member must have the nominal plant's modes")
            rows.append(list(params.values()))
        values = np.array(rows, dtype=float)
        values.setflags(write=False)
        return PlantFamily(nominal, names, values, tuple(f"member {i}" for i in range(len(rows))))
    raise InvalidSystemError(
        "family must be a PlantFamily (one_at_a_time, corners, monte_carlo) or a non-empty "
        f"sequence of FlexibleArms; got {type(family).__name__}"
    )


def robust_stability(controller: Any, nominal: Any, family: Any, omega: Any = None,
                     executor: Any = None, chunks: int | None = None,
                     curves: bool = True, *, limits: Limits | None = None) -> RobustStability:
    """Robust-stability test (3.6) and exact stability for every member of a plant family.

    Parameters
    ----------
    controller : object with ``feedback_path``
        The nominal controller.
    nominal : FlexibleArm
        The nominal plant ``P0``.
    family : PlantFamily or sequence of FlexibleArm
        E.g. :func:`smithpred.one_at_a_time`, :func:`smithpred.corners`,
        :func:`smithpred.monte_carlo`.
    omega : array_like, optional
        Grid for (3.6); default 800 points log-spaced on ``[10^-2, 10^4]`` rad/s.
    executor : concurrent.futures.Executor, optional
        Runs the member chunks.
    chunks : int, optional
        Number of chunks.
    curves : bool
        Keep every member's ``|Δm(jω)|`` (``RobustStability.delta``); large Monte Carlo runs
        may drop them (``delta`` is then None), which also saves moving them between processes.
    limits : smithpred.Limits, optional
        Bounds the family size, the grid and the memory of the curves.

    Returns
    -------
    RobustStability
    """
    if not isinstance(nominal, FlexibleArm):
        raise InvalidSystemError(f"nominal must be a FlexibleArm; got {type(nominal).__name__}")
    fam = _as_family(nominal, family)
    w = np.geomspace(1e-2, 1e4, 800) if omega is None else grid("omega", omega, limits=limits)
    count("family", len(fam), "max_family_size", "plants", limits, "use a smaller family")
    check_memory("omega", f"{w.size} frequencies x {len(fam)} plants",
                 64.0 * w.size * len(fam) * (2 if curves else 1), limits_of(limits),
                 "use fewer frequencies or plants, or curves=False")
    cfb = feedback_path(controller)
    T0 = complementary_sensitivity(nominal, controller).frequency_response(w)
    P0 = nominal.transfer_function().frequency_response(w)
    p0 = nominal.parameters()
    ratio = np.max(fam.values[:, fam.names.index("K")]) / p0["K"]
    shift = float(np.max(np.abs(fam.values[:, fam.names.index("Td")] - p0["Td"])))
    path = loop_path(loop_gain(nominal, controller), k_max=4.0 * max(ratio, 1.0),
                     extra_delay=shift)
    c_path = cfb.evaluate(path.s)
    tasks = [(fam.names, fam.values[sl], nominal, cfb, path, c_path, w, P0, T0, bool(curves))
             for sl in chunk_slices(len(fam), executor, chunks)]
    parts = run_chunks(_members, tasks, executor)
    delta = np.concatenate([p[0] for p in parts]) if curves else None
    peak = np.concatenate([p[1] for p in parts])
    stable = np.concatenate([p[2] for p in parts])
    bound = 1.0 / np.abs(T0)
    for arr in (w, bound, delta, peak, stable):
        if arr is not None:
            arr.setflags(write=False)
    small = peak < 1.0
    small.setflags(write=False)
    return RobustStability(fam.labels, w, bound, delta, peak, small, stable)


def _members(task: tuple) -> tuple[np.ndarray | None, np.ndarray, np.ndarray]:
    """(3.6) and exact verdicts for a chunk of members (module level: runs in workers)."""
    names, values, nominal, cfb, path, c_path, w, P0, T0, keep = task
    delta = arm_response(names, values, 1j * w) / P0[None, :] - 1.0
    peak = np.max(np.abs(delta * T0[None, :]), axis=1)
    curves = arm_response(names, values, path.s) * c_path[None, :]

    def refine(rows: np.ndarray, omega: np.ndarray) -> np.ndarray:
        return arm_response(names, values[rows], 1j * omega, pairwise=True) * cfb.evaluate(
            1j * omega)

    rows, gains, weights = crossing_table(curves, path, refine, (1.0, 1.0))
    z = unstable_counts(rows, gains, weights, len(values), np.ones(1), path.rhp_poles)[:, 0]
    stable = (z == 0) & (np.min(np.abs(1.0 + curves[:, path.on_axis]), axis=1) > 0)
    for i in np.flatnonzero(~_resolved(curves, path)):
        plant = PlantFamily(nominal, names, values, ("",) * len(values)).member(int(i))
        stable[i] = stability_report(feedback(series(cfb, plant.transfer_function()))).stable
    return (np.abs(delta) if keep else None), peak, stable


def _resolved(curves: np.ndarray, path: LoopPath) -> np.ndarray:
    """Members whose curve the shared path resolves (see the module docstring)."""
    axis = np.flatnonzero(path.on_axis)
    c = curves[:, axis]
    with np.errstate(invalid="ignore", divide="ignore"):
        step = np.abs(np.angle(c[:, 1:] / c[:, :-1]))
    big = np.maximum(np.abs(c[:, 1:]), np.abs(c[:, :-1])) >= 0.5
    contiguous = np.diff(axis) == 1
    bad = np.any((step > 0.5) & big & contiguous[None, :], axis=1)
    return ~bad & (np.abs(curves[:, -1]) < 0.5)
