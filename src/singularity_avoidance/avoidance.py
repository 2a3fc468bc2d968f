"""The singularity-avoidance hybrid automaton of dos Santos et al. (CCA 2006, §IV).

One location per kinematic state (a choice of three secondary joints). In every location the
activity is the Davies solution ``Ψs = −Ns⁻¹ Np Ψp`` with the closed-loop end-effector rates
``Ψ*e = ξ̇d + K (ξd − ξ)``; the primary robot joints follow quintic maneuvers (eq. 9) stored
in the continuous state as *plan variables* (zero flow, set by resets):
``plan_<joint>_{t0,p0,v0,a0,pf,T}``.

Switching rule (§IV): in a state whose determinant depends on joints the invariant is
``γ_i ≥ γ_tol``; in a type-3 state (constant determinant) it is ``Σ_{k≠i} γ_k ≤ γ_saf``.
When it fails, the edge to the state of maximum γ fires (ties: ``tie_break`` order, through
edge priorities). Edge labels name the target (β → q0, α → q1, θ → q2, π → q3).

Guards and invariants are ordinary expressions over the signals ``gamma_<state>`` that this
module supplies as Python callables; the framework locates their crossings as solver events.
At a switch the reset starts a quintic for each joint that becomes primary, from its current
position, velocity and acceleration, so every joint velocity is continuous.

Frames and units: world frame, metres, radians, seconds; twists ``[ω, v_ox, v_oy]`` about the
world origin (see :mod:`.twists`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hybrid_automata.expressions import parse_condition
from hybrid_automata.model import (
    CallableFlow,
    CallableReset,
    Edge,
    HybridAutomaton,
    Location,
    Signal,
)

from .chain import PlanarChain
from .config import AvoidanceSpec
from .davies import network_from_geometry, solve_secondary
from .kinematics import chain_geometry
from .states import KinematicState
from .task import EndEffectorTask

__all__ = [
    "PLAN_FIELDS",
    "AvoidanceDynamics",
    "CaseStudy",
    "RobotKinematics",
    "build_automaton",
    "plan_name",
    "quintic_rate",
]

FloatArray = NDArray[np.float64]

#: Fields of one joint's maneuver plan, stored as continuous variables with zero flow.
PLAN_FIELDS: tuple[str, ...] = ("t0", "p0", "v0", "a0", "pf", "T")


def plan_name(joint: str, field_name: str) -> str:
    """Name of the plan variable ``field_name`` of ``joint`` (e.g. ``plan_q2_pf``)."""
    return f"plan_{joint}_{field_name}"


def quintic_rate(t: float, t0: float, p0: float, v0: float, a0: float, pf: float, duration: float) -> float:
    """Velocity at ``t`` of the quintic from (p0, v0, a0) at t0 to rest at pf after ``duration``."""
    tau = t - t0
    if tau >= duration or duration <= 0.0:
        return 0.0
    tau = max(tau, 0.0)
    T = duration
    d = pf - p0
    c3 = (20.0 * d - (12.0 * v0 + 3.0 * a0 * T) * T) / (2.0 * T**3)
    c4 = (-30.0 * d + (16.0 * v0 + 3.0 * a0 * T) * T) / (2.0 * T**4)
    c5 = (12.0 * d - (6.0 * v0 + a0 * T) * T) / (2.0 * T**5)
    return v0 + tau * (a0 + tau * (3.0 * c3 + tau * (4.0 * c4 + tau * 5.0 * c5)))


class RobotKinematics:
    """Memoised kinematics of one chain at the last posture asked for: forward kinematics,
    network matrix and end-effector pose are computed once per posture.

    The flow needs the pose and the network matrix at the same posture, and the guards
    evaluate several γ there; without the memo each would redo the forward kinematics.
    """

    def __init__(self, chain: PlanarChain) -> None:
        self.chain = chain
        self.n = chain.n
        self._key: bytes = b""
        self._network: FloatArray = np.zeros((3, chain.n + 3))
        self._pose: FloatArray = np.zeros(3)

    def _update(self, q: FloatArray) -> None:
        key = q.tobytes()
        if key != self._key:
            geometry = chain_geometry(self.chain, q)
            self._network = network_from_geometry(self.chain, geometry)
            self._pose = np.asarray(geometry.end_effector, dtype=float)
            self._key = key

    def network(self, q: FloatArray) -> FloatArray:
        """(3, n+3) network matrix ``[$_1 … $_n −$φe −$ye −$xe]`` at ``q`` (as
        :func:`~singularity_avoidance.davies.network_matrix`, reference point at the origin)."""
        self._update(q)
        return self._network

    def pose(self, q: FloatArray) -> FloatArray:
        """End-effector pose ``[x_e, y_e, φ_e]`` at ``q`` (m, m, rad)."""
        self._update(q)
        return self._pose.copy()

    def det(self, secondary_idx: Sequence[int], q: FloatArray) -> float:
        return float(np.linalg.det(self.network(q)[:, list(secondary_idx)]))


@dataclass(frozen=True)
class CaseStudy:
    """Everything the automaton is built from.

    ``states`` holds every declared kinematic state (γ is exposed for all of them);
    ``config.locations`` selects the locations L. ``types`` maps a state to its class
    ("initial", "type1", ...); ``labels`` a state to the label of the edges entering it.
    """

    name: str
    chain: PlanarChain
    states: Mapping[str, KinematicState]
    types: Mapping[str, str]
    labels: Mapping[str, str]
    task: EndEffectorTask
    config: AvoidanceSpec
    posture: tuple[float, ...]
    description: str = ""

    @property
    def locations(self) -> tuple[str, ...]:
        return tuple(self.config.locations)

    @property
    def initial_location(self) -> str:
        return self.config.initial or self.config.locations[0]

    def is_constant(self, state: str) -> bool:
        """Whether the state's determinant is a nonzero constant (type 3)."""
        return self.types.get(state) == "type3"


class AvoidanceDynamics:
    """Flows, signals and resets of the automaton, as closures over one case study."""

    def __init__(self, cs: CaseStudy) -> None:
        self.cs = cs
        self.kin = RobotKinematics(cs.chain)
        self.names = cs.chain.names
        self.n = len(self.names)
        self.plan_base = self.n
        self.K = cs.config.clik_gain
        self.sec_idx: dict[str, list[int]] = {
            s: cs.chain.indices(st.secondary) for s, st in cs.states.items()
        }
        self.pri_idx: dict[str, list[int]] = {
            s: [i for i in range(self.n) if i not in idx] for s, idx in self.sec_idx.items()
        }
        self.den: dict[str, float] = {s: abs(st.det_vicinity) for s, st in cs.states.items()}

    # -- plan variables --------------------------------------------------------------------
    def plan_slice(self, j: int) -> slice:
        start = self.plan_base + j * len(PLAN_FIELDS)
        return slice(start, start + len(PLAN_FIELDS))

    def primary_rate(self, j: int, t: float, y: FloatArray) -> float:
        t0, p0, v0, a0, pf, T = y[self.plan_slice(j)]
        return quintic_rate(t, t0, p0, v0, a0, pf, T)

    # -- activities ------------------------------------------------------------------------
    def joint_rates(self, state: str, t: float, y: FloatArray) -> FloatArray:
        """All joint rates (m/s, rad/s) in ``state`` at ``(t, y)``: Ψs = −Ns⁻¹ Np Ψp."""
        q = y[: self.n]
        rates = np.zeros(self.n)
        for j in self.pri_idx[state]:
            rates[j] = self.primary_rate(j, t, y)
        xi_d, xi_d_dot, _ = self.cs.task.evaluate(t)
        err = xi_d - self.kin.pose(q)
        ee = xi_d_dot + self.K * err  # Ψ*e = [ẋe, ẏe, φ̇e]
        psi = np.concatenate([rates, [ee[2], ee[1], ee[0]]])  # column order: …, φe, ye, xe
        sec = self.sec_idx[state]
        primary_cols = [c for c in range(self.n + 3) if c not in sec]
        network = self.kin.network(q)
        names = (*self.names, "phi_e", "y_e", "x_e")
        rates[sec] = solve_secondary(
            network,
            sec,
            psi[primary_cols],
            state=state,
            names=names,
            posture=dict(zip(self.names, map(float, q), strict=True)),
        )
        return rates

    def flow(self, state: str) -> Callable[[float, FloatArray], FloatArray]:
        def f(t: float, y: FloatArray) -> FloatArray:
            dy = np.zeros_like(y)
            dy[: self.n] = self.joint_rates(state, t, y)
            return dy

        return f

    def joint_accelerations(self, state: str, t: float, y: FloatArray) -> FloatArray:
        """Joint accelerations by a central difference of the rates along the flow."""
        h = self.cs.config.accel_step
        dy = np.zeros_like(y)
        dy[: self.n] = self.joint_rates(state, t, y)
        ahead = self.joint_rates(state, t + h, y + h * dy)
        behind = self.joint_rates(state, t - h, y - h * dy)
        return (ahead - behind) / (2.0 * h)

    def breakpoints(self, t: float, y: FloatArray) -> list[float]:
        """Times where the flow's jerk jumps: the task's knots and the ends of the maneuvers."""
        ends = [float(y[self.plan_slice(j)][0] + y[self.plan_slice(j)][5]) for j in range(self.n)]
        return [*self.cs.task.knots, *ends]

    # -- signals ---------------------------------------------------------------------------
    def gamma(self, state: str, q: FloatArray) -> float:
        """γ = |det Ns(q)| / |det Ns(q_sv)| (eq. 7)."""
        return abs(self.kin.det(self.sec_idx[state], q)) / self.den[state]

    def signals(self) -> list[Signal]:
        """γ of every state, γ of the active one, end-effector pose and errors, joint rates."""
        out: list[Signal] = []
        for s in self.cs.states:
            out.append(
                Signal(f"gamma_{s}", self._gamma_signal(s), f"performance index γ of state {s} (eq. 7)", "1")
            )
        out.append(Signal("gamma_active", self._active_gamma, "γ of the active kinematic state", "1"))
        for k, coord in enumerate(("xe", "ye", "phie")):
            unit = "rad" if k == 2 else "m"
            out.append(Signal(coord, self._pose_signal(k), f"end-effector {coord}", unit))
            out.append(Signal(f"{coord}_d", self._desired_signal(k), f"desired end-effector {coord}", unit))
        out.append(Signal("position_error", self._position_error, "‖(x_e, y_e)_d − (x_e, y_e)‖", "m"))
        out.append(Signal("orientation_error", self._orientation_error, "|φ_e,d − φ_e|", "rad"))
        for j, name in enumerate(self.names):
            unit = "rad/s" if self.cs.chain.is_revolute[j] else "m/s"
            out.append(
                Signal(
                    f"qdot_{name}", self._rate_signal(j), f"rate of joint {name} in the active state", unit
                )
            )
        return out

    def _gamma_signal(self, state: str) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: self.gamma(state, y[: self.n])

    def _active_gamma(self, t: float, y: FloatArray, loc: str) -> float:
        return self.gamma(loc, y[: self.n])

    def _pose_signal(self, k: int) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: float(self.kin.pose(y[: self.n])[k])

    def _desired_signal(self, k: int) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: float(self.cs.task.pose(t)[k])

    def _rate_signal(self, j: int) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: float(self.joint_rates(loc, t, y)[j])

    def _position_error(self, t: float, y: FloatArray, loc: str) -> float:
        e = self.cs.task.pose(t) - self.kin.pose(y[: self.n])
        return float(math.hypot(e[0], e[1]))

    def _orientation_error(self, t: float, y: FloatArray, loc: str) -> float:
        e = self.cs.task.pose(t) - self.kin.pose(y[: self.n])
        return float(abs(e[2]))

    # -- resets ----------------------------------------------------------------------------
    def reset(self, source: str, target: str) -> Callable[[float, FloatArray], FloatArray]:
        cfg = self.cs.config
        man = cfg.maneuver
        rec = cfg.recovery
        scaled = set(self.names) if man.alpha_joints is None else set(man.alpha_joints)
        recovering = self.cs.is_constant(target) and rec.mode != "hold"
        initial = self.cs.posture
        goals: dict[str, float] = {}
        if recovering and rec.mode == "home":
            home = rec.joints if rec.joints is not None else [self.names[j] for j in self.pri_idx[target]]
            goals = {name: initial[self.names.index(name)] for name in home}
        elif recovering:
            goals = dict(rec.posture)

        def reset(t: float, y: FloatArray) -> FloatArray:
            q = y[: self.n]
            rates = self.joint_rates(source, t, y)
            acc = self.joint_accelerations(source, t, y)
            if man.alpha == "source":
                g = self.gamma(source, q)
            elif man.alpha == "target":
                g = self.gamma(target, q)
            else:
                g = 1.0
            alpha = 1.0 / g if g > 0 else 1.0
            out = y.copy()
            for j in self.pri_idx[target]:
                name = self.names[j]
                newly_primary = j in self.sec_idx[source]
                if name in goals:
                    goal = goals[name]
                    if rec.mode == "posture" and rec.sign == "velocity":
                        sgn = (
                            math.copysign(1.0, rates[j])
                            if abs(rates[j]) > 1e-12
                            else math.copysign(1.0, q[j])
                        )
                        goal = sgn * abs(goal)
                    elif rec.mode == "posture" and rec.sign == "initial":
                        goal = math.copysign(abs(goal), initial[j])
                    plan = (t, q[j], rates[j], acc[j], goal, rec.duration)
                elif newly_primary:
                    pf = alpha * q[j] if name in scaled else q[j]
                    plan = (t, q[j], rates[j], acc[j], pf, man.durations.get(name, man.duration))
                else:
                    continue  # already primary: keeps its own maneuver
                out[self.plan_slice(j)] = plan
            return out

        return reset


def build_automaton(cs: CaseStudy) -> HybridAutomaton:
    """The singularity-avoidance automaton of ``cs`` (see the module docstring)."""
    dyn = AvoidanceDynamics(cs)
    cfg = cs.config
    L = list(cs.locations)
    order = list(cfg.tie_break or L)
    names = cs.chain.names
    variables = [*names, *(plan_name(j, f) for j in names for f in PLAN_FIELDS)]
    parameters = {"gamma_tol": cfg.gamma_tol, "gamma_saf": cfg.gamma_saf}
    signals = dyn.signals()
    known = [*parameters, *variables, *(s.name for s in signals)]

    def leave_text(s: str) -> tuple[str, str]:
        others = [k for k in L if k != s]
        if cs.is_constant(s):
            total = " + ".join(f"gamma_{k}" for k in others) or "0"
            return f"{total} >= gamma_saf", f"{total} <= gamma_saf"
        return f"gamma_{s} < gamma_tol", f"gamma_{s} >= gamma_tol"

    locations: list[Location] = []
    edges: list[Edge] = []
    for s in L:
        leave, stay = leave_text(s)
        locations.append(
            Location(
                name=s,
                flow=CallableFlow(dyn.flow(s), "Ψs = −Ns⁻¹ Np Ψp"),
                invariant=parse_condition(stay, known, f"location {s!r} invariant"),
                description=f"secondary joints {', '.join(cs.states[s].secondary)} ({cs.types.get(s, '?')})",
            )
        )
        for target in L:
            if target == s:
                continue
            rivals = [k for k in L if k not in (s, target)]
            guard = " and ".join([leave, *(f"gamma_{target} >= gamma_{k}" for k in rivals)])
            edges.append(
                Edge(
                    source=s,
                    target=target,
                    label=cs.labels.get(target),
                    guard=parse_condition(guard, known, f"edge {s} -> {target} guard"),
                    reset=CallableReset(
                        dyn.reset(s, target), "quintic maneuvers of the new primary joints (eq. 9)"
                    ),
                    priority=order.index(target) if target in order else len(order),
                )
            )

    q0 = np.array(cs.posture, dtype=float)
    initial_state: dict[str, float] = dict(zip(names, map(float, q0), strict=True))
    for j, name in enumerate(names):
        hold = {"t0": 0.0, "p0": q0[j], "v0": 0.0, "a0": 0.0, "pf": q0[j], "T": 1.0}
        for f in PLAN_FIELDS:
            initial_state[plan_name(name, f)] = float(hold[f])
    labels = tuple(dict.fromkeys(lab for t in L if (lab := cs.labels.get(t)) is not None))
    return HybridAutomaton(
        name=cs.name,
        variables=tuple(variables),
        locations=tuple(locations),
        edges=tuple(edges),
        initial_location=cs.initial_location,
        initial_state=initial_state,
        labels=labels,
        parameters=parameters,
        signals=tuple(signals),
        description=cs.description,
        metadata={
            "plugin": "singularity_avoidance",
            "joints": list(names),
            "plot_variables": list(names),
            "case_study": cs,
        },
        breakpoints=dyn.breakpoints,
    )
