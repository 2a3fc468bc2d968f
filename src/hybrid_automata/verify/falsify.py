"""Robustness-guided falsification (``hybrid verify --search guided``).

The varied ranges form a box, scaled to the unit cube; a choice set is one more coordinate
(its value index: ``floor(n z)``). scipy's :func:`~scipy.optimize.dual_annealing` (generalised
simulated annealing with derivative-free Powell local searches, tolerance ``1e-4`` of the
range) minimises the property's robustness over the cube (``PropertyResult.robustness``: the
STL robustness for ``stl``/``always``/``eventually``/``invariants``, the margin to the
tolerance for ``continuous``, the jumps left for ``max_jumps``), seeded; every evaluation is
one simulation and a run that fails stops it at once. When the optimiser ends before the
budget, it restarts with the next seed. Runs are the same cached runs as the random search's.

Dual annealing was preferred to differential evolution (Sobol population of 16) after a small
experiment on the ball's narrow failure (``v >= -7.6``, 2 % of the range), where it needed far
fewer runs. Its local searches are Powell's (no derivatives): with finite-difference L-BFGS-B
it found the case study's joint-rate cascade in 3 of 5 seeds within 200 runs, without local
search in 5 of 5 but missing the ball's narrow corner, with Powell in 5 of 5 and the corner
too (``benchmarks/bench_falsify.py``, docs/verification.md).

The first failing point is then handed to hypothesis through an in-memory example database
(phases *reuse* and *shrink*): hypothesis replays it and shrinks it exactly as it shrinks
its own finds, so a guided and a random counterexample read the same. ``examples`` counts
the optimiser's runs up to and including the first failure, ``shrinks`` hypothesis' runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import scipy.optimize

from .joint_search import failed_result
from .properties import Property, PropertyResult
from .runs import Builder, Values, check_run, run_example
from .search import SearchResult
from .section import Choices, Range, Varied

__all__ = ["FD_STEP", "guided_search"]

#: Finite-difference step of the local searches, as a fraction of each range.
FD_STEP = 1e-4

_HUGE = 1e300


class _Stop(Exception):
    pass


class _Failed(Exception):
    def __init__(self, values: Values, result: PropertyResult) -> None:
        super().__init__("violated")
        self.values = values
        self.result = result



def _coordinates(varied: Sequence[Varied]) -> list[tuple[int, float, float]]:
    """``(index into varied, low, high)`` of every free coordinate."""
    out = []
    for k, v in enumerate(varied):
        d = v.domain
        if isinstance(d, Range):
            if d.high > d.low:
                out.append((k, d.low, d.high))
        elif len(d.values) > 1:
            out.append((k, 0.0, float(len(d.values))))
    return out


def _decode(varied: Sequence[Varied], coords: list[tuple[int, float, float]], z: np.ndarray) -> Values:
    values: Values = {}
    for v in varied:
        d = v.domain
        values[(v.group, v.name)] = d.low if isinstance(d, Range) else d.values[0]
    for (k, low, high), x in zip(coords, z, strict=True):
        v = varied[k]
        d = v.domain
        u = min(max(float(x), 0.0), 1.0)
        if isinstance(d, Range):
            values[(v.group, v.name)] = float(min(max(low + u * (high - low), low), high))
        else:
            assert isinstance(d, Choices)
            values[(v.group, v.name)] = d.values[min(math.floor(u * len(d.values)), len(d.values) - 1)]
    return values


def guided_search(
    prop: Property,
    builder: Builder,
    varied: Sequence[Varied],
    *,
    examples: int,
    seed: int,
    constants: Mapping[str, str | float] | None = None,
    progress: Callable[[], None] | None = None,
    shrink: bool = True,
) -> SearchResult:
    """Minimise ``prop``'s robustness over the varied box for up to ``examples`` runs; shrink
    the first violation with hypothesis."""
    coords = _coordinates(varied)
    calls = 0

    def objective(z: np.ndarray) -> float:
        nonlocal calls
        if calls >= examples:
            raise _Stop
        calls += 1
        values = _decode(varied, coords, z)
        result = check_run(prop, run_example(builder, values, constants))
        if progress is not None:
            progress()
        if not result.holds:
            raise _Failed(values, result)
        r = result.robustness
        if r is None or math.isnan(r):
            return _HUGE
        return float(min(max(r, -_HUGE), _HUGE))

    failed: _Failed | None = None
    try:
        if not coords:
            objective(np.zeros(0))
        else:
            bounds = [(0.0, 1.0)] * len(coords)
            # Local searches are derivative-free (Powell): robustness is not smooth (a min over
            # time of a max over atoms), so finite-difference gradients waste runs.
            local = {"method": "Powell", "bounds": bounds, "options": {"xtol": FD_STEP}}
            restart = 0
            while calls < examples:
                scipy.optimize.dual_annealing(objective, bounds, seed=seed + restart, maxfun=examples,
                                              minimizer_kwargs=local)
                restart += 1
    except _Stop:
        pass
    except _Failed as exc:
        failed = exc
    if failed is None:
        return SearchResult(prop.name, prop.kind, True, calls)
    return failed_result(prop, builder, varied, examples=examples, seed=seed, constants=constants,
                         values=failed.values, result=failed.result, calls=calls, shrink=shrink)
