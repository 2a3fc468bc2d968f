"""A plain, single-file ``scipy.integrate.solve_ivp`` implementation of the three-state case
study (specs/fig3_three_states.yaml), written the way one would without the framework.

No import from ``hybrid_automata`` or ``singularity_avoidance``: its own closed-form 2P4R
kinematics (a1 = 2.5 m, a2 = 2 m), its own task, its own quintic maneuvers, the guards as
terminal ``solve_ivp`` events, the same switching rule (leave q0/q1 at γ = 1, q3 when
γ0 + γ1 = 2.2; go to the largest γ, ties in the order q0, q1, q3) and the same resets
(keep-position quintics of 12 s for the joints that become primary; arm home in 6 s in q3).
It is the baseline of ``benchmarks/bench_case_study.py``.

Units: metres, radians, seconds.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

A1, A2 = 2.5, 2.0
INITIAL = (1.0, 1.0, 0.0, 1.64, -1.39, 0.79)  # x, y, phi, q1, q2, q3
SECONDARY = {"q0": (3, 4, 5), "q1": (1, 3, 5), "q3": (0, 1, 2)}
ORDER = ("q0", "q1", "q3")
GAMMA_TOL, GAMMA_SAF, K = 1.0, 2.2, 1.0
MANEUVER_T, RECOVERY_T, ACCEL_STEP = 12.0, 6.0, 1e-5
RTOL, ATOL, T_END = 1e-11, 1e-12, 25.0


def pose(q: list[float]) -> tuple[float, float, float]:
    """End-effector (x_e, y_e, φ_e) of the 2P4R."""
    x, y, phi, q1, q2, q3 = q
    t1, t2 = phi + q1, phi + q1 + q2
    return (x + A1 * math.cos(t1) + A2 * math.cos(t2), y + A1 * math.sin(t1) + A2 * math.sin(t2), t2 + q3)


def jacobian_columns(q: list[float]) -> list[tuple[float, float, float]]:
    """Columns (ω, ẋ_e, ẏ_e) of the end-effector Jacobian, one per joint."""
    _, _, phi, q1, q2, _ = q
    t1, t2 = phi + q1, phi + q1 + q2
    s1, c1, s2, c2 = A1 * math.sin(t1), A1 * math.cos(t1), A2 * math.sin(t2), A2 * math.cos(t2)
    rot = (1.0, -(s1 + s2), c1 + c2)
    return [(0.0, 1.0, 0.0), (0.0, 0.0, 1.0), rot, rot, (1.0, -s2, c2), (1.0, 0.0, 0.0)]


def det3(a: tuple[float, ...], b: tuple[float, ...], c: tuple[float, ...]) -> float:
    return (
        a[0] * (b[1] * c[2] - b[2] * c[1])
        - b[0] * (a[1] * c[2] - a[2] * c[1])
        + c[0] * (a[1] * b[2] - a[2] * b[1])
    )


DET_SV = {
    "q0": A1 * A2 * math.sin(0.78),
    "q1": A1 * math.sin(0.5) + A2 * math.sin(0.5),
    "q3": 1.0,
}


def gamma(state: str, q: list[float]) -> float:
    cols = jacobian_columns(q)
    i, j, k = SECONDARY[state]
    return abs(det3(cols[i], cols[j], cols[k])) / DET_SV[state]


def task(t: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Desired pose and rate: x +2 m over [0, 10], y +1.5 m over [12.5, 22.5], φ to 0.52 over [0, 25]."""
    x0, y0, phi0 = pose(list(INITIAL))
    out_p, out_v = [x0, y0, phi0], [0.0, 0.0, 0.0]
    for k, d, t0, t1 in ((0, 2.0, 0.0, 10.0), (1, 1.5, 12.5, 22.5), (2, 0.52 - phi0, 0.0, 25.0)):
        s = (t - t0) / (t1 - t0)
        if s >= 1.0:
            out_p[k] += d
        elif s > 0.0:
            out_p[k] += d * s**3 * (10 - 15 * s + 6 * s * s)
            out_v[k] += d * 30 * s * s * (1 - s) ** 2 / (t1 - t0)
    return (out_p[0], out_p[1], out_p[2]), (out_v[0], out_v[1], out_v[2])


def quintic_rate(t: float, plan: tuple[float, ...]) -> float:
    t0, p0, v0, a0, pf, T = plan
    tau = t - t0
    if tau >= T:
        return 0.0
    tau = max(tau, 0.0)
    d = pf - p0
    c3 = (20 * d - (12 * v0 + 3 * a0 * T) * T) / (2 * T**3)
    c4 = (-30 * d + (16 * v0 + 3 * a0 * T) * T) / (2 * T**4)
    c5 = (12 * d - (6 * v0 + a0 * T) * T) / (2 * T**5)
    return v0 + tau * (a0 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))


def rates(state: str, t: float, q: list[float], plans: list[tuple[float, ...]]) -> list[float]:
    """Joint rates: primaries from their quintics, secondaries from J_s q̇_s = ξ̇* − J_p q̇_p."""
    sec = SECONDARY[state]
    cols = jacobian_columns(q)
    (xd, yd, phid), (vx, vy, vphi) = task(t)
    x_e, y_e, phi_e = pose(q)
    r = [vphi + K * (phid - phi_e), vx + K * (xd - x_e), vy + K * (yd - y_e)]
    out = [0.0] * 6
    for j in range(6):
        if j not in sec:
            out[j] = w = quintic_rate(t, plans[j])
            r = [r[0] - cols[j][0] * w, r[1] - cols[j][1] * w, r[2] - cols[j][2] * w]
    a, b, c = (cols[i] for i in sec)
    d = det3(a, b, c)
    rr = (r[0], r[1], r[2])
    out[sec[0]], out[sec[1]], out[sec[2]] = det3(rr, b, c) / d, det3(a, rr, c) / d, det3(a, b, rr) / d
    return out


def leave(state: str):  # -> a solve_ivp event function
    def event(t: float, q: np.ndarray) -> float:
        ql = q.tolist()
        if state == "q3":
            return gamma("q0", ql) + gamma("q1", ql) - GAMMA_SAF
        return gamma(state, ql) - GAMMA_TOL

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = 1.0 if state == "q3" else -1.0  # type: ignore[attr-defined]
    return event


def simulate(max_step: float = math.inf) -> tuple[list[tuple[str, str, float]], float, int]:
    """Run the 25 s task with solver steps at most ``max_step`` (s); return the switches
    (source, target, t), the largest position tracking error at the solver's points (m) and
    the number of RHS evaluations."""
    plans = [(0.0, p, 0.0, 0.0, p, 1.0) for p in INITIAL]
    state, t, q = "q0", 0.0, np.array(INITIAL)
    switches: list[tuple[str, str, float]] = []
    err, nfev = 0.0, 0
    while t < T_END:
        fun = lambda tt, yy, s=state, p=list(plans): np.array(rates(s, tt, yy.tolist(), p))  # noqa: E731
        sol = solve_ivp(
            fun, (t, T_END), q, method="DOP853", rtol=RTOL, atol=ATOL, max_step=max_step, events=leave(state)
        )
        nfev += sol.nfev
        for tt, yy in zip(sol.t, sol.y.T, strict=True):
            (xd, yd, _), _ = task(float(tt))
            x_e, y_e, _ = pose(yy.tolist())
            err = max(err, math.hypot(xd - x_e, yd - y_e))
        if sol.status != 1:
            break
        t, q = float(sol.t_events[0][0]), sol.y_events[0][0]
        ql = q.tolist()
        others = [s for s in ORDER if s != state]
        target = max(others, key=lambda s: (gamma(s, ql), -ORDER.index(s)))
        v = rates(state, t, ql, plans)
        ahead = rates(state, t + ACCEL_STEP, [p + ACCEL_STEP * w for p, w in zip(ql, v, strict=True)], plans)
        behind = rates(state, t - ACCEL_STEP, [p - ACCEL_STEP * w for p, w in zip(ql, v, strict=True)], plans)
        acc = [(a - b) / (2 * ACCEL_STEP) for a, b in zip(ahead, behind, strict=True)]
        for j in range(6):
            if j in SECONDARY[target]:
                continue
            if target == "q3" and j >= 3:  # recovery: the arm goes home
                plans[j] = (t, ql[j], v[j], acc[j], INITIAL[j], RECOVERY_T)
            elif j in SECONDARY[state]:  # newly primary: pf = α p, α = 1/γ_source (arm only)
                pf = ql[j] / gamma(state, ql) if j >= 3 else ql[j]
                plans[j] = (t, ql[j], v[j], acc[j], pf, MANEUVER_T)
        switches.append((state, target, t))
        state = target
    return switches, err, nfev


if __name__ == "__main__":
    sw, e, n = simulate()
    print(sw, f"max position error {e:.2e} m, {n} RHS evaluations")
