"""Shared, once-per-process runs of the paper's case study and independent checking tools.

A full event-driven scenario costs seconds, so each is simulated once per test process
(:func:`event_run`, memoised) and shared by every test module that needs it. Call these
helpers from inside a test or a function-scoped fixture, so that the symbolic cache already
points at the isolated directory of ``conftest.py``.

The checking tools here do not use the plug-in's kinematics: :func:`forward_kinematics` is the
2P4R's closed form, :func:`one_sided_rate` a 4th-order finite difference of the dense output.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hybrid_automata.model import HybridAutomaton
from hybrid_automata.simulate import simulate
from hybrid_automata.spec import LoadedSpec, load_spec
from hybrid_automata.trajectory import Segment, Trajectory
from singularity_avoidance.analysis import RunAnalysis, analyse

__all__ = [
    "A1",
    "A2",
    "JOINTS",
    "SPECS",
    "SPEC_FILES",
    "CaseRun",
    "event_run",
    "forward_kinematics",
    "one_sided_rate",
    "quintic_position",
    "tracking_errors",
]

FloatArray = NDArray[np.float64]

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"
SPEC_FILES = {
    "three_states": SPECS / "fig3_three_states.yaml",
    "four_states": SPECS / "fig2_four_states.yaml",
}
JOINTS = ("x", "y", "phi", "q1", "q2", "q3")
A1, A2 = 2.5, 2.0  # link lengths of the paper's arm (m)


@dataclass(frozen=True)
class CaseRun:
    spec: LoadedSpec
    trajectory: Trajectory
    analysis: RunAnalysis

    @property
    def automaton(self) -> HybridAutomaton:
        return self.spec.automaton


@cache
def event_run(scenario: str) -> CaseRun:
    """The shipped scenario simulated with its spec's options (event detection), analysed."""
    spec = load_spec(SPEC_FILES[scenario])
    trajectory = simulate(spec.automaton, spec.options)
    return CaseRun(spec, trajectory, analyse(spec.automaton, trajectory, scenario))


def forward_kinematics(q: FloatArray) -> FloatArray:
    """Closed-form end-effector pose ``[x_e, y_e, φ_e]`` of the 2P4R, rows of ``q`` =
    ``[x, y, φ, q1, q2, q3]`` (end-effector point on the q3 axis)."""
    q = np.atleast_2d(q)
    x, y, phi, q1, q2, q3 = q.T
    a = phi + q1
    b = a + q2
    return np.column_stack([x + A1 * np.cos(a) + A2 * np.cos(b), y + A1 * np.sin(a) + A2 * np.sin(b), b + q3])


def tracking_errors(run: CaseRun, dt: float = 5e-3) -> tuple[float, float]:
    """Max position (m) and orientation (rad) error on every segment, sampled every ``dt``
    plus the segment ends, with the closed-form kinematics."""
    task = run.analysis.case_study.task
    n = len(JOINTS)
    pos = ori = 0.0
    for seg in run.trajectory.segments:
        ts = np.union1d(np.arange(seg.t_start, seg.t_end, dt), [seg.t_start, seg.t_end])
        q = np.array([seg.state_at(float(t))[:n] for t in ts])
        xi = forward_kinematics(q)
        xi_d = np.array([task.pose(float(t)) for t in ts])
        e = xi_d - xi
        pos = max(pos, float(np.max(np.hypot(e[:, 0], e[:, 1]))))
        ori = max(ori, float(np.max(np.abs(e[:, 2]))))
    return pos, ori


#: 4th-order one-sided difference weights (offsets 0, 1, 2, 3, 4 steps away from the point).
_W = np.array([25.0, -48.0, 36.0, -16.0, 3.0]) / 12.0


def one_sided_rate(seg: Segment, t: float, side: str, h: float = 1e-2) -> FloatArray:
    """Rate of every state variable at ``t`` from the dense output of ``seg`` alone, by a
    4th-order one-sided difference (``side='left'``: points before ``t``, ``'right'``: after)."""
    sign = -1.0 if side == "left" else 1.0
    ys = np.array([seg.state_at(t + sign * k * h) for k in range(5)])
    return -sign * (_W @ ys) / h


def quintic_position(t: float, t0: float, p0: float, v0: float, a0: float, pf: float, T: float) -> float:
    """The quintic from ``(p0, v0, a0)`` at ``t0`` to rest at ``pf`` at ``t0 + T``, computed by
    solving its end conditions (independent of the plug-in's closed-form coefficients)."""
    tau = min(max(t - t0, 0.0), T)
    m = np.array([[T**3, T**4, T**5], [3 * T**2, 4 * T**3, 5 * T**4], [6 * T, 12 * T**2, 20 * T**3]])
    rhs = np.array([pf - p0 - v0 * T - 0.5 * a0 * T**2, -v0 - a0 * T, -a0])
    c3, c4, c5 = np.linalg.solve(m, rhs)
    return float(p0 + v0 * tau + 0.5 * a0 * tau**2 + c3 * tau**3 + c4 * tau**4 + c5 * tau**5)
