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
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hybrid_automata.io import atomic_path
from hybrid_automata.plot import location_colors, new_figure, save_figure

from .analysis import RunAnalysis
from .kinematics import chain_geometry

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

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

FloatArray = NDArray[np.float64]

#: smallest value drawn on the logarithmic error axes
ERROR_FLOOR = 1e-16
#: number of robot snapshots in the planar view
N_SNAPSHOTS = 6
#: frames and frame rate of the animation
GIF_FRAMES = 80
GIF_FPS = 10
GIF_DPI = 100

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


# -- small helpers ---------------------------------------------------------------------------


@contextmanager
def _style() -> Iterator[None]:
    import matplotlib

    rc: Any = _RC
    with matplotlib.rc_context(rc):
        yield


def _tex(name: str, rate: bool = False) -> str:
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


def _state_label(result: RunAnalysis, state: str) -> str:
    kind = _TYPE_NAMES.get(result.case_study.types.get(state, ""), "")
    return f"state {state} ({kind})" if kind else f"state {state}"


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


def _posture_at(result: RunAnalysis, t: float) -> tuple[FloatArray, str]:
    seg = _segment_at(result, t)
    n = len(result.joints)
    tt = min(max(t, seg.t_start), seg.t_end)
    return np.asarray(seg.state_at(float(tt))[:n], dtype=float), str(seg.location)


def _time_span(result: RunAnalysis) -> tuple[float, float]:
    return float(result.t[0]), float(result.t[-1])


def _split_joints(result: RunAnalysis) -> tuple[list[int], list[int]]:
    """Indices of the base joints (the leading prismatic joints and the revolute joint that
    follows them) and of the arm joints (the rest)."""
    rev = list(result.case_study.chain.is_revolute)
    k = 0
    while k < len(rev) and not rev[k]:
        k += 1
    if k == 0 or k == len(rev):
        return [], list(range(len(rev)))
    return list(range(k + 1)), list(range(k + 1, len(rev)))


def _unit(result: RunAnalysis, i: int, rate: bool = False) -> str:
    base = "rad" if result.case_study.chain.is_revolute[i] else "m"
    return f"{base}/s" if rate else base


def _mark_switches(ax: Axes, result: RunAnalysis) -> None:
    for sw in result.switches:
        ax.axvline(float(sw["t"]), color="0.35", ls=(0, (4, 3)), lw=0.8, zorder=1)


def _state_band(ax: Axes, result: RunAnalysis, colors: dict[str, Any]) -> None:
    """The active location over time as a coloured band, named where it is wide enough."""
    t0, t1 = _time_span(result)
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


def _time_figure(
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
        ax.set_xlim(*_time_span(result))
        ax.set_xlabel("t (s)")
        _mark_switches(ax, result)
        axes.append(ax)
    return fig, axes


def _darker(color: Any, factor: float = 0.7) -> tuple[float, float, float]:
    """``color`` darkened towards black (for text in a state's colour)."""
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(color)
    return (r * factor, g * factor, b * factor)


def _title(result: RunAnalysis, what: str) -> str:
    locs = ", ".join(result.case_study.locations)
    return f"{result.scenario} (L = {{{locs}}}): {what}"


# -- the robot -------------------------------------------------------------------------------


@dataclass(frozen=True)
class RobotOutline:
    """World-frame outline of the robot at one posture (m): the base cart polygon (empty for a
    fixed base), the arm polyline (joint points and the end effector) and the end-effector
    pose ``[x_e, y_e, φ_e]``."""

    cart: FloatArray
    arm: FloatArray
    end_effector: FloatArray


def _arm_reach(result: RunAnalysis) -> float:
    g = chain_geometry(result.case_study.chain, result.q[0])
    _, arm = _split_joints(result)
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
    base, arm = _split_joints(result)
    if cart_size is None:
        reach = _arm_reach(result)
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


class _RobotArtist:
    """Matplotlib artists of one robot drawing, updatable (used for snapshots and frames)."""

    def __init__(self, ax: Axes, result: RunAnalysis, zorder: float = 3.0) -> None:
        from matplotlib.patches import Polygon

        self.result = result
        self.reach = _arm_reach(result)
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


def _plan_extent(result: RunAnalysis) -> tuple[tuple[float, float], tuple[float, float]]:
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


def _base_xy(result: RunAnalysis) -> FloatArray | None:
    base, _ = _split_joints(result)
    if not base:
        return None
    k = base[-1]
    return np.array([chain_geometry(result.case_study.chain, q).points[k] for q in result.q])


# -- the figures -----------------------------------------------------------------------------


def path_figure(result: RunAnalysis, colors: dict[str, Any], n_snapshots: int = N_SNAPSHOTS) -> Figure:
    """Fig. 4: the planar view of the run with robot snapshots."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    (x0, x1), (y0, y1) = _plan_extent(result)
    aspect = (y1 - y0) / (x1 - x0)
    width = 7.5
    fig = new_figure(width, min(10.0, max(4.0, 0.85 * width * aspect + 1.6)))
    ax = fig.add_subplot()
    t0, t1 = _time_span(result)
    times = np.linspace(t0, t1, n_snapshots)
    reach = _arm_reach(result)
    tags: list[tuple[FloatArray, list[str], set[str]]] = []  # label anchor, times, states there
    for k, t in enumerate(times):
        q, loc = _posture_at(result, float(t))
        art = _RobotArtist(ax, result, zorder=2.0 + 0.01 * k)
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
        ink = _darker(colors.get(next(iter(locs)), "0.1")) if len(locs) == 1 else "0.1"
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
    base_xy = _base_xy(result)
    if base_xy is not None:
        _colored_path(ax, result, base_xy, colors, lw=1.3, zorder=5, ls="--")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    step = (t1 - t0) / max(1, n_snapshots - 1)
    ax.set_title(_title(result, f"planar view, robot every {step:.3g} s"))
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
            label=_state_label(result, s) + ("" if s in visited else ", not visited"),
        )
        for s in result.case_study.locations
        if s in colors
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=2, frameon=False)
    return fig


def _switch_arrows(ax: Axes, result: RunAnalysis, values: dict[float, float], top: float) -> None:
    """Arrows from labels near the top of ``ax`` to the switching points ``(t, γ)``."""
    t0, t1 = _time_span(result)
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
    fig, (ax,) = _time_figure(result, 1, 9.0, 5.4, colors)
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
    fig.suptitle(_title(result, "performance indices $\\gamma_i$ and switches"))
    return fig


def error_figure(result: RunAnalysis, colors: dict[str, Any]) -> Figure:
    """Figs. 5/8 (right): end-effector position and orientation errors (log scale)."""
    fig, (ax_p, ax_o) = _time_figure(result, 2, 10.0, 4.2, colors)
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
    fig.suptitle(_title(result, "end-effector tracking errors (dashed: switches)"))
    return fig


def joints_figure(
    result: RunAnalysis, idx: list[int], colors: dict[str, Any], what: str, singular: bool = False
) -> Figure:
    """Figs. 6/7 (9/10): positions (left) and rates (right) of the joints ``idx``; with
    ``singular``, the initial state's singular line θ = 0 and its crossings."""
    fig, (ax_q, ax_v) = _time_figure(result, 2, 11.0, 5.0, colors)
    units = {_unit(result, i) for i in idx}
    for n, i in enumerate(idx):
        name = result.joints[i]
        ax_q.plot(result.t, result.q[:, i], color=f"C{n}", label=f"{_tex(name)} ({_unit(result, i)})")
        ax_v.plot(
            result.t,
            result.qdot[:, i],
            color=f"C{n}",
            label=f"{_tex(name, rate=True)} ({_unit(result, i, True)})",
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
    fig.suptitle(_title(result, what + " (dashed: switches)"))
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
    name = _tex(result.joints[i]).strip("$")
    ax.plot([], [], color="0.1", lw=0.9, alpha=0.6, label=f"${name} = 0$: singular in {init}")
    if not crossings:
        return
    ts = [t for t, _ in crossings]
    vs = [float(np.interp(t, result.t, result.q[:, i])) for t in ts]
    ax.plot(ts, vs, "o", ms=9, mfc="none", mec=f"C{n}", mew=1.8, zorder=5, label=f"${name}$ crosses it")
    # one "in <state>" label per group of close crossings in the same state
    t0, t1 = _time_span(result)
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
            color=_darker(state_colors(result).get(loc, "0.1")),
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
        )


# -- the animation -----------------------------------------------------------------------------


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

    (x0, x1), (y0, y1) = _plan_extent(result)
    aspect = (y1 - y0) / (x1 - x0)
    fig = new_figure(7.2, min(8.0, max(3.5, 0.8 * 7.2 * aspect + 0.8)))
    ax = fig.add_subplot()
    ax.plot(result.pose_d[:, 0], result.pose_d[:, 1], color="0.75", lw=4.0, solid_capstyle="round", zorder=1)
    base_xy = _base_xy(result)
    (trace,) = ax.plot([], [], color="0.1", lw=1.4, zorder=2)
    (btrace,) = ax.plot([], [], color="0.4", lw=1.0, ls="--", zorder=2)
    robot = _RobotArtist(ax, result, zorder=3.0)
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
    ax.set_title(_title(result, "animation"))
    fig.legend(
        handles=[
            Patch(color=colors[s], label=_state_label(result, s))
            for s in result.case_study.locations
            if s in colors
        ],
        loc="outside lower center",
        ncols=2,
        frameon=False,
    )
    t0, t1 = _time_span(result)
    times = np.linspace(t0, t1, frames)

    def draw(t: float) -> None:
        q, loc = _posture_at(result, t)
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


# -- entry point -------------------------------------------------------------------------------


def write_figures(result: RunAnalysis, out_dir: Path, *, gif: bool = True, dpi: int = 150) -> list[Path]:
    """Write the case-study figures of ``result`` into ``out_dir`` (created if missing).

    Files: ``<scenario>_path.png``, ``_gamma.png``, ``_error.png``, ``_base_joints.png``
    (when the robot has a mobile base), ``_arm_joints.png`` and, if ``gif``,
    ``_animation.gif``. Returns the paths written, in that order.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    colors = state_colors(result)
    base, arm = _split_joints(result)
    prefix = result.scenario
    written: list[Path] = []
    with _style():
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
                        result, base, colors, "base joints " + ", ".join(_tex(result.joints[i]) for i in base)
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
                    "arm joints " + ", ".join(_tex(result.joints[i]) for i in arm),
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
