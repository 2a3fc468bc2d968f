"""The planar view of a run (the paper's Fig. 4): desired and actual end-effector path, base
path and snapshots of the robot, coloured by the active kinematic state. Units: s, m."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from hybrid_automata.plot import new_figure

from .analysis import RunAnalysis
from .figure_helpers import FloatArray, darker, figure_title, posture_at, state_label, time_span
from .robot_drawing import RobotArtist, arm_reach, base_path, plan_extent

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["N_SNAPSHOTS", "path_figure"]

#: number of robot snapshots in the planar view
N_SNAPSHOTS = 6


def _location_runs(result: RunAnalysis) -> list[tuple[str, int, int]]:
    """``(location, first, last)`` sample index ranges of constant location (``last`` inclusive,
    shared with the next run so that the pieces join)."""
    runs: list[tuple[str, int, int]] = []
    start = 0
    locs = result.location
    for k in range(1, len(locs) + 1):
        if k == len(locs) or locs[k] != locs[start]:
            runs.append((locs[start], start, min(k, len(locs) - 1)))
            start = k
    return runs


def _colored_path(
    ax: Axes,
    result: RunAnalysis,
    xy: FloatArray,
    colors: dict[str, Any],
    lw: float,
    zorder: float,
    ls: str = "-",
) -> None:
    """A path drawn in the colour of the active location, one piece per location run."""
    for loc, a, b in _location_runs(result):
        ax.plot(xy[a : b + 1, 0], xy[a : b + 1, 1], color=colors.get(loc, "0.5"), lw=lw, ls=ls, zorder=zorder)


def path_figure(result: RunAnalysis, colors: dict[str, Any], n_snapshots: int = N_SNAPSHOTS) -> Figure:
    """Fig. 4: the planar view of the run with robot snapshots."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    (x0, x1), (y0, y1) = plan_extent(result)
    aspect = (y1 - y0) / (x1 - x0)
    width = 7.5
    fig = new_figure(width, min(10.0, max(4.0, 0.85 * width * aspect + 1.6)))
    ax = fig.add_subplot()
    t0, t1 = time_span(result)
    times = np.linspace(t0, t1, n_snapshots)
    reach = arm_reach(result)
    tags: list[tuple[FloatArray, list[str], set[str]]] = []  # label anchor, times, states there
    for k, t in enumerate(times):
        q, loc = posture_at(result, float(t))
        art = RobotArtist(ax, result, zorder=2.0 + 0.01 * k)
        out = art.update(q, colors.get(loc, "0.5"), alpha=0.45 + 0.55 * k / max(1, n_snapshots - 1))
        # label each snapshot under its base (the cart's lowest corner; the arm's root if fixed)
        root = out.arm[0]
        anchor = np.array([root[0], float(out.cart[:, 1].min())]) if len(out.cart) else root
        for pt, names, locs in tags:
            if float(np.hypot(*(pt - anchor))) < 0.08 * reach:
                names.append(f"{t:.3g}")
                locs.add(loc)
                break
        else:
            tags.append((anchor, [f"{t:.3g}"], {loc}))
    for anchor, names, locs in tags:
        ink = darker(colors.get(next(iter(locs)), "0.1")) if len(locs) == 1 else "0.1"
        ax.annotate(
            "t = " + ", ".join(names) + " s",
            xy=(anchor[0], anchor[1]),
            xytext=(0, -3),
            textcoords="offset points",
            ha="center",
            va="top",
            fontsize=8.5,
            color=ink,
            zorder=7,
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
        )
    ax.plot(
        result.pose_d[:, 0],
        result.pose_d[:, 1],
        color="0.7",
        lw=5.0,
        solid_capstyle="round",
        zorder=4,
        label="desired end-effector path",
    )
    _colored_path(ax, result, result.pose[:, :2], colors, lw=1.6, zorder=5)
    base_xy = base_path(result)
    if base_xy is not None:
        _colored_path(ax, result, base_xy, colors, lw=1.3, zorder=5, ls="--")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    step = (t1 - t0) / max(1, n_snapshots - 1)
    ax.set_title(figure_title(result, f"planar view, robot every {step:.3g} s"))
    handles: list[Any] = [
        Line2D([], [], color="0.7", lw=5.0, label="desired end-effector path"),
        Line2D([], [], color="0.35", lw=1.6, label="actual end-effector path (state colour)"),
    ]
    if base_xy is not None:
        handles.append(Line2D([], [], color="0.35", lw=1.3, ls="--", label="base path (state colour)"))
    visited = set(result.location)
    handles += [
        Patch(
            facecolor=colors[s],
            edgecolor=colors[s],
            label=state_label(result, s) + ("" if s in visited else ", not visited"),
        )
        for s in result.case_study.locations
        if s in colors
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=2, frameon=False)
    return fig
