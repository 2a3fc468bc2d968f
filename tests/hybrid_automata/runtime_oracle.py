"""The oracle of the compiled-runtime tests: every expression on its own, by sympy
substitution (no lambdify, no cse), and the rich automaton they compile."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
import sympy

from hybrid_automata.expressions import Atom, Expression, condition_atoms, parse_condition, parse_expression
from hybrid_automata.model import (
    CallableAlgebraic,
    CallableFlow,
    Edge,
    HybridAutomaton,
    ImplicitAlgebraic,
    Input,
    Location,
    Signal,
)
from hybrid_automata.runtime import CompiledAutomaton


def _ev(expr: Expression, values: dict[str, float]) -> float:
    """``expr`` at ``values`` by exact substitution and evalf (no lambdify, no cse)."""
    repl = {s: sympy.Float(values[str(s)], 30) for s in expr.sym.free_symbols}
    return float(sympy.re(expr.sym.xreplace(repl).evalf(30)))


def oracle_names(m: HybridAutomaton, loc: Location, t: float, y: np.ndarray) -> dict[str, float]:
    """Every name's value at ``(t, y)`` in ``loc``, computed one expression at a time."""
    vals: dict[str, float] = {"t": t, **m.parameters, **dict(zip(m.variables, map(float, y), strict=True))}
    for w in m.inputs:
        vals[w.name] = _ev(w.value, vals) if isinstance(w.value, Expression) else float(w.value(t))
    for s in m.signals:
        vals[s.name] = float(s.fn(t, y, loc.name))
    if isinstance(loc.algebraic, CallableAlgebraic):
        vals.update(zip(loc.algebraic.names, map(float, loc.algebraic.fn(t, y)), strict=True))
    else:
        for z, e in loc.algebraic.items():
            vals[z] = _ev(e, vals)
    return vals


def oracle_flow(m: HybridAutomaton, loc: Location, vals: dict[str, float]) -> np.ndarray:
    assert not isinstance(loc.flow, CallableFlow)
    return np.array([_ev(loc.flow[v], vals) for v in m.variables])


def all_atoms(m: HybridAutomaton, loc: Location) -> list[Atom]:
    out = [a for _, e in m.outgoing(loc.name) for a in condition_atoms(e.guard)]
    return out + condition_atoms(loc.invariant)


def check_location(
    ca: CompiledAutomaton, name: str, t: float, y: np.ndarray, extra: dict[str, float] | None = None
) -> None:
    """Compiled flow and atoms of ``name`` at ``(t, y)`` equal the oracle's."""
    m = ca.automaton
    loc = m.location(name)
    vals = oracle_names(m, loc, t, y) | (extra or {})
    cl = ca.locations[name]
    if not isinstance(loc.flow, CallableFlow):
        np.testing.assert_allclose(cl.flow(t, y), oracle_flow(m, loc, vals), rtol=1e-12, atol=1e-12)
    values = cl.atom_values(t, y)
    assert values.shape == (len(cl.atoms),)
    for atom in all_atoms(m, loc):
        expected = _ev(atom.s, vals)
        assert values[cl.atom_slot(atom)] == pytest.approx(expected, rel=1e-12, abs=1e-12), atom.text
        assert cl.atom_value(atom, t, y) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def counting(fn: Callable[..., float], counter: list[int]) -> Callable[..., float]:
    def wrapped(*args: object) -> float:
        counter[0] += 1
        return fn(*args)

    return wrapped


def rich_automaton(signal_calls: list[int], alg_calls: list[int] | None = None) -> HybridAutomaton:
    """Explicit algebraic variables (chained), an expression input, a callable input, a
    signal, implicit variables, a constant atom and duplicated atoms."""
    P = parse_expression
    C = parse_condition
    imp = ImplicitAlgebraic(("q",), (P("q**3 + q - x"),), (0.0,))
    a = Location(
        "a",
        {"x": P("z2 - z1 + w*u"), "v": P("sin(z1)*t - k*v + s + q")},
        invariant=C("x <= high and s <= 10"),
        algebraic={"z1": P("x + 1"), "z2": P("z1*v + exp(-z1)")},
        implicit=imp,
    )
    b = Location("b", {"x": P("-x"), "v": P("1")}, invariant=C("v >= -5"))
    return HybridAutomaton(
        name="rich",
        variables=("x", "v"),
        locations=(a, b),
        edges=(
            Edge("a", "b", guard=C("x >= 2 and z2 >= 0")),
            Edge("a", "a", guard=C("x >= high and 2 > 1"), reset={"v": P("-v + z1")}, priority=1),
            Edge("a", "b", guard=C("s >= 3 or q > 1"), priority=2),
            Edge("b", "a", guard=C("v >= 4")),
        ),
        initial_location="a",
        initial_state={"x": 0.5, "v": 0.2},
        inputs=(Input("w", P("2*sin(t)")), Input("u", lambda t: t**2)),
        parameters={"k": 0.3, "high": 2.0},
        signals=(Signal("s", counting(lambda t, y, loc: float(y[0] * y[1] + t), signal_calls)),),
    )
