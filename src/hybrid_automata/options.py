"""Options of a simulation run (:class:`SimulationOptions`), validated at construction."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any

from .errors import InvalidOptionError

__all__ = ["MAX_IMPLIED_STEPS", "RECORD_MODES", "SOLVE_IVP_METHODS", "SimulationOptions"]

SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")

#: What a run keeps: every solver point and the dense output, the points only, or only the
#: segments' end points (and the jumps).
RECORD_MODES = ("dense", "samples", "jumps")

#: Largest number of integration steps a run's settings may imply ((t_end - t0) / max_step).
MAX_IMPLIED_STEPS = 1e9


@dataclass(frozen=True)
class SimulationOptions:
    """Options of a run. Times are in the model's time unit.

    ``max_step=None`` bounds the step to ``(t_end - t0) / 100`` so that sign changes of the
    event functions cannot hide inside a long step; ``math.inf`` lifts the bound.
    ``event_tol`` scales the band within which an atom counts as on its boundary:
    ``|s| <= event_tol * (1 + scale)`` (see :mod:`hybrid_automata.boundary`).
    ``target_invariant`` is ``"check"`` (an edge is enabled only if the target location's
    invariant holds at the reset state, as in SpaceEx and CORA) or ``"ignore"``.
    ``max_memory_mb`` bounds the memory of the recorded trajectory (cause ``memory_limit``);
    ``record`` (:data:`RECORD_MODES`) chooses what is kept: with ``samples`` or ``jumps`` the
    solver is restarted every ~2000 steps so that memory stays flat on long runs.
    """

    t_end: float = 10.0
    t0: float = 0.0
    method: str = "RK45"
    rtol: float = 1e-8
    atol: float = 1e-10
    max_step: float | None = None
    first_step: float | None = None
    euler_dt: float = 2e-3
    max_jumps: int = 10_000
    zeno_jumps: int = 10
    zeno_window: float = 1e-2
    event_tol: float = 1e-9
    dense_checks: int = 8
    target_invariant: str = "check"
    max_memory_mb: float = 512.0
    record: str = "dense"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.t_end) and math.isfinite(self.t0)) or self.t_end < self.t0:
            raise InvalidOptionError(f"t_end must be finite and >= t0={self.t0}, got {self.t_end!r}")
        if self.method not in (*SOLVE_IVP_METHODS, "Euler"):
            raise InvalidOptionError(
                f"unknown method {self.method!r}; known methods: {', '.join((*SOLVE_IVP_METHODS, 'Euler'))}"
            )
        for name in ("rtol", "atol", "euler_dt", "zeno_window", "event_tol", "max_memory_mb"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and v > 0 and math.isfinite(v)):
                raise InvalidOptionError(f"{name} must be a positive number, got {v!r}")
        if self.max_step is not None and not self.max_step > 0:
            raise InvalidOptionError(f"max_step must be positive, got {self.max_step!r}")
        for name in ("max_jumps", "zeno_jumps", "dense_checks"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise InvalidOptionError(f"{name} must be a positive integer, got {v!r}")
        if self.record not in RECORD_MODES:
            raise InvalidOptionError(f"record must be one of {', '.join(RECORD_MODES)}, got {self.record!r}")
        if self.target_invariant not in ("check", "ignore"):
            raise InvalidOptionError(
                f"target_invariant must be 'check' or 'ignore', got {self.target_invariant!r}"
            )
        span = self.t_end - self.t0
        step = self.euler_dt if self.method == "Euler" else self.max_step
        if step is not None and math.isfinite(step) and span / step > MAX_IMPLIED_STEPS:
            name = "euler_dt" if self.method == "Euler" else "max_step"
            raise InvalidOptionError(
                f"{name}={step:g} over t_end - t0 = {span:g} implies {span / step:.3g} steps "
                f"(more than {MAX_IMPLIED_STEPS:.0e}): the run cannot finish; raise {name} or lower t_end"
            )

    def with_changes(self, **kw: Any) -> SimulationOptions:
        return replace(self, **kw)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        if d["max_step"] is not None and math.isinf(d["max_step"]):
            d["max_step"] = "inf"
        return d
