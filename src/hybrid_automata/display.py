"""Short text and notebook (Jupyter) representations of automata and trajectories.

``repr()`` of a :class:`~hybrid_automata.model.HybridAutomaton`,
:class:`~hybrid_automata.trajectory.Trajectory`, ``Segment`` or ``Jump`` is one line
(never the arrays). In a notebook an automaton shows its diagram (:func:`automaton_svg`,
through :func:`hybrid_automata.render.render`, matplotlib when Graphviz is absent) and a
trajectory its termination, a table of its first jumps and a small plot
(:func:`trajectory_html`).
"""

from __future__ import annotations

import base64
import html
import io
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from .model import HybridAutomaton
    from .trajectory import Jump, Segment, Trajectory

__all__ = [
    "MAX_JUMP_ROWS",
    "automaton_repr",
    "automaton_svg",
    "jump_repr",
    "segment_repr",
    "trajectory_html",
    "trajectory_repr",
]

#: Jumps listed in a trajectory's HTML table; the rest are counted.
MAX_JUMP_ROWS = 10


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _names(names: tuple[str, ...] | list[str], limit: int = 8) -> str:
    shown = ", ".join(names[:limit])
    return shown + (f", ... ({len(names)} in all)" if len(names) > limit else "")


def automaton_repr(ha: HybridAutomaton) -> str:
    """``HybridAutomaton('ball': 1 location, 1 edge, variables x, v)``."""
    return (
        f"HybridAutomaton({ha.name!r}: {_plural(len(ha.locations), 'location')}, "
        f"{_plural(len(ha.edges), 'edge')}, variables {_names(list(ha.variables)) or '(none)'})"
    )


def automaton_svg(ha: HybridAutomaton, detail: str = "guards") -> str:
    """The diagram as SVG text (Graphviz, or matplotlib without it; no notice printed)."""
    from .render import render

    return render(ha, "svg", detail, notify=lambda _message: None).decode("utf-8")


def segment_repr(seg: Segment) -> str:
    """``Segment(j=2, 'fall', t=[0.45, 1.2], 37 points)``."""
    return (
        f"Segment(j={seg.j}, {seg.location!r}, t=[{seg.t_start:.6g}, {seg.t_end:.6g}], "
        f"{_plural(len(seg.ts), 'point')})"
    )


def jump_repr(jp: Jump) -> str:
    """``Jump(j=1, t=0.4515, fall -> fall [bounce])``."""
    label = f" [{jp.label}]" if jp.label else ""
    return f"Jump(j={jp.j}, t={jp.t:.6g}, {jp.source} -> {jp.target}{label})"


def trajectory_repr(traj: Trajectory) -> str:
    """``Trajectory('ball': zeno at t=4.06 in 'fall', 36 jumps, 37 segments, 1234 points)``."""
    term = traj.termination
    points = sum(len(s.ts) for s in traj.segments)
    return (
        f"Trajectory({traj.automaton!r}: {term.cause} at t={term.t:.6g} in {term.location!r}, "
        f"{_plural(len(traj.jumps), 'jump')}, {_plural(len(traj.segments), 'segment')}, "
        f"{_plural(points, 'point')})"
    )


def _plot_png(traj: Trajectory) -> str | None:
    """A small PNG of the states over time, base64-encoded, or ``None`` without matplotlib."""
    try:
        from .plot import new_figure, plot_jumps, plot_states
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        return None
    fig = new_figure(6.0, 2.6)
    ax = fig.subplots()
    names = list(traj.variables[:6])
    plot_states(ax, traj, names, per_segment=60)
    plot_jumps(ax, traj, labels=False)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def trajectory_html(traj: Trajectory, *, plot: bool = True) -> str:
    """Termination, final state, the first :data:`MAX_JUMP_ROWS` jumps and a small plot."""
    esc = html.escape
    term = traj.termination
    state = ", ".join(f"{esc(k)} = {v:.6g}" for k, v in traj.final_state.items())
    parts = [
        f"<div><b>{esc(traj.automaton)}</b>: ended by <code>{esc(term.cause)}</code> at "
        f"t = {term.t:.6g} in <code>{esc(term.location)}</code> after {_plural(len(traj.jumps), 'jump')}"
        f"<br><small>{esc(term.message)}</small><br>final state: {state}</div>"
    ]
    if traj.jumps:
        rows = "".join(
            f"<tr><td>{jp.j}</td><td>{jp.t:.6g}</td><td>{esc(jp.source)}</td><td>{esc(jp.target)}</td>"
            f"<td>{esc(jp.label or '')}</td></tr>"
            for jp in traj.jumps[:MAX_JUMP_ROWS]
        )
        more = len(traj.jumps) - MAX_JUMP_ROWS
        if more > 0:
            rows += f"<tr><td colspan='5'>... {_plural(more, 'more jump')}</td></tr>"
        parts.append(
            "<table><thead><tr><th>j</th><th>t</th><th>source</th><th>target</th><th>label</th>"
            f"</tr></thead><tbody>{rows}</tbody></table>"
        )
    png = _plot_png(traj) if plot else None
    if png is not None:
        parts.append(f"<img alt='states over time' src='data:image/png;base64,{png}'/>")
    return "\n".join(parts)
