"""Running campaign tasks on a local process pool, a failed task retried once here."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future, as_completed
from typing import Any

from .dask_backend import UnitFailure

__all__ = ["map_in_pool"]


def map_in_pool(
    pool: Executor,
    fn: Callable[[Any], Any],
    tasks: Sequence[Any],
    progress: Callable[[int], None] | None = None,
) -> tuple[list[Any | None], list[UnitFailure]]:
    """``fn(task)`` for every task on ``pool``: the results aligned with ``tasks`` and the
    failures in task order. A task that raises in a worker is run once more in this process;
    if that raises too, its result is ``None`` and a :class:`~.dask_backend.UnitFailure`
    (``task.batch``, both errors) says why. ``progress(k)`` is called with the index of each
    task done."""
    results: list[Any | None] = [None] * len(tasks)
    failures: list[UnitFailure] = []
    futures: dict[Future[Any], int] = {pool.submit(fn, task): k for k, task in enumerate(tasks)}
    for fut in as_completed(futures):
        k = futures[fut]
        try:
            results[k] = fut.result()
        except Exception as exc:
            try:
                results[k] = fn(tasks[k])
            except Exception as again:
                failures.append(UnitFailure(getattr(tasks[k], "batch", k), f"{type(again).__name__}: {again}"
                                            f" (first attempt: {type(exc).__name__}: {exc})"))
        if progress is not None:
            progress(k)
    failures.sort(key=lambda f: f.batch)
    return results, failures
