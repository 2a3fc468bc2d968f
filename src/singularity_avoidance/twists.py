"""Planar normalized screws (twists of unit joint rate).

Convention: a planar twist is ``[ω, v_ox, v_oy]`` -- angular rate (rad/s) and the velocity
(m/s) of the moving body's point that coincides with the reference point O. For unit joint
rate:

- revolute joint at point p: ``[1, (p_y − O_y), −(p_x − O_x)]``, i.e. ``[1, p_y, −p_x]``
  for O at the world origin (v_O = ω k × (O − p));
- prismatic joint along the unit vector u: ``[0, u_x, u_y]`` (independent of O).

``sign = -1`` flips the v-part (the opposite orientation convention for the moment arm). It
changes no joint rate solved by the Davies method and no |det| of a 3 × 3 secondary matrix
(two rows change sign).

Examples
--------
>>> revolute_twist([2.0, 1.0]).tolist()
[1.0, 1.0, -2.0]
>>> prismatic_twist([0.0, 1.0]).tolist()
[0.0, 0.0, 1.0]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

__all__ = ["joint_twists", "prismatic_twist", "revolute_twist"]

FloatArray = npt.NDArray[np.float64]
ArrayLike2 = Sequence[float] | FloatArray


def revolute_twist(point: ArrayLike2, reference: ArrayLike2 = (0.0, 0.0), sign: float = 1.0) -> FloatArray:
    """Normalized screw ``[1, s(p_y − O_y), −s(p_x − O_x)]`` of a revolute joint at ``point``."""
    px, py = float(point[0]) - float(reference[0]), float(point[1]) - float(reference[1])
    return np.array([1.0, sign * py, -sign * px])


def prismatic_twist(axis: ArrayLike2, sign: float = 1.0) -> FloatArray:
    """Normalized screw ``[0, s·u_x, s·u_y]`` of a prismatic joint along the unit ``axis``."""
    return np.array([0.0, sign * float(axis[0]), sign * float(axis[1])])


def joint_twists(
    is_revolute: npt.ArrayLike,
    points: FloatArray,
    axes: FloatArray,
    reference: ArrayLike2 = (0.0, 0.0),
    sign: float = 1.0,
) -> FloatArray:
    """(3, n) matrix of normalized screws, one column per joint.

    ``points`` (n, 2) are the revolute joints' axis points and ``axes`` (n, 2) the prismatic
    joints' world unit axes (metres, world frame); each row of the mask picks one of them.
    """
    rev = np.asarray(is_revolute, dtype=bool)
    pts = np.asarray(points, dtype=float) - np.asarray(reference, dtype=float)
    ax = np.asarray(axes, dtype=float)
    out = np.empty((3, rev.size))
    out[0] = np.where(rev, 1.0, 0.0)
    out[1] = sign * np.where(rev, pts[:, 1], ax[:, 0])
    out[2] = sign * np.where(rev, -pts[:, 0], ax[:, 1])
    return out
