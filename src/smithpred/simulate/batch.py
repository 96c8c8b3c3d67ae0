"""Many systems of one structure simulated together (one compiled loop over the members).

:func:`simulate_members` takes the rational parts of the members stacked along a leading axis
(:class:`~smithpred.simulate._discretise.Members`) and one input; each member gets exactly the
internal step, discretisation and recursion :func:`smithpred.simulate` would give it alone (so
the results agree with one-by-one simulation to rounding), but the members sharing a step are
discretised and marched together, without building a DelayLTI per member. It is the engine of
the plant-family studies of :mod:`smithpred.analysis.time_family`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..limits import DEFAULT_LIMITS, Limits, check_memory, check_work
from . import _kernel
from ._discretise import HERMITE_ORDER, Members, choose_step, discretise
from .core import plan_steps

__all__ = ["Members", "simulate_members"]

#: Members discretised and marched at once (bounds the working memory of a batch).
BATCH = 256


def simulate_members(members: Members, t: np.ndarray, dt: float, u: np.ndarray, *,
                     tol: float, max_step: float | None = None, limits: Limits | None = None,
                     progress: Callable[[int, int], Any] | None = None,
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Responses of every member, at rest, to the piecewise-linear input ``u`` ``(nu, len(t))``.

    ``t`` is a validated uniform grid from 0 with step ``dt``. Returns the outputs
    ``(members, ny, len(t))`` and each member's internal step. ``progress(done, total)`` is
    called after each batch.

    Raises
    ------
    WorkLimitError
        Before any allocation, when the members, one member's internal steps or the memory
        exceed ``limits``.
    """
    lim = DEFAULT_LIMITS if limits is None else limits
    npm, ny, npts = len(members), members.C1.shape[1], t.size
    check_work("plants", npm, npm, lim.max_family_size, "plants",
               "split the family or raise Limits.max_family_size")
    plans = [plan_steps(choose_step(members.member(p), tol), members.tau[p], dt, npts,
                        max_step, limits) for p in range(npm)]
    n, L = members.A.shape[1], members.A.shape[1] + 2 * u.shape[0] + 4 * members.tau.shape[1] * (
        2 * HERMITE_ORDER + 2)
    steps = max(plan.steps for plan in plans)
    per_member = 8.0 * (L * (n + 3 * members.tau.shape[1] * (HERMITE_ORDER + 1)) * 2
                        + (steps + 4) * members.tau.shape[1] * (2 * HERMITE_ORDER + 2))
    check_memory("plants", npm, 8.0 * npm * ny * npts + min(npm, BATCH) * per_member
                 + 8.0 * (steps + 1) * (1 + 3 * u.shape[0]), limits,
                 "use fewer plants or output points, or raise Limits.max_memory_bytes")
    nsub = np.array([plan.nsub for plan in plans])
    Y = np.zeros((npm, ny, npts))
    done = 0
    for sub in np.unique(nsub):
        group = np.flatnonzero(nsub == sub)
        plan = plans[int(group[0])]
        tg = plan.h * np.arange(plan.steps + 1)
        ug = np.ascontiguousarray(np.column_stack([np.interp(tg, t, row) for row in u]))
        for start in range(0, group.size, BATCH):
            idx = group[start:start + BATCH]
            disc = discretise(members.take(idx), plan.h, HERMITE_ORDER, plan.steps)
            out = _kernel.run(disc, ug, int(sub), np.zeros((idx.size, n)))
            Y[idx] = out.transpose(0, 2, 1)
            done += idx.size
            if progress is not None:
                progress(done, npm)
    return Y, np.array([plan.h for plan in plans])
