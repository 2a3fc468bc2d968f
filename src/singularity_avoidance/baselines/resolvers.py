"""Rate resolvers of the baselines: joint rates from the imposed end-effector rates.

Every resolver maps a posture ``q`` and the closed-loop end-effector rates
``ξ̇* = ξ̇_d + K (ξ_d − ξ)`` (``[ẋ_e, ẏ_e, φ̇_e]``, m/s and rad/s, the CLIK law of eq. 6 with the
case study's gain K) to all joint rates (n,), in chain order:

* :class:`FixedState` -- one kinematic state for the whole run: the primary joints are held
  at rest (as the avoidance automaton holds them at t = 0) and the three secondary joints solve
  the Davies system ``Ns Ψs = −Np Ψp`` exactly (network matrix about the end-effector point;
  :func:`..davies.solve_secondary`, which raises
  :class:`..davies.SingularSecondaryError` where Ns is singular);
* :class:`DampedLeastSquares` -- the same secondary set, with ``Ψs = J_sᵀ (J_s J_sᵀ + λ² I)⁻¹ ξ̇*``
  and a damping λ that grows near the singularity (:func:`sigma_damping`,
  :func:`manipulability_damping`);
* :class:`Pseudoinverse` -- every joint, minimum-norm: ``q̇ = J⁺ ξ̇* = Jᵀ (J Jᵀ)⁻¹ ξ̇*``, or
  with a weighted norm ``Σ w_i q̇_i²``.

``damping(q)`` gives the damping λ a resolver applies at ``q`` (0 for the undamped ones).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Literal, Protocol

import numpy as np
import numpy.typing as npt

from ..chain import PlanarChain
from ..davies import column_names, solve_secondary
from .jacobian import end_effector_jacobian, network_about_end_effector

__all__ = [
    "DampedLeastSquares",
    "DampingVariant",
    "FixedState",
    "Pseudoinverse",
    "RateResolver",
    "manipulability_damping",
    "sigma_damping",
]

FloatArray = npt.NDArray[np.float64]
DampingVariant = Literal["sigma", "manipulability"]


class RateResolver(Protocol):
    """Joint rates from the posture and the imposed end-effector rates."""

    name: str
    secondary: tuple[str, ...]

    def rates(self, q: FloatArray, xi_dot: FloatArray, jacobian: FloatArray | None = None) -> FloatArray:
        """All joint rates (n,) at posture ``q`` for the end-effector rates ``xi_dot``;
        ``jacobian`` is J(q) when the caller has it (:func:`.jacobian.end_effector_jacobian`)."""
        ...

    def damping(self, q: FloatArray) -> float:
        """Damping λ applied at posture ``q`` (0 when the resolver does not damp)."""
        ...


def sigma_damping(sigma_min: float, lambda_max: float, epsilon: float) -> float:
    """Damping λ of Chiaverini's singular-value rule (m or rad, the units of σ).

    ``λ² = λ_max² (1 − (σ_min/ε)²)`` for ``σ_min < ε``, else ``λ = 0``: no damping outside the
    singular region, ``λ = λ_max`` at the singularity.
    """
    if lambda_max < 0 or not epsilon > 0:
        raise ValueError(f"need lambda_max >= 0 and epsilon > 0, got {lambda_max}, {epsilon}")
    if sigma_min >= epsilon:
        return 0.0
    return lambda_max * math.sqrt(1.0 - (sigma_min / epsilon) ** 2)


def manipulability_damping(w: float, lambda_max: float, w0: float) -> float:
    """Damping λ of Nakamura & Hanafusa's manipulability rule.

    ``λ² = λ_max² (1 − w/w0)²`` (their ``k = k0 (1 − w/w0)²``) for ``w < w0``, else 0, with
    ``w = |det J_s|`` the manipulability.
    """
    if lambda_max < 0 or not w0 > 0:
        raise ValueError(f"need lambda_max >= 0 and w0 > 0, got {lambda_max}, {w0}")
    if w >= w0:
        return 0.0
    return lambda_max * (1.0 - w / w0)


class FixedState:
    """One kinematic state without switching; the primary joints held at rest."""

    def __init__(self, chain: PlanarChain, secondary: Sequence[str], name: str = "fixed state") -> None:
        self.name = name
        self.chain = chain
        self.secondary = tuple(secondary)
        self._sec = chain.indices(self.secondary)
        self._columns = column_names(chain)

    def damping(self, q: FloatArray) -> float:
        return 0.0

    def rates(self, q: FloatArray, xi_dot: FloatArray, jacobian: FloatArray | None = None) -> FloatArray:
        n = self.chain.n
        jac = end_effector_jacobian(self.chain, q) if jacobian is None else jacobian
        network = network_about_end_effector(jac)
        # primary magnitudes in column order: held robot joints (0), then φ̇e, ẏe, ẋe
        psi = np.zeros(n + 3)
        psi[n:] = (xi_dot[2], xi_dot[1], xi_dot[0])
        primary = [c for c in range(n + 3) if c not in self._sec]
        out = np.zeros(n)
        out[self._sec] = solve_secondary(
            network,
            self._sec,
            psi[primary],
            state=self.name,
            names=self._columns,
            posture=self.chain.as_mapping(q),
        )
        return out


class DampedLeastSquares:
    """Damped least squares on one secondary set; the other joints held at rest.

    ``variant="sigma"``: λ from :func:`sigma_damping` with σ_min of ``J_s`` and ``epsilon``;
    ``variant="manipulability"``: λ from :func:`manipulability_damping` with ``w = |det J_s|``
    and ``w0 = epsilon``.
    """

    def __init__(
        self,
        chain: PlanarChain,
        secondary: Sequence[str],
        *,
        lambda_max: float,
        epsilon: float,
        variant: DampingVariant = "sigma",
        name: str = "DLS",
    ) -> None:
        if variant not in ("sigma", "manipulability"):
            raise ValueError(f"unknown damping variant {variant!r}; variants: sigma, manipulability")
        sigma_damping(0.0, lambda_max, epsilon)  # validates the parameters
        self.name = name
        self.chain = chain
        self.secondary = tuple(secondary)
        self._sec = chain.indices(self.secondary)
        self.lambda_max = float(lambda_max)
        self.epsilon = float(epsilon)
        self.variant: DampingVariant = variant

    def damping_of(self, js: FloatArray) -> float:
        """λ at the secondary Jacobian ``js`` (3 × 3)."""
        if self.variant == "sigma":
            sigma_min = float(np.linalg.svd(js, compute_uv=False)[-1])
            return sigma_damping(sigma_min, self.lambda_max, self.epsilon)
        return manipulability_damping(abs(float(np.linalg.det(js))), self.lambda_max, self.epsilon)

    def damping(self, q: FloatArray) -> float:
        return self.damping_of(end_effector_jacobian(self.chain, q)[:, self._sec])

    def rates(self, q: FloatArray, xi_dot: FloatArray, jacobian: FloatArray | None = None) -> FloatArray:
        jac = end_effector_jacobian(self.chain, q) if jacobian is None else jacobian
        js = jac[:, self._sec]
        lam = self.damping_of(js)
        out = np.zeros(self.chain.n)
        out[self._sec] = js.T @ np.linalg.solve(js @ js.T + lam * lam * np.eye(3), xi_dot)
        return out


class Pseudoinverse:
    """Minimum-norm rates over every joint: ``q̇ = Jᵀ (J Jᵀ)⁻¹ ξ̇*`` (J full row rank).

    With ``weights`` (joint name → w > 0, default 1) the norm is ``Σ w_i q̇_i²``:
    ``q̇ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ ξ̇*``; a heavy weight makes a joint move less.
    """

    def __init__(
        self, chain: PlanarChain, name: str = "pseudoinverse", weights: Mapping[str, float] | None = None
    ) -> None:
        self.name = name
        self.chain = chain
        self.secondary = chain.names
        given = dict(weights or {})
        for joint, w in given.items():
            chain.index(joint)  # UnknownJointError names the joints
            if not (math.isfinite(w) and w > 0):
                raise ValueError(f"weight of joint {joint!r} must be a positive number, got {w!r}")
        self.weights = tuple(float(given.get(j, 1.0)) for j in chain.names)
        self._inverse_weights = 1.0 / np.array(self.weights)

    def damping(self, q: FloatArray) -> float:
        return 0.0

    def rates(self, q: FloatArray, xi_dot: FloatArray, jacobian: FloatArray | None = None) -> FloatArray:
        jac = end_effector_jacobian(self.chain, q) if jacobian is None else jacobian
        weighted = jac * self._inverse_weights  # J W⁻¹
        return weighted.T @ np.linalg.solve(weighted @ jac.T, xi_dot)
