"""Scale-out of sweeps: split work in chunks and run them on any ``concurrent.futures.Executor``.

``executor=None`` runs the chunks in order in the calling process. Any executor with
``submit`` works: ``concurrent.futures.ThreadPoolExecutor``/``ProcessPoolExecutor``, or a
``dask.distributed`` cluster through ``Client.get_executor()`` (smithpred itself never imports
dask). Chunk functions are module-level and their arguments plain data (arrays, DelayLTIs), so
they pickle; the results are concatenated in chunk order, so a parallel run returns exactly what
the serial run returns.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..errors import InvalidParameterError

__all__ = ["chunk_slices", "run_chunks"]


def chunk_slices(n: int, executor: Any = None, chunks: int | None = None) -> list[slice]:
    """Split ``range(n)`` into contiguous slices.

    Parameters
    ----------
    n : int
        Number of work items.
    executor : Executor, optional
        Without one (and without ``chunks``) the work is one chunk; with one, four chunks per
        worker (``_max_workers`` when the executor exposes it, else 8 chunks).
    chunks : int, optional
        Number of chunks (clipped to ``n``).
    """
    if chunks is None:
        workers = getattr(executor, "_max_workers", None) if executor is not None else None
        chunks = 1 if executor is None else 4 * int(workers) if workers else 8
    if not isinstance(chunks, (int, np.integer)) or chunks < 1:
        raise InvalidParameterError("chunks", chunks, "must be an integer >= 1")
    edges = np.linspace(0, n, min(int(chunks), max(n, 1)) + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def run_chunks(func: Callable[[Any], Any], tasks: Sequence[Any], executor: Any = None) -> list:
    """``[func(t) for t in tasks]``, on ``executor`` when given (results in task order).

    Raises
    ------
    InvalidParameterError
        If ``executor`` has no ``submit`` method.
    """
    if executor is None:
        return [func(t) for t in tasks]
    if not callable(getattr(executor, "submit", None)):
        raise InvalidParameterError(
            "executor", executor,
            "must be None or a concurrent.futures.Executor (e.g. ProcessPoolExecutor, or "
            "dask.distributed Client.get_executor())",
        )
    futures = [executor.submit(func, t) for t in tasks]
    return [f.result() for f in futures]
