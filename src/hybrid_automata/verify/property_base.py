"""What every property returns: :class:`PropertyResult` with an optional :class:`Violation`,
and the :class:`Property` interface."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import FloatArray
from ..runtime import CompiledAutomaton
from ..trajectory import Trajectory
from .sampling import RunSignals

__all__ = ["Property", "PropertyResult", "Violation", "state_dict", "state_vector"]


@dataclass(frozen=True)
class Violation:
    """Where and how a property fails: time ``t``, active ``location``, hybrid index ``j``,
    a ``value`` (robustness, jump size or count; ``None`` when there is none) and the state
    (``{variable: value}``) at ``t``."""

    t: float
    location: str
    value: float | None
    message: str
    j: int | None = None
    state: Mapping[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "location": self.location,
            "j": self.j,
            "value": self.value,
            "message": self.message,
            "state": dict(self.state),
        }


@dataclass(frozen=True)
class PropertyResult:
    """Outcome of one property on one run; ``robustness`` is a signed margin (>= 0 where the
    property holds) when the kind has one, used to guide the search."""

    name: str
    holds: bool
    violation: Violation | None = None
    robustness: float | None = None


class Property:
    """Base class: ``check(trajectory, compiled, constants, signals) -> PropertyResult``.

    ``signals`` is the run's shared :class:`~.sampling.RunSignals` (built when omitted), so
    that every property of one run evaluates each signal once."""

    name: str
    kind: str

    def check(
        self,
        traj: Trajectory,
        ca: CompiledAutomaton,
        constants: Mapping[str, float] | None = None,
        signals: RunSignals | None = None,
    ) -> PropertyResult:
        raise NotImplementedError

    def _ok(self, robustness: float | None = None) -> PropertyResult:
        return PropertyResult(self.name, True, None, robustness)

    def _fail(self, v: Violation, robustness: float | None = None) -> PropertyResult:
        return PropertyResult(self.name, False, v, robustness)


def state_vector(traj: Trajectory, state: Mapping[str, float]) -> FloatArray:
    return np.array([float(state[v]) for v in traj.variables], dtype=float)


def state_dict(traj: Trajectory, y: FloatArray) -> dict[str, float]:
    return {v: float(x) for v, x in zip(traj.variables, y, strict=True)}
