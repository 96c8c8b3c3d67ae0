"""Exact-delay output-error fit of the arm (2.2) to time records, open or closed loop.

Open loop (torque ``u`` → velocity ``y``): the plant integrates, so a record carries an unknown
initial velocity and, with a constant torque offset, a drift. The model of the samples is

.. math::

    y(t_n) = ŷ_θ(t_n) + c + b (t_n − t_0) + e_n,

``ŷ_θ`` the response of ``P_θ`` from rest to ``u`` (taken linear between samples, as
:func:`smithpred.simulate` does) computed by the exact-delay simulator, ``c`` and ``b`` an
offset and a drift, ``e_n`` white noise. ``c`` and ``b`` enter linearly and are eliminated
(variable projection: for each θ the residual is ``y − ŷ_θ`` minus its least-squares fit by
``[1, t − t_0]``), so the optimiser sees θ only. The record must start at rest apart from that
offset (the flexible transients of a record that does not decay within a fraction of a second:
drop its first second).

Closed loop (``loop = (controller, H)``, the controller and reference filter that ran, e.g.
:class:`smithpred.SmithPredictor`): ``u`` is then the **reference** ``r`` fed to the loop and
``ŷ_θ`` the response of ``velocity_loop(P_θ, controller, H)`` from ``r`` to ``y`` (Fig. 2.2),
again exact. With measurement noise fed back by the loop the residual is the noise filtered by
the sensitivity: the estimate stays consistent, the intervals (which assume white residuals)
are then approximate.

Route: a nonparametric estimate first (:func:`.experiment.frequency_response_from_data`,
periodic when ``periods`` is given, Welch otherwise) on the lines it estimates to better than
a fifth of their size (``|Ĝ| ≥ 5 std``), in closed loop turned into the plant's
``P = T/(C_r H − C_f T)`` from the measured ``T = y/r`` and the known reference and feedback
paths ``C_r``, ``C_f``; the frequency fit of :mod:`.frequency` on it gives the starting point;
then ``scipy.optimize.least_squares`` refines θ on the output error (finite-difference
Jacobian, the bounds of :mod:`.model`). Standard deviations as in :mod:`.result`, with
``n_r − p − 2`` degrees of freedom (offset and drift).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..design.smith import controller_path, velocity_loop
from ..errors import InvalidParameterError, InvalidSystemError, SmithPredError
from ..limits import DEFAULT_LIMITS, Limits, check_work
from ..lti import as_delay_lti
from ..simulate import simulate
from .experiment import _signals, frequency_response_from_data
from .frequency import _modes, _starts, finish, fit_lines
from .model import ArmModel
from .result import Identification

__all__ = ["identify_time_response"]


def _loop(loop: Any) -> tuple[Any, Any] | None:
    if loop is None:
        return None
    if isinstance(loop, tuple):
        if len(loop) != 2:
            raise InvalidParameterError("loop", loop, "must be (controller, H) or a controller")
        controller, H = loop
    else:
        controller, H = loop, None
    controller_path(controller, "reference_path")
    controller_path(controller, "feedback_path")
    if H is not None and not as_delay_lti(H).is_siso:
        raise InvalidSystemError("loop: the reference filter H must be SISO")
    return controller, H


def _plant_lines(frd: Any, loop: tuple[Any, Any] | None) -> tuple[np.ndarray, np.ndarray,
                                                                   np.ndarray]:
    """Lines, plant response and weights of the starting fit (closed loop: P from T)."""
    w, G, std = frd.omega, frd.response, frd.std
    ok = np.isfinite(std) & (std > 0) & (np.abs(G) >= 5.0 * std)
    w, G, std = w[ok], G[ok], std[ok]
    if loop is None:
        return w, G, 1.0 / std
    controller, H = loop
    s = 1j * w
    Cr = controller_path(controller, "reference_path").evaluate(s)
    Cf = controller_path(controller, "feedback_path").evaluate(s)
    Hs = np.ones(w.size) if H is None else as_delay_lti(H).evaluate(s)
    den = Cr * Hs - Cf * G
    P = G / den
    dP = np.abs(Cr * Hs / den**2)          # |dP/dT|: first-order propagation of the error
    good = np.isfinite(P) & (np.abs(den) > 0) & np.isfinite(dP) & (dP > 0)
    return w[good], P[good], 1.0 / (dP[good] * std[good])


def identify_time_response(t: Any, u: Any, y: Any, *, n_modes: int, loop: Any = None,
                           seed: int = 0, periods: int | None = None, starts: int = 4,
                           limits: Limits | None = None) -> Identification:
    """Fit the arm (2.2) to a time record by output error with the exact-delay simulator.

    Parameters
    ----------
    t : array_like
        Uniformly spaced, increasing sample times (s).
    u : array_like
        Open loop: the torque. Closed loop (``loop`` given): the velocity reference ``r``.
    y : array_like
        The measured velocity.
    n_modes : int
        Number of flexible pairs.
    loop : (controller, H) or controller, optional
        The velocity controller (with ``reference_path`` and ``feedback_path``, e.g.
        :class:`smithpred.SmithPredictor`) and reference filter that ran; None: open loop.
    seed : int
        Seed of the starting points and of the weight's parameter draws.
    periods : int, optional
        Number of periods of a periodic input (for the starting estimate).
    starts : int
        Starting points of the frequency-domain fit that initialises the output error.
    limits : Limits, optional
        Bounds the simulated samples per model evaluation (``max_simulation_steps``).

    Returns
    -------
    Identification
        ``residuals`` are ``y − ŷ − c − b t`` per sample.

    Raises
    ------
    InvalidParameterError
        Bad times or signals (NaN, non-uniform, non-increasing), a constant input, or too little
        excitation (fewer coherent lines than twice the parameters).
    DimensionMismatchError
        Mismatched lengths.
    InvalidSystemError
        A ``loop`` that is not a controller (and filter).

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> arm = sp.FlexibleArm(K=10.0, Td=0.1, omega0=30.0, zeta0=0.2)
    >>> ms = sp.multisine(2.0, 80.0, 20.0, 0.005)
    >>> y = sp.simulate(arm.transfer_function(), ms.t, ms.u).y + 0.3   # an offset
    >>> fit = sp.identify_time_response(ms.t, ms.u, y, n_modes=0, periods=ms.periods)
    >>> round(fit.arm.K, 6), round(fit.arm.Td, 6), round(fit.arm.omega0, 5)
    (10.0, 0.1, 30.0)
    """
    from scipy.optimize import least_squares

    n = _modes(n_modes)
    tt, _, uu, yy = _signals(t, u, y)
    lp = _loop(loop)
    n_starts = _starts(starts)
    lim = DEFAULT_LIMITS if limits is None else limits
    check_work("t", f"{tt.size} samples", tt.size, lim.max_simulation_steps, "samples",
               "use a shorter record")
    frd = frequency_response_from_data(tt, uu, yy, periods=periods)
    omega, Pl, wl = _plant_lines(frd, lp)
    model = ArmModel(n) if omega.size == 0 else ArmModel.for_band(n, omega)
    if omega.size < 2 * model.size:
        raise InvalidParameterError(
            "u", f"{omega.size} coherent frequency lines",
            f"too little excitation: n_modes = {model.n_modes} needs at least {2 * model.size} "
            "lines estimated to better than a fifth of their size (excite a wider band, longer or "
            "stronger)")
    x0, _ = fit_lines(model, omega, Pl, wl, int(seed), n_starts)
    t0 = tt - tt[0]
    basis = np.column_stack([np.ones(tt.size), t0])
    Qb, _ = np.linalg.qr(basis)

    def predict(x: np.ndarray) -> np.ndarray:
        P = model.arm(x).transfer_function()
        sys = P if lp is None else velocity_loop(P, lp[0], lp[1])["y", "r"]
        return np.asarray(simulate(sys, t0, uu).y)

    def residual(x: np.ndarray) -> np.ndarray:
        try:
            with np.errstate(all="ignore"):
                e = yy - predict(x)
        except SmithPredError:  # a trial point far outside the data's scales: reject the step
            e = np.full(yy.size, np.inf)
        if not np.all(np.isfinite(e)):
            return np.full(yy.size, 1e6 * (1.0 + float(np.max(np.abs(yy)))))
        return e - Qb @ (Qb.T @ e)

    lo, hi = model.bounds()
    sol = least_squares(residual, x0, bounds=(lo, hi), method="trf", x_scale="jac",
                        diff_step=1e-4, max_nfev=30 * model.size)
    x = sol.x
    r = sol.fun
    J_x = sol.jac
    J_phys = J_x @ model.dx_dtheta(x)
    scale_y = float(np.linalg.norm(yy - yy.mean()))
    fit = 100.0 * (1.0 - float(np.linalg.norm(r)) / scale_y) if scale_y > 0 else -np.inf
    # the weight's unexplained part is judged on the lines of the starting estimate, whose
    # weights are absolute (1/std): noise scale 1 there
    return finish(model, x, bool(sol.status > 0), J_phys, J_x, r, r.copy(), fit, omega, Pl, wl,
                  int(seed), n_starts, nuisance=2, line_scale=1.0)
