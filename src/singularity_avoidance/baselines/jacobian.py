"""End-effector Jacobian of a planar chain, and the measures the baselines report.

``J(q)`` (3 × n) maps joint rates (m/s, rad/s) to the end-effector rates ``[ẋ_e, ẏ_e, φ̇_e]``
(m/s, m/s, rad/s). It is read off the Davies network matrix (:mod:`..davies`) with the twists
taken about the end-effector point: there a joint's normalized screw ``[ω, v_ox, v_oy]`` *is*
the end-effector velocity it produces, so ``J = [$_1 … $_n]`` with its rows reordered to
``[v_x, v_y, ω]``. Restricted to three secondary columns, ``J_s`` is ``Ns`` of the kinematic
state about that point (same ``|det|`` as about any point; singular values are those of the
end-effector Jacobian, which is what damped least squares damps).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from ..chain import PlanarChain
from ..kinematics import chain_geometry
from ..twists import joint_twists

__all__ = ["end_effector_jacobian", "manipulability", "network_about_end_effector", "pose_and_jacobian"]

FloatArray = npt.NDArray[np.float64]

#: Rows of the twist [ω, v_x, v_y] in the order of the task vector [x_e, y_e, φ_e].
_TASK_ROWS = [1, 2, 0]
#: ... and back: the twist rows [ω, v_x, v_y] of J's rows.
_TWIST_ROWS = [2, 0, 1]
#: Virtual-chain screws [$φe $ye $xe] about the end-effector point (rows ω, v_x, v_y).
_VIRTUAL_AT_END_EFFECTOR = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


def pose_and_jacobian(chain: PlanarChain, q: Sequence[float] | FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(ξ, J)``: the pose ``[x_e, y_e, φ_e]`` and the (3, n) Jacobian at posture ``q``."""
    geometry = chain_geometry(chain, q)
    pose = np.asarray(geometry.end_effector, dtype=float)
    twists = joint_twists(chain.is_revolute, geometry.points, geometry.axes, reference=pose[:2])
    return pose, np.asarray(twists[_TASK_ROWS, :], dtype=float)


def end_effector_jacobian(chain: PlanarChain, q: Sequence[float] | FloatArray) -> FloatArray:
    """(3, n) Jacobian ``∂[x_e, y_e, φ_e]/∂q`` at posture ``q``."""
    return pose_and_jacobian(chain, q)[1]


def manipulability(jacobian: FloatArray) -> float:
    """Yoshikawa's manipulability ``w = sqrt(det(J Jᵀ))`` (``|det J|`` for a square J)."""
    value = float(np.linalg.det(jacobian @ jacobian.T))
    return math.sqrt(max(value, 0.0))


def network_about_end_effector(jacobian: FloatArray) -> FloatArray:
    """The Davies network matrix ``[$_1 … $_n −$φe −$ye −$xe]`` about the end-effector point,
    from J (the same as :func:`..davies.network_matrix` with ``reference`` = that point)."""
    return np.hstack([jacobian[_TWIST_ROWS, :], -_VIRTUAL_AT_END_EFFECTOR])
