"""Dense output of a flow segment: pieces of ``solve_ivp`` solutions stitched in time."""

from __future__ import annotations

import bisect
from typing import Any

import numpy as np

from .model import FloatArray

__all__ = ["PiecewiseDense", "dense_bytes"]


class PiecewiseDense:
    """Dense output of a segment integrated in pieces (breakpoints, chunks): ``(t)`` picks the
    piece that covers ``t`` by bisection."""

    def __init__(self, t_start: float, dense: Any) -> None:
        self._starts: list[float] = [t_start]
        self._pieces: list[Any] = [dense]

    def append(self, t_start: float, dense: Any) -> None:
        self._starts.append(t_start)
        self._pieces.append(dense)

    def __call__(self, t: Any) -> FloatArray:
        if np.ndim(t) == 0:
            i = max(bisect.bisect_left(self._starts, t) - 1, 0)
            return np.asarray(self._pieces[i](t), dtype=float)
        ts = np.asarray(t, dtype=float)
        which = np.maximum(np.searchsorted(self._starts, ts, side="left") - 1, 0)
        parts = {int(i): np.asarray(self._pieces[int(i)](ts[which == i]), dtype=float)
                 for i in np.unique(which)}
        first = next(iter(parts.values()))
        out = np.empty((first.shape[0], ts.size))
        for i, values in parts.items():
            out[:, which == i] = values
        return out


def dense_bytes(dense: Any) -> int:
    """Approximate memory of a ``solve_ivp`` dense output (its interpolants' arrays)."""
    total = 0
    for interp in getattr(dense, "interpolants", ()) or ():
        for value in vars(interp).values():
            if isinstance(value, np.ndarray):
                total += value.nbytes
    return total
