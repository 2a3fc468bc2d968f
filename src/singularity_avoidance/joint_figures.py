"""The joint figures of a run (the paper's Figs. 6/7 and 9/10): positions and rates of a group
of joints against t, optionally with the initial state's singular line θ = 0 and its
crossings. Units: s, m, rad, m/s, rad/s."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .analysis import RunAnalysis
from .figure_helpers import darker, figure_title, joint_tex, joint_unit, state_colors, time_figure, time_span

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["joints_figure"]


def joints_figure(
    result: RunAnalysis, idx: list[int], colors: dict[str, Any], what: str, singular: bool = False
) -> Figure:
    """Figs. 6/7 (9/10): positions (left) and rates (right) of the joints ``idx``; with
    ``singular``, the initial state's singular line θ = 0 and its crossings."""
    fig, (ax_q, ax_v) = time_figure(result, 2, 11.0, 5.0, colors)
    units = {joint_unit(result, i) for i in idx}
    for n, i in enumerate(idx):
        name = result.joints[i]
        ax_q.plot(
            result.t, result.q[:, i], color=f"C{n}", label=f"{joint_tex(name)} ({joint_unit(result, i)})"
        )
        ax_v.plot(
            result.t,
            result.qdot[:, i],
            color=f"C{n}",
            label=f"{joint_tex(name, rate=True)} ({joint_unit(result, i, True)})",
        )
    ulab = " / ".join(sorted(units))
    vlab = " / ".join(sorted(f"{u}/s" for u in units))
    ax_q.set_ylabel(f"joint position ({ulab})")
    ax_v.set_ylabel(f"joint velocity ({vlab})")
    if singular:
        _mark_singularity(ax_q, result, idx)
    for ax in (ax_q, ax_v):
        handles, _ = ax.get_legend_handles_labels()
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncols=min(3, len(handles)), frameon=False)
    fig.suptitle(figure_title(result, what + " (dashed: switches)"))
    return fig


def _singular_joint(result: RunAnalysis, idx: list[int], crossings: list[tuple[float, str]]) -> int | None:
    """The revolute joint closest to 0 (mod π) at the initial state's singularity crossings."""
    rev = [i for i in idx if result.case_study.chain.is_revolute[i]]
    if not rev:
        return None
    if not crossings:
        return next((i for i in rev if result.joints[i] == "q2"), None)
    score = {
        i: sum(abs(math.sin(float(np.interp(t, result.t, result.q[:, i])))) for t, _ in crossings)
        for i in rev
    }
    return min(score, key=lambda i: score[i])


def _mark_singularity(ax: Axes, result: RunAnalysis, idx: list[int]) -> None:
    crossings = result.crossings_of_initial_singularity()
    i = _singular_joint(result, idx, crossings)
    if i is None:
        return
    n = idx.index(i)
    init = result.case_study.initial_location
    lo, hi = float(np.min(result.q[:, i])), float(np.max(result.q[:, i]))
    for k in range(math.ceil(lo / math.pi - 0.05), math.floor(hi / math.pi + 0.05) + 1):
        ax.axhline(k * math.pi, color="0.1", lw=0.9, ls="-", alpha=0.6, zorder=1)
    name = joint_tex(result.joints[i]).strip("$")
    ax.plot([], [], color="0.1", lw=0.9, alpha=0.6, label=f"${name} = 0$: singular in {init}")
    if not crossings:
        return
    ts = [t for t, _ in crossings]
    vs = [float(np.interp(t, result.t, result.q[:, i])) for t in ts]
    ax.plot(ts, vs, "o", ms=9, mfc="none", mec=f"C{n}", mew=1.8, zorder=5, label=f"${name}$ crosses it")
    # one "in <state>" label per group of close crossings in the same state
    t0, t1 = time_span(result)
    groups: list[tuple[str, list[float], list[float]]] = []
    for t, v, (_, loc) in zip(ts, vs, crossings, strict=True):
        if groups and groups[-1][0] == loc and t - groups[-1][1][-1] < 0.1 * ((t1 - t0) or 1.0):
            groups[-1][1].append(t)
            groups[-1][2].append(v)
        else:
            groups.append((loc, [t], [v]))
    for loc, gts, gvs in groups:
        ax.annotate(
            f"in {loc}",
            xy=(float(np.mean(gts)), min(gvs)),
            xytext=(0, -10),
            textcoords="offset points",
            ha="center",
            va="top",
            fontsize=8.5,
            zorder=6,
            color=darker(state_colors(result).get(loc, "0.1")),
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
        )
