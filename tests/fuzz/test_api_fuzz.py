"""Fuzzing every public function and class of ``smithpred``, ``smithpred.design`` and
``smithpred.analysis`` with a pool of valid objects and bad values (booleans, complex numbers,
strings, huge integers and magnitudes, NaN/inf, wrong shapes, wrong types).

Every call must return, or raise a typed :class:`smithpred.errors.SmithPredError` with a
message (an :class:`~smithpred.errors.InvalidParameterError` names its parameter), within the
time limit: never a bare numpy/scipy/Python exception, never a hang.
"""

from __future__ import annotations

import functools
import inspect
import time
import warnings

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import smithpred as sp
from smithpred.errors import InvalidParameterError, SmithPredError

from .harness import FUZZ, Hang, Outcome, record, time_limit, timed

API_TIME_LIMIT = 60.0


def _public() -> dict[str, object]:
    out = {}
    for module, names in ((sp, sp.__all__), (sp.design, sp.design.__all__),
                          (sp.analysis, sp.analysis.__all__)):
        for name in names:
            obj = getattr(module, name)
            protocol = getattr(obj, "_is_protocol", False)  # typing constructs, not callables
            if callable(obj) and not inspect.ismodule(obj) and not protocol:
                out[f"{module.__name__}.{name}"] = obj
    return out


TARGETS = _public()


@functools.cache
def _valid() -> list[object]:
    arm = sp.FlexibleArm.thesis()
    design = sp.design.constant_rejection(1.0, 0.2)
    controller = sp.SmithPredictor(design, 20.0)
    G = sp.tf([1.0], [1.0, 1.0])
    return [G, G * sp.delay(0.2), sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2), arm, design,
            controller, sp.one_at_a_time(arm, rel={"K": 0.2}), np.linspace(0.0, 1.0, 11),
            np.ones(11), 0.2, 1.0, 2, 20.0, [1.0, 2.0], [[1.0]], "K", "auto", (1.5, 1),
            [(1.5, 1)], {"K": 0.1}]


BAD = [None, True, False, 1j, np.complex128(1.0), -1.0, 0, 0.0, float("nan"), float("inf"),
       -float("inf"), 10**400, -(10**400), 1e308, -1e300, 1e-300, "x", "", "1.0", [], [[]],
       [[1.0, 2.0], [3.0]], np.ones((2, 2, 2)), np.array([1j, 2.0]), np.array([True]),
       {"a": 1}, object(), 10**6, 2**31, 10**9, [float("nan")], (lambda t: 1j * t),
       np.zeros((0,)), ["a", "b"]]


@st.composite
def calls(draw: st.DrawFn) -> tuple[str, list, dict]:
    name = draw(st.sampled_from(sorted(TARGETS)))
    target = TARGETS[name]
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return name, [], {}
    pool = st.one_of(st.sampled_from(BAD), st.sampled_from(_valid()))
    args, kwargs = [], {}
    for p in sig.parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            if draw(st.booleans()):
                args += draw(st.lists(pool, max_size=2)) if p.kind == p.VAR_POSITIONAL else []
            continue
        required = p.default is inspect.Parameter.empty
        if not required and not draw(st.booleans()):
            continue
        value = draw(pool)
        if p.kind == p.POSITIONAL_ONLY or (p.kind == p.POSITIONAL_OR_KEYWORD and required
                                           and not kwargs):
            args.append(value)
        else:
            kwargs[p.name] = value
    return name, args, kwargs


def check_call(name: str, args: list, kwargs: dict) -> Outcome:
    start = time.perf_counter()
    label = f"api:{name}"
    shown_kwargs = {k: repr(v)[:60] for k, v in kwargs.items()}
    shown = f"args={[repr(a)[:60] for a in args]} kwargs={shown_kwargs}"
    try:
        with time_limit(API_TIME_LIMIT), warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            TARGETS[name](*args, **kwargs)
    except Hang as exc:
        return Outcome(label, "hang", timed(start), f"hang: {exc}", shown)
    except InvalidParameterError as exc:
        problem = "" if exc.name and str(exc) else "typed error without a parameter name"
        return Outcome(label, "typed_error", timed(start), problem, shown if problem else "")
    except SmithPredError as exc:
        problem = "" if str(exc) else "typed error without a message"
        return Outcome(label, "typed_error", timed(start), problem, shown if problem else "")
    except Exception as exc:  # noqa: BLE001 - the fuzzer's job is to find these
        return Outcome(label, "untyped", timed(start),
                       f"untyped: {type(exc).__name__}: {str(exc)[:200]}", shown)
    return Outcome(label, "ok", timed(start))


@FUZZ
@given(call=calls())
def test_public_api_raises_only_typed_errors(call):
    record(check_call(*call))


def test_every_public_function_is_a_target():
    assert {"smithpred.simulate", "smithpred.feedback", "smithpred.design.pade_implementation",
            "smithpred.analysis.vector_margin_map", "smithpred.analysis.corners"} <= set(TARGETS)
