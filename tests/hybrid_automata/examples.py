"""Standard hybrid automata built in Python, parameterised for tests and property tests.

Each builder returns a validated :class:`~hybrid_automata.model.HybridAutomaton`, plus (where
there is one) a closed form of its event times.
"""

from __future__ import annotations

import math

from hybrid_automata.expressions import parse_condition, parse_expression
from hybrid_automata.model import Edge, HybridAutomaton, Location, edge_from_text, location_from_text

__all__ = [
    "blocking",
    "bouncing_ball",
    "bouncing_ball_impacts",
    "sin5x",
    "thermostat",
    "thermostat_switch_times",
    "water_tanks",
    "water_tanks_switch_times",
]


def bouncing_ball(g: float = 9.81, h0: float = 1.0, v0: float = 0.0, e: float = 0.8) -> HybridAutomaton:
    """x' = v, v' = -g; guard x <= 0 and v < 0; reset v := -e*v; invariant x >= 0."""
    return HybridAutomaton(
        name="bouncing_ball",
        variables=("x", "v"),
        locations=(location_from_text("fall", {"x": "v", "v": "-g"}, "x >= 0"),),
        edges=(edge_from_text("fall", "fall", "bounce", "x <= 0 and v < 0", {"v": "-e*v"}),),
        initial_location="fall",
        initial_state={"x": h0, "v": v0},
        labels=("bounce",),
        parameters={"g": g, "e": e},
    )


def bouncing_ball_impacts(n: int, g: float = 9.81, h0: float = 1.0, e: float = 0.8) -> list[float]:
    """First ``n`` impact times for a ball dropped at rest: t_k = t1 (1 + 2e(1 - e^(k-1))/(1 - e))."""
    t1 = math.sqrt(2 * h0 / g)
    return [t1 * (1 + 2 * e * (1 - e ** (k - 1)) / (1 - e)) for k in range(1, n + 1)]


def water_tanks(
    w: float = 0.75, v1: float = 0.5, v2: float = 0.5, x1: float = 1.0, x2: float = 1.0
) -> HybridAutomaton:
    """Two tanks drained at v1, v2; inflow w goes to one tank, switched when the other empties.

    Location ``q1`` fills tank 1 (x1' = w - v1, x2' = -v2), invariant x2 >= 0; ``q2`` the
    converse. Requires w < v1 + v2 (Zeno).
    """
    return HybridAutomaton(
        name="water_tanks",
        variables=("x1", "x2"),
        locations=(
            location_from_text("q1", {"x1": "w - v1", "x2": "-v2"}, "x2 >= 0"),
            location_from_text("q2", {"x1": "-v1", "x2": "w - v2"}, "x1 >= 0"),
        ),
        edges=(
            edge_from_text("q1", "q2", "to2", "x2 <= 0"),
            edge_from_text("q2", "q1", "to1", "x1 <= 0"),
        ),
        initial_location="q1",
        initial_state={"x1": x1, "x2": x2},
        labels=("to1", "to2"),
        parameters={"w": w, "v1": v1, "v2": v2},
    )


def water_tanks_switch_times(
    n: int, w: float = 0.75, v1: float = 0.5, v2: float = 0.5, x1: float = 1.0, x2: float = 1.0
) -> list[float]:
    """Exact switch times of :func:`water_tanks` (piecewise linear, computed in closed form)."""
    t, a, b, loc, out = 0.0, x1, x2, 1, []
    for _ in range(n):
        if loc == 1:
            dt = b / v2
            a, b = a + (w - v1) * dt, 0.0
        else:
            dt = a / v1
            a, b = 0.0, b + (w - v2) * dt
        t += dt
        out.append(t)
        loc = 3 - loc
    return out


def thermostat(
    low: float = 18.0, high: float = 22.0, x0: float = 20.0, a: float = 0.1, heat: float = 5.0
) -> HybridAutomaton:
    """on: x' = heat - a x (invariant x <= high), off when x >= high; off: x' = -a x, on when x <= low."""
    return HybridAutomaton(
        name="thermostat",
        variables=("x",),
        locations=(
            location_from_text("on", {"x": "heat - a*x"}, "x <= high"),
            location_from_text("off", {"x": "-a*x"}, "x >= low"),
        ),
        edges=(
            edge_from_text("on", "off", "turn_off", "x >= high"),
            edge_from_text("off", "on", "turn_on", "x <= low"),
        ),
        initial_location="on",
        initial_state={"x": x0},
        labels=("turn_off", "turn_on"),
        parameters={"low": low, "high": high, "a": a, "heat": heat},
    )


def thermostat_switch_times(
    n: int, low: float = 18.0, high: float = 22.0, x0: float = 20.0, a: float = 0.1, heat: float = 5.0
) -> list[float]:
    """Logarithmic closed form: on x(t) = xe + (x - xe) e^{-a t}, xe = heat/a; off xe = 0."""
    xe = heat / a
    t, out = math.log((xe - x0) / (xe - high)) / a, []
    out.append(t)
    on_time = math.log((xe - low) / (xe - high)) / a
    off_time = math.log(high / low) / a
    for k in range(1, n):
        t += off_time if k % 2 == 1 else on_time
        out.append(t)
    return out


def sin5x(x0: float = 0.0, freq: float = 5.0) -> HybridAutomaton:
    """x' = 1; ``pos`` while sin(freq x) >= 0, ``neg`` while <= 0; crossings at k pi / freq.

    Each location's invariant is the complement's guard: the run switches at every zero of
    sin(freq x) after t0.
    """
    return HybridAutomaton(
        name="sin5x",
        variables=("x",),
        locations=(
            location_from_text("pos", {"x": "1"}, "sin(k*x) >= 0"),
            location_from_text("neg", {"x": "1"}, "sin(k*x) <= 0"),
        ),
        edges=(
            edge_from_text("pos", "neg", None, "sin(k*x) < 0"),
            edge_from_text("neg", "pos", None, "sin(k*x) > 0"),
        ),
        initial_location="pos" if math.sin(freq * x0) >= 0 else "neg",
        initial_state={"x": x0},
        parameters={"k": freq},
    )


def blocking(x0: float = 0.0, rate: float = 1.0, limit: float = 1.5) -> HybridAutomaton:
    """x' = rate with invariant x <= limit and an edge that is never enabled: blocks at
    t = (limit - x0)/rate."""
    return HybridAutomaton(
        name="blocking",
        variables=("x",),
        locations=(
            location_from_text("a", {"x": "r"}, "x <= limit"),
            location_from_text("b", {"x": "0"}),
        ),
        edges=(edge_from_text("a", "b", None, "x <= -1"),),
        initial_location="a",
        initial_state={"x": x0},
        parameters={"r": rate, "limit": limit},
    )


# Re-exported for tests that build automata by hand.
__all__ += ["Edge", "Location", "parse_condition", "parse_expression"]
