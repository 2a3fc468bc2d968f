"""Figures of merit of one run, the same for the hybrid method and for every baseline.

:func:`run_metrics` samples a run (every integrator point plus a uniform grid of each flow
segment), evaluates the joint rates the method applies there, and reduces them to the
comparison's columns. Units: s, m, rad, m/s, rad/s; "peak joint rate" is the largest
``|q̇_i|`` over joints and samples, in m/s or rad/s (the unit of that joint).

* ``det_active``: ``|det J_s|`` of the active secondary set (= ``|det Ns|``, the quantity whose
  zero is the state's singularity; NaN for the pseudoinverse, which has no secondary set);
* ``manipulability``: ``sqrt(det(J Jᵀ))`` of the full 3 × n Jacobian (every method);
* ``det_initial``: ``|det|`` of the initial kinematic state's set, whatever the active one is,
  so that a passage through the initial state's singularity shows in every method;
* ``initial_primaries_at_rest_until_s``: how long the joints outside the initial secondary set
  (the 2P4R's base) stay at rest (``|q̇| ≤ 1e-9``; the last sample before they move): the
  hybrid method and the fixed-state baselines leave them still while the initial state can do
  the task;
* ``prismatic_travel`` / ``revolute_travel``: ``Σ_i ∫ |q̇_i| dt`` over the prismatic
  (m) and the revolute (rad) joints.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from hybrid_automata.trajectory import Trajectory

from ..chain import PlanarChain
from ..task import EndEffectorTask
from .jacobian import manipulability, pose_and_jacobian

__all__ = ["RunSeries", "run_metrics", "sample_times"]

FloatArray = npt.NDArray[np.float64]

#: A joint rate at or below this (m/s, rad/s) counts as at rest.
REST_RATE = 1e-9

#: Joint rates at (t, q, location): a method's flow restricted to the joints.
RatesFn = Callable[[float, FloatArray, str], FloatArray]


@dataclass
class RunSeries:
    """Sampled time series of one run (index: sample), and its scalar metrics."""

    method: str
    scenario: str
    t: FloatArray
    location: list[str]
    q: FloatArray
    qdot: FloatArray
    position_error: FloatArray
    orientation_error: FloatArray
    det_active: FloatArray
    det_initial: FloatArray
    manipulability: FloatArray
    damping: FloatArray
    metrics: dict[str, Any] = field(default_factory=dict)

    @property
    def peak_rate(self) -> FloatArray:
        """Largest ``|q̇_i|`` over the joints, per sample."""
        return np.max(np.abs(self.qdot), axis=1)


def sample_times(trajectory: Trajectory, per_segment: int = 1000) -> list[tuple[float, FloatArray, str]]:
    """``(t, y, location)`` at every integrator point and ``per_segment`` uniform points of
    each flow segment, in hybrid-time order."""
    out: list[tuple[float, FloatArray, str]] = []
    for seg in trajectory.segments:
        if seg.t_end > seg.t_start:
            grid = np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, per_segment))
        else:
            grid = seg.ts[:1]
        out += [(float(tt), seg.state_at(float(tt)), seg.location) for tt in grid]
    return out


def _travel(t: FloatArray, qdot: FloatArray, mask: npt.NDArray[np.bool_]) -> float:
    if len(t) < 2 or not mask.any():
        return 0.0
    speed = np.sum(np.abs(qdot[:, mask]), axis=1)
    return float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)))


def _nan_max(values: FloatArray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.max(finite)) if finite.size else math.nan


def _nan_min(values: FloatArray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.min(finite)) if finite.size else math.nan


def run_metrics(
    *,
    method: str,
    scenario: str,
    chain: PlanarChain,
    task: EndEffectorTask,
    trajectory: Trajectory,
    rates: RatesFn,
    secondary_of: Callable[[str], Sequence[str] | None],
    initial_secondary: Sequence[str],
    damping: Callable[[FloatArray], float] | None = None,
    per_segment: int = 1000,
) -> RunSeries:
    """Sample ``trajectory`` and compute the comparison's metrics.

    ``rates(t, y, location)`` gives the joint rates the method applies; ``secondary_of(location)``
    the active secondary joints (``None``: every joint moves, no secondary set); ``damping(q)``
    the damping λ (DLS only). A sample where the rates cannot be evaluated (e.g. exactly at a
    singular posture) gets NaN rates and is left out of the maxima.
    """
    n = chain.n
    samples = sample_times(trajectory, per_segment)
    t = np.array([s[0] for s in samples])
    locs = [s[2] for s in samples]
    ys = np.array([s[1] for s in samples]).reshape(len(samples), -1)
    q = ys[:, :n]
    qdot = np.full((len(t), n), np.nan)
    for k, (tt, yy, loc) in enumerate(samples):
        try:
            qdot[k] = rates(tt, yy, loc)
        except Exception:  # a singular posture: leave NaN, the termination says why
            continue
    init_idx = chain.indices(initial_secondary)
    pos_err, ori_err = np.empty(len(t)), np.empty(len(t))
    det_active, det_initial = np.full(len(t), np.nan), np.empty(len(t))
    manip, lam = np.empty(len(t)), np.zeros(len(t))
    for k in range(len(t)):
        pose, jac = pose_and_jacobian(chain, q[k])
        e = task.pose(float(t[k])) - pose
        pos_err[k], ori_err[k] = math.hypot(e[0], e[1]), abs(e[2])
        secondary = secondary_of(locs[k])
        if secondary is not None:
            det_active[k] = abs(float(np.linalg.det(jac[:, chain.indices(secondary)])))
        det_initial[k] = abs(float(np.linalg.det(jac[:, init_idx])))
        manip[k] = manipulability(jac)
        if damping is not None:
            lam[k] = damping(q[k])
    series = RunSeries(
        method, scenario, t, locs, q, qdot, pos_err, ori_err, det_active, det_initial, manip, lam
    )
    primaries = [i for i in range(n) if i not in init_idx]
    moving = np.any(np.abs(np.nan_to_num(qdot[:, primaries])) > REST_RATE, axis=1) if primaries else []
    # the last sample before the first one where they move (the whole run if they never do)
    first_move = int(np.argmax(moving)) if np.any(moving) else len(t)
    at_rest_until = float(t[max(first_move - 1, 0)])
    peak = np.where(np.isfinite(qdot), np.abs(qdot), -1.0)
    k_peak, j_peak = np.unravel_index(int(np.argmax(peak)), peak.shape)
    term = trajectory.termination
    series.metrics = {
        "method": method,
        "scenario": scenario,
        "termination": term.to_dict(),
        "reaches_t_end": term.cause == "t_end",
        "t_final_s": float(trajectory.t_final),
        "max_position_error_m": _nan_max(pos_err),
        "max_orientation_error_rad": _nan_max(ori_err),
        "final_position_error_m": float(pos_err[-1]),
        "peak_joint_rate": float(peak[k_peak, j_peak]) if peak[k_peak, j_peak] >= 0 else math.nan,
        "peak_joint": chain.names[int(j_peak)],
        "peak_joint_rate_t_s": float(t[k_peak]),
        "peak_rate_per_joint": {name: _nan_max(np.abs(qdot[:, i])) for i, name in enumerate(chain.names)},
        "min_det_active": _nan_min(det_active),
        "min_det_initial_state": _nan_min(det_initial),
        "min_manipulability": _nan_min(manip),
        "max_damping": float(np.max(lam)),
        "switches": len(trajectory.jumps),
        "sequence": [trajectory.segments[0].location, *(jp.target for jp in trajectory.jumps)],
        "initial_primaries_at_rest_until_s": at_rest_until,
        "prismatic_travel_m": _travel(t, np.nan_to_num(qdot), ~chain.is_revolute),
        "revolute_travel_rad": _travel(t, np.nan_to_num(qdot), chain.is_revolute),
        "wall_time_s": float(trajectory.stats.get("wall_time_s", math.nan)),
        "final_posture": chain.as_mapping(q[-1]),
    }
    return series
