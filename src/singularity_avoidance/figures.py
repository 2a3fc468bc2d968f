"""Figures of a singularity-avoidance run, equivalent to the paper's Figs. 4-10.

:func:`write_figures` draws, from a :class:`~singularity_avoidance.analysis.RunAnalysis`,
the files ``<scenario>_<name>.png`` (and an animated GIF) into a directory:

* ``path``: the planar view (Fig. 4): desired and actual end-effector path, base path and
  snapshots of the robot (base cart and arm links), coloured by the active kinematic state;
* ``gamma``: the performance index γ of every location against t (Figs. 5/8, left), with
  γ_tol, γ_saf (when a type-3 state is a location), the switches marked by arrows (edge
  label and source → target) and the active location as a band;
* ``error``: end-effector position (m) and orientation (rad) errors, log scale (Figs. 5/8 right);
* ``base_joints`` / ``arm_joints``: positions and rates of the base joints (the prismatic
  joints and the base rotation: x, y, φ) and of the arm joints (q1, q2, q3), Figs. 6/9 and
  7/10; the arm figure marks θ = 0 of the initial state's singular joint and its crossings;
* ``animation.gif``: the robot moving, its end-effector trace and the active state.

Every state has the same colour in every figure and scenario (tab10, in the order of the
case study's declared states). Figures are built on the Agg canvas without pyplot and
written atomically. Units: s, m, rad, m/s, rad/s.

This module writes the figure set; the figures themselves live in :mod:`.path_figure`,
:mod:`.gamma_error_figures`, :mod:`.joint_figures` and :mod:`.robot_animation`, on the shared
helpers of :mod:`.figure_helpers` and the robot drawing of :mod:`.robot_drawing` (their public
names are re-exported here).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hybrid_automata.plot import save_figure

from .analysis import RunAnalysis
from .figure_helpers import figure_style, joint_tex, split_joints, state_colors
from .gamma_error_figures import ERROR_FLOOR as ERROR_FLOOR
from .gamma_error_figures import error_figure, gamma_figure
from .joint_figures import joints_figure
from .path_figure import N_SNAPSHOTS as N_SNAPSHOTS
from .path_figure import path_figure
from .robot_animation import GIF_DPI as GIF_DPI
from .robot_animation import GIF_FPS as GIF_FPS
from .robot_animation import GIF_FRAMES as GIF_FRAMES
from .robot_animation import write_animation
from .robot_drawing import RobotOutline, robot_outline

__all__ = [
    "RobotOutline",
    "error_figure",
    "gamma_figure",
    "joints_figure",
    "path_figure",
    "robot_outline",
    "state_colors",
    "write_animation",
    "write_figures",
]


def write_figures(result: RunAnalysis, out_dir: Path, *, gif: bool = True, dpi: int = 150) -> list[Path]:
    """Write the case-study figures of ``result`` into ``out_dir`` (created if missing).

    Files: ``<scenario>_path.png``, ``_gamma.png``, ``_error.png``, ``_base_joints.png``
    (when the robot has a mobile base), ``_arm_joints.png`` and, if ``gif``,
    ``_animation.gif``. Returns the paths written, in that order.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    colors = state_colors(result)
    base, arm = split_joints(result)
    prefix = result.scenario
    written: list[Path] = []
    with figure_style():
        figures: list[tuple[str, Any]] = [
            ("path", lambda: path_figure(result, colors)),
            ("gamma", lambda: gamma_figure(result, colors)),
            ("error", lambda: error_figure(result, colors)),
        ]
        if base:
            figures.append(
                (
                    "base_joints",
                    lambda: joints_figure(
                        result,
                        base,
                        colors,
                        "base joints " + ", ".join(joint_tex(result.joints[i]) for i in base),
                    ),
                )
            )
        figures.append(
            (
                "arm_joints",
                lambda: joints_figure(
                    result,
                    arm,
                    colors,
                    "arm joints " + ", ".join(joint_tex(result.joints[i]) for i in arm),
                    singular=True,
                ),
            )
        )
        for name, make in figures:
            fig = make()
            written.append(save_figure(fig, out / f"{prefix}_{name}.png", dpi=dpi))
            fig.clear()
        if gif:
            written.append(write_animation(result, out / f"{prefix}_animation.gif", colors))
    return written
