"""What a run keeps: its flow segments (thinned as ``simulation.record`` asks) and its jumps,
with the memory they take checked against ``simulation.max_memory_mb``."""

from __future__ import annotations

from typing import Any

import numpy as np

from .dense_output import PiecewiseDense, dense_bytes
from .discrete import RunStop
from .model import FloatArray, HybridAutomaton
from .options import SimulationOptions
from .trajectory import Jump, Segment

__all__ = ["TrajectoryRecorder"]


class TrajectoryRecorder:
    """The segments and jumps of one run. ``stats["segments"]`` counts the pieces appended."""

    def __init__(
        self, automaton: HybridAutomaton, options: SimulationOptions, stats: dict[str, float]
    ) -> None:
        self.m = automaton
        self.record = options.record
        self.t0 = options.t0
        self.max_memory_mb = options.max_memory_mb
        self.stats = stats
        self.segments: list[Segment] = []
        self.jumps: list[Jump] = []
        self._bytes = 0
        self._max_bytes = options.max_memory_mb * 2**20

    def jump(self, idx: int, t: float, y: FloatArray, y_new: FloatArray) -> str:
        """Record the jump along edge ``idx`` at ``t`` from ``y`` to ``y_new``; its target."""
        edge = self.m.edges[idx]
        self.jumps.append(
            Jump(
                t=t,
                j=len(self.jumps) + 1,
                source=edge.source,
                target=edge.target,
                label=edge.label,
                edge=idx,
                state_before=self.m.state_dict(y),
                state_after=self.m.state_dict(y_new),
            )
        )
        self.count_bytes(64 * (2 * len(y) + 8))
        return edge.target

    def count_bytes(self, n: int) -> None:
        self._bytes += n
        if self._bytes > self._max_bytes:
            raise RunStop(
                "memory_limit",
                self.segments[-1].t_end if self.segments else self.t0,
                f"the recorded trajectory passed max_memory_mb={self.max_memory_mb:g} "
                "(raise simulation.max_memory_mb, shorten t_end, or record less)",
            )

    def append(self, j: int, location: str, ts: FloatArray, ys: FloatArray, dense: Any) -> None:
        """Record a piece of segment ``j``, thinned as ``record`` asks (``dense``: every solver
        point and the dense output; ``samples``: the points only; ``jumps``: the end points)."""
        self.stats["segments"] += 1
        ts = np.asarray(ts, dtype=float)
        ys = np.asarray(ys, dtype=float).reshape(len(ts), -1)
        record = self.record
        if record != "dense":
            dense = None
        if record == "jumps" and len(ts) > 2:
            ts, ys = ts[[0, -1]], ys[[0, -1]]
        self.count_bytes(ts.nbytes + ys.nbytes + dense_bytes(dense))
        if self.segments and self.segments[-1].j == j:
            prev = self.segments[-1]
            was_point = len(prev.ts) == 1
            if was_point and ts[0] == prev.ts[0] and ys[0].tolist() == prev.ys[0].tolist():
                # a flow piece from the segment's start point (after a jump): it replaces it
                prev.ts, prev.ys = ts, ys
                prev.dense = None if dense is None else PiecewiseDense(prev.t_end, dense)
                prev.t_end = float(ts[-1])
                return
            if record == "jumps":
                prev.ts = np.array([prev.ts[0], ts[-1]])
                prev.ys = np.vstack([prev.ys[0], ys[-1]])
            else:
                prev.ts = np.concatenate([prev.ts, ts[1:]])
                prev.ys = np.vstack([prev.ys, ys[1:]])
            if was_point:
                prev.dense = None if dense is None else PiecewiseDense(prev.t_end, dense)
            elif isinstance(prev.dense, PiecewiseDense) and dense is not None:
                prev.dense.append(prev.t_end, dense)
            else:
                prev.dense = None
            prev.t_end = float(ts[-1])
            return
        self.segments.append(
            Segment(
                j=j,
                location=location,
                t_start=float(ts[0]),
                t_end=float(ts[-1]),
                ts=ts,
                ys=ys,
                dense=None if dense is None else PiecewiseDense(float(ts[0]), dense),
            )
        )
