"""Forward kinematics of planar serial chains (metres, radians, world frame).

The geometry convention is the one of :mod:`.chain`: joint *i*'s origin is offset from the
previous moving frame's origin by ``R(θ_{i-1}) · offset_i``; a revolute joint turns the frame
by ``q_i`` about that origin; a prismatic joint translates it by ``q_i · R(θ_{i-1}) · axis_i``.
The end-effector pose is ``[x_e, y_e, φ_e]`` with φ_e the last frame's angle.

The array functions take the geometry as arrays; :func:`chain_geometry` and
:func:`end_effector_pose` take a :class:`~.chain.PlanarChain`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from singularity_avoidance.chain import PlanarChain

__all__ = [
    "ChainGeometry",
    "chain_geometry",
    "end_effector_pose",
    "forward_kinematics",
    "rotation",
]

FloatArray = npt.NDArray[np.float64]


class ChainGeometry(NamedTuple):
    """World-frame geometry of a chain at one posture.

    ``points`` (n, 2): joint origins (a revolute joint's axis point; a prismatic joint's
    origin before its displacement). ``axes`` (n, 2): prismatic joints' unit axes (zeros for
    revolute joints). ``angles`` (n,): orientation of the frame each joint is attached to
    (θ_{i-1}). ``end_effector`` (3,): ``[x_e, y_e, φ_e]``.
    """

    points: FloatArray
    axes: FloatArray
    angles: FloatArray
    end_effector: FloatArray


def rotation(theta: float) -> FloatArray:
    """2 × 2 rotation matrix of angle ``theta`` (radians)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def forward_kinematics(
    is_revolute: npt.ArrayLike,
    offsets: FloatArray,
    axes: FloatArray,
    end_effector_offset: Sequence[float] | FloatArray,
    q: Sequence[float] | FloatArray,
) -> ChainGeometry:
    """Forward kinematics from geometry arrays (see :class:`ChainGeometry`).

    ``offsets`` and ``axes`` (n, 2) are in the previous moving frames; ``axes`` unit.
    """
    rev = np.asarray(is_revolute, dtype=bool)
    q_arr = np.asarray(q, dtype=float)
    n = rev.size
    if q_arr.shape != (n,):
        raise ValueError(f"posture has shape {q_arr.shape}, expected ({n},)")
    points = np.empty((n, 2))
    world_axes = np.zeros((n, 2))
    angles = np.empty(n)
    origin = np.zeros(2)
    theta = 0.0
    for i in range(n):
        rot = rotation(theta)
        angles[i] = theta
        origin = origin + rot @ offsets[i]
        points[i] = origin
        if rev[i]:
            theta += q_arr[i]
        else:
            world_axes[i] = rot @ axes[i]
            origin = origin + q_arr[i] * world_axes[i]
    tip = origin + rotation(theta) @ np.asarray(end_effector_offset, dtype=float)
    return ChainGeometry(points, world_axes, angles, np.array([tip[0], tip[1], theta]))


def chain_geometry(chain: PlanarChain, q: Sequence[float] | FloatArray) -> ChainGeometry:
    """World-frame geometry of ``chain`` at posture ``q`` (joint order)."""
    return forward_kinematics(chain.is_revolute, chain.offsets, chain.axes, chain.end_effector_offset, q)


def end_effector_pose(chain: PlanarChain, q: Sequence[float] | FloatArray) -> FloatArray:
    """End-effector pose ``[x_e (m), y_e (m), φ_e (rad)]`` of ``chain`` at posture ``q``."""
    return chain_geometry(chain, q).end_effector
