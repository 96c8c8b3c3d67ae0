"""The discrete-time Smith predictor: ``discretise`` and :class:`DiscreteController`.

Specification
-------------
``u = R̂ε_d^(−1) · (1/K̂) · v``, ``v = C0_d · (e − m)``, ``e = H_d r − y``,
``m[k] = Ts · (Σ_{i=1..N} v[k−i] + f·v[k−N−1])`` — the sampled Cv of (2.3), (2.34) with the
window ``T_w = T̂d + c·Ts = (N + f)·Ts`` (c the computation delay in samples; the output is then
``u[k − c]``).

* The moving integral (1 − e^(−T̂d s))/s is its exact ZOH window (an FIR filter: no pole at
  z = 1, nothing to drift). When ``T_w/Ts`` is an integer (to 1e-9 relative) f = 0 and the delay
  is exactly z^(−N). Otherwise the fractional tap f (linear interpolation between z^(−N) and
  z^(−N−1)) is the ZOH equivalent of the window for held inputs; as a model of the delay it errs
  by ``|(1 − f) + f e^(−jωTs) − e^(−jωfTs)| <= f(1 − f)(ωTs)²/2`` (reported at the design's
  fastest closed-loop pole as ``fractional_delay_error``); ``strict=True`` refuses it.
* The window sum is a running sum ``S ← S + (v[k] − v[k−N])`` restarted exactly every N steps
  from a fresh accumulator that has summed the N values now in the window (both additions
  compensated, Kahan). So at every step S is the floating-point sum of at most 2N rounded
  operations on values of the last 2N samples: even uncompensated ``|S − Σ| <= 3N·u·N·max|v|``
  (u the unit round-off), for ever — no drift; compensation makes it ``O(u·N·max|v|)``.
* The section states are updated with compensated (Kahan) additions, so the marginal
  internal-model modes integrate their increments without a rounding drift: over 10^7 closed-loop
  steps the double code stays within ~3e-14 of a long-double recomputation fed the same
  measurements. The float export carries in double-float what float rounding would spoil
  (:mod:`.export_float`) and stays within 4.5e-7 of max|u| of it, without growing.
* C0_d is re-solved in discrete time (:mod:`.design`): the closed-loop poles of the continuous
  design map to ``e^(p Ts)`` and Cv's internal-model poles sit exactly (to rounding) at z = 1 with
  their multiplicity and at ``e^(±jω_d Ts)``.
* C0_d, R̂ε^(−1) and H are chains of δ-operator second-order sections (:mod:`.sections`); R̂ε^(−1)
  and H are discretised by ``method``. The default is "tustin": R̂ε^(−1) is a lead filter whose
  gain rises to 1/(ε²ω0²) ≈ 110 above 1/ε = 1000 rad/s, and its ZOH (step-invariant) equivalent
  loses that lead (the fast pole settles within one sample), so with "zoh" the thesis loop 2.3.3
  at Ts = 1 ms is unstable (spectral radius 1.0013) while "tustin" keeps it within 1e-4 of the
  continuous step response.

The Python ``step`` is the reference implementation: the exported double C code performs the
same floating-point operations in the same order.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import positive
from ..design.smith import SmithPredictor
from ..design.velocity import VelocityDesign
from ..errors import InvalidParameterError, InvalidSystemError
from ..lti import as_delay_lti
from .design import DiscreteC0, condition_residuals, discrete_c0
from .sections import Method, run_sections, sections_from_system, sections_response, zpk_sections

__all__ = ["DiscreteController", "discretise"]


def _sos_json(sos: np.ndarray) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.asarray(sos, float)]


@dataclass(frozen=True, eq=False)
class DiscreteController:
    """A sampled Smith predictor (see the module docstring); build it with :func:`discretise`.

    Attributes
    ----------
    Ts : float
        Sample time (s).
    K_hat : float
        The gain estimate (u = R̂ε_d^(−1) v / K̂).
    N, f : int, float
        Window ``(N + f)·Ts`` of the moving integral (computation delay included).
    computation_delay : int
        Samples between reading y[k] and applying u.
    c0_sections, inverse_sections, reference_sections : numpy.ndarray
        Rows ``[b0, b1, b2, a1, a2]`` of the δ-operator sections (reference: empty without H).
    c0 : DiscreteC0
        The re-solved discrete design (δ-polynomials, conditions).
    fractional_delay_error : float
        0 when the window is a whole number of samples, else the bound of the module docstring.
    method : str
        Discretisation of R̂ε^(−1) and H.
    source : SmithPredictor
        The continuous controller.
    H : DelayLTI or None
        The continuous reference filter given to :func:`discretise`.
    """

    Ts: float
    K_hat: float
    N: int
    f: float
    computation_delay: int
    c0_sections: np.ndarray
    inverse_sections: np.ndarray
    reference_sections: np.ndarray
    c0: DiscreteC0
    fractional_delay_error: float
    method: str
    source: SmithPredictor
    H: Any = None
    _state: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        for name in ("c0_sections", "inverse_sections", "reference_sections"):
            arr = np.array(getattr(self, name), float).reshape(-1, 5)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        self.reset()

    # ------------------------------------------------------------------ data
    @property
    def coefficients(self) -> dict[str, Any]:
        """Every number of the implementation as plain JSON-serialisable data."""
        return {
            "Ts": self.Ts, "K_hat": self.K_hat, "inverse_K_hat": 1.0 / self.K_hat,
            "window": {"N": self.N, "f": self.f, "seconds": (self.N + self.f) * self.Ts},
            "computation_delay": self.computation_delay,
            "sections": {"c0": _sos_json(self.c0_sections),
                         "inverse": _sos_json(self.inverse_sections),
                         "reference": _sos_json(self.reference_sections)},
            "section_form": "delta: (b0 d^2 + b1 d + b2)/(d^2 + a1 d + a2), d = (z - 1)/Ts",
            "method": self.method,
            "fractional_delay_error": self.fractional_delay_error,
        }

    @property
    def state_size(self) -> int:
        """Number of real numbers in the controller state (sections with their compensation
        terms, window, sums, delay line)."""
        sec = 4 * (len(self.c0_sections) + len(self.inverse_sections)
                   + len(self.reference_sections))
        return sec + (self.N + 1) + 4 + self.computation_delay

    def condition_residuals(self) -> np.ndarray:
        """Relative residuals of Cv's internal-model pole conditions, recomputed from the
        realised C0 sections (:func:`.design.condition_residuals`)."""
        num, den = _delta_polys(self.c0_sections)
        return condition_residuals(num, den, self.Ts, self.N, self.f, self.c0.points)

    # ------------------------------------------------------------------ frequency response
    def feedback_response(self, z: np.ndarray) -> np.ndarray:
        """``−∂u/∂y`` at the points z: ``R̂ε_d^(−1)/K̂ · C0_d/(1 + C0_d M_d) · z^(−c)``."""
        z = np.asarray(z, complex)
        c0 = sections_response(self.c0_sections, z, self.Ts)
        inv = sections_response(self.inverse_sections, z, self.Ts)
        return inv / self.K_hat * c0 / (1.0 + c0 * self.window_response(z)) * z**(
            -self.computation_delay)

    def reference_response(self, z: np.ndarray) -> np.ndarray:
        """``∂u/∂r`` at the points z (H_d times the feedback response)."""
        return sections_response(self.reference_sections, z, self.Ts) * self.feedback_response(z)

    def window_response(self, z: np.ndarray) -> np.ndarray:
        """``M_d(z) = Ts (Σ_{i=1..N} z^(−i) + f z^(−N−1))`` (Dirichlet-kernel form on |z| = 1)."""
        z = np.asarray(z, complex)
        theta = np.angle(z)
        on_circle = np.all(np.abs(np.abs(z) - 1.0) < 1e-12)
        if on_circle:
            half = np.sin(theta / 2)
            with np.errstate(invalid="ignore", divide="ignore"):
                ratio = np.where(np.abs(half) > 1e-300,
                                 np.sin(self.N * theta / 2) / np.where(half == 0, 1, half),
                                 self.N)
            s = np.exp(-0.5j * (self.N + 1) * theta) * ratio
        else:
            s = sum(z ** (-i) for i in range(1, self.N + 1))
        return self.Ts * (s + self.f * z ** (-(self.N + 1)))

    # ------------------------------------------------------------------ the reference step
    def reset(self) -> None:
        """Return to rest (all states 0)."""
        self._state.clear()
        self._state.update(_new_state(self))

    def step(self, r: float, y: float) -> float:
        """One sample: reference r[k] and measurement y[k] in, torque u[k] out."""
        return _step(self._state, float(r), float(y))

    def export_c(self, out_dir: Any, name: str = "smithpred_controller",
                 precision: str = "double", *, plant: Any = None,
                 n_vectors: int = 100_000) -> Any:
        """Write the C99 controller, test vectors and test program (:func:`.export.export_c`)."""
        from .export import export_c

        return export_c(self, out_dir, name=name, precision=precision, plant=plant,
                        n_vectors=n_vectors)

    def to_json(self, path: Any) -> None:
        """Write :attr:`coefficients` to ``path``."""
        Path(path).write_text(json.dumps(self.coefficients, indent=2))


def _delta_polys(sos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of a chain in δ (descending), multiplied out per section."""
    num, den = np.ones(1), np.ones(1)
    for b0, b1, b2, a1, a2 in np.asarray(sos, float):
        if a2 == 0 and b2 == 0:
            nb, db = ([b0], [1.0]) if a1 == 0 and b1 == 0 else ([b0, b1], [1.0, a1])
        else:
            nb, db = [b0, b1, b2], [1.0, a1, a2]
        num, den = np.polymul(num, nb), np.polymul(den, db)
    return np.trim_zeros(num, "f"), den


def _new_state(c: DiscreteController) -> dict:
    return {
        "Ts": c.Ts, "k": 1.0 / c.K_hat, "f": c.f, "N": c.N,
        "sos_h": [list(map(float, r)) for r in c.reference_sections],
        "sos_c": [list(map(float, r)) for r in c.c0_sections],
        "sos_r": [list(map(float, r)) for r in c.inverse_sections],
        "st_h": [[0.0] * 4 for _ in c.reference_sections],
        "st_c": [[0.0] * 4 for _ in c.c0_sections],
        "st_r": [[0.0] * 4 for _ in c.inverse_sections],
        "buf": [0.0] * (c.N + 1), "pos": 0, "sum": 0.0, "csum": 0.0, "fresh": 0.0,
        "cfresh": 0.0,
        "count": 0,
        "line": [0.0] * c.computation_delay, "lpos": 0,
    }


def _step(s: dict, r: float, y: float) -> float:
    """The reference algorithm (same operations, same order as the generated C)."""
    Ts = s["Ts"]
    rf = run_sections(s["sos_h"], s["st_h"], r, Ts) if s["sos_h"] else r
    e = rf - y
    buf, pos, n1 = s["buf"], s["pos"], s["N"] + 1
    m = Ts * (s["sum"] + s["f"] * buf[pos])
    v = run_sections(s["sos_c"], s["st_c"], e - m, Ts)
    u = run_sections(s["sos_r"], s["st_r"], v * s["k"], Ts)
    nxt = pos + 1 if pos + 1 < n1 else 0
    old = buf[nxt]  # v[k − N]
    buf[pos] = v
    s["pos"] = nxt
    inc = v - s["cfresh"]
    t = s["fresh"] + inc
    s["cfresh"] = (t - s["fresh"]) - inc
    s["fresh"] = t
    s["count"] += 1
    if s["count"] == s["N"]:
        s["sum"] = s["fresh"]
        s["csum"] = s["cfresh"]
        s["fresh"] = 0.0
        s["cfresh"] = 0.0
        s["count"] = 0
    else:
        inc = (v - old) - s["csum"]
        t = s["sum"] + inc
        s["csum"] = (t - s["sum"]) - inc
        s["sum"] = t
    line = s["line"]
    if line:
        out = line[s["lpos"]]
        line[s["lpos"]] = u
        s["lpos"] = s["lpos"] + 1 if s["lpos"] + 1 < len(line) else 0
        return out
    return u


def _rational_siso(system: Any, name: str):
    sys = as_delay_lti(system)
    if not sys.is_rational or not sys.is_siso:
        raise InvalidSystemError(f"{name} must be a rational SISO system; got {sys!r}")
    return sys.A, sys.B1, sys.C1, sys.D11


def discretise(controller: Any, Ts: float, *, H: Any = None, method: Method = "tustin",
               computation_delay: int = 0, strict: bool = False) -> DiscreteController:
    """The sampled Smith predictor of a continuous one (see the module docstring).

    Parameters
    ----------
    controller : SmithPredictor
        With its :class:`~smithpred.design.VelocityDesign` (the conditions are re-solved).
    Ts : float
        Sample time (s), ``0 < Ts < T̂d``.
    H : system-like, optional
        Reference filter (rational SISO, e.g. :func:`smithpred.reference_filter`).
    method : {"tustin", "zoh"}
        Discretisation of R̂ε^(−1) and H (see the module docstring for why tustin is the
        default).
    computation_delay : int
        Whole samples between reading y and applying u (>= 0); the predictor's window grows by
        as many samples.
    strict : bool
        Refuse a window that is not a whole number of samples.

    Returns
    -------
    DiscreteController

    Raises
    ------
    InvalidParameterError
        For Ts <= 0, non-finite, Ts >= T̂d, a bad method or computation delay, or (strict) a
        fractional window.
    InvalidSystemError
        For a controller without a delay model (not a SmithPredictor with a design).

    Examples
    --------
    >>> import smithpred as sp
    >>> d = sp.design.constant_sinusoid_rejection(a=1, e=2, f=3, omega_d=1.5, Td_hat=0.2)
    >>> cv = sp.SmithPredictor(d, K_hat=20.0, modes_hat=sp.FlexibleArm.thesis())
    >>> dc = sp.discretise(cv, 0.01, H=sp.reference_filter(design=d))
    >>> dc.N, dc.f, len(dc.c0_sections)
    (20, 0.0, 2)
    >>> bool(max(dc.condition_residuals()) < 1e-9)
    True
    """
    if not isinstance(controller, SmithPredictor) or controller.Td_hat <= 0:
        raise InvalidSystemError(
            f"controller must be a SmithPredictor with a delay model (T̂d > 0) and its design; "
            f"got {type(controller).__name__}"
        )
    design = controller.design
    if not isinstance(design, VelocityDesign):
        raise InvalidSystemError(
            "controller must carry its VelocityDesign (built from a design, not a bare C0): the "
            "discrete interpolation conditions are re-solved from its poles and disturbances"
        )
    ts = positive("Ts", Ts, "the sample time must be finite and > 0 seconds")
    td = controller.Td_hat
    if ts >= td:
        raise InvalidParameterError("Ts", Ts, f"must be below the predictor delay T̂d = {td:g} s")
    if method not in ("zoh", "tustin"):
        raise InvalidParameterError("method", method, "one of 'zoh', 'tustin'")
    if isinstance(computation_delay, bool) or not isinstance(computation_delay,
                                                             (int, np.integer)) \
            or computation_delay < 0:
        raise InvalidParameterError("computation_delay", computation_delay,
                                    "a whole number of samples >= 0")
    c = int(computation_delay)
    q = td / ts + c
    nearest = round(q)
    if abs(q - nearest) <= 1e-9 * q:
        N, f = int(nearest), 0.0
    else:
        if strict:
            raise InvalidParameterError(
                "Ts", Ts, f"(strict) must divide T̂d = {td:g} s: T̂d/Ts = {td / ts:.12g} is not "
                "an integer")
        N, f = int(math.floor(q)), float(q - math.floor(q))
    c0 = discrete_c0(design, ts, N, f)
    zeros = np.roots(c0.numerator) if c0.numerator.size > 1 else np.zeros(0)
    lead = float(np.trim_zeros(c0.numerator, "f")[0])
    c0_sos = zpk_sections(zeros, np.roots(c0.denominator), lead)
    inv_sos = sections_from_system(*_rational_siso(controller.inverse, "R̂ε^(-1)"), ts, method)
    ref_sos = np.zeros((0, 5)) if H is None else sections_from_system(
        *_rational_siso(H, "H"), ts, method)
    w = float(np.max(np.abs(design.closed_loop_poles))) * ts
    err = 0.0 if f == 0 else float(abs((1 - f) + f * np.exp(-1j * w) - np.exp(-1j * w * f)))
    return DiscreteController(
        Ts=ts, K_hat=controller.K_hat, N=N, f=f, computation_delay=c, c0_sections=c0_sos,
        inverse_sections=inv_sos, reference_sections=ref_sos, c0=c0,
        fractional_delay_error=err, method=method, source=controller,
        H=None if H is None else as_delay_lti(H),
    )
