"""Post-processing of a singularity-avoidance run: dense samples and the paper's figures of merit.

:func:`analyse` turns a :class:`~hybrid_automata.trajectory.Trajectory` of the avoidance
automaton into a :class:`RunAnalysis`: time series sampled on every integrator point plus a
uniform dense grid (joint positions and rates, γ of every state, end-effector pose and its
errors) and the metrics of ``summary.json``. Units: s, m, rad, m/s, rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hybrid_automata.model import HybridAutomaton
from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.trajectory import Trajectory

from .avoidance import AvoidanceDynamics, CaseStudy

__all__ = ["RunAnalysis", "analyse", "case_study_of"]

FloatArray = NDArray[np.float64]


def case_study_of(automaton: HybridAutomaton) -> CaseStudy:
    """The :class:`CaseStudy` an avoidance automaton was built from."""
    cs = automaton.metadata.get("case_study")
    if not isinstance(cs, CaseStudy):
        raise TypeError(f"automaton {automaton.name!r} was not built by the singularity_avoidance plug-in")
    return cs


@dataclass
class RunAnalysis:
    """Sampled time series and metrics of one run.

    Arrays are indexed by sample; ``q``/``qdot`` have one column per joint (``joints``),
    ``gamma`` one per state (``states``), ``pose``/``pose_d`` columns ``[x_e, y_e, φ_e]``.
    """

    scenario: str
    case_study: CaseStudy
    trajectory: Trajectory
    t: FloatArray
    j: NDArray[np.int64]
    location: list[str]
    q: FloatArray
    qdot: FloatArray
    gamma: FloatArray
    pose: FloatArray
    pose_d: FloatArray
    joints: tuple[str, ...]
    states: tuple[str, ...]
    switches: list[dict[str, Any]] = field(default_factory=list)
    velocity_jumps: list[float] = field(default_factory=list)
    method: str = "RK45"

    @property
    def position_error(self) -> FloatArray:
        e = self.pose_d[:, :2] - self.pose[:, :2]
        return np.hypot(e[:, 0], e[:, 1])

    @property
    def orientation_error(self) -> FloatArray:
        return np.abs(self.pose_d[:, 2] - self.pose[:, 2])

    @property
    def active_gamma(self) -> FloatArray:
        idx = [self.states.index(loc) for loc in self.location]
        return self.gamma[np.arange(len(self.t)), idx]

    def gamma_of(self, state: str) -> FloatArray:
        return self.gamma[:, self.states.index(state)]

    def crossings_of_initial_singularity(self) -> list[tuple[float, str]]:
        """Times (and active locations) where det Ns of the initial state changes sign."""
        cs = self.case_study
        init = cs.initial_location
        dyn = AvoidanceDynamics(cs)
        det = np.array([dyn.kin.det(dyn.sec_idx[init], qq) for qq in self.q])
        out: list[tuple[float, str]] = []
        for k in range(len(det) - 1):
            if self.j[k] == self.j[k + 1] and det[k] * det[k + 1] < 0:
                out.append((float(self.t[k]), self.location[k]))
        return out

    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` entry of this run (the contract's keys plus extras)."""
        init = self.case_study.initial_location
        crossings = self.crossings_of_initial_singularity()
        constant = [self.case_study.is_constant(loc) for loc in self.location]
        active = self.active_gamma
        rated = np.array([not c for c in constant])
        term = self.trajectory.termination
        return {
            "scenario": self.scenario,
            "switches": self.switches,
            "max_position_error_m": float(np.max(self.position_error)),
            "max_orientation_error_rad": float(np.max(self.orientation_error)),
            "max_joint_velocity_jump": float(max(self.velocity_jumps, default=0.0)),
            "min_active_gamma": float(np.min(active[rated])) if rated.any() else float("nan"),
            "q2_crosses_singularity": any(loc != init for _, loc in crossings),
            "initial_singularity_crossings": [{"t": t, "location": loc} for t, loc in crossings],
            "sequence": [self.trajectory.segments[0].location, *(s["target"] for s in self.switches)],
            "termination": term.to_dict(),
            "method": self.method,
            "wall_time_s": float(self.trajectory.stats.get("wall_time_s", float("nan"))),
        }


def _samples(
    trajectory: Trajectory, per_segment: int, max_points: int
) -> tuple[FloatArray, NDArray[np.int64], FloatArray, list[str]]:
    """Integrator points (at most ``max_points`` a segment, evenly strided, ends kept) plus
    ``per_segment`` uniformly spaced dense-output points per segment, in hybrid-time order."""
    t_all: list[float] = []
    j_all: list[int] = []
    y_all: list[FloatArray] = []
    l_all: list[str] = []
    for seg in trajectory.segments:
        pts = seg.ts
        if len(pts) > max_points:
            stride = int(np.ceil(len(pts) / max_points))
            pts = np.union1d(pts[::stride], pts[-1:])
        if seg.t_end > seg.t_start:
            grid = np.union1d(pts, np.linspace(seg.t_start, seg.t_end, per_segment))
        else:
            grid = pts[:1]
        for tt in grid:
            t_all.append(float(tt))
            j_all.append(seg.j)
            y_all.append(seg.state_at(float(tt)))
            l_all.append(seg.location)
    return np.array(t_all), np.array(j_all, dtype=np.int64), np.array(y_all), l_all


def analyse(
    automaton: HybridAutomaton,
    trajectory: Trajectory,
    scenario: str,
    per_segment: int = 400,
    max_points: int = 1500,
) -> RunAnalysis:
    """Sample ``trajectory`` densely and compute the run's metrics.

    Long fixed-step segments are strided to ``max_points`` integrator points, so the maxima
    reported for a fixed-step run are taken over that subset of its steps."""
    cs = case_study_of(automaton)
    dyn = AvoidanceDynamics(cs)
    ca = CompiledAutomaton(automaton)
    n = cs.chain.n
    t, j, ys, locs = _samples(trajectory, per_segment, max_points)
    states = tuple(cs.states)
    q = ys[:, :n]
    qdot = np.array([dyn.joint_rates(loc, float(tt), yy) for tt, yy, loc in zip(t, ys, locs, strict=True)])
    gamma = np.array([[dyn.gamma(s, qq) for s in states] for qq in q])
    pose = np.array([dyn.kin.pose(qq) for qq in q])
    pose_d = np.array([cs.task.pose(float(tt)) for tt in t])
    switches: list[dict[str, Any]] = []
    jumps: list[float] = []
    for jp in trajectory.jumps:
        before = automaton.state_vector(jp.state_before)
        gammas = {s: dyn.gamma(s, before[:n]) for s in states}
        switches.append(
            {"t": jp.t, "source": jp.source, "target": jp.target, "label": jp.label, "gamma": gammas}
        )
        after = automaton.state_vector(jp.state_after)
        v0 = dyn.joint_rates(jp.source, jp.t, before)
        v1 = dyn.joint_rates(jp.target, jp.t, after)
        jumps.append(float(np.max(np.abs(v1 - v0))))
    del ca
    return RunAnalysis(
        scenario=scenario,
        case_study=cs,
        trajectory=trajectory,
        t=t,
        j=j.astype(np.int64),
        location=locs,
        q=q,
        qdot=qdot,
        gamma=gamma,
        pose=pose,
        pose_d=pose_d,
        joints=cs.chain.names,
        states=states,
        switches=switches,
        velocity_jumps=jumps,
        method=str(trajectory.options.get("method", "")),
    )
