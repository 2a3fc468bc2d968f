"""End-effector tasks: desired pose ``ξ_d(t) = [x_e, y_e, φ_e]`` as sums of smooth moves.

Each move changes one task coordinate by ``displacement`` (metres or radians) between
``start`` and ``end`` (seconds) with a rest-to-rest profile:

* ``quintic`` (minimum jerk): ``d·(10s³ − 15s⁴ + 6s⁵)``, ``s = (t − start)/(end − start)``;
  position, velocity and acceleration are continuous, velocity and acceleration vanish at
  both ends;
* ``cubic``: ``d·(3s² − 2s³)`` (velocity continuous, acceleration jumps at the ends).

Outside ``[start, end]`` a move contributes 0 before and ``displacement`` after. A coordinate
may also be given a ``target`` instead of a displacement: the move then goes from the
coordinate's initial value to ``target``.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = [
    "COORDINATES",
    "EndEffectorTask",
    "Move",
    "MoveSpec",
    "TaskSpec",
    "profile",
    "profile_rate",
    "profile_rate_grid",
]

FloatArray = NDArray[np.float64]

#: Task coordinates, in the order of the pose vector ξ = [x_e, y_e, φ_e].
COORDINATES: tuple[str, ...] = ("xe", "ye", "phie")

Profile = Literal["quintic", "cubic"]


def profile(kind: Profile, s: float) -> tuple[float, float, float]:
    """Normalised profile ``(p, dp/ds, d²p/ds²)`` at ``s`` (clamped to [0, 1])."""
    p, dp = profile_rate(kind == "quintic", s)
    if s <= 0.0 or s >= 1.0:
        return p, dp, 0.0
    if kind == "quintic":
        return p, dp, 60 * s * (1 - 3 * s + 2 * s * s)
    return p, dp, 6 - 12 * s


def profile_rate(quintic: bool, s: float) -> tuple[float, float]:
    """``(p, dp/ds)`` of :func:`profile` (quintic, else cubic), for the hot path."""
    if s <= 0.0:
        return 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0
    if quintic:
        return s**3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2
    return 3 * s * s - 2 * s**3, 6 * s * (1 - s)


def profile_rate_grid(quintic: bool, s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """:func:`profile_rate` over an array of ``s`` (the same operations per element)."""
    inside = np.clip(s, 0.0, 1.0)
    if quintic:
        p = inside**3 * (10 - 15 * inside + 6 * inside * inside)
        dp = 30 * inside * inside * (1 - inside) ** 2
    else:
        p = 3 * inside * inside - 2 * inside**3
        dp = 6 * inside * (1 - inside)
    p = np.where(s <= 0.0, 0.0, np.where(s >= 1.0, 1.0, p))
    dp = np.where((s <= 0.0) | (s >= 1.0), 0.0, dp)
    return p, dp


class MoveSpec(BaseModel):
    """One move of the spec's ``task.moves`` list."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    coordinate: Literal["xe", "ye", "phie"]
    start: float = Field(ge=0.0, description="start time (s)")
    end: float = Field(description="end time (s)")
    displacement: float | None = Field(default=None, description="change (m or rad)")
    target: float | None = Field(default=None, description="final value (m or rad)")
    profile: Profile = "quintic"

    @model_validator(mode="after")
    def _check(self) -> MoveSpec:
        if self.end <= self.start:
            raise ValueError(f"end ({self.end}) must be after start ({self.start})")
        if (self.displacement is None) == (self.target is None):
            raise ValueError("give exactly one of displacement or target")
        return self


class TaskSpec(BaseModel):
    """The spec's ``task:`` section: the duration and the moves of the end-effector."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    duration: float = Field(gt=0.0, description="task duration (s)")
    moves: list[MoveSpec] = Field(min_length=1)


@dataclass(frozen=True)
class Move:
    """A resolved move: ``coordinate`` index into ξ, times (s), displacement (m or rad)."""

    coordinate: int
    start: float
    end: float
    displacement: float
    profile: Profile = "quintic"


@dataclass(frozen=True)
class EndEffectorTask:
    """Desired end-effector pose starting at ``xi0`` (``[x_e, y_e, φ_e]``, m and rad)."""

    xi0: tuple[float, float, float]
    moves: tuple[Move, ...]
    duration: float

    @classmethod
    def from_spec(cls, spec: TaskSpec, xi0: Sequence[float]) -> EndEffectorTask:
        moves = []
        for m in spec.moves:
            k = COORDINATES.index(m.coordinate)
            d = m.displacement if m.displacement is not None else float(m.target or 0.0) - float(xi0[k])
            moves.append(Move(k, m.start, m.end, float(d), m.profile))
        x0 = (float(xi0[0]), float(xi0[1]), float(xi0[2]))
        return cls(x0, tuple(moves), spec.duration)

    def scaled(self, factor: float) -> EndEffectorTask:
        """The same task with every displacement multiplied by ``factor``."""
        moves = tuple(
            Move(m.coordinate, m.start, m.end, m.displacement * factor, m.profile) for m in self.moves
        )
        return EndEffectorTask(self.xi0, moves, self.duration)

    def evaluate(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(ξ_d, ξ̇_d, ξ̈_d)`` at time ``t`` (s)."""
        p = np.array(self.xi0, dtype=float)
        v = np.zeros(3)
        a = np.zeros(3)
        for m in self.moves:
            span = m.end - m.start
            f, df, ddf = profile(m.profile, (t - m.start) / span)
            p[m.coordinate] += m.displacement * f
            v[m.coordinate] += m.displacement * df / span
            a[m.coordinate] += m.displacement * ddf / span**2
        return p, v, a

    def pose(self, t: float) -> FloatArray:
        """Desired pose ``ξ_d(t)`` (m, m, rad)."""
        return self.evaluate(t)[0]

    def pose_and_rate(self, t: float) -> tuple[list[float], list[float]]:
        """``(ξ_d, ξ̇_d)`` at ``t`` as float lists: :meth:`evaluate` without numpy or the second
        derivative, for the simulation's hot path (the same sums in the same order, so the
        same floats)."""
        p = list(self.xi0)
        v = [0.0, 0.0, 0.0]
        for k, start, span, d, quintic in self.hot_moves:
            f, df = profile_rate(quintic, (t - start) / span)
            p[k] += d * f
            v[k] += d * df / span
        return p, v

    def pose_and_rate_grid(self, ts: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:meth:`pose_and_rate` at every time of ``ts`` (s, shape (N,)): ``(ξ_d, ξ̇_d)``, each of
        shape (3, N). The same sums in the same order, per element, with numpy."""
        ts = np.asarray(ts, dtype=float)
        p = np.repeat(np.asarray(self.xi0, dtype=float)[:, None], len(ts), axis=1)
        v = np.zeros((3, len(ts)))
        for k, start, span, d, quintic in self.hot_moves:
            f, df = profile_rate_grid(quintic, (ts - start) / span)
            p[k] += d * f
            v[k] += d * df / span
        return p, v

    @functools.cached_property
    def hot_moves(self) -> tuple[tuple[int, float, float, float, bool], ...]:
        """Per move: coordinate, start, span, displacement and whether the profile is quintic."""
        return tuple(
            (m.coordinate, m.start, m.end - m.start, m.displacement, m.profile == "quintic")
            for m in self.moves
        )

    @property
    def knots(self) -> tuple[float, ...]:
        """Times where a move starts or ends (s), sorted."""
        return tuple(sorted({m.start for m in self.moves} | {m.end for m in self.moves}))
