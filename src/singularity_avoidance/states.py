"""Kinematic states: enumeration, symbolic classification, performance index γ and α.

A kinematic state is a choice of three secondary joints (paper §IV.A). For a chain of n
joints there are C(n, 3) of them, enumerated in chain order. Each one's det Ns is computed
symbolically (:mod:`.symbolic`); its *dependence* is the set of joints whose symbols appear
in the canonical determinant once the length parameters take their (exact) values -- link
lengths are parameters, not joints. With J0 the dependence of the initial state:

======================  ===================================================================
``initial``             the initial secondary set itself
``always_singular``     det Ns ≡ 0
``equivalent``          same dependence as the initial state: D = J0
``type1``               D meets J0 and D ≠ J0 (other joints too, or a proper subset of J0)
``type2``               D is not empty and has no joint of J0
``type3``               D is empty: det Ns is a nonzero constant
======================  ===================================================================

If J0 is empty (the initial determinant is constant), every nonsingular constant set is
``equivalent`` and every other nonsingular one ``type2``.

Numerically, ``γ = |det Ns(q)| / |det Ns(q_sv)|`` (eq. 7) with q_sv the state's
singular-vicinity posture, and ``α = 1/γ`` (eq. 8). Numeric determinants use the network
matrix of :mod:`.davies` (reference point and sign convention do not change |det|).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from itertools import combinations
from typing import Any

import numpy as np
import numpy.typing as npt
import sympy as sp

from singularity_avoidance.cache import CacheEntry, DeterminantCache
from singularity_avoidance.chain import PlanarChain, UnknownJointError, secondary_problems
from singularity_avoidance.davies import (
    DEFAULT_RTOL,
    SingularSecondaryError,
    check_nonsingular,
    robot_network_matrix,
)
from singularity_avoidance.symbolic import (
    canonical_trig,
    exact_parameter_values,
    symbolic_determinant,
    symbolic_robot_network,
)

__all__ = [
    "KinematicState",
    "SecondarySet",
    "StateType",
    "alpha",
    "analyse_secondary_sets",
    "classify",
    "classify_type",
    "gamma",
    "numeric_determinant",
    "secondary_determinant",
    "secondary_sets",
]

FloatArray = npt.NDArray[np.float64]
Posture = Sequence[float] | FloatArray


class StateType(StrEnum):
    """Type of a secondary set relative to the initial kinematic state."""

    INITIAL = "initial"
    EQUIVALENT = "equivalent"
    TYPE1 = "type1"
    TYPE2 = "type2"
    TYPE3 = "type3"
    ALWAYS_SINGULAR = "always_singular"


@dataclass(frozen=True)
class SecondarySet:
    """Classification of one secondary set (names in chain order)."""

    secondary: tuple[str, ...]
    determinant: sp.Expr
    depends_on: tuple[str, ...]
    type: StateType

    @property
    def latex(self) -> str:
        """LaTeX of the determinant."""
        return sp.latex(self.determinant)

    @property
    def pretty(self) -> str:
        """Unicode pretty-print of the determinant."""
        return str(sp.pretty(self.determinant, use_unicode=True))

    def as_dict(self) -> dict[str, Any]:
        """JSON row: secondary, determinant (str), depends_on, type, latex."""
        return {
            "secondary": list(self.secondary),
            "determinant": str(self.determinant),
            "depends_on": list(self.depends_on),
            "type": str(self.type),
            "latex": self.latex,
        }


def secondary_sets(chain: PlanarChain) -> list[tuple[str, ...]]:
    """Every choice of three secondary joints, as name triples in chain order."""
    return list(combinations(chain.names, 3))


def analyse_secondary_sets(chain: PlanarChain, cache: DeterminantCache | None = None) -> CacheEntry:
    """Symbolic det, dependence and ≡ 0 flag of every secondary set (cached when ``cache``)."""
    if cache is not None:
        found = cache.get(chain)
        if found is not None:
            return found
    network = symbolic_robot_network(chain)
    values = exact_parameter_values(chain)
    joint_of = {sp.Symbol(n, real=True): n for n in chain.names}
    entry: CacheEntry = {}
    for secondary in secondary_sets(chain):
        det = symbolic_determinant(chain, secondary, network)
        numeric = canonical_trig(det.subs(values)) if values else det
        present = numeric.free_symbols
        depends = tuple(name for sym, name in joint_of.items() if sym in present)
        entry[secondary] = (det, depends, bool(numeric == 0))
    if cache is not None:
        cache.put(chain, entry)
    return entry


def classify_type(
    depends_on: Sequence[str],
    identically_zero: bool,
    initial_depends: Sequence[str],
    *,
    is_initial: bool = False,
) -> StateType:
    """Type of a set from its dependence D and the initial dependence J0 (module table)."""
    if is_initial:
        return StateType.INITIAL
    if identically_zero:
        return StateType.ALWAYS_SINGULAR
    d, j0 = set(depends_on), set(initial_depends)
    if d == j0:
        return StateType.EQUIVALENT
    if d & j0:
        return StateType.TYPE1
    if d:
        return StateType.TYPE2
    return StateType.TYPE3


def _canonical_set(chain: PlanarChain, secondary: Sequence[str]) -> tuple[str, ...]:
    problems = secondary_problems(secondary, chain.names)
    if problems:
        raise UnknownJointError(
            "secondary set " + ", ".join(secondary) + ": " + "; ".join(m for _, m in problems)
        )
    return tuple(sorted(secondary, key=chain.index))


def classify(
    chain: PlanarChain, initial_secondary: Sequence[str], *, cache: DeterminantCache | None = None
) -> list[SecondarySet]:
    """Classify every secondary set of ``chain`` relative to ``initial_secondary``.

    Raises :class:`SingularSecondaryError` if the initial set is always singular.
    """
    initial = _canonical_set(chain, initial_secondary)
    entry = analyse_secondary_sets(chain, cache)
    _, j0, zero0 = entry[initial]
    if zero0:
        raise SingularSecondaryError(
            "initial", initial, chain.as_mapping(chain.initial), "its determinant is identically zero"
        )
    return [
        SecondarySet(sec, det, dep, classify_type(dep, zero, j0, is_initial=sec == initial))
        for sec, (det, dep, zero) in entry.items()
    ]


def secondary_determinant(
    chain: PlanarChain,
    secondary: Sequence[str],
    q: Posture,
    *,
    reference: Posture = (0.0, 0.0),
    sign: float = 1.0,
) -> float:
    """Numeric det Ns at posture ``q``, columns in the order of ``secondary``; exactly 0.0
    where it lies within rounding of zero (see :func:`numeric_determinant`)."""
    network = robot_network_matrix(chain, q, reference=reference, sign=sign)
    return numeric_determinant(network[:, chain.indices(secondary)])


def numeric_determinant(matrix: npt.ArrayLike) -> float:
    """``det(matrix)``, or exactly 0.0 when ``|det|`` is below the rounding of LU
    factorisation: ``8 n eps`` times Hadamard's bound (the product of the column norms).

    A singular posture (two collinear columns) then gives the same 0.0 (and ``α = inf``) on
    every machine, whatever rounding the BLAS kernel in use makes; nonsingular ones keep their
    value."""
    m = np.asarray(matrix, dtype=float)
    value = float(np.linalg.det(m))
    bound = float(np.prod(np.linalg.norm(m, axis=0)))
    return 0.0 if abs(value) <= 8 * m.shape[0] * np.finfo(float).eps * bound else value


def gamma(
    chain: PlanarChain,
    secondary: Sequence[str],
    q: Posture,
    q_sv: Posture,
    *,
    state: str | None = None,
    rtol: float = DEFAULT_RTOL,
) -> float:
    """Performance index ``γ = |det Ns(q)| / |det Ns(q_sv)|`` (eq. 7).

    Raises :class:`SingularSecondaryError` when Ns is singular at ``q_sv``.
    """
    return KinematicState.build(chain, state or "?", secondary, q_sv, rtol=rtol).gamma(q)


def alpha(
    chain: PlanarChain, secondary: Sequence[str], q: Posture, q_sv: Posture, *, state: str | None = None
) -> float:
    """Reactive control ``α = 1/γ`` (eq. 8); ``inf`` where γ = 0."""
    g = gamma(chain, secondary, q, q_sv, state=state)
    return math.inf if g == 0.0 else 1.0 / g


@dataclass(frozen=True)
class KinematicState:
    """A named kinematic state: secondary joints and singular-vicinity posture ``q_sv``.

    Build it with :meth:`build`, which checks that Ns is nonsingular at ``q_sv``.
    """

    name: str
    chain: PlanarChain = field(repr=False)
    secondary: tuple[str, ...]
    vicinity: tuple[float, ...]
    det_vicinity: float

    @classmethod
    def build(
        cls,
        chain: PlanarChain,
        name: str,
        secondary: Sequence[str],
        vicinity: Posture | Mapping[str, float] | None = None,
        *,
        rtol: float = DEFAULT_RTOL,
    ) -> KinematicState:
        """State ``name``; ``vicinity`` is a posture array or a name → value mapping over
        the initial posture (``None``: the initial posture)."""
        sec = tuple(secondary)
        _canonical_set(chain, sec)
        if vicinity is None or isinstance(vicinity, Mapping):
            q_sv = chain.posture(vicinity)
        else:
            q_sv = np.asarray(vicinity, dtype=float)
        network = robot_network_matrix(chain, q_sv)
        ns = network[:, chain.indices(sec)]
        check_nonsingular(ns, state=name, secondary=sec, posture=chain.as_mapping(q_sv), rtol=rtol)
        return cls(name, chain, sec, tuple(float(v) for v in q_sv), float(np.linalg.det(ns)))

    def determinant(self, q: Posture) -> float:
        """Numeric det Ns at posture ``q``."""
        return secondary_determinant(self.chain, self.secondary, q)

    def gamma(self, q: Posture) -> float:
        """``γ(q) = |det Ns(q)| / |det Ns(q_sv)|``."""
        return abs(self.determinant(q)) / abs(self.det_vicinity)

    def alpha(self, q: Posture) -> float:
        """``α(q) = 1/γ(q)``; ``inf`` where γ = 0."""
        g = self.gamma(q)
        return math.inf if g == 0.0 else 1.0 / g
