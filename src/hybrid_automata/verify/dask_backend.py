"""Running campaign units on Dask (``hybrid verify --dask ADDRESS | local[:N]``).

Every :class:`~.campaign.WorkUnit` becomes one task ``run_unit(unit)`` (plain picklable data;
each worker reloads the spec from ``unit.spec_path``, which must therefore be readable at that
path on every worker), and every refuted property one more, ``run_shrink`` (its shrink, see
:mod:`.shrink_phase`), on the same client. ``local`` or ``local:N`` starts a
:class:`dask.distributed.LocalCluster` of ``N`` worker processes (default 2, one thread
each) for the duration of the campaign; any other address is a running scheduler
(``tcp://host:8786``).

Failures: a task that raises is retried ``retries`` times (Dask's ``retries``); a task whose
worker dies is rescheduled by the scheduler (up to ``distributed.scheduler.allowed-failures``
times, then it fails with ``KilledWorker``). A unit that still fails is returned in the
failure list with its error, never dropped; the caller reports it.

Dask is an optional dependency (``pip install 'hybrid-automata[dask]'``).
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import InvalidOptionError

__all__ = ["UnitFailure", "dask_client", "map_on_dask", "parse_dask_address", "run_units_on_dask"]

_LOCAL = re.compile(r"^local(?::(\d+))?$")


@dataclass(frozen=True)
class UnitFailure:
    """A unit that kept failing: its ``batch`` index and the last error."""

    batch: int
    error: str

    def to_dict(self) -> dict[str, Any]:
        return {"batch": self.batch, "error": self.error}


def parse_dask_address(address: str) -> tuple[str, int | None]:
    """``("local", N)`` for ``local[:N]``, else ``(address, None)``; ``InvalidOptionError``
    for an empty address or ``N < 1``."""
    text = address.strip()
    if not text:
        raise InvalidOptionError("--dask needs a scheduler address (tcp://host:8786) or local[:N]")
    m = _LOCAL.match(text)
    if m is not None:
        n = int(m.group(1)) if m.group(1) else 2
        if n < 1:
            raise InvalidOptionError(f"--dask local:N needs N >= 1, got {n}")
        return "local", n
    if text.startswith("local:"):
        raise InvalidOptionError(f"--dask: expected local or local:N (N workers), got {address!r}")
    return text, None


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError:  # pragma: no cover - depends on the installation
        raise InvalidOptionError("--dask needs dask.distributed: "
                                 "pip install 'hybrid-automata[dask]'") from None
    return distributed


@contextlib.contextmanager
def dask_client(address: str) -> Iterator[Any]:
    """A ``distributed.Client`` for ``address`` (:func:`parse_dask_address`): on a
    :class:`~distributed.LocalCluster` started for the block (``local[:N]``), or on a running
    scheduler. Closed (and the local cluster stopped) when the block ends."""
    distributed = _import_distributed()
    where, n_workers = parse_dask_address(address)
    cluster = None
    if where == "local":
        cluster = distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=40)
        client = distributed.Client(cluster)
    else:
        try:
            client = distributed.Client(where, timeout="30s")
        except (OSError, TimeoutError) as exc:
            raise InvalidOptionError(f"--dask: cannot reach the scheduler at {where!r}: {exc}") from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def map_on_dask(
    client: Any,
    fn: Callable[[Any], Any],
    units: Sequence[Any],
    *,
    retries: int = 2,
    progress: Callable[[int], None] | None = None,
) -> tuple[list[Any | None], list[UnitFailure]]:
    """``fn(unit)`` for every unit on ``client``: the results aligned with ``units`` (``None``
    for a failed unit) and the failures in unit order (by ``unit.batch``, else the index).
    ``progress(k)`` is called with the index of each unit completed."""
    distributed = _import_distributed()
    results: list[Any | None] = [None] * len(units)
    failures: list[UnitFailure] = []
    if not units:
        return results, failures
    futures = client.map(fn, list(units), pure=False, retries=retries)
    index = {f.key: k for k, f in enumerate(futures)}
    for fut in distributed.as_completed(futures):
        k = index[fut.key]
        try:
            results[k] = fut.result()
        except Exception as exc:
            failures.append(UnitFailure(getattr(units[k], "batch", k), f"{type(exc).__name__}: {exc}"))
        if progress is not None:
            progress(k)
    failures.sort(key=lambda f: f.batch)
    return results, failures


def run_units_on_dask(
    units: Sequence[Any],
    address: str,
    *,
    fn: Callable[[Any], Any] | None = None,
    retries: int = 2,
    progress: Callable[[int], None] | None = None,
) -> tuple[list[Any | None], list[UnitFailure]]:
    """Run ``fn(unit)`` (default :func:`~.campaign.run_unit`) for every unit on Dask
    (:func:`dask_client` and :func:`map_on_dask`).

    Returns the results aligned with ``units`` (``None`` for a failed unit) and the failures
    in unit order. ``progress(k)`` is called with the index of each unit completed."""
    if fn is None:
        from .campaign import run_unit

        fn = run_unit
    with dask_client(address) as client:
        return map_on_dask(client, fn, units, retries=retries, progress=progress)
