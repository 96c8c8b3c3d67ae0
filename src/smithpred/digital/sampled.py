"""Exact sampled-data analysis: the continuous plant with its delay under a discrete controller.

Definitions
-----------
The controller reads ``y[k] = y(kTs)`` and holds ``u[k]`` on ``[kTs, (k+1)Ts)`` (ZOH); the plant
is continuous with its exact delay, ``y = P (u + d)`` with the load d at the plant input
(as :func:`smithpred.velocity_loop`).

* **Simulation** (:meth:`SampledLoop.simulate`). By linearity ``y = y_u + y_d``. The part driven
  by u is exact at and between samples (:mod:`.plant_sampling`: matrix exponentials, the delay's
  fractional part included); the load's part is the exact-delay simulation of
  :func:`smithpred.simulate` (its accuracy contract: ``tol``, internal step at most Ts) on the
  output grid and on the sample grid (uniform grids when d is given), the load being linear
  between the points of each grid.
* **Stability** (:attr:`SampledLoop.is_stable`). The sampled plant with its delay is
  finite-dimensional (plant state plus the last ``Np + 1`` inputs), and so is the controller
  (sections, window, delay line), so the sampled closed loop is ``X[k+1] = F X[k]`` and it is
  stable iff the spectral radius of F is below 1 (sampled-data stability also holds between
  samples since the plant is finite-dimensional over one period). Eigenvalues that the Smith
  predictor's shift chains leave at z = 0 are defective (multiplicity m up to the window
  length); they are computed on a ring of radius about ``(‖F‖ u)^(1/m)``, below 1 whenever
  ``‖F‖ u < 1``, so they cannot make a stable loop look unstable, but for long windows the ring
  can exceed the true spectral radius (``spectral_radius`` then over-reports, safely).
* **Margins** (:meth:`SampledLoop.margins`): of the discrete loop gain at the plant input
  ``L(e^(jωTs)) = P_d(e^(jωTs)) · C_fb(e^(jωTs))`` for ``0 < ω < π/Ts`` (P_d the sampled
  plant, C_fb = −∂u/∂y), with the definitions and the root refinement of
  :mod:`smithpred.analysis.margins` (:func:`~smithpred.analysis.margins.margins_of_response`) on
  the continuous loop's adapted grid joined with one adapted to the sampled loop gain itself
  (which folds near the Nyquist frequency), up to and including ``ω = π/Ts``: there
  ``z = −1`` and the loop gain is real, so a negative value is a phase crossover (a gain margin)
  and the vector margin may be reached at that end point. The delay margin is
  ``PM/ω_c`` of the sampled loop (an added delay that is a multiple of Ts acts exactly so).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ..analysis.contour import Piece, sample_path
from ..analysis.loops import loop_gain
from ..analysis.margins import Margins, margins_of_response
from ..analysis.nyquist import loop_frequency_grid
from ..errors import DimensionMismatchError, InvalidParameterError, InvalidSystemError
from ..limits import Limits, check_memory, check_work
from ..simulate import TimeResponse, simulate
from .controller import DiscreteController, _new_state, _step
from .plant_sampling import SampledPlant, sample_plant
from .sections import sections_state_space

__all__ = ["SampledLoop", "sampled_loop"]


def _controller_matrices(c: DiscreteController):
    """(A, Br, By, C, Dr, Dy) of the controller: X+ = A X + Br r + By y, u = C X + Dr r + Dy y."""
    Ts = c.Ts
    h = sections_state_space(c.reference_sections, Ts) if len(c.reference_sections) else None
    q = sections_state_space(c.c0_sections, Ts)
    p = sections_state_space(c.inverse_sections, Ts)
    nh = 0 if h is None else h[0].shape[0]
    nq, npr, nf, nd = q[0].shape[0], p[0].shape[0], c.N + 1, c.computation_delay
    n = nh + nq + npr + nf + nd
    ih, iq, ip, iff, idl = 0, nh, nh + nq, nh + nq + npr, nh + nq + npr + nf
    # every signal as a row over [X, r, y]
    def zero():
        return np.zeros(n + 2)
    rf = zero()
    if h is None:
        rf[n] = 1.0
    else:
        rf[ih:ih + nh] = h[2][0]
        rf[n] = h[3][0, 0]
    e = rf.copy()
    e[n + 1] -= 1.0
    m = zero()
    m[iff:iff + c.N] = Ts
    m[iff + c.N] += c.f * Ts
    w = e - m
    v = zero()
    v[iq:iq + nq] = q[2][0]
    v += q[3][0, 0] * w
    u1 = v / c.K_hat
    u0 = zero()
    u0[ip:ip + npr] = p[2][0]
    u0 += p[3][0, 0] * u1
    M = np.zeros((n, n + 2))
    if h is not None:
        M[ih:ih + nh, ih:ih + nh] = h[0]
        M[ih:ih + nh, n] = h[1][:, 0]
    M[iq:iq + nq, iq:iq + nq] = q[0]
    M[iq:iq + nq] += np.outer(q[1][:, 0], w)
    M[ip:ip + npr, ip:ip + npr] = p[0]
    M[ip:ip + npr] += np.outer(p[1][:, 0], u1)
    M[iff] = v
    for i in range(1, nf):
        M[iff + i, iff + i - 1] = 1.0
    if nd:
        M[idl] = u0
        for i in range(1, nd):
            M[idl + i, idl + i - 1] = 1.0
        out = zero()
        out[idl + nd - 1] = 1.0
    else:
        out = u0
    return M[:, :n], M[:, n], M[:, n + 1], out[:n], out[n], out[n + 1]


def _time_grid(t: Any) -> np.ndarray:
    tt = np.asarray(t, float).reshape(-1)
    if tt.size < 2 or not np.all(np.isfinite(tt)) or tt[0] != 0 or np.any(np.diff(tt) <= 0):
        raise InvalidParameterError("t", t, "finite increasing times from 0 (at least two)")
    return tt


def _signal(name: str, value: Any, grid: np.ndarray, t: np.ndarray) -> np.ndarray:
    """A signal at the times ``grid``: None (0), a scalar, samples on t (linear) or a callable."""
    if value is None:
        return np.zeros(grid.size)
    if callable(value):
        out = np.array([float(value(x)) for x in grid]) if grid.size else np.zeros(0)
    else:
        arr = np.asarray(value, float)
        if arr.ndim == 0:
            out = np.full(grid.size, float(arr))
        elif arr.shape == t.shape:
            out = np.interp(grid, t, arr)
        else:
            raise DimensionMismatchError(f"{name} must have one value per time; {arr.shape}")
    if not np.all(np.isfinite(out)):
        raise InvalidParameterError(name, value, "finite values")
    return out


@dataclass(frozen=True, eq=False)
class SampledLoop:
    """A continuous plant with its exact delay under a :class:`DiscreteController` (see the
    module docstring); build it with :func:`sampled_loop`.

    Attributes
    ----------
    plant : object
        The continuous plant as given.
    controller : DiscreteController
    sampled_plant : SampledPlant
        Its exact ZOH sampling.
    limits : Limits or None
    """

    plant: Any
    controller: DiscreteController
    sampled_plant: SampledPlant
    limits: Limits | None = None

    @cached_property
    def closed_loop_matrix(self) -> np.ndarray:
        """F of ``X[k+1] = F X[k]``, ``X = [plant state, u[k−1..k−Np−1], controller state]``."""
        sp, c = self.sampled_plant, self.controller
        A, Br, By, Cu, Dr, Dy = _controller_matrices(c)
        nx, nb, nc = sp.Phi.shape[0], sp.Np + 1, A.shape[0]
        n = nx + nb + nc
        check_memory("Ts", c.Ts, 8.0 * n * n * 4, self.limits,
                     "use a larger sample time (the window and delay grow as 1/Ts)")
        y = np.zeros(n)
        y[:nx] = sp.C[0]
        u = np.zeros(n)
        u[nx + nb:] = Cu
        u += Dy * y
        F = np.zeros((n, n))
        F[:nx, :nx] = sp.Phi
        hist = [u] + [np.eye(n)[nx + j] for j in range(nb)]  # u[k], u[k−1], ...
        F[:nx] += np.outer(sp.Gamma0[:, 0], hist[sp.Np]) + np.outer(sp.Gamma1[:, 0],
                                                                      hist[sp.Np + 1])
        F[nx] = u
        for j in range(1, nb):
            F[nx + j, nx + j - 1] = 1.0
        F[nx + nb:, nx + nb:] = A
        F[nx + nb:] += np.outer(By, y)
        return F

    @cached_property
    def spectral_radius(self) -> float:
        """Largest |eigenvalue| of :attr:`closed_loop_matrix`."""
        return float(np.max(np.abs(np.linalg.eigvals(self.closed_loop_matrix))))

    @property
    def is_stable(self) -> bool:
        """Exact sampled-data stability: spectral radius below 1."""
        return self.spectral_radius < 1.0

    def loop_gain_response(self, omega: Any) -> np.ndarray:
        """``L(e^(jωTs))`` at the frequencies omega (rad/s)."""
        z = np.exp(1j * np.asarray(omega, float) * self.controller.Ts)
        return self.sampled_plant.response(z) * self.controller.feedback_response(z)

    def margins(self) -> Margins:
        """GM (lower, upper), PM, DM and VM of the sampled loop (module docstring)."""
        c = self.controller
        nyq = math.pi / c.Ts
        G = loop_gain(self.plant, c.source)
        below = loop_frequency_grid(G, None, nyq * (1 - 1e-9))
        below = below[below < nyq * (1 - 1e-9)]

        def func(s: np.ndarray) -> np.ndarray:
            g = self.loop_gain_response(s.imag)
            return np.vstack([g, 1.0 + g])

        lo = float(below[0]) if below.size else nyq * 1e-6
        edge = sample_path([Piece("axis", lo, nyq)], func,
                           max_step=0.5 / float(np.sum(G.tau)) if G.ndelays else np.inf,
                           max_passes=30).s.imag
        w = np.union1d(below, edge[edge < nyq])
        return margins_of_response(self.loop_gain_response, np.append(w, nyq),
                                   stable=self.is_stable, real_at_end=True)

    def simulate(self, t: Any, r: Any = None, d: Any = None, *, tol: float = 1e-9
                 ) -> TimeResponse:
        """Response from rest: outputs ("y", "u"), inputs ("r", "d") (module docstring).

        Parameters
        ----------
        t : array_like
            Output times, increasing from 0 (any spacing, finer or coarser than Ts).
        r : None, float, array_like or callable
            Velocity reference, read at the sample instants (samples on t: linear between).
        d : None, float, array_like or callable
            Load torque at the plant input, continuous.
        tol : float
            ``tol`` of the exact-delay simulation of the load's response.
        """
        tt = _time_grid(t)
        c, sp = self.controller, self.sampled_plant
        K = int(math.floor(tt[-1] / c.Ts + 1e-9)) + 1
        check_work("t", tt[-1], K, (self.limits or Limits()).max_simulation_steps, "samples",
                   "shorten the horizon or use a larger sample time")
        tk = np.arange(K) * c.Ts
        rk = _signal("r", r, tk, tt)
        d_t = _signal("d", d, tt, tt)
        yd_t = yd_k = None
        if d is not None:
            from ..lti import as_delay_lti

            P = self.plant.transfer_function() if hasattr(self.plant, "transfer_function") \
                else as_delay_lti(self.plant)
            yd_t = _uniform_response(P, tt, d, d_t, tol, c.Ts)
            grid_k = np.arange(K + 1) * c.Ts
            yd_k = _uniform_response(P, grid_k, d, _signal("d", d, grid_k, tt), tol, c.Ts)[:K]
        nx, Np = sp.Phi.shape[0], sp.Np
        X = np.zeros((K + 1, nx))
        u = np.zeros(K)
        state = _new_state(c)
        Phi, G0, G1, C = sp.Phi, sp.Gamma0[:, 0], sp.Gamma1[:, 0], sp.C[0]
        x = np.zeros(nx)
        for k in range(K):
            yk = float(C @ x) + (0.0 if yd_k is None else yd_k[k])
            u[k] = _step(state, rk[k], yk)
            a = u[k - Np] if k >= Np else 0.0
            b = u[k - Np - 1] if k >= Np + 1 else 0.0
            x = Phi @ x + G0 * a + G1 * b
            X[k + 1] = x
        kt = np.minimum(np.floor(tt / c.Ts + 1e-9).astype(int), K - 1)
        tau = tt - kt * c.Ts
        y = np.empty(tt.size)
        keys = np.round(tau / c.Ts, 12)
        for key in np.unique(keys):
            idx = np.flatnonzero(keys == key)
            E, Ga, Gb = sp.intersample(float(tau[idx[0]]))
            ka = kt[idx] - Np
            a = np.where(ka >= 0, u[np.maximum(ka, 0)], 0.0)
            b = np.where(ka - 1 >= 0, u[np.maximum(ka - 1, 0)], 0.0)
            xs = X[kt[idx]] @ E.T + np.outer(a, Gb[:, 0]) + np.outer(b, Ga[:, 0])
            y[idx] = xs @ C
        if yd_t is not None:
            y = y + yd_t
        yu = np.vstack([y, u[kt]])
        uu = np.vstack([_signal("r", r, tt, tt), d_t])
        for arr in (yu, uu):
            arr.setflags(write=False)
        return TimeResponse(t=tt, y=yu, u=uu, internal_step=c.Ts, output_names=("y", "u"),
                            input_names=("r", "d"))


def _uniform_response(P, grid: np.ndarray, d: Any, samples: np.ndarray, tol: float,
                      Ts: float) -> np.ndarray:
    """The load's response on a uniform grid, internal step at most Ts."""
    steps = np.diff(grid)
    if np.allclose(steps, steps[0], rtol=1e-9, atol=0):
        return np.asarray(simulate(P, grid, d if callable(d) else samples, tol=tol,
                                   max_step=Ts).y)
    raise InvalidParameterError("t", "non-uniform", "uniform times when a load d is given")


def sampled_loop(plant: Any, dcontroller: DiscreteController, *,
                 limits: Limits | None = None) -> SampledLoop:
    """The sampled-data velocity loop of a continuous plant and a discrete controller.

    Parameters
    ----------
    plant : FlexibleArm or system-like
        The true plant, ``rational · e^(−Td s)``, strictly proper.
    dcontroller : DiscreteController
        From :func:`discretise`.
    limits : Limits, optional
        Bounds on memory (the closed-loop matrix) and samples.

    Examples
    --------
    >>> import math, smithpred as sp
    >>> d = sp.design.constant_rejection(a=1.0, Td_hat=0.2)
    >>> dc = sp.discretise(sp.SmithPredictor(d, 20.0), 0.01)
    >>> loop = sp.sampled_loop(sp.tf([20], [1, 0]) * sp.delay(0.2), dc)
    >>> loop.is_stable, abs(loop.spectral_radius - math.exp(-0.01)) < 1e-6
    (True, True)
    """
    if not isinstance(dcontroller, DiscreteController):
        raise InvalidSystemError(
            f"dcontroller must be a DiscreteController (smithpred.discretise); got "
            f"{type(dcontroller).__name__}")
    return SampledLoop(plant, dcontroller, sample_plant(plant, dcontroller.Ts), limits)
