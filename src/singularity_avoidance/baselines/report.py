"""Output of ``hybrid compare``: the table (Markdown and JSON) and the comparison figure.

The figure has four panels against time: end-effector position and orientation errors
(log), the peak joint rate ``max_i |q̇_i|`` (log) and ``|det|`` of the initial kinematic
state's secondary set (its zero is that state's singularity, e.g. θ2 = 0 for the 2P4R's q0).
A run that ends before ``t_end`` is marked with a cross at its last point.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hybrid_automata.io import atomic_write_text, json_safe
from hybrid_automata.plot import new_figure, save_figure

from .compare import BASELINES, Comparison
from .metrics import RunSeries

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["comparison_figure", "markdown_table", "write_json", "write_report"]

#: smallest value drawn on the logarithmic axes
FLOOR = 1e-16
_COLORS = {"hybrid": "tab:blue", "fixed state": "tab:red", "DLS": "tab:orange", "pseudoinverse": "tab:green"}
_STYLES = ("-", "--", ":", "-.")


def _fmt(value: Any, spec: str = ".2e") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return format(value, spec)


def _termination(row: dict[str, Any]) -> str:
    term = row["termination"]
    return "t_end" if term["cause"] == "t_end" else f"**{term['cause']}** at {term['t']:.3f} s"


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """The comparison as a Markdown table (one row per method and scenario)."""
    head = (
        "| method | scenario | end | max position error (m) | max orientation error (rad) "
        "| peak joint rate | min active \\|det\\| | min manipulability | switches "
        "| initial primaries at rest until (s) | prismatic travel (m) | wall time (s) |"
    )
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        lines.append(
            f"| {r['method']} | {', '.join(r['scenarios'])} | {_termination(r)} "
            f"| {_fmt(r['max_position_error_m'])} | {_fmt(r['max_orientation_error_rad'])} "
            f"| {_fmt(r['peak_joint_rate'], '.3g')} ({r['peak_joint']}) | {_fmt(r['min_det_active'], '.3g')} "
            f"| {_fmt(r['min_manipulability'], '.3g')} | {r['switches']} "
            f"| {_fmt(r['initial_primaries_at_rest_until_s'], '.3f')} "
            f"| {_fmt(r['prismatic_travel_m'], '.3f')} | {_fmt(r['wall_time_s'], '.2f')} |"
        )
    return "\n".join(lines) + "\n"


def write_json(path: Path, comparison: Comparison) -> None:
    """``{"rows": [...], "dls": {...}}`` as JSON (non-finite numbers as null)."""
    data = {"rows": comparison.rows, "dls": comparison.dls}
    atomic_write_text(path, json.dumps(json_safe(data), indent=2, allow_nan=False, default=str) + "\n")


def _positive(values: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(values), np.maximum(values, FLOOR), np.nan)


def _label(series: RunSeries, scenarios_with_hybrid: int) -> str:
    if series.method == "hybrid" and scenarios_with_hybrid > 1:
        return f"hybrid ({series.scenario})"
    return series.method


def comparison_figure(comparison: Comparison) -> Figure:
    """The four-panel comparison figure (see the module docstring)."""
    fig = new_figure(11.0, 7.5)
    axes = fig.subplots(2, 2, sharex=True)
    n_hybrid = sum(1 for s in comparison.series if s.method == "hybrid")
    panels = [
        (axes[0, 0], "position error (m)", lambda s: _positive(s.position_error), True),
        (axes[0, 1], "orientation error (rad)", lambda s: _positive(s.orientation_error), True),
        (axes[1, 0], "peak joint rate max |q̇ᵢ| (m/s, rad/s)", lambda s: _positive(s.peak_rate), True),
        (axes[1, 1], "|det| of the initial state's secondary set", lambda s: s.det_initial, False),
    ]
    hybrid_index = 0
    for series in comparison.series:
        color = _COLORS.get(series.method.split(" (")[0], "black")
        if series.method == "hybrid":
            style = _STYLES[hybrid_index % len(_STYLES)]
            hybrid_index += 1
        else:
            style = "-"
        ended_early = not series.metrics["reaches_t_end"]
        for ax, _, values, _log in panels:
            v = values(series)
            ax.plot(series.t, v, style, color=color, label=_label(series, n_hybrid), linewidth=1.3)
            if ended_early and len(v) and np.isfinite(v[-1]):
                ax.plot(series.t[-1], v[-1], "x", color=color, markersize=9, markeredgewidth=2)
    for ax, title, _, log in panels:
        ax.set_ylabel(title)
        if log:
            ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(loc="best", fontsize=8)
    methods = ", ".join(("hybrid", *BASELINES))
    fig.suptitle(f"Same task, same initial posture: {methods} (× = run ended before t_end)")
    return fig


def write_report(out: Path, comparison: Comparison) -> list[Path]:
    """Write ``comparison.md``, ``comparison.json`` and ``comparison.png`` into ``out``."""
    md, js, png = out / "comparison.md", out / "comparison.json", out / "comparison.png"
    text = markdown_table(comparison.rows)
    if comparison.dls:
        text += (
            "\nDLS damping: "
            + "; ".join(
                f"{scenario}: {d['formula']}, λ_max = {d['lambda_max']:g}, ε = {d['epsilon']:.6g}"
                for scenario, d in comparison.dls.items()
            )
            + "\n"
        )
    atomic_write_text(md, text)
    write_json(js, comparison)
    save_figure(comparison_figure(comparison), png)
    return [md, js, png]
