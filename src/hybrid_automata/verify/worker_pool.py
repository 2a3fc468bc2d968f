"""Running campaign tasks on a local process pool, a failed task retried once here.

:func:`drain` runs tasks that may add follow-ups as they finish (a campaign's shrinks,
:mod:`.shrink_phase`): at most ``slots`` tasks are in the pool at once, so that a follow-up
goes ahead of the tasks still waiting.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass
from typing import Any

__all__ = ["Job", "drain"]


def _run_again(fn: Callable[[Any], Any], task: Any, first: BaseException) -> tuple[Any, str | None]:
    """``fn(task)`` in this process after a worker's error ``first``: the result, or ``None``
    and both errors."""
    try:
        return fn(task), None
    except Exception as again:
        return None, f"{type(again).__name__}: {again} (first attempt: {type(first).__name__}: {first})"


@dataclass(frozen=True)
class Job:
    """``fn(task)``, to run in a pool."""

    fn: Callable[[Any], Any]
    task: Any


def drain(
    pool: Executor,
    slots: int,
    jobs: Iterable[Job],
    done: Callable[[Job, Any, str | None], Iterable[Job]],
) -> None:
    """Run ``jobs`` on ``pool``, at most ``slots`` at a time, in order. When a job finishes,
    ``done(job, result, error)`` is called (``error``: ``None``, or why the job failed in a
    worker and again in this process, its result then ``None``); the jobs it returns run
    before those still waiting."""
    waiting = deque(jobs)
    running: dict[Future[Any], Job] = {}
    while waiting or running:
        while waiting and len(running) < max(slots, 1):
            job = waiting.popleft()
            running[pool.submit(job.fn, job.task)] = job
        finished, _ = wait(running, return_when=FIRST_COMPLETED)
        for fut in finished:
            job = running.pop(fut)
            error: str | None = None
            try:
                result = fut.result()
            except Exception as exc:
                result, error = _run_again(job.fn, job.task, exc)
            waiting.extendleft(reversed(list(done(job, result, error))))
