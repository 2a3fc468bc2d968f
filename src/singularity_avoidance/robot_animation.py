"""The animation of a run: the robot moving with its end-effector trace, its base trace and
the active kinematic state, written atomically as an animated GIF. Units: s, m."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hybrid_automata.io import atomic_path
from hybrid_automata.plot import new_figure

from .analysis import RunAnalysis
from .figure_helpers import figure_title, posture_at, state_label, time_span
from .robot_drawing import RobotArtist, base_path, plan_extent

__all__ = ["GIF_DPI", "GIF_FPS", "GIF_FRAMES", "write_animation"]

#: frames and frame rate of the animation
GIF_FRAMES = 80
GIF_FPS = 10
GIF_DPI = 100


def write_animation(
    result: RunAnalysis,
    path: Path,
    colors: dict[str, Any],
    *,
    frames: int = GIF_FRAMES,
    fps: int = GIF_FPS,
    dpi: int = GIF_DPI,
) -> Path:
    """The robot moving with its end-effector trace and the active state, as a GIF (atomic).

    The static part of the figure is rendered once; each frame restores it and draws only
    the moving artists (blitting on the Agg canvas), so ``frames`` frames cost about one full
    draw each in total. The frames share one palette (quantised from a few spread frames).
    """
    from matplotlib.patches import Patch
    from PIL import Image

    (x0, x1), (y0, y1) = plan_extent(result)
    aspect = (y1 - y0) / (x1 - x0)
    fig = new_figure(7.2, min(8.0, max(3.5, 0.8 * 7.2 * aspect + 0.8)))
    ax = fig.add_subplot()
    ax.plot(result.pose_d[:, 0], result.pose_d[:, 1], color="0.75", lw=4.0, solid_capstyle="round", zorder=1)
    base_xy = base_path(result)
    (trace,) = ax.plot([], [], color="0.1", lw=1.4, zorder=2)
    (btrace,) = ax.plot([], [], color="0.4", lw=1.0, ls="--", zorder=2)
    robot = RobotArtist(ax, result, zorder=3.0)
    label = ax.text(
        0.02,
        0.97,
        "",
        transform=ax.transAxes,
        ha="left",
        va="top",
        fontsize=11,
        fontweight="bold",
        bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "0.6"},
        zorder=10,
    )
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(figure_title(result, "animation"))
    fig.legend(
        handles=[
            Patch(color=colors[s], label=state_label(result, s))
            for s in result.case_study.locations
            if s in colors
        ],
        loc="outside lower center",
        ncols=2,
        frameon=False,
    )
    t0, t1 = time_span(result)
    times = np.linspace(t0, t1, frames)

    def draw(t: float) -> None:
        q, loc = posture_at(result, t)
        color = colors.get(loc, "0.5")
        robot.update(q, color)
        m = result.t <= t
        trace.set_data(result.pose[m, 0], result.pose[m, 1])
        if base_xy is not None:
            btrace.set_data(base_xy[m, 0], base_xy[m, 1])
        label.set_text(f"t = {t:5.2f} s   state {loc}")
        label.set_color(color)

    moving: list[Any] = [trace, btrace, robot.cart, robot.links, robot.joints, robot.grip, label]
    for artist in moving:
        artist.set_animated(True)
    fig.set_dpi(dpi)
    canvas: Any = fig.canvas
    # Lay the figure out once, then freeze it so that every frame has the same geometry.
    canvas.draw()
    fig.set_layout_engine("none")
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    rgb: list[Any] = []
    for t in times:
        draw(float(t))
        canvas.restore_region(background)
        for artist in moving:
            fig.draw_artist(artist)
        rgb.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy(), "RGB"))
    picks = [rgb[k] for k in np.linspace(0, len(rgb) - 1, min(6, len(rgb))).astype(int)]
    montage = Image.new("RGB", (picks[0].width, picks[0].height * len(picks)))
    for k, im in enumerate(picks):
        montage.paste(im, (0, k * im.height))
    palette = montage.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    pal = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in rgb]
    with atomic_path(path, suffix=".gif") as tmp:
        pal[0].save(
            tmp, format="GIF", save_all=True, append_images=pal[1:], duration=round(1000 / fps), loop=0
        )
    fig.clear()
    return path
