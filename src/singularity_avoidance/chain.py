"""Planar serial chains of prismatic and revolute joints, and the spec's ``robot:`` model.

Geometry convention (metres, radians). Joints are listed in order from the ground. Every
joint *i* carries a moving frame F_i; F_{-1} is the world frame (origin (0, 0), angle 0).

- Joint *i*'s origin is ``o_i = origin(F_{i-1}) + R(θ_{i-1}) · offset_i``: ``offset`` is given
  in the previous moving frame, either as a length *L* (the vector (L, 0), i.e. along the
  current x axis) or as a 2-vector. The default is 0.
- A **revolute** joint turns about ``o_i``: F_i has origin ``o_i`` and angle ``θ_{i-1} + q_i``.
- A **prismatic** joint slides along the unit vector ``u_i = R(θ_{i-1}) · axis_i`` (``axis``
  is given in the previous moving frame and normalized): F_i has origin ``o_i + q_i · u_i``
  and angle ``θ_{i-1}``. So ``x`` with axis (1, 0) at the origin *is* the world x coordinate.
- The end-effector reference point is ``origin(F_{n-1}) + R(θ_{n-1}) · end_effector.offset``
  (default 0: on the last joint's axis) and its orientation is ``θ_{n-1}``.

Each nonzero offset component is a named length parameter for the symbolic determinants: a
scalar offset gets ``a1``, ``a2``, ... in order of appearance (as in the paper), a 2-vector
gets ``d1_x``, ``d1_y``, ...; ``symbol:`` overrides the name.

Example (the paper's 2P4R)::

    robot:
      joints:
        - {name: x, type: prismatic, axis: [1, 0]}
        - {name: y, type: prismatic, axis: [0, 1]}
        - {name: phi, type: revolute}
        - {name: q1, type: revolute}
        - {name: q2, type: revolute, offset: 2.5}
        - {name: q3, type: revolute, offset: 2.0}
      initial: {x: 1.0, y: 1.0, phi: 0.0, q1: 0.3, q2: 1.2, q3: -0.5}
"""

from __future__ import annotations

import copy
import keyword
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field

from hybrid_automata.errors import ModelError, known_list

__all__ = [
    "PAPER_2P4R",
    "EndEffectorSpec",
    "InvalidChainError",
    "Joint",
    "JointSpec",
    "JointType",
    "PlanarChain",
    "RobotSection",
    "UnknownJointError",
    "chain_problems",
    "paper_2p4r",
]

JointType = Literal["prismatic", "revolute"]
FloatArray = npt.NDArray[np.float64]
Path = tuple[str | int, ...]

#: Names reserved for the virtual 2PR chain's joints (see :mod:`.davies`).
RESERVED_NAMES = frozenset({"x_e", "y_e", "phi_e"})


class InvalidChainError(ModelError):
    """A planar chain description is inconsistent; the message names the joint."""


class UnknownJointError(InvalidChainError):
    """A name does not denote a joint of the chain; the message lists the joints."""


# --------------------------------------------------------------------------- spec models


class JointSpec(BaseModel):
    """One entry of ``robot.joints`` (lengths in metres, axis in the previous moving frame)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    type: JointType
    offset: float | tuple[float, float] = 0.0
    axis: tuple[float, float] | None = None
    symbol: str | None = None


class EndEffectorSpec(BaseModel):
    """``robot.end_effector``: offset of the end-effector point in the last moving frame."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    offset: float | tuple[float, float] = 0.0
    symbol: str | None = None


class RobotSection(BaseModel):
    """The spec's ``robot:`` section (structure only; see :func:`chain_problems`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    joints: list[JointSpec] = Field(min_length=3)
    initial: dict[str, float]
    end_effector: EndEffectorSpec = EndEffectorSpec()
    initial_secondary: list[str] | None = None


# --------------------------------------------------------------------------- validation


def _is_identifier(name: str) -> bool:
    return name.isidentifier() and not keyword.iskeyword(name)


def chain_problems(section: RobotSection) -> list[tuple[Path, str]]:
    """Return every semantic problem of ``section`` as ``(path inside robot:, message)``.

    Checks: joint names are identifiers, unique and not reserved; prismatic joints have a
    nonzero finite axis, revolute joints have none; offsets are finite; length symbols are
    identifiers distinct from each other and from joint names; ``initial`` gives every joint
    a finite value and names no other; ``initial_secondary`` names three distinct joints.
    """
    problems: list[tuple[Path, str]] = []
    names: list[str] = []
    for i, joint in enumerate(section.joints):
        where: Path = ("joints", i)
        label = f"joint {joint.name!r}"
        if not _is_identifier(joint.name):
            problems.append(((*where, "name"), f"{label}: name must be an identifier"))
        elif joint.name in RESERVED_NAMES:
            problems.append(
                (
                    (*where, "name"),
                    f"{label}: name is reserved for the virtual chain ({known_list(RESERVED_NAMES)})",
                )
            )
        elif joint.name in names:
            problems.append(((*where, "name"), f"{label}: duplicate joint name"))
        names.append(joint.name)
        if joint.type == "prismatic":
            if joint.axis is None:
                problems.append((where, f"{label}: a prismatic joint needs an axis"))
            elif not all(math.isfinite(c) for c in joint.axis) or math.hypot(*joint.axis) == 0:
                problems.append(((*where, "axis"), f"{label}: axis must be finite and nonzero"))
        elif joint.axis is not None:
            problems.append(((*where, "axis"), f"{label}: a revolute joint takes no axis"))
        if not all(math.isfinite(c) for c in _offset_vector(joint.offset)):
            problems.append(((*where, "offset"), f"{label}: offset must be finite"))
    if not all(math.isfinite(c) for c in _offset_vector(section.end_effector.offset)):
        problems.append((("end_effector", "offset"), "end effector: offset must be finite"))
    if not problems:
        seen: dict[str, str] = {}
        for owner, symbol, where in _symbol_owners(section):
            if not _is_identifier(symbol):
                problems.append((where, f"{owner}: symbol {symbol!r} must be an identifier"))
            elif symbol in names:
                problems.append((where, f"{owner}: symbol {symbol!r} is also a joint name"))
            elif symbol in seen:
                problems.append((where, f"{owner}: symbol {symbol!r} is already used by {seen[symbol]}"))
            seen[symbol] = owner
    known = set(names)
    for name, value in section.initial.items():
        if name not in known:
            problems.append((("initial", name), f"unknown joint {name!r}; joints: {known_list(known)}"))
        elif not math.isfinite(value):
            problems.append((("initial", name), f"joint {name!r}: initial value must be finite"))
    for name in names:
        if name not in section.initial:
            problems.append((("initial",), f"joint {name!r}: missing initial value"))
    if section.initial_secondary is not None:
        problems += [
            (("initial_secondary", *p), m) for p, m in secondary_problems(section.initial_secondary, names)
        ]
    return problems


def secondary_problems(secondary: Sequence[str], names: Sequence[str]) -> list[tuple[Path, str]]:
    """Problems of a secondary set: three distinct joint names of the chain."""
    problems: list[tuple[Path, str]] = []
    for i, name in enumerate(secondary):
        if name not in names:
            problems.append(((i,), f"unknown joint {name!r}; joints: {known_list(set(names))}"))
    if len(set(secondary)) != len(secondary):
        problems.append(((), "secondary joints must be distinct"))
    if len(secondary) != 3:
        problems.append(((), f"a planar secondary set has 3 joints, got {len(secondary)}"))
    return problems


def _offset_vector(offset: float | tuple[float, float]) -> tuple[float, float]:
    if isinstance(offset, tuple):
        return (float(offset[0]), float(offset[1]))
    return (float(offset), 0.0)


def _symbol_owners(section: RobotSection) -> list[tuple[str, str, Path]]:
    """(owner label, symbol name, path) of every length parameter of ``section``."""
    out: list[tuple[str, str, Path]] = []
    n_scalar = n_vector = 0
    items: list[tuple[str, float | tuple[float, float], str | None, Path]] = [
        (f"joint {j.name!r}", j.offset, j.symbol, ("joints", i, "offset"))
        for i, j in enumerate(section.joints)
    ]
    items.append(
        ("end effector", section.end_effector.offset, section.end_effector.symbol, ("end_effector", "offset"))
    )
    for owner, offset, symbol, where in items:
        if isinstance(offset, tuple):
            if offset == (0.0, 0.0):
                continue
            n_vector += 1
            base = symbol or f"d{n_vector}"
            out += [(owner, f"{base}_{c}", where) for c, v in zip("xy", offset, strict=True) if v != 0.0]
        elif offset != 0.0:
            n_scalar += 1
            out.append((owner, symbol or f"a{n_scalar}", where))
    return out


# --------------------------------------------------------------------------- chain classes


@dataclass(frozen=True)
class Joint:
    """A joint of a :class:`PlanarChain`.

    ``offset`` (metres) and ``axis`` (unit, prismatic only) are in the previous moving
    frame; ``axis_given`` is the axis as written (kept for exact symbolic normalization);
    ``offset_symbols`` names the length parameter of each offset component (``None``: 0).
    """

    name: str
    type: JointType
    offset: tuple[float, float]
    offset_symbols: tuple[str | None, str | None]
    axis: tuple[float, float] | None = None
    axis_given: tuple[float, float] | None = None

    @property
    def is_revolute(self) -> bool:
        """Whether the joint is revolute (its variable is an angle in radians)."""
        return self.type == "revolute"


@dataclass(frozen=True)
class PlanarChain:
    """A planar serial chain: joints from the ground, end-effector offset, initial posture.

    Build it with :meth:`from_section` (validated). Postures are arrays in joint order
    (metres for prismatic joints, radians for revolute ones); :meth:`posture` turns a
    name → value mapping into one.
    """

    joints: tuple[Joint, ...]
    end_effector_offset: tuple[float, float]
    end_effector_symbols: tuple[str | None, str | None]
    initial: tuple[float, ...]

    @classmethod
    def from_section(cls, section: RobotSection) -> PlanarChain:
        """Validate ``section`` and build the chain; raise :class:`InvalidChainError`."""
        problems = chain_problems(section)
        if problems:
            raise InvalidChainError("; ".join(message for _, message in problems))
        symbols = iter(_symbol_owners(section))
        joints = []

        def take(offset: tuple[float, float]) -> tuple[str | None, str | None]:
            return (
                next(symbols)[1] if offset[0] != 0.0 else None,
                next(symbols)[1] if offset[1] != 0.0 else None,
            )

        for spec in section.joints:
            offset = _offset_vector(spec.offset)
            axis = given = None
            if spec.axis is not None:
                given = (float(spec.axis[0]), float(spec.axis[1]))
                norm = math.hypot(*given)
                axis = (given[0] / norm, given[1] / norm)
            joints.append(Joint(spec.name, spec.type, offset, take(offset), axis, given))
        ee = _offset_vector(section.end_effector.offset)
        ee_symbols = take(ee)
        initial = tuple(float(section.initial[j.name]) for j in joints)
        return cls(tuple(joints), ee, ee_symbols, initial)

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> PlanarChain:
        """Build a chain from a plain ``robot:`` mapping (pydantic-validated)."""
        return cls.from_section(RobotSection.model_validate(data))

    # ----------------------------------------------------------------- names and postures
    @property
    def names(self) -> tuple[str, ...]:
        """Joint names in chain order."""
        return tuple(j.name for j in self.joints)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    def index(self, name: str) -> int:
        """Position of joint ``name``; raise :class:`UnknownJointError`."""
        for i, joint in enumerate(self.joints):
            if joint.name == name:
                return i
        raise UnknownJointError(f"unknown joint {name!r}; joints: {known_list(self.names)}")

    def indices(self, names: Sequence[str]) -> list[int]:
        """Positions of the joints ``names``, in the given order."""
        return [self.index(name) for name in names]

    def posture(
        self, values: Mapping[str, float] | None = None, base: Sequence[float] | None = None
    ) -> FloatArray:
        """Posture array: ``base`` (default: the initial posture) overridden by ``values``."""
        q = np.array(self.initial if base is None else base, dtype=float)
        for name, value in (values or {}).items():
            q[self.index(name)] = float(value)
        return q

    def as_mapping(self, q: Sequence[float] | FloatArray) -> dict[str, float]:
        """Joint name → value of the posture ``q``."""
        return {name: float(v) for name, v in zip(self.names, q, strict=True)}

    @property
    def initial_posture(self) -> FloatArray:
        """The initial posture as an array."""
        return np.array(self.initial, dtype=float)

    # ----------------------------------------------------------------- geometry arrays
    @property
    def is_revolute(self) -> npt.NDArray[np.bool_]:
        """Boolean mask of revolute joints."""
        return np.array([j.is_revolute for j in self.joints], dtype=bool)

    @property
    def offsets(self) -> FloatArray:
        """(n, 2) joint offsets in the previous moving frames, metres."""
        return np.array([j.offset for j in self.joints], dtype=float)

    @property
    def axes(self) -> FloatArray:
        """(n, 2) unit prismatic axes in the previous moving frames (zeros for revolute)."""
        return np.array([j.axis or (0.0, 0.0) for j in self.joints], dtype=float)

    @property
    def parameters(self) -> dict[str, float]:
        """Length parameter name → value (metres), e.g. ``{"a1": 2.5, "a2": 2.0}``."""
        out: dict[str, float] = {}
        items = [(j.offset, j.offset_symbols) for j in self.joints]
        items.append((self.end_effector_offset, self.end_effector_symbols))
        for offset, symbols in items:
            for value, symbol in zip(offset, symbols, strict=True):
                if symbol is not None:
                    out[symbol] = value
        return out


#: The paper's 2P4R (dos Santos et al., CCA 2006, §V) as a ``robot:`` mapping: base x, y
#: (prismatic, world axes) and phi; arm q1 on the base axis, a1 = 2.5 m, a2 = 2 m; x0 = y0 = 1 m.
PAPER_2P4R: dict[str, object] = {
    "joints": [
        {"name": "x", "type": "prismatic", "axis": [1, 0]},
        {"name": "y", "type": "prismatic", "axis": [0, 1]},
        {"name": "phi", "type": "revolute"},
        {"name": "q1", "type": "revolute"},
        {"name": "q2", "type": "revolute", "offset": 2.5},
        {"name": "q3", "type": "revolute", "offset": 2.0},
    ],
    "initial": {"x": 1.0, "y": 1.0, "phi": 0.0, "q1": 0.3, "q2": 1.2, "q3": -0.5},
}


def paper_2p4r() -> PlanarChain:
    """The paper's 2P4R chain (see :data:`PAPER_2P4R`)."""
    return PlanarChain.from_dict(copy.deepcopy(PAPER_2P4R))
