"""Davies method for a planar chain closed by the 2PR virtual chain.

Network matrix (3 × (n + 3)), twists as in :mod:`.twists`::

    N = [$_1 … $_n  −$φe  −$ye  −$xe],   Ψ = [Ψ_1 … Ψ_n  Ψφe  Ψye  Ψxe]

The virtual chain goes from the ground through x_e (prismatic, world x), y_e (prismatic,
world y) to φ_e (revolute at the end-effector point), so ``Ψxe = ẋ_e``, ``Ψye = ẏ_e``,
``Ψφe = φ̇_e`` (m/s, rad/s) and ``N Ψ = 0`` states that the robot's end-effector twist equals
the virtual chain's. A choice of three *secondary* columns S gives ``Ns Ψs = −Np Ψp``;
:func:`solve_secondary` solves it with :func:`numpy.linalg.solve` (never an inverse).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from hybrid_automata.errors import HybridAutomatonError
from singularity_avoidance.chain import PlanarChain
from singularity_avoidance.kinematics import ChainGeometry, chain_geometry
from singularity_avoidance.twists import joint_twists, prismatic_twist, revolute_twist

__all__ = [
    "DEFAULT_RTOL",
    "VIRTUAL_JOINTS",
    "SingularSecondaryError",
    "check_nonsingular",
    "column_names",
    "joint_rates",
    "network_from_geometry",
    "network_matrix",
    "robot_network_matrix",
    "solve_secondary",
    "split_network",
    "virtual_twists",
]

FloatArray = npt.NDArray[np.float64]
Point = Sequence[float] | FloatArray

#: Names of the virtual chain's columns, in the order they appear in N.
VIRTUAL_JOINTS: tuple[str, str, str] = ("phi_e", "y_e", "x_e")

#: Default relative threshold on the singular values of Ns (σ_min ≤ rtol·σ_max: singular).
DEFAULT_RTOL = 1e-12


class SingularSecondaryError(HybridAutomatonError):
    """The secondary matrix Ns is singular at a posture.

    Attributes: ``state`` (kinematic state name or ``None``), ``secondary`` (column names),
    ``posture`` (joint name → value).
    """

    def __init__(
        self, state: str | None, secondary: Sequence[str], posture: Mapping[str, float], detail: str = ""
    ) -> None:
        self.state = state
        self.secondary = tuple(secondary)
        self.posture = dict(posture)
        who = f"state {state!r} " if state is not None else ""
        where = ", ".join(f"{k}={v:.6g}" for k, v in self.posture.items())
        msg = (
            f"secondary matrix of {who}(secondary {', '.join(self.secondary)}) is singular at posture {where}"
        )
        super().__init__(f"{msg}: {detail}" if detail else msg)


def column_names(chain: PlanarChain) -> tuple[str, ...]:
    """Names of the columns of N: the joints, then ``phi_e, y_e, x_e``."""
    return chain.names + VIRTUAL_JOINTS


def robot_network_matrix(
    chain: PlanarChain, q: Point, *, reference: Point = (0.0, 0.0), sign: float = 1.0
) -> FloatArray:
    """(3, n) normalized screws of the chain's joints at posture ``q``."""
    geometry = chain_geometry(chain, q)
    return joint_twists(chain.is_revolute, geometry.points, geometry.axes, reference, sign)


def virtual_twists(end_effector: Point, *, reference: Point = (0.0, 0.0), sign: float = 1.0) -> FloatArray:
    """(3, 3) screws ``[$φe $ye $xe]`` (not negated) of the virtual chain at pose ``[x, y, φ]``."""
    return np.column_stack(
        [
            revolute_twist(end_effector[:2], reference, sign),
            prismatic_twist((0.0, 1.0), sign),
            prismatic_twist((1.0, 0.0), sign),
        ]
    )


def network_matrix(
    chain: PlanarChain, q: Point, *, reference: Point = (0.0, 0.0), sign: float = 1.0
) -> FloatArray:
    """(3, n + 3) network matrix ``[$_1 … $_n −$φe −$ye −$xe]`` at posture ``q``."""
    return network_from_geometry(chain, chain_geometry(chain, q), reference=reference, sign=sign)


def network_from_geometry(
    chain: PlanarChain, geometry: ChainGeometry, *, reference: Point = (0.0, 0.0), sign: float = 1.0
) -> FloatArray:
    """The network matrix of :func:`network_matrix` from already computed forward kinematics."""
    robot = joint_twists(chain.is_revolute, geometry.points, geometry.axes, reference, sign)
    virtual = virtual_twists(geometry.end_effector, reference=reference, sign=sign)
    return np.hstack([robot, -virtual])


def split_network(network: FloatArray, secondary: Sequence[int]) -> tuple[FloatArray, FloatArray, list[int]]:
    """Return ``(Ns, Np, primary)``: secondary columns in the given order, the others in order."""
    sec = list(secondary)
    primary = [j for j in range(network.shape[1]) if j not in sec]
    return network[:, sec], network[:, primary], primary


def check_nonsingular(
    ns: FloatArray,
    *,
    state: str | None,
    secondary: Sequence[str],
    posture: Mapping[str, float] | None,
    rtol: float = DEFAULT_RTOL,
) -> None:
    """Raise :class:`SingularSecondaryError` when σ_min(Ns) ≤ ``rtol`` · σ_max(Ns)."""
    sigma = np.linalg.svd(ns, compute_uv=False)
    if not sigma[0] > 0.0 or sigma[-1] <= rtol * sigma[0]:
        raise SingularSecondaryError(
            state,
            secondary,
            posture or {},
            f"smallest singular value {sigma[-1]:.3g} <= {rtol:g} x largest {sigma[0]:.3g}",
        )


def solve_secondary(
    network: FloatArray,
    secondary: Sequence[int],
    psi_primary: Point,
    *,
    state: str | None = None,
    names: Sequence[str] | None = None,
    posture: Mapping[str, float] | None = None,
    rtol: float = DEFAULT_RTOL,
) -> FloatArray:
    """Secondary magnitudes ``Ψs`` solving ``Ns Ψs = −Np Ψp``.

    ``secondary`` indexes columns of ``network`` (3 of them); ``psi_primary`` holds the other
    columns' magnitudes in column order. Ns is declared singular when its smallest singular
    value is at most ``rtol`` times its largest; then :class:`SingularSecondaryError` names
    ``state``, the secondary columns (by ``names`` when given) and ``posture``.
    """
    ns, np_, _ = split_network(network, secondary)
    psi_p = np.asarray(psi_primary, dtype=float)
    if ns.shape != (3, 3):
        raise ValueError(f"Ns must be 3 x 3, got {ns.shape}: give 3 secondary columns")
    if psi_p.shape != (np_.shape[1],):
        raise ValueError(f"psi_primary has shape {psi_p.shape}, expected ({np_.shape[1]},)")
    labels = [names[j] for j in secondary] if names is not None else [str(j) for j in secondary]
    check_nonsingular(ns, state=state, secondary=labels, posture=posture, rtol=rtol)
    try:
        return np.linalg.solve(ns, -(np_ @ psi_p))
    except np.linalg.LinAlgError as exc:  # pragma: no cover - excluded by the SVD test
        raise SingularSecondaryError(state, labels, posture or {}, str(exc)) from exc


def joint_rates(
    chain: PlanarChain,
    q: Point,
    secondary: Sequence[str],
    primary_rates: Mapping[str, float],
    end_effector_rates: Point,
    *,
    state: str | None = None,
    reference: Point = (0.0, 0.0),
    sign: float = 1.0,
    rtol: float = DEFAULT_RTOL,
) -> FloatArray:
    """All joint rates (n,) at posture ``q`` for a kinematic state.

    ``secondary`` names three joints; ``primary_rates`` gives every other joint's rate
    (m/s or rad/s); ``end_effector_rates`` is the imposed ``[ẋ_e, ẏ_e, φ̇_e]``.
    """
    names = chain.names
    sec = chain.indices(secondary)
    missing = [n for i, n in enumerate(names) if i not in sec and n not in primary_rates]
    extra = [n for n in primary_rates if n not in names or chain.index(n) in sec]
    if missing or extra:
        raise ValueError(f"primary rates: missing {missing}, not primary {extra}")
    xd, yd, phid = (float(v) for v in end_effector_rates)
    full = {n: float(v) for n, v in primary_rates.items()} | {"phi_e": phid, "y_e": yd, "x_e": xd}
    cols = column_names(chain)
    network = network_matrix(chain, q, reference=reference, sign=sign)
    _, _, primary = split_network(network, sec)
    psi_p = np.array([full[cols[j]] for j in primary])
    psi_s = solve_secondary(
        network, sec, psi_p, state=state, names=cols, posture=chain.as_mapping(q), rtol=rtol
    )
    rates = np.array([full.get(n, 0.0) for n in names])
    rates[sec] = psi_s
    return rates
