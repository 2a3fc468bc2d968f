"""A baseline as a hybrid automaton with one location: the resolved-rate CLIK loop.

The continuous state is the joint vector (chain order, m and rad); the flow is
``q̇ = resolver(q, ξ̇_d + K (ξ_d − ξ))`` (:mod:`.resolvers`), given to the framework as a
:class:`~hybrid_automata.model.CallableFlow`. The location has no invariant and no edge, so
the run ends at ``t_end`` or with the simulator's typed cause: ``solver_failure`` when the
resolver raises (e.g. :class:`~singularity_avoidance.davies.SingularSecondaryError`) or the
integrator cannot continue, ``non_finite`` when the rates stop being finite. The task's knots
are breakpoints, as in the avoidance automaton, so no step straddles a jump of the jerk.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hybrid_automata.model import CallableFlow, HybridAutomaton, Location

from ..chain import PlanarChain
from ..task import EndEffectorTask
from .jacobian import pose_and_jacobian
from .resolvers import RateResolver

__all__ = ["BaselineModel", "baseline_automaton"]

FloatArray = npt.NDArray[np.float64]


class BaselineModel:
    """The CLIK loop of one resolver: ``ξ̇* = ξ̇_d + K (ξ_d − ξ)``, then ``q̇ = resolver(q, ξ̇*)``."""

    def __init__(
        self, chain: PlanarChain, task: EndEffectorTask, gain: float, resolver: RateResolver
    ) -> None:
        self.chain = chain
        self.task = task
        self.gain = float(gain)
        self.resolver = resolver

    def imposed_rates(self, t: float, pose: FloatArray) -> FloatArray:
        """``ξ̇* = [ẋ_e, ẏ_e, φ̇_e]`` at time ``t`` and pose ``ξ`` (m/s, m/s, rad/s)."""
        xi_d, xi_d_dot, _ = self.task.evaluate(t)
        return np.asarray(xi_d_dot + self.gain * (xi_d - pose), dtype=float)

    def joint_rates(self, t: float, q: FloatArray) -> FloatArray:
        """All joint rates (n,) at ``(t, q)`` (one forward-kinematics evaluation)."""
        pose, jacobian = pose_and_jacobian(self.chain, q)
        return self.resolver.rates(q, self.imposed_rates(t, pose), jacobian)

    def flow(self, t: float, y: FloatArray) -> FloatArray:
        return self.joint_rates(t, np.asarray(y, dtype=float))


def baseline_automaton(model: BaselineModel, name: str, posture: FloatArray | None = None) -> HybridAutomaton:
    """One-location automaton of ``model`` starting at ``posture`` (default: the chain's initial)."""
    chain = model.chain
    q0 = chain.initial_posture if posture is None else np.asarray(posture, dtype=float)
    resolver = model.resolver
    location = Location(
        name="run",
        flow=CallableFlow(model.flow, f"{resolver.name}: q̇ = resolver(q, ξ̇d + K(ξd − ξ))"),
        description=f"{resolver.name} (secondary {', '.join(resolver.secondary)})",
    )
    return HybridAutomaton(
        name=name,
        variables=chain.names,
        locations=(location,),
        edges=(),
        initial_location="run",
        initial_state=chain.as_mapping(q0),
        description=f"baseline {resolver.name} of the singularity-avoidance case study",
        metadata={"plugin": "singularity_avoidance", "baseline": resolver.name, "joints": list(chain.names)},
        breakpoints=model.task.knots,
    )
