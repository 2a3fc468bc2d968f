"""The robot's kinematics memoised at the last posture (the γ signals' hot path).

Floats throughout (:mod:`.fast_kinematics`); world frame, metres, radians; twists
``[ω, v_ox, v_oy]`` about the world origin (see :mod:`.twists`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .chain import PlanarChain
from .fast_kinematics import Column, FastChain, Pose, det3, virtual_columns

__all__ = ["RobotKinematics"]

FloatArray = NDArray[np.float64]


class RobotKinematics:
    """Kinematics of one chain memoised at the last posture asked for.

    One forward-kinematics pass per new posture gives the end-effector pose and every
    column of the network matrix (floats, :class:`~.fast_kinematics.FastChain`); each
    secondary set's det Ns is computed at most once per posture. The memo key is the
    posture's bytes, so a posture that changes in place is recomputed.
    """

    def __init__(self, chain: PlanarChain) -> None:
        self.chain = chain
        self.n = chain.n
        self.fast = FastChain(chain)
        self._key: bytes = b""
        self._pose: Pose = (0.0, 0.0, 0.0)
        self._columns: list[Column] = []
        self._dets: dict[tuple[int, ...], float] = {}

    def _update(self, q: FloatArray) -> None:
        key = q.tobytes()
        if key != self._key:
            self._compute(key, q.tolist())

    def _compute(self, key: bytes, q: list[float]) -> None:
        pose, cols = self.fast.columns(q)
        cols.extend(virtual_columns(pose))
        self._pose, self._columns, self._dets, self._key = pose, cols, {}, key

    def at(self, key: bytes, q: list[float]) -> tuple[Pose, list[Column]]:
        """Pose and network columns at the posture ``q`` whose bytes are ``key`` (the hot
        path's entry: the caller already holds both)."""
        if key != self._key:
            self._compute(key, q)
        return self._pose, self._columns

    def columns(self, q: FloatArray) -> list[Column]:
        """The n + 3 columns ``$_1 … $_n −$φe −$ye −$xe`` of the network matrix at ``q``
        (do not modify the list)."""
        self._update(q)
        return self._columns

    def pose_floats(self, q: FloatArray) -> Pose:
        """End-effector pose ``(x_e, y_e, φ_e)`` at ``q`` (m, m, rad) as floats."""
        self._update(q)
        return self._pose

    def network(self, q: FloatArray) -> FloatArray:
        """(3, n+3) network matrix ``[$_1 … $_n −$φe −$ye −$xe]`` at ``q`` (as
        :func:`~singularity_avoidance.davies.network_matrix`, reference point at the origin)."""
        return np.array(self.columns(q), dtype=float).T

    def pose(self, q: FloatArray) -> FloatArray:
        """End-effector pose ``[x_e, y_e, φ_e]`` at ``q`` (m, m, rad)."""
        return np.array(self.pose_floats(q), dtype=float)

    def det(self, secondary_idx: Sequence[int], q: FloatArray) -> float:
        """det Ns at ``q``, columns ``secondary_idx`` in that order (3 of them)."""
        self._update(q)
        key = tuple(secondary_idx)
        found = self._dets.get(key)
        if found is None:
            cols = self._columns
            found = det3(cols[key[0]], cols[key[1]], cols[key[2]])
            self._dets[key] = found
        return found
