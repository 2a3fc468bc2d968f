"""The performance-index and error figures of a run (the paper's Figs. 5/8): γ of every
location against t with γ_tol, γ_saf and the switches, and the end-effector position (m) and
orientation (rad) errors on a log scale."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .analysis import RunAnalysis
from .figure_helpers import figure_title, time_figure, time_span

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["ERROR_FLOOR", "error_figure", "gamma_figure"]

#: smallest value drawn on the logarithmic error axes
ERROR_FLOOR = 1e-16


def _switch_arrows(ax: Axes, result: RunAnalysis, values: dict[float, float], top: float) -> None:
    """Arrows from labels near the top of ``ax`` to the switching points ``(t, γ)``."""
    t0, t1 = time_span(result)
    span = (t1 - t0) or 1.0
    last_t = -math.inf
    level = 0
    for sw in result.switches:
        t = float(sw["t"])
        level = (level + 1) % 2 if t - last_t < 0.12 * span else 0
        last_t = t
        y_text = top * (0.93 - 0.12 * level)
        ax.annotate(
            f"{sw['label']}: {sw['source']}→{sw['target']}",
            xy=(t, values.get(t, 1.0)),
            xytext=(t, y_text),
            ha="center",
            va="center",
            fontsize=8.5,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.6", "lw": 0.6},
            arrowprops={"arrowstyle": "-|>", "color": "0.2", "lw": 0.9, "shrinkA": 2, "shrinkB": 2},
            zorder=6,
        )


def gamma_figure(result: RunAnalysis, colors: dict[str, Any]) -> Figure:
    """Figs. 5/8 (left): γ of every location, the thresholds and the switches."""
    cs = result.case_study
    cfg = cs.config
    fig, (ax,) = time_figure(result, 1, 9.0, 5.4, colors)
    type3 = [s for s in cs.locations if cs.is_constant(s)]
    others = [s for s in cs.locations if not cs.is_constant(s)]
    top = 0.0
    for s in cs.locations:
        g = result.gamma_of(s)
        const = cs.is_constant(s)
        ax.plot(
            result.t,
            g,
            color=colors.get(s),
            lw=3.2 if const else 1.6,
            alpha=0.7 if const else 1.0,
            label=f"$\\gamma$ of {s}" + (" (constant)" if const else ""),
            zorder=2,
        )
        top = max(top, float(np.max(g)))
    ax.axhline(cfg.gamma_tol, color="0.15", ls="--", lw=1.0, label=f"$\\gamma_{{tol}}$ = {cfg.gamma_tol:g}")
    values: dict[float, float] = {}
    if type3:
        ax.axhline(
            cfg.gamma_saf, color="0.15", ls=":", lw=1.2, label=f"$\\gamma_{{saf}}$ = {cfg.gamma_saf:g}"
        )
        top = max(top, cfg.gamma_saf)
        in3 = np.array([loc in type3 for loc in result.location])
        if in3.any() and others:
            total = np.sum([result.gamma_of(s) for s in others], axis=0)
            masked = np.where(in3, total, np.nan)
            ax.plot(
                result.t,
                masked,
                color=colors.get(type3[0]),
                lw=1.2,
                ls="-.",
                label="sum of the others' $\\gamma$ (in " + ", ".join(type3) + ")",
            )
            for sw in result.switches:
                if sw["source"] in type3:
                    t = float(sw["t"])
                    values[t] = float(np.interp(t, result.t, total))
    for sw in result.switches:
        t = float(sw["t"])
        if t not in values:
            src = sw["source"]
            values[t] = float(np.interp(t, result.t, result.gamma_of(src))) if src in cs.states else 1.0
    ymax = 1.45 * max(top, cfg.gamma_tol)
    ax.set_ylim(0.0, ymax)
    _switch_arrows(ax, result, values, ymax)
    ax.set_ylabel("performance index $\\gamma$ (–)")
    fig.legend(loc="outside lower center", ncols=4, frameon=False)
    fig.suptitle(figure_title(result, "performance indices $\\gamma_i$ and switches"))
    return fig


def error_figure(result: RunAnalysis, colors: dict[str, Any]) -> Figure:
    """Figs. 5/8 (right): end-effector position and orientation errors (log scale)."""
    fig, (ax_p, ax_o) = time_figure(result, 2, 10.0, 4.2, colors)
    pos = np.clip(result.position_error, ERROR_FLOOR, None)
    ori = np.clip(result.orientation_error, ERROR_FLOOR, None)
    ax_p.semilogy(result.t, pos, color="C0", lw=0.9)
    ax_o.semilogy(result.t, ori, color="C3", lw=0.9)
    ax_p.set_ylabel("position error $\\|p_d - p_e\\|$ (m)")
    ax_o.set_ylabel("orientation error $|\\varphi_d - \\varphi_e|$ (rad)")
    for ax, v in ((ax_p, pos), (ax_o, ori)):
        above = v[v > ERROR_FLOOR]
        low = 0.1 * float(np.percentile(above, 1)) if above.size else ERROR_FLOOR
        ax.set_ylim(max(ERROR_FLOOR / 3, low), max(10 * float(np.max(v)), 1e-14))
        ax.text(
            0.02,
            0.97,
            f"max {float(np.max(v)):.2e}",
            transform=ax.transAxes,
            ha="left",
            va="top",
            fontsize=9,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.7", "lw": 0.6},
        )
    fig.suptitle(figure_title(result, "end-effector tracking errors (dashed: switches)"))
    return fig
