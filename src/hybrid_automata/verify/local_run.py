"""Running a campaign in this machine's processes: the start method of the workers, the
frozen heap while a campaign runs, and both phases of a campaign on a process pool."""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor
from typing import TYPE_CHECKING, Any

from .dask_backend import UnitFailure
from .shrink_phase import ShrinkScheduler, ShrinkUnit, run_shrink
from .worker_pool import Job, drain

if TYPE_CHECKING:
    from .campaign import WorkUnit

__all__ = ["heap_frozen", "run_in_pool", "worker_context"]


def worker_context() -> Any:
    """``fork`` where it is safe (Linux, and this process runs a single Python thread): the
    workers start with everything this process has imported and loaded, which is most of a
    short campaign's cost under ``spawn``. Otherwise ``spawn`` (the units are spawn-safe;
    macOS's system libraries do not survive ``fork``)."""
    if sys.platform.startswith("linux") and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


@contextlib.contextmanager
def heap_frozen() -> Iterator[None]:
    """The objects alive now kept out of garbage collections until the block ends
    (:func:`gc.freeze`; the objects made meanwhile are collected as usual).

    A campaign's process holds a loaded spec's modules and compiled code, about 10⁵ objects,
    and hypothesis' first run in a process calls :func:`gc.collect` (when it registers its
    random generator), about 0.1 s over such a heap; a forked worker makes that call again
    over the heap it inherited. Freezing before the workers are forked, the stdlib's
    documented step for ``fork``, spares both, and the parent's own collections too. A heap
    the caller has frozen already is left as it is."""
    if gc.get_freeze_count():
        yield
        return
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def run_in_pool(
    pool: Executor,
    workers: int,
    units: Sequence[WorkUnit],
    run_unit: Callable[[WorkUnit], Any],
    unit_done: Callable[[WorkUnit], None],
) -> tuple[list[Any], list[UnitFailure], list[ShrinkUnit], list[Any], list[UnitFailure]]:
    """Both phases of a campaign on ``pool``: the units in batch order, and each shrink as
    soon as it is decided (:class:`~.shrink_phase.ShrinkScheduler`), ahead of the units still
    waiting, so that a long shrink overlaps the last units. ``run_unit`` runs a unit
    (:func:`~.campaign.run_unit`); ``unit_done(unit)`` is called as each unit finishes.
    Returns the units' results and failures, the shrink units, their results and failures."""
    scheduler = ShrinkScheduler(units)
    position = {u.batch: k for k, u in enumerate(units)}
    results: list[Any] = [None] * len(units)
    tasks: list[ShrinkUnit] = []
    shrunk: list[Any] = []
    failures: list[UnitFailure] = []
    shrink_failures: list[UnitFailure] = []

    def done(job: Job, result: Any, error: str | None) -> list[Job]:
        if isinstance(job.task, ShrinkUnit):
            tasks.append(job.task)
            shrunk.append(result)
            if error is not None:
                shrink_failures.append(UnitFailure(job.task.batch, error))
            return []
        unit: WorkUnit = job.task
        results[position[unit.batch]] = result
        if error is not None:
            failures.append(UnitFailure(unit.batch, error))
        unit_done(unit)
        return [Job(run_shrink, t) for t in scheduler.unit_done(unit, result)]

    drain(pool, workers, [Job(run_unit, u) for u in units], done)
    failures.sort(key=lambda f: f.batch)
    shrink_failures.sort(key=lambda f: f.batch)
    return results, failures, tasks, shrunk, shrink_failures
