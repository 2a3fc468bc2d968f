"""The robot in the plane, for the figures: its outline at a posture (base cart, arm links,
end effector), updatable matplotlib artists of it, and the extent of a run's drawings (m)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .analysis import RunAnalysis
from .figure_helpers import FloatArray, split_joints
from .kinematics import chain_geometry

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = ["RobotArtist", "RobotOutline", "arm_reach", "base_path", "plan_extent", "robot_outline"]


@dataclass(frozen=True)
class RobotOutline:
    """World-frame outline of the robot at one posture (m): the base cart polygon (empty for a
    fixed base), the arm polyline (joint points and the end effector) and the end-effector
    pose ``[x_e, y_e, φ_e]``."""

    cart: FloatArray
    arm: FloatArray
    end_effector: FloatArray


def arm_reach(result: RunAnalysis) -> float:
    """Length of the arm's polyline at the run's first posture (m; 1 if degenerate)."""
    g = chain_geometry(result.case_study.chain, result.q[0])
    _, arm = split_joints(result)
    first = arm[0] if arm else 0
    pts = np.vstack([g.points[first:], g.end_effector[None, :2]])
    reach = float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
    return reach if reach > 0 else 1.0


def robot_outline(
    result: RunAnalysis, q: Sequence[float] | FloatArray, cart_size: tuple[float, float] | None = None
) -> RobotOutline:
    """The robot drawn at posture ``q``: a cart at the base point, rotated by the base angle,
    of ``cart_size`` (length, width; m; default proportional to the arm's reach)."""
    g = chain_geometry(result.case_study.chain, q)
    base, arm = split_joints(result)
    if cart_size is None:
        reach = arm_reach(result)
        cart_size = (0.24 * reach, 0.15 * reach)
    first = arm[0] if arm else 0
    arm_pts = np.vstack([g.points[first:], g.end_effector[None, :2]])
    if base:
        k = base[-1]
        centre = g.points[k]
        angle = float(g.angles[k + 1]) if k + 1 < len(g.angles) else float(g.end_effector[2])
        hl, hw = 0.5 * cart_size[0], 0.5 * cart_size[1]
        corners = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
        c, s = math.cos(angle), math.sin(angle)
        cart = corners @ np.array([[c, s], [-s, c]]) + centre
    else:
        cart = np.empty((0, 2))
    return RobotOutline(cart, arm_pts, np.asarray(g.end_effector, dtype=float))


def _gripper(pose: FloatArray, size: float) -> FloatArray:
    """A small two-finger gripper at the end effector, opening along φ_e (polyline, m)."""
    x, y, phi = pose
    d = np.array([math.cos(phi), math.sin(phi)])
    n = np.array([-d[1], d[0]])
    p = np.array([x, y])
    h = 0.5 * size
    return np.array([p + h * n + size * d, p + h * n, p - h * n, p - h * n + size * d])


class RobotArtist:
    """Matplotlib artists of one robot drawing, updatable (used for snapshots and frames)."""

    def __init__(self, ax: Axes, result: RunAnalysis, zorder: float = 3.0) -> None:
        from matplotlib.patches import Polygon

        self.result = result
        self.reach = arm_reach(result)
        self.cart = Polygon(np.zeros((4, 2)), closed=True, zorder=zorder, lw=1.2)
        ax.add_patch(self.cart)
        (self.links,) = ax.plot([], [], lw=3.0, solid_capstyle="round", zorder=zorder + 0.1)
        (self.joints,) = ax.plot([], [], "o", ms=4.5, mfc="white", mew=1.2, zorder=zorder + 0.2)
        (self.grip,) = ax.plot([], [], lw=1.6, zorder=zorder + 0.2)

    def update(self, q: FloatArray, color: Any, alpha: float = 1.0) -> RobotOutline:
        from matplotlib.colors import to_rgba

        out = robot_outline(self.result, q)
        if len(out.cart):
            self.cart.set_xy(out.cart)
            self.cart.set_visible(True)
        else:
            self.cart.set_visible(False)
        rgba = to_rgba(color)
        fill = (*rgba[:3], 0.25 * alpha)
        self.cart.set_facecolor(fill)
        self.cart.set_edgecolor((*rgba[:3], alpha))
        self.links.set_data(out.arm[:, 0], out.arm[:, 1])
        self.links.set_color(rgba)
        self.links.set_alpha(alpha)
        self.joints.set_data(out.arm[:-1, 0], out.arm[:-1, 1])
        self.joints.set_markeredgecolor(rgba)
        self.joints.set_alpha(alpha)
        g = _gripper(out.end_effector, 0.05 * self.reach)
        self.grip.set_data(g[:, 0], g[:, 1])
        self.grip.set_color("0.1")
        self.grip.set_alpha(alpha)
        return out


def plan_extent(result: RunAnalysis) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits covering every robot posture of the run (m), with a margin."""
    step = max(1, len(result.t) // 200)
    pts = []
    for q in result.q[::step]:
        o = robot_outline(result, q)
        pts.append(o.arm)
        if len(o.cart):
            pts.append(o.cart)
    pts.append(result.pose_d[:, :2])
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.07 * float(max(hi - lo))
    return (float(lo[0] - pad), float(hi[0] + pad)), (float(lo[1] - pad), float(hi[1] + pad))


def base_path(result: RunAnalysis) -> FloatArray | None:
    """The base point at every sample (m), or ``None`` for a fixed base."""
    base, _ = split_joints(result)
    if not base:
        return None
    k = base[-1]
    return np.array([chain_geometry(result.case_study.chain, q).points[k] for q in result.q])
