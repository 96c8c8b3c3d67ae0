"""The thesis velocity loop (design 2.3.3) against an independent method-of-steps reference.

Loop: design 2.3.3 with a = 1, e = 2, f = 3, ω_d = 1.5, T̂d = 0.2 (C0 of §3.1), Smith predictor
with K̂ = 20, R̂0 = R0 of (3.1)-(3.2), ε = 1e-3, reference filter H = 1/(1 + s/0.48); true plant
the model, and a mismatched one (K = 26, Td = 0.24). Reference: ``reference.MethodOfSteps``
(solve_ivp DOP853, rtol 1e-10, atol 1e-12, interval by interval between delay breakpoints; its
own error, checked against rtol 1e-12 / atol 1e-14 on 0-2 s, is below 2e-9 on the torque).

The references take about a minute of CPU; they are computed in two processes and kept in the
pytest cache, keyed by the loop's matrices and the reference's source, so reruns are fast.
"""

from __future__ import annotations

import hashlib
import inspect
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import smithpred as sp
from smithpred.plant import FlexibleArm

from . import reference

T = np.linspace(0.0, 20.0, 2001)
CASES = {"nominal": {}, "mismatched": {"K": 26.0, "Td": 0.24}}
BASE = {"nominal": 0.2, "mismatched": 0.04}  # every delay is a multiple of it


def thesis_loop(case: str) -> sp.DelayLTI:
    design = sp.design.constant_sinusoid_rejection(1.0, 2.0, 3.0, 1.5, 0.2)
    arm = FlexibleArm.thesis()
    controller = sp.SmithPredictor(design, 20.0, 0.2, modes_hat=arm, eps=1e-3)
    plant = arm.with_parameters(**CASES[case]) if CASES[case] else arm
    return sp.velocity_loop(plant, controller, sp.reference_filter(0.48))


def _reference(case: str) -> list:
    G = thesis_loop(case)
    ref = reference.MethodOfSteps(G, np.eye(2), float(T[-1]), BASE[case])
    return ref.outputs(T).tolist()  # (input r/d, output y/u, time)


def _key(case: str) -> str:
    G = thesis_loop(case)
    h = hashlib.sha256(inspect.getsource(reference).encode())
    for name in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22", "tau"):
        h.update(np.ascontiguousarray(getattr(G, name)).tobytes())
    h.update(T.tobytes())
    return f"smithpred/simulate/mos-{case}-{h.hexdigest()[:16]}"


@pytest.fixture(scope="module")
def references(request) -> dict[str, np.ndarray]:
    cache = getattr(request.config, "cache", None)  # absent with -p no:cacheprovider
    out, missing = {}, []
    for case in CASES:
        hit = None if cache is None else cache.get(_key(case), None)
        if hit is None:
            missing.append(case)
        else:
            out[case] = np.array(hit)
    if missing:
        with ProcessPoolExecutor(max_workers=len(missing)) as pool:
            for case, value in zip(missing, pool.map(_reference, missing), strict=True):
                if cache is not None:
                    cache.set(_key(case), value)
                out[case] = np.array(value)
    return out


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize(("column", "input_name"), [(0, "r"), (1, "d")])
def test_thesis_loop_step_matches_method_of_steps(references, case, column, input_name):
    G = thesis_loop(case)
    r = sp.step_response(G, T, input=input_name)
    ref = references[case][column]
    y, u = r.output("y"), r.output("u")
    # velocity within 1e-6 absolute and torque within 1e-6 of its peak (issue 3)
    np.testing.assert_allclose(y, ref[0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(u, ref[1], rtol=0, atol=1e-6 * np.max(np.abs(ref[1])))
    # and, measured, two orders tighter at the default tolerance
    assert np.max(np.abs(y - ref[0])) <= 1e-8 * max(1.0, np.max(np.abs(ref[0])))
    assert np.max(np.abs(u - ref[1])) <= 1e-6 * np.max(np.abs(ref[1])) / 2


def test_thesis_loop_tight_tolerance(references):
    r = sp.step_response(thesis_loop("nominal"), T, tol=1e-9)
    ref = references["nominal"][0]
    assert np.max(np.abs(r.output("y") - ref[0])) < 1e-10
    assert np.max(np.abs(r.output("u") - ref[1])) < 1e-8 * np.max(np.abs(ref[1]))


def test_thesis_loop_settles_like_the_thesis(references):
    # Thesis §3.2.1 quotes 2 % settling times of 5.1 s (2.3.3) and 8.46 s (the text says
    # "2.3.3" twice; the second is design 2.3.2, a = 1.75, e = 0.75, H = 1/(1 + s/0.5)). The
    # exact loops give 5.25 s and 8.45 s: 2.3.2 agrees; for 2.3.3 ours is 0.15 s longer, and the
    # ideal nominal response T0·H·e^(-0.2 s) (ε → 0) gives the same 5.25 s, so the difference is
    # not the simulation's (5.25 - 0.2 = 5.05 suggests the thesis read it without the dead time).
    info = sp.step_info(T, references["nominal"][0][0], steady_state=1.0)
    mine = sp.step_info(T, sp.step_response(thesis_loop("nominal"), T).output("y"),
                        steady_state=1.0)
    assert mine.settling_time == pytest.approx(info.settling_time, abs=1e-6)
    assert mine.settling_time == pytest.approx(5.25, abs=0.01)
    arm = FlexibleArm.thesis()
    design = sp.design.constant_ramp_rejection(1.75, 0.75, 0.2)
    loop = sp.velocity_loop(arm, sp.SmithPredictor(design, 20.0, 0.2, modes_hat=arm, eps=1e-3),
                            sp.reference_filter(0.5))
    t = np.linspace(0.0, 30.0, 3001)
    info = sp.step_info(t, sp.step_response(loop, t).output("y"), steady_state=1.0)
    assert info.settling_time == pytest.approx(8.46, abs=0.02)
