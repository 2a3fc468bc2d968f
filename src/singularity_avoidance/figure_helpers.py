"""Shared helpers of the case-study figures: style, state colours and labels, views of the
run (time span, segments, posture, base and arm joints) and the time-panel layout.

Every state has the same colour in every figure and scenario (tab10, in the order of the
case study's declared states). Units: s, m, rad.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hybrid_automata.plot import location_colors, new_figure

from .analysis import RunAnalysis

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "FloatArray",
    "darker",
    "figure_style",
    "figure_title",
    "joint_tex",
    "joint_unit",
    "posture_at",
    "split_joints",
    "state_colors",
    "state_label",
    "time_figure",
    "time_span",
]

FloatArray = NDArray[np.float64]

_RC: dict[str, Any] = {
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "figure.titlesize": 12,
    "lines.linewidth": 1.5,
    "axes.grid": True,
    "grid.alpha": 0.3,
}
_GREEK = {
    "alpha",
    "beta",
    "gamma",
    "delta",
    "theta",
    "phi",
    "psi",
    "rho",
    "sigma",
    "tau",
    "omega",
    "eta",
    "mu",
    "nu",
    "xi",
    "chi",
    "kappa",
    "lambda",
    "zeta",
    "epsilon",
}
_TYPE_NAMES = {"initial": "initial", "type1": "type 1", "type2": "type 2", "type3": "type 3"}


# -- style and text --------------------------------------------------------------------------


@contextmanager
def figure_style() -> Iterator[None]:
    """The rc parameters of every case-study figure, for the duration of the block."""
    import matplotlib

    rc: Any = _RC
    with matplotlib.rc_context(rc):
        yield


def joint_tex(name: str, rate: bool = False) -> str:
    """Mathtext of a joint name (``phi`` → φ, ``q2`` → q₂, ``x`` → x), dotted if ``rate``."""
    m = re.fullmatch(r"([A-Za-z]+)_?(\d*)", name)
    if m is None:
        return f"d{name}/dt" if rate else name
    base, sub = m.groups()
    body = ("\\varphi" if base == "phi" else "\\" + base) if base in _GREEK else base
    if rate:
        body = f"\\dot{{{body}}}"
    return f"${body}_{{{sub}}}$" if sub else f"${body}$"


def state_colors(result: RunAnalysis) -> dict[str, Any]:
    """The colour of each declared kinematic state (stable across figures and scenarios)."""
    return location_colors(list(result.case_study.states))


def state_label(result: RunAnalysis, state: str) -> str:
    """``state q1 (type 2)``: the legend entry of a kinematic state."""
    kind = _TYPE_NAMES.get(result.case_study.types.get(state, ""), "")
    return f"state {state} ({kind})" if kind else f"state {state}"


def darker(color: Any, factor: float = 0.7) -> tuple[float, float, float]:
    """``color`` darkened towards black (for text in a state's colour)."""
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(color)
    return (r * factor, g * factor, b * factor)


def figure_title(result: RunAnalysis, what: str) -> str:
    """``<scenario> (L = {locations}): <what>``."""
    locs = ", ".join(result.case_study.locations)
    return f"{result.scenario} (L = {{{locs}}}): {what}"


# -- views of the run ------------------------------------------------------------------------


def _segments(result: RunAnalysis) -> list[tuple[str, float, float]]:
    """``(location, t_start, t_end)`` of each flow segment of positive length."""
    return [(s.location, s.t_start, s.t_end) for s in result.trajectory.segments if s.t_end > s.t_start]


def _segment_at(result: RunAnalysis, t: float) -> Any:
    """The flow segment active at ``t`` (the later one at a jump time)."""
    segs = result.trajectory.segments
    chosen = segs[0]
    for seg in segs:
        if seg.t_start <= t:
            chosen = seg
    return chosen


def posture_at(result: RunAnalysis, t: float) -> tuple[FloatArray, str]:
    """The joint positions and the active location at ``t`` (from the dense output)."""
    seg = _segment_at(result, t)
    n = len(result.joints)
    tt = min(max(t, seg.t_start), seg.t_end)
    return np.asarray(seg.state_at(float(tt))[:n], dtype=float), str(seg.location)


def time_span(result: RunAnalysis) -> tuple[float, float]:
    """First and last sample time of the run (s)."""
    return float(result.t[0]), float(result.t[-1])


def split_joints(result: RunAnalysis) -> tuple[list[int], list[int]]:
    """Indices of the base joints (the leading prismatic joints and the revolute joint that
    follows them) and of the arm joints (the rest)."""
    rev = list(result.case_study.chain.is_revolute)
    k = 0
    while k < len(rev) and not rev[k]:
        k += 1
    if k == 0 or k == len(rev):
        return [], list(range(len(rev)))
    return list(range(k + 1)), list(range(k + 1, len(rev)))


def joint_unit(result: RunAnalysis, i: int, rate: bool = False) -> str:
    """Unit of joint ``i`` (``rad`` or ``m``), per second if ``rate``."""
    base = "rad" if result.case_study.chain.is_revolute[i] else "m"
    return f"{base}/s" if rate else base


# -- time panels -----------------------------------------------------------------------------


def _mark_switches(ax: Axes, result: RunAnalysis) -> None:
    for sw in result.switches:
        ax.axvline(float(sw["t"]), color="0.35", ls=(0, (4, 3)), lw=0.8, zorder=1)


def _state_band(ax: Axes, result: RunAnalysis, colors: dict[str, Any]) -> None:
    """The active location over time as a coloured band, named where it is wide enough."""
    t0, t1 = time_span(result)
    span = (t1 - t0) or 1.0
    for loc, a, b in _segments(result):
        ax.broken_barh([(a, b - a)], (0.0, 1.0), color=colors.get(loc, "0.5"), alpha=0.9)
        if (b - a) / span > 0.045:
            ax.text(
                0.5 * (a + b),
                0.5,
                loc,
                ha="center",
                va="center",
                fontsize=8.5,
                color="white",
                fontweight="bold",
            )
    ax.set_ylim(0, 1)
    ax.set_xlim(t0, t1)
    ax.set_yticks([])
    ax.grid(False)
    ax.tick_params(axis="x", labelbottom=False, length=0)
    for side in ("top", "right", "left", "bottom"):
        ax.spines[side].set_visible(False)
    ax.set_ylabel("state", rotation=0, ha="right", va="center", fontsize=9)


def time_figure(
    result: RunAnalysis, ncols: int, width: float, height: float, colors: dict[str, Any]
) -> tuple[Figure, list[Axes]]:
    """A figure of ``ncols`` time panels, each with the active-state band on top."""
    fig = new_figure(width, height)
    gs = fig.add_gridspec(2, ncols, height_ratios=[0.07, 1.0])
    axes: list[Axes] = []
    for c in range(ncols):
        ax = fig.add_subplot(gs[1, c])
        band = fig.add_subplot(gs[0, c], sharex=ax)
        _state_band(band, result, colors)
        ax.set_xlim(*time_span(result))
        ax.set_xlabel("t (s)")
        _mark_switches(ax, result)
        axes.append(ax)
    return fig, axes
