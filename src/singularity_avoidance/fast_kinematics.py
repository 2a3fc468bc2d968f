"""Float-level kinematics of planar chains for the simulation's hot path.

The same quantities as :mod:`.kinematics` and :mod:`.davies` (which stay the readable numpy
reference and the test oracle), computed with the :mod:`math` module on Python floats:

* :meth:`FastChain.columns` -- the end-effector pose ``(x_e, y_e, φ_e)`` (m, m, rad) and the
  joints' normalized screws ``(ω, v_ox, v_oy)`` about the world origin (sign +1), one
  forward-kinematics pass, the chain's geometry read from tuples cached at construction;
* :func:`det3` -- the closed-form determinant of three columns (``a · (b × c)``);
* :func:`solve3` -- Cramer's rule for ``[a b c] x = r``, declaring the matrix singular when
  ``|det| ≤ rtol · ‖a‖‖b‖‖c‖`` (Hadamard's bound, so the test is scale-free: it is the
  volume of the parallelepiped relative to that of a box with the same edges).

Virtual-chain columns of the network matrix (:data:`VIRTUAL_COLUMNS`): ``−$φe``, ``−$ye``,
``−$xe`` at the end-effector point. Conventions are those of :mod:`.chain` and :mod:`.twists`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from .chain import PlanarChain

__all__ = ["Column", "FastChain", "Pose", "det3", "solve3", "virtual_columns"]

FloatArray = npt.NDArray[np.float64]
Column = tuple[float, float, float]
Pose = tuple[float, float, float]


#: A float, or an array of them (the closed forms below work on both, elementwise).
Scalars = TypeVar("Scalars", float, FloatArray)


def det3(a: Sequence[Scalars], b: Sequence[Scalars], c: Sequence[Scalars]) -> Scalars:
    """Determinant of the 3 × 3 matrix with columns ``a, b, c`` (elementwise on arrays)."""
    return (
        a[0] * (b[1] * c[2] - b[2] * c[1])
        - b[0] * (a[1] * c[2] - a[2] * c[1])
        + c[0] * (a[1] * b[2] - a[2] * b[1])
    )


def solve3(a: Column, b: Column, c: Column, r: Column, rtol: float) -> tuple[float, float, float] | None:
    """Solution of ``[a b c] x = r`` by Cramer's rule, or ``None`` when the matrix is
    singular: ``|det| ≤ rtol · ‖a‖ ‖b‖ ‖c‖`` (or not finite)."""
    d = det3(a, b, c)
    bound = math.sqrt(
        (a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
        * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
    )
    if not abs(d) > rtol * bound:
        return None
    return (det3(r, b, c) / d, det3(a, r, c) / d, det3(a, b, r) / d)


def virtual_columns(pose: Pose) -> tuple[Column, Column, Column]:
    """Columns ``−$φe, −$ye, −$xe`` of the network matrix at the end-effector ``pose``."""
    return ((-1.0, -pose[1], pose[0]), (0.0, 0.0, -1.0), (0.0, -1.0, 0.0))


class FastChain:
    """Forward kinematics and screws of one planar chain on Python floats.

    ``revolute``, ``offsets`` and ``axes`` (unit, zeros for revolute joints) are cached as
    tuples from the :class:`~.chain.PlanarChain`; nothing is allocated per call but the
    output tuples.
    """

    __slots__ = ("axes", "end_effector_offset", "n", "offsets", "revolute")

    def __init__(self, chain: PlanarChain) -> None:
        self.n = chain.n
        self.revolute: tuple[bool, ...] = tuple(j.is_revolute for j in chain.joints)
        self.offsets: tuple[tuple[float, float], ...] = tuple(
            (float(j.offset[0]), float(j.offset[1])) for j in chain.joints
        )
        self.axes: tuple[tuple[float, float], ...] = tuple(
            (float(j.axis[0]), float(j.axis[1])) if j.axis is not None else (0.0, 0.0) for j in chain.joints
        )
        ee = chain.end_effector_offset
        self.end_effector_offset = (float(ee[0]), float(ee[1]))

    @property
    def geometry(self) -> tuple[object, ...]:
        """Everything the kinematics depend on; two chains with the same geometry are equal."""
        return (self.revolute, self.offsets, self.axes, self.end_effector_offset)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, FastChain) and other.geometry == self.geometry

    def __hash__(self) -> int:
        return hash(self.geometry)

    def columns(self, q: Sequence[float]) -> tuple[Pose, list[Column]]:
        """End-effector pose and the (n) joint screws at posture ``q`` (joint order)."""
        x = y = theta = 0.0
        c, s = 1.0, 0.0
        cols: list[Column] = []
        for i in range(self.n):
            ox, oy = self.offsets[i]
            if ox != 0.0 or oy != 0.0:
                x += c * ox - s * oy
                y += s * ox + c * oy
            qi = float(q[i])
            if self.revolute[i]:
                cols.append((1.0, y, -x))
                if qi != 0.0:
                    theta += qi
                    c, s = math.cos(theta), math.sin(theta)
            else:
                ax, ay = self.axes[i]
                ux, uy = c * ax - s * ay, s * ax + c * ay
                cols.append((0.0, ux, uy))
                x += qi * ux
                y += qi * uy
        ex, ey = self.end_effector_offset
        if ex != 0.0 or ey != 0.0:
            x += c * ex - s * ey
            y += s * ex + c * ey
        return (x, y, theta), cols

    def columns_grid(self, Q: FloatArray) -> tuple[tuple[FloatArray, ...], list[tuple[FloatArray, ...]]]:
        """:meth:`columns` at many postures at once: ``Q`` of shape (n, N); the pose and each
        screw as triples of (N,) arrays (the same operations per point, vectorised)."""
        N = Q.shape[1]
        x, y, theta = np.zeros(N), np.zeros(N), np.zeros(N)
        c, s = np.ones(N), np.zeros(N)
        ones, zeros = np.ones(N), np.zeros(N)
        cols: list[tuple[FloatArray, ...]] = []
        for i in range(self.n):
            ox, oy = self.offsets[i]
            if ox != 0.0 or oy != 0.0:
                x, y = x + (c * ox - s * oy), y + (s * ox + c * oy)
            qi = np.asarray(Q[i], dtype=float)
            if self.revolute[i]:
                cols.append((ones, y, -x))
                theta = theta + qi
                c, s = np.cos(theta), np.sin(theta)
            else:
                ax, ay = self.axes[i]
                ux, uy = c * ax - s * ay, s * ax + c * ay
                cols.append((zeros, ux, uy))
                x, y = x + qi * ux, y + qi * uy
        ex, ey = self.end_effector_offset
        if ex != 0.0 or ey != 0.0:
            x, y = x + (c * ex - s * ey), y + (s * ex + c * ey)
        return (x, y, theta), cols

    def pose(self, q: Sequence[float]) -> Pose:
        """End-effector pose ``(x_e, y_e, φ_e)`` at posture ``q``."""
        return self.columns(q)[0]

    def network(self, q: Sequence[float]) -> FloatArray:
        """(3, n + 3) network matrix ``[$_1 … $_n −$φe −$ye −$xe]`` as a numpy array."""
        pose, cols = self.columns(q)
        return np.array([*cols, *virtual_columns(pose)], dtype=float).T
