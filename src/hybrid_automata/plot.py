"""Matplotlib figures of hybrid trajectories.

matplotlib is imported lazily, and figures are built on the Agg canvas without pyplot (no
global state, no display needed). The building blocks draw on a given ``Axes`` so that other
figures (verification reports, plug-in figures) can reuse them:

* :func:`plot_states`: state variables against t, one line per flow segment (jumps leave a
  gap), with the state before (open marker) and after (filled marker) each jump;
* :func:`plot_jumps`: dotted vertical lines at the jump times, labelled with the edge label;
* :func:`plot_locations`: the active location over time as a band per location;
* :func:`plot_hybrid_time_domain`: the hybrid time domain, segment j drawn at height j.

:func:`trajectory_figure` combines them; :func:`plot_trajectory` also saves the figure
atomically (:func:`save_figure`). :func:`phase_figure` draws a phase plane (one quantity
against another). Signals (``HybridAutomaton.signals``: plug-in quantities such as a
performance index) are plotted like variables once :func:`with_signals` has sampled them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .io import atomic_path
from .trajectory import Jump, Segment, Trajectory

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "location_colors",
    "new_figure",
    "phase_figure",
    "plot_hybrid_time_domain",
    "plot_jumps",
    "plot_locations",
    "plot_states",
    "plot_trajectory",
    "save_figure",
    "supported_formats",
    "trajectory_figure",
    "with_signals",
]

#: A signal's function ``fn(t, y, location) -> float`` (see ``hybrid_automata.model.Signal``).
SignalFunction = Callable[[float, Any, str], float]

_MAX_PANELS = 6


def new_figure(width: float = 9.0, height: float = 6.0) -> Figure:
    """A matplotlib ``Figure`` on the Agg canvas (no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def supported_formats() -> list[str]:
    """File extensions :func:`save_figure` can write (``png``, ``svg``, ``pdf``, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def location_colors(locations: Sequence[str]) -> dict[str, Any]:
    """A stable colour per location name (matplotlib's tab10 cycle, in the given order)."""
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    return {name: cmap(i % 10) for i, name in enumerate(dict.fromkeys(locations))}


def _variable_indices(traj: Trajectory, variables: Sequence[str] | None) -> list[int]:
    if variables is None:
        return list(range(len(traj.variables)))
    unknown = [v for v in variables if v not in traj.variables]
    if unknown:
        raise ValueError(f"unknown variable(s) {', '.join(unknown)}; variables: {', '.join(traj.variables)}")
    return [traj.variables.index(v) for v in variables]


def plot_states(
    ax: Axes,
    traj: Trajectory,
    variables: Sequence[str] | None = None,
    *,
    per_segment: int = 300,
    jump_markers: bool = True,
    colors: Sequence[Any] | None = None,
) -> None:
    """Draw ``variables`` (default: all) against t from the dense output of each segment."""
    idx = _variable_indices(traj, variables)
    palette = list(colors) if colors is not None else [f"C{k}" for k in range(10)]
    for n, k in enumerate(idx):
        color = palette[n % len(palette)]
        labelled = False
        for seg in traj.segments:
            if seg.t_end > seg.t_start:
                grid = np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, per_segment))
                values = np.array([seg.state_at(float(t))[k] for t in grid])
            else:
                grid, values = seg.ts[:1], seg.ys[:1, k]
            ax.plot(grid, values, color=color, lw=1.4, label=None if labelled else traj.variables[k])
            labelled = True
        if jump_markers and traj.jumps:
            name = traj.variables[k]
            ts = [jp.t for jp in traj.jumps]
            before = [jp.state_before[name] for jp in traj.jumps]
            after = [jp.state_after[name] for jp in traj.jumps]
            ax.plot(ts, before, "o", mfc="white", mec=color, ms=4, zorder=3)
            ax.plot(ts, after, "o", color=color, ms=3, zorder=3)
    ax.set_xlabel("t")
    ax.grid(True, alpha=0.3)
    if len(idx) > 1:
        ax.legend(loc="best", fontsize="small")
    elif idx:
        ax.set_ylabel(traj.variables[idx[0]])


def plot_jumps(ax: Axes, traj: Trajectory, *, labels: bool = True, min_gap: float = 0.03) -> None:
    """Dotted vertical lines at the jump times; labels at the top of ``ax`` (edge label, or
    ``source→target``), skipped where they would overlap (closer than ``min_gap`` of the
    time span to the previous label)."""
    if not traj.jumps:
        return
    t0, t1 = traj.segments[0].t_start, traj.t_final
    span = (t1 - t0) or 1.0
    last: float | None = None
    for jp in traj.jumps:
        ax.axvline(jp.t, color="0.35", ls=":", lw=0.9, zorder=1)
        if not labels or (last is not None and jp.t - last < min_gap * span):
            continue
        text = jp.label if jp.label else f"{jp.source}→{jp.target}"
        ax.annotate(
            text,
            xy=(jp.t, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, -2),
            textcoords="offset points",
            rotation=90,
            va="top",
            ha="left",
            fontsize=7,
            color="0.25",
        )
        last = jp.t


def plot_locations(ax: Axes, traj: Trajectory, locations: Sequence[str] | None = None) -> None:
    """The active location over time: one row per location, a coloured band while active."""
    names = list(locations) if locations is not None else list(dict.fromkeys(traj.locations_visited))
    colors = location_colors(names)
    row = {name: i for i, name in enumerate(names)}
    for seg in traj.segments:
        if seg.location not in row:
            continue
        y = row[seg.location]
        width = seg.t_end - seg.t_start
        if width > 0:
            ax.broken_barh([(seg.t_start, width)], (y - 0.35, 0.7), color=colors[seg.location], alpha=0.85)
        else:
            ax.plot([seg.t_start], [y], "|", color=colors[seg.location], ms=10)
    for a, b in zip(traj.segments[:-1], traj.segments[1:], strict=True):
        if a.location in row and b.location in row and a.location != b.location:
            ax.plot([b.t_start, b.t_start], [row[a.location], row[b.location]], color="0.3", lw=0.8)
    ax.set_yticks(range(len(names)), names)
    ax.set_ylim(-0.6, len(names) - 0.4)
    ax.set_ylabel("location")
    ax.set_xlabel("t")
    ax.grid(True, axis="x", alpha=0.3)


def plot_hybrid_time_domain(ax: Axes, traj: Trajectory) -> None:
    """The hybrid time domain: segment j is the interval [t_j, t_{j+1}] drawn at height j."""
    colors = location_colors(list(dict.fromkeys(traj.locations_visited)))
    for seg in traj.segments:
        color = colors[seg.location]
        ax.plot([seg.t_start, seg.t_end], [seg.j, seg.j], color=color, lw=2.0, solid_capstyle="butt")
        ax.plot([seg.t_start], [seg.j], "o", color=color, ms=3)
    for jp in traj.jumps:
        ax.plot([jp.t, jp.t], [jp.j - 1, jp.j], color="0.4", ls=":", lw=0.8)
    ax.set_xlabel("t")
    ax.set_ylabel("j (jumps)")
    top = max((s.j for s in traj.segments), default=0)
    ax.set_ylim(-0.5, top + 0.5)
    ax.grid(True, alpha=0.3)


def trajectory_figure(
    traj: Trajectory,
    *,
    variables: Sequence[str] | None = None,
    title: str | None = None,
    locations: Sequence[str] | None = None,
    width: float = 9.0,
) -> Figure:
    """The standard figure of a run: one panel per state variable (all in one panel when
    there are more than six), jump markers, the active location, and the hybrid time domain."""
    idx = _variable_indices(traj, variables)
    names = [traj.variables[k] for k in idx]
    groups = [[n] for n in names] if len(names) <= _MAX_PANELS else [names]
    ratios = [2.0] * len(groups) + [0.5 + 0.3 * len(set(traj.locations_visited)), 1.4]
    fig = new_figure(width, 1.6 * sum(ratios) + 0.6)
    axes = fig.subplots(len(ratios), 1, sharex=True, gridspec_kw={"height_ratios": ratios})
    for ax, group in zip(axes, groups, strict=False):
        plot_states(ax, traj, group)
        plot_jumps(ax, traj, labels=ax is axes[0])
    plot_locations(axes[-2], traj, locations)
    plot_jumps(axes[-2], traj, labels=False)
    plot_hybrid_time_domain(axes[-1], traj)
    for ax in axes[:-1]:
        ax.set_xlabel("")
    term = traj.termination
    fig.suptitle(
        title
        if title is not None
        else f"{traj.automaton}: {len(traj.jumps)} jumps, ended by {term.cause} at t = {term.t:.6g}",
        fontsize="medium",
    )
    return fig


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path`` atomically (format from the extension)."""
    target = Path(path)
    fmt = target.suffix.lstrip(".").lower()
    if fmt not in supported_formats():
        raise ValueError(
            f"cannot write a plot as {target.name!r}: unknown format {fmt!r}; "
            f"supported: {', '.join(supported_formats())}"
        )
    with atomic_path(target) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt)
    return target


def _value(fn: SignalFunction, t: float, y: Any, location: str) -> float:
    try:
        value = float(fn(t, y, location))
    except (ArithmeticError, ValueError, TypeError):
        return math.nan
    return value if math.isfinite(value) else math.nan


def with_signals(traj: Trajectory, signals: Mapping[str, SignalFunction], *,
                 per_segment: int = 300) -> Trajectory:
    """A copy of ``traj`` whose variables are followed by the named ``signals``.

    Each segment is sampled at its integrator points plus ``per_segment`` uniform points
    (between them the copy interpolates linearly); jumps get the signals before and after.
    A signal that cannot be evaluated at a point is NaN there (a gap in the plot).
    """
    names = [n for n in signals if n not in traj.variables]
    if not names:
        return traj
    segments: list[Segment] = []
    for seg in traj.segments:
        grid = (np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, per_segment))
                if seg.t_end > seg.t_start else seg.ts[:1])
        states = np.array([seg.state_at(float(t)) for t in grid]).reshape(len(grid), -1)
        extra = np.array([[_value(signals[n], float(t), y, seg.location) for n in names]
                          for t, y in zip(grid, states, strict=True)])
        segments.append(replace(seg, ts=np.asarray(grid, dtype=float), ys=np.hstack([states, extra]),
                                dense=None))
    jumps: list[Jump] = []
    for jp in traj.jumps:
        before = np.array([jp.state_before[v] for v in traj.variables])
        after = np.array([jp.state_after[v] for v in traj.variables])
        extra_before = {n: _value(signals[n], jp.t, before, jp.source) for n in names}
        extra_after = {n: _value(signals[n], jp.t, after, jp.target) for n in names}
        jumps.append(replace(jp, state_before={**jp.state_before, **extra_before},
                             state_after={**jp.state_after, **extra_after}))
    return replace(traj, variables=(*traj.variables, *names), segments=segments, jumps=jumps)


def phase_figure(traj: Trajectory, x: str, y: str, *, title: str | None = None) -> Figure:
    """The phase plane ``y`` against ``x`` (variables of ``traj``): one line per flow segment,
    coloured by location, the start marked, each jump a dotted line from before to after."""
    ix, iy = _variable_indices(traj, [x, y])
    fig = new_figure(6.5, 5.5)
    ax = fig.subplots()
    colors = location_colors(list(dict.fromkeys(traj.locations_visited)))
    labelled: set[str] = set()
    for seg in traj.segments:
        if seg.t_end > seg.t_start:
            grid = np.union1d(seg.ts, np.linspace(seg.t_start, seg.t_end, 300))
            pts = np.array([seg.state_at(float(t)) for t in grid])
        else:
            pts = seg.ys[:1]
        label = None if seg.location in labelled else seg.location
        labelled.add(seg.location)
        ax.plot(pts[:, ix], pts[:, iy], color=colors[seg.location], lw=1.4, label=label)
    for jp in traj.jumps:
        ax.plot([jp.state_before[x], jp.state_after[x]], [jp.state_before[y], jp.state_after[y]],
                color="0.4", ls=":", lw=0.9)
    first = traj.segments[0].ys[0]
    ax.plot([first[ix]], [first[iy]], "o", color="black", ms=5, label="start")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(title if title is not None else f"{traj.automaton}: {y} against {x}", fontsize="medium")
    return fig


def plot_trajectory(
    traj: Trajectory,
    path: str | os.PathLike[str],
    *,
    variables: Sequence[str] | None = None,
    title: str | None = None,
    dpi: int = 150,
    signals: Mapping[str, SignalFunction] | None = None,
    phase: tuple[str, str] | None = None,
) -> Path:
    """Draw :func:`trajectory_figure` (or, with ``phase=(x, y)``, :func:`phase_figure`) and save
    it atomically to ``path``; ``signals`` (name -> function) may be plotted like variables."""
    if signals:
        traj = with_signals(traj, signals)
    if phase is not None:
        fig = phase_figure(traj, phase[0], phase[1], title=title)
    else:
        fig = trajectory_figure(traj, variables=variables, title=title)
    return save_figure(fig, path, dpi=dpi)
