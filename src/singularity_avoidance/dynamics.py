"""Flows, signals and resets of the singularity-avoidance automaton (see :mod:`.avoidance`).

The hot path runs on Python floats. The flow ``Ψs = −Ns⁻¹ Np Ψp`` of each state is one
generated straight-line function (:mod:`.rate_code`: forward kinematics, quintics, task and
Cramer's rule unrolled for the chain and the state; the same floats as the loop-based
:meth:`AvoidanceDynamics.reference_joint_rates`), and the joint rates of a state at one point
``(t, y)`` are computed once however many signals ask for them. For the γ signals of the
guards (:mod:`.fast_kinematics`), one forward-kinematics pass per posture gives the pose and
every screw, and each state's det Ns is computed once (closed form) and shared by the guards,
the invariants and the property checks.

Frames and units: world frame, metres, radians, seconds; twists ``[ω, v_ox, v_oy]`` about the
world origin (see :mod:`.twists`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hybrid_automata.model import Signal

from .chain import PlanarChain
from .config import AvoidanceSpec
from .davies import DEFAULT_RTOL, SingularSecondaryError
from .fast_kinematics import det3, solve3
from .rate_code import RateFunction, joint_rate_function
from .robot_kinematics import RobotKinematics
from .signal_grids import SignalGrids
from .states import KinematicState
from .task import EndEffectorTask

__all__ = [
    "PLAN_FIELDS",
    "AvoidanceDynamics",
    "CaseStudy",
    "RobotKinematics",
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
        self.rtol = DEFAULT_RTOL
        self._rate_functions: dict[str, RateFunction] = {}
        self._rates_key: tuple[str, float, bytes] | None = None
        self._rate_list: list[float] = []
        self._rates: FloatArray | None = None

    # -- plan variables --------------------------------------------------------------------
    def plan_slice(self, j: int) -> slice:
        start = self.plan_base + j * len(PLAN_FIELDS)
        return slice(start, start + len(PLAN_FIELDS))

    def primary_rate(self, j: int, t: float, y: FloatArray) -> float:
        t0, p0, v0, a0, pf, T = y[self.plan_slice(j)]
        return quintic_rate(t, t0, p0, v0, a0, pf, T)

    # -- activities ------------------------------------------------------------------------
    def joint_rates(self, state: str, t: float, y: FloatArray) -> FloatArray:
        """All joint rates (m/s, rad/s) in ``state`` at ``(t, y)``: Ψs = −Ns⁻¹ Np Ψp.

        Memoised for the last ``(state, t, y)``: the flow, the rate signals and the resets
        at one point share one solve. The returned array is read-only.
        """
        rates = self.rate_list(state, t, y)
        out = self._rates
        if out is None:
            out = self._rates = np.array(rates)
            out.flags.writeable = False
        return out

    def rate_list(self, state: str, t: float, y: FloatArray) -> list[float]:
        """:meth:`joint_rates` as a list of floats (do not modify it), by the state's
        generated function; :class:`SingularSecondaryError` where Ns is singular."""
        key = (state, t, y.tobytes())
        if key == self._rates_key:
            return self._rate_list
        rates = self.rate_function(state)(t, y.tolist())
        if rates is None:  # singular: the reference path raises the error with its details
            rates = self.reference_joint_rates(state, t, y).tolist()
        self._rates_key, self._rate_list, self._rates = key, rates, None
        return rates

    def rate_function(self, state: str) -> RateFunction:
        """The generated ``rates(t, yl)`` of ``state`` (:mod:`.rate_code`), written on first use."""
        fn = self._rate_functions.get(state)
        if fn is None:
            task = self.cs.task
            fn = joint_rate_function(self.kin.fast, self.pri_idx[state], self.sec_idx[state],
                                     task.hot_moves, task.xi0, self.K, self.rtol)
            self._rate_functions[state] = fn
        return fn

    def reference_joint_rates(self, state: str, t: float, y: FloatArray) -> FloatArray:
        """:meth:`joint_rates` by loops over the chain (:class:`~.fast_kinematics.FastChain`,
        :func:`quintic_rate`, :meth:`~.task.EndEffectorTask.pose_and_rate`, :func:`solve3`):
        the oracle of the generated functions, not memoised."""
        n = self.n
        yl = y.tolist()
        (x_e, y_e, phi_e), cols = self.kin.at(y[:n].tobytes(), yl[:n])
        rates = [0.0] * n
        for j in self.pri_idx[state]:
            b = self.plan_base + 6 * j
            rates[j] = quintic_rate(t, yl[b], yl[b + 1], yl[b + 2], yl[b + 3], yl[b + 4], yl[b + 5])
        (xd, yd, phid), (vx, vy, vphi) = self.cs.task.pose_and_rate(t)
        k = self.K
        # Ψ*e = ξ̇d + K (ξd − ξ); columns n, n+1, n+2 are φe, ye, xe.
        psi_virtual = (vphi + k * (phid - phi_e), vy + k * (yd - y_e), vx + k * (xd - x_e))
        r0 = r1 = r2 = 0.0
        for j in self.pri_idx[state]:
            c, w = cols[j], rates[j]
            r0 -= c[0] * w
            r1 -= c[1] * w
            r2 -= c[2] * w
        for m, w in enumerate(psi_virtual):
            c = cols[n + m]
            r0 -= c[0] * w
            r1 -= c[1] * w
            r2 -= c[2] * w
        s0, s1, s2 = self.sec_idx[state]
        solved = solve3(cols[s0], cols[s1], cols[s2], (r0, r1, r2), self.rtol)
        if solved is None:
            det = det3(cols[s0], cols[s1], cols[s2])
            raise SingularSecondaryError(
                state,
                self.cs.states[state].secondary,
                dict(zip(self.names, yl[:n], strict=True)),
                f"|det Ns| = {abs(det):.3g} <= {self.rtol:g} x the product of its column norms",
            )
        rates[s0], rates[s1], rates[s2] = solved
        return np.array(rates)

    def flow(self, state: str) -> Callable[[float, FloatArray], FloatArray]:
        """``dy/dt`` in ``state``: the joint rates, zero for the plan variables. The solver's
        points are new ones: the generated function is called without the memo of
        :meth:`rate_list` (which the signals and resets at one point share)."""
        n, rate_list, zeros = self.n, self.rate_list, np.zeros

        def f(t: float, y: FloatArray) -> FloatArray:
            rates = self.rate_function(state)(t, y.tolist())
            dy = zeros(len(y))
            dy[:n] = rates if rates is not None else rate_list(state, t, y)  # (that one raises)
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
        b = self.plan_base
        ends = [float(y[b + 6 * j] + y[b + 6 * j + 5]) for j in range(self.n)]
        return [*self.cs.task.knots, *ends]

    # -- signals ---------------------------------------------------------------------------
    def gamma(self, state: str, q: FloatArray) -> float:
        """γ = |det Ns(q)| / |det Ns(q_sv)| (eq. 7)."""
        return abs(self.kin.det(self.sec_idx[state], q)) / self.den[state]

    def signals(self) -> list[Signal]:
        """γ of every state, γ of the active one, end-effector pose and errors, joint rates;
        all but the desired poses also over a grid (:class:`~.signal_grids.SignalGrids`)."""
        grids = SignalGrids(self)
        out: list[Signal] = []
        for s in self.cs.states:
            what = f"performance index γ of state {s} (eq. 7)"
            out.append(Signal(f"gamma_{s}", self._gamma_signal(s), what, "1", grid=grids.gamma_of(s)))
        out.append(Signal("gamma_active", self._active_gamma, "γ of the active kinematic state", "1",
                          grid=grids.active_gamma))
        for k, coord in enumerate(("xe", "ye", "phie")):
            unit = "rad" if k == 2 else "m"
            out.append(Signal(coord, self._pose_signal(k), f"end-effector {coord}", unit, grid=grids.pose(k)))
            out.append(Signal(f"{coord}_d", self._desired_signal(k), f"desired end-effector {coord}", unit))
        out.append(Signal("position_error", self._position_error, "‖(x_e, y_e)_d − (x_e, y_e)‖", "m",
                          grid=grids.position_error))
        out.append(Signal("orientation_error", self._orientation_error, "|φ_e,d − φ_e|", "rad",
                          grid=grids.orientation_error))
        for j, name in enumerate(self.names):
            unit = "rad/s" if self.cs.chain.is_revolute[j] else "m/s"
            what = f"rate of joint {name} in the active state"
            out.append(Signal(f"qdot_{name}", self._rate_signal(j), what, unit, grid=grids.rate(j)))
        return out

    def _gamma_signal(self, state: str) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: self.gamma(state, y[: self.n])

    def _active_gamma(self, t: float, y: FloatArray, loc: str) -> float:
        return self.gamma(loc, y[: self.n])

    def _pose_signal(self, k: int) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: self.kin.pose_floats(y[: self.n])[k]

    def _desired_signal(self, k: int) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: float(self.cs.task.pose(t)[k])

    def _rate_signal(self, j: int) -> Callable[[float, FloatArray, str], float]:
        return lambda t, y, loc: float(self.joint_rates(loc, t, y)[j])

    def _position_error(self, t: float, y: FloatArray, loc: str) -> float:
        (xd, yd, _), _ = self.cs.task.pose_and_rate(t)
        x_e, y_e, _ = self.kin.pose_floats(y[: self.n])
        return math.hypot(xd - x_e, yd - y_e)

    def _orientation_error(self, t: float, y: FloatArray, loc: str) -> float:
        (_, _, phid), _ = self.cs.task.pose_and_rate(t)
        return abs(phid - self.kin.pose_floats(y[: self.n])[2])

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
            if man.start_acceleration == "zero":
                acc = np.zeros_like(acc)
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


