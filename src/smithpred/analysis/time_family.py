"""Time-domain robustness: exact step responses of a whole plant family (3.3, Figs. 3.13-3.14).

The thesis shows one or two perturbed step responses; :func:`family_step_responses` gives all of
them — the velocity loop of Fig. 2.2 (inputs r, d; outputs y, u) closed around every member of
a :class:`~smithpred.analysis.families.PlantFamily` (or a sequence of flexible arms), each with
its exact delay — and :class:`FamilyResponse` their spread: settling time, rise time,
overshoot, peak and peak torque per plant and their percentiles.

Only the plant block changes between members, so no DelayLTI is built per member: the
controller and the reference filter are interconnected once (one block with inputs r, y and
output u, its own delays exact), each member's plant ``K/s · R0(s)`` of (2.2) is realised
directly from its parameters (a chain of second-order sections, all members at once), and the
loop's LFT matrices are assembled from the two:

    x = [x_c; x_p],  u = C_c x_c + D_r r + D_y w_p + D_w w_c,   x_p' = A_p x_p + B_p (u + d),
    y = w_p(t) = z_p(t − Td) with z_p = C_p x_p,

the plant's delay being one more delay channel. :mod:`smithpred.simulate.batch` then runs all
members in one compiled loop with the internal step, discretisation and recursion
:func:`smithpred.step_response` would use for each alone, so each response agrees with
``step_response(velocity_loop(member, controller, H), t)`` to rounding. With ``executor`` (any
``concurrent.futures.Executor``, e.g. a process pool or Dask's ``Client.get_executor()``) the
members are split in chunks run in parallel; the results are identical to a serial run.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from math import ceil
from typing import Any

import numpy as np

from .._checks import positive
from ..design.smith import controller_block
from ..errors import InvalidParameterError, InvalidSystemError
from ..limits import DEFAULT_LIMITS, Limits, check_memory, check_work
from ..lti import DelayLTI, as_delay_lti, connect, gain, lower_distributed
from ..plant import FlexibleArm
from ..simulate.batch import Members, simulate_members
from ..simulate.core import DEFAULT_TOL, _time_grid
from ..simulate.metrics import step_info
from .families import PlantFamily

__all__ = ["FamilyResponse", "FamilyStepInfo", "family_step_responses"]


@dataclass(frozen=True)
class FamilyStepInfo:
    """Step characteristics over a family (one entry per plant, or per percentile).

    Attributes
    ----------
    settling_time, rise_time : numpy.ndarray
        Seconds (nan where the response does not settle or cross within the horizon).
    overshoot_pct : numpy.ndarray
        Percent of the final value.
    peak : numpy.ndarray
        Largest ``|y|``.
    peak_torque : numpy.ndarray
        Largest ``|u|`` (the torque demand).
    """

    settling_time: np.ndarray
    rise_time: np.ndarray
    overshoot_pct: np.ndarray
    peak: np.ndarray
    peak_torque: np.ndarray

    def as_dict(self) -> dict[str, list[float]]:
        """Plain lists by field name (for JSON)."""
        return {name: np.asarray(getattr(self, name)).tolist() for name in _FIELDS}


_FIELDS = ("settling_time", "rise_time", "overshoot_pct", "peak", "peak_torque")


@dataclass(frozen=True, eq=False)
class FamilyResponse:
    """Step responses of the velocity loop over a plant family.

    Attributes
    ----------
    t : numpy.ndarray
        Output times (s).
    y : numpy.ndarray
        ``(n_plants, n_outputs, len(t))``; outputs ``output_names`` = ("y", "u").
    input : str
        The input stepped ("r" or "d").
    labels : tuple of str
        One label per plant.
    internal_steps : numpy.ndarray
        Internal step (s) of each plant's simulation.
    output_names : tuple of str
    """

    t: np.ndarray
    y: np.ndarray
    input: str
    labels: tuple[str, ...]
    internal_steps: np.ndarray
    output_names: tuple[str, ...] = ("y", "u")

    def output(self, key: str) -> np.ndarray:
        """``(n_plants, len(t))`` responses of one output ("y" or "u")."""
        if key not in self.output_names:
            raise InvalidParameterError("key", key, f"known outputs are {self.output_names}")
        return self.y[:, self.output_names.index(key)]

    def step_info(self, settling_band: float = 0.02,
                  steady_state: float | None = None) -> FamilyStepInfo:
        """Per-plant characteristics of the velocity ``y`` (see :func:`smithpred.step_info`)
        and the peak torque ``max |u|``. For a step of d (y returns to 0) only the peaks are
        defined: settling time, rise time and overshoot are nan."""
        y, u = self.output("y"), self.output("u")
        if self.input == "r":
            infos = [step_info(self.t, row, settling_band, steady_state) for row in y]
            out = {name: np.array([getattr(i, name) for i in infos]) for name in _FIELDS[:4]}
        else:
            out = {name: np.full(y.shape[0], np.nan) for name in _FIELDS[:3]}
            out["peak"] = np.max(np.abs(y), axis=1)
        out["peak_torque"] = np.max(np.abs(u), axis=1)
        for arr in out.values():
            arr.setflags(write=False)
        return FamilyStepInfo(**out)

    def percentiles(self, q: Any, settling_band: float = 0.02,
                    steady_state: float | None = None) -> FamilyStepInfo:
        """Percentiles ``q`` (in [0, 100]) of each characteristic over the plants (nan-aware).

        Examples
        --------
        >>> import numpy as np, smithpred as sp
        >>> arm = sp.FlexibleArm.thesis()
        >>> d = sp.design.constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
        >>> cv = sp.SmithPredictor(d, 20.0, 0.2, modes_hat=arm, eps=1e-3)
        >>> fam = sp.family_step_responses(cv, sp.monte_carlo(arm, 0.2, n=8, seed=1),
        ...                                np.linspace(0, 20, 2001), H=sp.reference_filter(0.48))
        >>> fam.y.shape
        (8, 2, 2001)
        >>> p = fam.percentiles([0, 100])
        >>> bool(p.settling_time[0] < 5.25 < p.settling_time[1])  # nominal 5.25 s (3.2.1)
        True
        """
        qq = np.atleast_1d(np.asarray(q, dtype=float))
        if qq.ndim != 1 or not np.all((qq >= 0) & (qq <= 100)):
            raise InvalidParameterError("q", q, "percentiles must lie in [0, 100]")
        info = self.step_info(settling_band, steady_state)
        return FamilyStepInfo(**{name: np.nanpercentile(getattr(info, name), qq)
                                 for name in _FIELDS})


def _table(plants: Any) -> tuple[tuple[str, ...], np.ndarray, tuple[str, ...]]:
    """Parameter names, ``(members, parameters)`` values and labels of the plants."""
    if isinstance(plants, PlantFamily):
        return plants.names, np.asarray(plants.values, dtype=float), plants.labels
    if isinstance(plants, (str, bytes)) or not isinstance(plants, Sequence) or not plants:
        raise InvalidParameterError("plants", plants,
                                    "must be a PlantFamily or a non-empty sequence of FlexibleArm")
    rows, names = [], None
    for i, arm in enumerate(plants):
        if not isinstance(arm, FlexibleArm):
            raise InvalidParameterError(f"plants[{i}]", arm, "must be a FlexibleArm")
        params = arm.parameters()
        if names is None:
            names = tuple(params)
        elif tuple(params) != names:
            raise InvalidParameterError(
                f"plants[{i}]", arm, f"every arm needs the same modes as plants[0] ({names})")
        rows.append(list(params.values()))
    return names, np.array(rows, dtype=float), tuple(f"plant {i}" for i in range(len(rows)))


def _arm_state_space(names: tuple[str, ...], values: np.ndarray):
    """``K/s · R0(s)`` of (2.2) for every member: ``A (m, n, n)``, ``B (m, n)``, ``C (m, n)``.

    The sections in series: the integrator K/s, the rigid mode ω0²/(s² + 2ζ0ω0 s + ω0²) and
    each flexible mode (ωk²/ω̃k²)(s² + 2ζ̃kω̃k s + ω̃k²)/(s² + 2ζkωk s + ωk²), each in controllable
    form; ``cur`` is the running section output as a row over the states.
    """
    col = {name: values[:, j] for j, name in enumerate(names)}
    nmodes = sum(1 for name in names if name.startswith("omega_tilde"))
    m, n = values.shape[0], 3 + 2 * nmodes
    A, B, cur = np.zeros((m, n, n)), np.zeros((m, n)), np.zeros((m, n))
    B[:, 0] = 1.0
    cur[:, 0] = col["K"]
    w0, z0 = col["omega0"], col["zeta0"]
    A[:, 1, 2] = 1.0
    A[:, 2, 1], A[:, 2, 2] = -w0 * w0, -2.0 * z0 * w0
    A[:, 2, :] += cur
    cur = np.zeros((m, n))
    cur[:, 1] = w0 * w0
    for k in range(1, nmodes + 1):
        wt, zt, w, z = (col[f"omega_tilde{k}"], col[f"zeta_tilde{k}"], col[f"omega{k}"],
                        col[f"zeta{k}"])
        e, f = 1 + 2 * k, 2 + 2 * k
        c = (w * w) / (wt * wt)
        A[:, e, f] = 1.0
        A[:, f, e], A[:, f, f] = -w * w, -2.0 * z * w
        A[:, f, :] += cur
        new = c[:, None] * cur
        new[:, e] += c * (wt * wt - w * w)
        new[:, f] += c * (2.0 * zt * wt - 2.0 * z * w)
        cur = new
    return A, B, cur


def _controller_part(controller: Any, H: Any) -> DelayLTI:
    """The loop without the plant: inputs (r, y), output u (the reference filter inside; distributed
    delays lowered to an integrator and a point delay for the compiled loop)."""
    Hs = gain(1.0) if H is None else as_delay_lti(H)
    if not Hs.is_siso:
        raise InvalidSystemError(f"the reference filter H must be SISO; shape {Hs.shape}")
    C = controller_block(controller).with_names(["e_r", "e_y"], ["u"])
    return lower_distributed(connect([Hs.with_names(["r"], ["r_f"]), C], [("r_f", "e_r")],
                                     inputs=["r", "e_y"], outputs=["u"]))


def _loop_members(K: DelayLTI, names: tuple[str, ...], values: np.ndarray) -> Members:
    """The LFT matrices of the velocity loop around every member (module docstring)."""
    Ap, Bp, Cp = _arm_state_space(names, values)
    Td = values[:, names.index("Td")]
    m, npl = Bp.shape
    nk, nwk = K.nstates, K.ndelays
    n, nw = nk + npl, nwk + 1
    Dr, Dy, Dw = K.D11[0, 0], K.D11[0, 1], K.D12[0]
    Ck = K.C1[0]
    A = np.zeros((m, n, n))
    A[:, :nk, :nk] = K.A
    A[:, nk:, :nk] = Bp[:, :, None] * Ck[None, None, :]
    A[:, nk:, nk:] = Ap
    B1 = np.zeros((m, n, 2))
    B1[:, :nk, 0] = K.B1[:, 0]
    B1[:, nk:, 0] = Bp * Dr
    B1[:, nk:, 1] = Bp
    B2 = np.zeros((m, n, nw))
    B2[:, :nk, :nwk] = K.B2
    B2[:, :nk, nwk] = K.B1[:, 1]
    B2[:, nk:, :nwk] = Bp[:, :, None] * Dw[None, None, :]
    B2[:, nk:, nwk] = Bp * Dy
    C1 = np.zeros((m, 2, n))
    C1[:, 1, :nk] = Ck
    D11 = np.zeros((m, 2, 2))
    D11[:, 1, 0] = Dr
    D12 = np.zeros((m, 2, nw))
    D12[:, 0, nwk] = 1.0
    D12[:, 1, :nwk] = Dw
    D12[:, 1, nwk] = Dy
    C2 = np.zeros((m, nw, n))
    C2[:, :nwk, :nk] = K.C2
    C2[:, nwk, nk:] = Cp
    D21 = np.zeros((m, nw, 2))
    D21[:, :nwk, 0] = K.D21[:, 0]
    D22 = np.zeros((m, nw, nw))
    D22[:, :nwk, :nwk] = K.D22
    D22[:, :nwk, nwk] = K.D21[:, 1]
    tau = np.zeros((m, nw))
    tau[:, :nwk] = K.tau
    tau[:, nwk] = Td
    return Members(A=A, B1=B1, B2=B2, C1=C1, C2=C2, D11=D11, D12=D12, D21=D21, D22=D22,
                   tau=tau)


@dataclass(frozen=True)
class _Chunk:
    """One chunk of a family run (picklable: what a worker process needs)."""

    K: DelayLTI
    names: tuple[str, ...]
    values: np.ndarray
    t: np.ndarray
    dt: float
    u: np.ndarray
    tol: float
    limits: Limits | None


def _run_chunk(chunk: _Chunk) -> tuple[np.ndarray, np.ndarray]:
    members = _loop_members(chunk.K, chunk.names, chunk.values)
    return simulate_members(members, chunk.t, chunk.dt, chunk.u, tol=chunk.tol,
                            limits=chunk.limits)


def family_step_responses(controller: Any, plants: Any, t: Any, *, H: Any = None,
                          input: str = "r", executor: Any = None,
                          progress: Callable[[int, int], Any] | None = None,
                          tol: float = DEFAULT_TOL,
                          limits: Limits | None = None) -> FamilyResponse:
    """Exact unit-step responses of the velocity loop (Fig. 2.2) for every plant of a family.

    Parameters
    ----------
    controller : velocity controller
        E.g. :class:`smithpred.SmithPredictor` (anything :func:`smithpred.velocity_loop` takes).
    plants : PlantFamily or sequence of FlexibleArm
        The true plants (members with the same number of flexible modes).
    t : array_like
        Output times: uniform from 0.
    H : system-like, optional
        Reference filter (default 1).
    input : {"r", "d"}
        The input stepped: the reference, or a torque disturbance at the plant input.
    executor : concurrent.futures.Executor, optional
        Runs chunks of members in parallel (``map``); results identical to a serial run.
    progress : callable, optional
        ``progress(done, total)`` after each chunk (and each batch when serial).
    tol : float
        Step-choice tolerance, as in :func:`smithpred.simulate`.
    limits : smithpred.Limits, optional
        Bounds on the plants, the internal steps of each simulation and the memory.

    Returns
    -------
    FamilyResponse

    Raises
    ------
    InvalidParameterError
        For bad plants, times, input or tol.
    WorkLimitError
        Before any simulation, when the family, a member's internal steps or the memory
        exceed ``limits``.
    """
    names, values, labels = _table(plants)
    if input not in ("r", "d"):
        raise InvalidParameterError("input", input, "must be 'r' or 'd'")
    if np.any(values[:, names.index("Td")] <= 0):
        raise InvalidParameterError("plants", "a member with Td = 0",
                                    "every plant delay must be > 0 for the exact loop")
    tol = positive("tol", tol)
    grid, dt = _time_grid(t)
    u = np.zeros((2, grid.size))
    u[0 if input == "r" else 1] = 1.0
    K = _controller_part(controller, H)
    npm = values.shape[0]
    lim = DEFAULT_LIMITS if limits is None else limits
    check_work("plants", npm, npm, lim.max_family_size, "plants",
               "split the family or raise Limits.max_family_size")
    check_memory("plants", npm, 8.0 * npm * 2 * grid.size, limits,
                 "use fewer plants or output points, or raise Limits.max_memory_bytes")
    if executor is None:
        members = _loop_members(K, names, values)
        Y, steps = simulate_members(members, grid, dt, u, tol=tol, limits=limits,
                                    progress=progress)
    else:
        size = min(512, max(16, ceil(npm / 16)))
        chunks = [_Chunk(K, names, values[i:i + size], grid, dt, u, tol, limits)
                  for i in range(0, npm, size)]
        parts, done = [], 0
        for part in executor.map(_run_chunk, chunks):
            parts.append(part)
            done += part[0].shape[0]
            if progress is not None:
                progress(done, npm)
        Y = np.concatenate([p[0] for p in parts])
        steps = np.concatenate([p[1] for p in parts])
    for arr in (Y, steps):
        arr.setflags(write=False)
    return FamilyResponse(t=grid, y=Y, input=input, labels=tuple(labels), internal_steps=steps)
