"""The four public SpaceEx models of ../shared/spaceex: import, simulate from the cfg's initial
point (centre of its box) and compare every event time with a closed form (1e-8).

Skipped when ../shared (beside the repository root) is absent; ``HYBRID_SHARED_DIR`` may
point elsewhere. The runs use the imported strategy ``simulation.transitions: forced``: a
may-transition fires when the source invariant is about to be violated.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from hybrid_automata.network import ProductAutomaton, simulate_network
from hybrid_automata.trajectory import Trajectory

from .helpers import import_spec

ROOT = Path(__file__).resolve().parents[3]
SHARED = Path(os.environ.get("HYBRID_SHARED_DIR", ROOT.parent / "shared")) / "spaceex"
pytestmark = pytest.mark.skipif(not SHARED.is_dir(), reason=f"{SHARED} is absent")

TOL = 1e-8


def run(tmp_path: Path, folder: str, stem: str) -> Trajectory:
    spec, _ = import_spec(SHARED / folder / f"{stem}.xml", SHARED / folder / f"{stem}.cfg", tmp_path)
    assert spec.network is not None
    return simulate_network(ProductAutomaton(spec.network), spec.options)


def smallest_positive_root(a: float, b: float, c: float, eps: float = 1e-12) -> float:
    """Smallest root s > eps of a s^2 + b s + c (inf when none)."""
    if abs(a) < 1e-300:
        roots = [-c / b] if b else []
    else:
        disc = b * b - 4 * a * c
        if disc < 0:
            return math.inf
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        roots = [q / a, c / q] if q else [0.0]
    return min((r for r in roots if r > eps), default=math.inf)


def test_bouncing_ball_impacts(tmp_path: Path) -> None:
    traj = run(tmp_path, "bball", "bball")
    g, c, x0 = 1.0, 0.75, 10.1  # x0: centre of 10 <= x <= 10.2
    t, speed = math.sqrt(2 * x0 / g), math.sqrt(2 * g * x0)
    assert len(traj.jumps) >= 20
    for k, jump in enumerate(traj.jumps[:20]):
        assert jump.t == pytest.approx(t, abs=TOL), k
        assert jump.state_after["v"] == pytest.approx(c * speed, abs=1e-7)
        speed *= c
        t += 2 * speed / g
    assert traj.termination.cause == "zeno"
    zeno_time = math.sqrt(2 * x0 / g) + 2 * c * math.sqrt(2 * g * x0) / (g * (1 - c))
    assert traj.termination.t == pytest.approx(zeno_time, abs=1e-3)


def test_heater_switching_times(tmp_path: Path) -> None:
    traj = run(tmp_path, "heaterLygeros", "heaterLygeros")
    # off: x' = -0.1 x until the invariant x >= 18 ends (the guard x <= 18.1 holds from 18.1 on);
    # on: x' = -0.1 (x - 37) until x = 29.
    off = lambda x: 10 * math.log(x / 18)  # noqa: E731
    on = lambda x: 10 * math.log((37 - x) / (37 - 29))  # noqa: E731
    expected, t, x, heating = [], 0.0, 18.2, False
    while True:
        t += on(x) if heating else off(x)
        if t > 25:
            break
        expected.append(t)
        x, heating = (29.0, False) if heating else (18.0, True)
    assert len(expected) == 4
    assert [j.t for j in traj.jumps] == pytest.approx(expected, abs=TOL)
    assert [j.target for j in traj.jumps] == ["on", "off", "on", "off"]
    assert traj.final_state["t_clock"] == pytest.approx(25.0)


def test_filtered_oscillator_switching(tmp_path: Path) -> None:
    traj = run(tmp_path, "filtered_oscillator", "filtered_oscillator")
    k = 0.5 / 0.7  # c / x0 of the oscillator: the switching line y = -k x
    x0, y0 = 0.25, 0.0  # centre of the initial box; starts in pp (x >= 0, y >= -k x)
    # pp: x = 0.7 + (x0 - 0.7) u^2, y = -0.7 + (y0 + 0.7) u with u = exp(-t); y + k x = 0 is a
    # quadratic in u; the first crossing is its largest root below 1.
    a, b, cc = k * (x0 - 0.7), y0 + 0.7, -0.7 + 0.7 * k
    disc = math.sqrt(b * b - 4 * a * cc)
    u = max(r for r in ((-b + disc) / (2 * a), (-b - disc) / (2 * a)) if 0 < r < 1)
    t1 = -math.log(u)
    x1 = 0.7 + (x0 - 0.7) * u * u
    # pn: x = -0.7 + (x1 + 0.7) exp(-2 s) reaches x = 0 (invariant x >= 0 ends)
    t2 = t1 + 0.5 * math.log((x1 + 0.7) / 0.7)
    assert [(j.source, j.target) for j in traj.jumps] == [("pp", "pn"), ("pn", "nn")]
    assert [j.t for j in traj.jumps] == pytest.approx([t1, t2], abs=TOL)
    assert traj.termination.cause == "t_end"


def test_gearbox_meshing(tmp_path: Path) -> None:
    traj = run(tmp_path, "gearbox", "GRBX01-MES01")
    zeta, ms, mg2, jg2, rs, fs, tf, deltap = 0.9, 3.2, 18.1, 0.7, 0.08, 70.0, 1.0, -0.003
    k, sa, ca = 0.726542528005361, 0.587785252292473, 0.809016994374947
    ax, ay = fs / ms, -rs * tf / jg2
    den = ms * ca * ca + mg2 * sa * sa
    px, py, vx, vy, t = -0.0167, 0.003, 0.0, 0.0, 0.0  # centre of the initial box
    expected: list[tuple[float, str]] = []
    while True:
        # move_free: p(s) = p + v s + a s^2 / 2; events: py + k px = 0 (upper wall), py - k px = 0
        # (lower wall), px = deltap (meshing)
        s_up = smallest_positive_root((ay + k * ax) / 2, vy + k * vx, py + k * px)
        s_lo = smallest_positive_root((ay - k * ax) / 2, vy - k * vx, py - k * px)
        s_mesh = smallest_positive_root(ax / 2, vx, px - deltap)
        s = min(s_up, s_lo, s_mesh)
        t += s
        px, py = px + vx * s + ax * s * s / 2, py + vy * s + ay * s * s / 2
        vx, vy = vx + ax * s, vy + ay * s
        if s == s_mesh:
            expected.append((t, "transition31" if vx >= 0 and vy >= 0 else "transition3x"))
            break
        if s == s_up:  # transition1
            vx, vy = (
                (vx * (ms * ca * ca - mg2 * zeta * sa * sa) + vy * (-(zeta + 1) * mg2 * sa * ca)) / den,
                (vx * (-(zeta + 1) * ms * sa * ca) + vy * (mg2 * sa * sa - ms * zeta * ca * ca)) / den,
            )
            expected.append((t, "transition1"))
        else:  # transition2
            vx, vy = (
                (vx * (ms * ca * ca - mg2 * zeta * sa * sa) + vy * ((zeta + 1) * mg2 * sa * ca)) / den,
                (vx * ((zeta + 1) * ms * sa * ca) + vy * (mg2 * sa * sa - ms * zeta * ca * ca)) / den,
            )
            expected.append((t, "transition2"))
    assert len(expected) == 4
    assert [j.t for j in traj.jumps] == pytest.approx([e[0] for e in expected], abs=TOL)
    assert [j.label for j in traj.jumps] == [f"Stateflow_2_{e[1]}" for e in expected]
    # the meshed location is urgent with no way out: no time may pass, the run stops there
    assert traj.termination.cause == "blocked" and traj.termination.location == "meshed"
    assert traj.termination.t == pytest.approx(expected[-1][0], abs=TOL)
