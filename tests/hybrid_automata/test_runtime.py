"""The compiled runtime: whole-location flow and atom functions against a plain
per-expression oracle, grid = point, lazy compilation, arithmetic errors."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
import sympy
from hypothesis import given
from hypothesis import strategies as st

from hybrid_automata.errors import EvaluationError, SimulationError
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
    edge_from_text,
    location_from_text,
)
from hybrid_automata.runtime import CompiledAutomaton, CompiledLocation
from hybrid_automata.simulate import simulate

from .examples import bouncing_ball, thermostat

# -- the oracle: every expression on its own, by sympy substitution ------------------------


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


def test_rich_location_matches_the_oracle() -> None:
    calls = [0]
    ca = CompiledAutomaton(rich_automaton(calls))
    for t, y in [(0.0, [0.5, 0.2]), (1.3, [-0.7, 2.5]), (4.0, [3.0, -1.0])]:
        yy = np.array(y)
        q = float(np.real(np.roots([1, 0, 1, -yy[0]])[np.isreal(np.roots([1, 0, 1, -yy[0]]))][0]))
        check_location(ca, "a", t, yy, {"q": q})
        check_location(ca, "b", t, yy)


def test_duplicated_atoms_share_one_slot() -> None:
    ca = CompiledAutomaton(rich_automaton([0]))
    cl = ca.locations["a"]
    # x >= 2 (edge 0) and x >= high (edge 1, high = 2) are one atom; x <= high (invariant)
    # has the opposite signed function; 2 > 1 is a constant atom.
    texts = [a.text for a in cl.atoms]
    assert texts == ["x >= 2", "z2 >= 0", "2 > 1", "s >= 3", "q > 1", "x <= high", "s <= 10"]
    guard1 = condition_atoms(ca.automaton.edges[1].guard)
    assert cl.atom_slot(guard1[0]) == 0
    assert cl.atom_slot(Atom(parse_expression("x - 2"), "ge", "x >= 2")) == 0
    with pytest.raises(KeyError, match="not an atom"):
        cl.atom_slot(Atom(parse_expression("x - 2"), "gt", "x > 2"))
    # each slot is one entry: the values of equal atoms are one value
    assert len(set(map(id, cl.atoms))) == len(cl.atoms) == 7


def test_signals_and_plugin_algebraic_are_evaluated_once_per_point() -> None:
    calls = [0]
    ca = CompiledAutomaton(rich_automaton(calls))
    cl = ca.locations["a"]
    cl.atom_values(0.5, np.array([0.1, 0.2]))
    assert calls[0] == 1  # three atoms use s
    cl.atom_values(0.5, np.array([0.1, 0.2]))  # the same point: memoised
    assert calls[0] == 1
    cl.flow(0.5, np.array([0.1, 0.2]))
    assert calls[0] == 2
    grid_calls = calls[0]
    cl.atom_values_grid(np.linspace(0, 1, 5), np.ones((2, 5)))
    assert calls[0] == grid_calls + 5

    alg_calls = [0]

    def alg(t: float, y: np.ndarray) -> np.ndarray:
        alg_calls[0] += 1
        return np.array([y[0] + 1, 2 * y[0]])

    loc = Location(
        "a",
        {"x": parse_expression("p1 + p2")},
        invariant=parse_condition("p1 <= 5 and p2 <= 5"),
        algebraic=CallableAlgebraic(("p1", "p2"), alg),
    )
    m = HybridAutomaton("alg", ("x",), (loc,), (), "a", {"x": 0.0})
    cm = CompiledAutomaton(m)
    y = np.array([1.5])
    assert cm.locations["a"].flow(0.0, y)[0] == pytest.approx(2.5 + 3.0)
    assert alg_calls[0] == 1
    np.testing.assert_allclose(cm.locations["a"].atom_values(0.0, y), [5 - 2.5, 5 - 3.0])
    assert alg_calls[0] == 2
    check_location(cm, "a", 0.0, y)


def test_callable_flow_keeps_its_interface() -> None:
    seen: list[tuple[float, np.ndarray]] = []

    def flow(t: float, y: np.ndarray) -> np.ndarray:
        seen.append((t, y))
        return -2.0 * y

    loc = Location("a", CallableFlow(flow), invariant=parse_condition("x >= -1"))
    m = HybridAutomaton(
        "cf", ("x",), (loc,), (edge_from_text("a", "a", None, "x <= 0.5", {"x": "1"}),), "a", {"x": 1.0}
    )
    cl = CompiledAutomaton(m).locations["a"]
    y = np.array([0.75])
    np.testing.assert_array_equal(cl.flow(0.25, y), [-1.5])
    assert seen[-1][0] == 0.25 and seen[-1][1] is y
    np.testing.assert_allclose(cl.flow_grid(np.array([0.0, 1.0]), np.array([[1.0, 2.0]])), [[-2.0, -4.0]])
    np.testing.assert_allclose(cl.atom_values(0.0, y), [0.5 - 0.75, 0.75 + 1])


def test_constant_atoms_broadcast_over_the_grid() -> None:
    loc = location_from_text("a", {"x": "1"}, "2 > 1 and t >= 0")
    m = HybridAutomaton("c", ("x",), (loc,), (edge_from_text("a", "a", None, "3 >= 3", {}),), "a", {"x": 0.0})
    cl = CompiledAutomaton(m).locations["a"]
    ts = np.linspace(0.0, 1.0, 4)
    grid = cl.atom_values_grid(ts, np.zeros((1, 4)))
    assert grid.shape == (3, 4)
    np.testing.assert_array_equal(grid, [[0.0] * 4, [1.0] * 4, ts])
    np.testing.assert_array_equal(cl.flow_grid(ts, np.zeros((1, 4))), [[1.0] * 4])


@pytest.mark.parametrize("make", [bouncing_ball, thermostat])
def test_grid_equals_point_on_standard_models(make: Callable[[], HybridAutomaton]) -> None:
    m = make()
    ca = CompiledAutomaton(m)
    rng = np.random.default_rng(0)
    for name in m.location_names:
        cl = ca.locations[name]
        ts = rng.uniform(0, 5, 7)
        Y = rng.normal(0, 20, (len(m.variables), 7))
        grid = cl.atom_values_grid(ts, Y)
        fgrid = cl.flow_grid(ts, Y)
        for j in range(7):
            np.testing.assert_allclose(grid[:, j], cl.atom_values(ts[j], Y[:, j]), rtol=1e-13, atol=1e-13)
            np.testing.assert_allclose(fgrid[:, j], cl.flow(ts[j], Y[:, j]), rtol=1e-13, atol=1e-13)
            check_location(ca, name, float(ts[j]), Y[:, j])


def test_grid_with_externals_equals_point() -> None:
    calls = [0]
    ca = CompiledAutomaton(rich_automaton(calls))
    cl = ca.locations["a"]
    ts = np.linspace(0.0, 2.0, 6)
    Y = np.vstack([np.linspace(-1, 3, 6), np.linspace(2, -2, 6)])
    grid = cl.atom_values_grid(ts, Y)
    fgrid = cl.flow_grid(ts, Y)
    for j in range(6):
        np.testing.assert_allclose(grid[:, j], cl.atom_values(ts[j], Y[:, j]), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(fgrid[:, j], cl.flow(ts[j], Y[:, j]), rtol=1e-9, atol=1e-12)


def test_resets_match_the_oracle() -> None:
    ca = CompiledAutomaton(rich_automaton([0]))
    y = np.array([2.5, -0.5])
    out = ca.apply_reset(1, 0.3, y)
    assert out[0] == 2.5 and out[1] == pytest.approx(0.5 + 3.5)
    assert y.tolist() == [2.5, -0.5]


# -- random polynomial flows -------------------------------------------------------------

_monomial = st.tuples(
    st.floats(-3, 3, allow_nan=False),
    st.lists(st.integers(0, 3), min_size=4, max_size=4),
    st.integers(0, 1),
)


@given(
    n=st.integers(1, 4),
    polys=st.lists(st.lists(_monomial, min_size=1, max_size=4), min_size=4, max_size=4),
    point=st.lists(st.floats(-2, 2, allow_nan=False), min_size=5, max_size=5),
)
def test_random_polynomial_flows_match_numpy(
    n: int, polys: list[list[tuple[float, list[int], int]]], point: list[float]
) -> None:
    names = [f"x{i}" for i in range(n)]
    texts = []
    for poly in polys[:n]:
        terms = []
        for c, exps, use_t in poly:
            factors = (
                [repr(c)]
                + [f"{names[i]}**{e}" for i, e in enumerate(exps[:n]) if e]
                + (["t"] if use_t else [])
            )
            terms.append("*".join(factors))
        texts.append(" + ".join(terms))
    flow = dict(zip(names, texts, strict=True))
    loc = location_from_text("a", flow, f"{texts[0]} <= 100")
    edge = edge_from_text("a", "a", None, f"{texts[-1]} >= 1 and {texts[0]} <= 100", {})
    m = HybridAutomaton("poly", tuple(names), (loc,), (edge,), "a", {v: 0.0 for v in names})
    t, y = point[-1], np.array(point[:n])

    def numpy_value(poly: list[tuple[float, list[int], int]]) -> float:
        return float(
            sum(c * np.prod(y ** np.array(exps[:n])) * (t if use_t else 1.0) for c, exps, use_t in poly)
        )

    expected = np.array([numpy_value(p) for p in polys[:n]])
    cl = CompiledAutomaton(m).locations["a"]
    np.testing.assert_allclose(cl.flow(t, y), expected, rtol=1e-12, atol=1e-12)
    assert len(cl.atoms) == 2  # "texts[0] <= 100" appears twice
    np.testing.assert_allclose(
        cl.atom_values(t, y), [numpy_value(polys[n - 1]) - 1, 100 - expected[0]], rtol=1e-12, atol=1e-11
    )
    ts = np.array([t, t / 2])
    Y = np.vstack([y, y / 2]).T
    np.testing.assert_allclose(cl.flow_grid(ts, Y)[:, 0], cl.flow(t, y), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(
        cl.atom_values_grid(ts, Y)[:, 1], cl.atom_values(t / 2, y / 2), rtol=1e-13, atol=1e-12
    )


# -- lazy compilation --------------------------------------------------------------------


def test_locations_are_compiled_on_first_use_only() -> None:
    m = thermostat()
    chain = HybridAutomaton(
        "three",
        ("x",),
        (
            location_from_text("a", {"x": "1"}),
            location_from_text("b", {"x": "1"}),
            location_from_text("never", {"x": "1/(k - 1)"}),
        ),
        (edge_from_text("a", "b", None, "x >= 1"),),
        "a",
        {"x": 0.0},
        parameters={"k": 1.0},
    )
    ca = CompiledAutomaton(chain)
    assert ca.locations.compiled == ()
    assert len(ca.locations) == 3 and list(ca.locations) == ["a", "b", "never"]
    assert "b" in ca.locations and "zz" not in ca.locations
    assert ca.locations.compiled == ()
    assert isinstance(ca.locations["b"], CompiledLocation)
    assert ca.locations.compiled == ("b",)
    with pytest.raises(KeyError):
        ca.locations["zz"]
    # a run compiles only the visited locations: "never" (undefined flow) is never compiled
    tr = simulate(chain, t_end=2.0)
    assert tr.termination.cause == "t_end" and [j.target for j in tr.jumps] == ["b"]
    with pytest.raises(EvaluationError, match=r"flow of 'x': expression '1/\(k - 1\)' is undefined"):
        ca.locations["never"].flow(0.0, np.zeros(1))
    assert CompiledAutomaton(m).locations["on"].name == "on"


# -- arithmetic errors -------------------------------------------------------------------


def one_location(
    flow: str, invariant: str | bool = True, params: dict[str, float] | None = None
) -> CompiledLocation:
    loc = location_from_text("a", {"x": flow}, invariant)
    m = HybridAutomaton("e", ("x",), (loc,), (), "a", {"x": 1.0}, parameters=params or {"k": 2.0})
    return CompiledAutomaton(m).locations["a"]


@pytest.mark.parametrize(
    ("flow", "t", "x", "reason"),
    [
        ("1/t", 0.0, 1.0, "division by zero"),
        ("log(-k*x)", 0.0, 1.0, "real domain"),
        ("acos(2.0*x)", 0.0, 1.0, "real domain"),
        ("x**0.5", 0.0, -1.0, "real domain"),
        ("x**(1/3) + 1", 0.0, -8.0, "real domain"),
        ("exp(x)", 0.0, 1000.0, "overflow"),
        ("sqrt(x - 2)", 0.5, 1.0, "real domain"),
    ],
)
def test_arithmetic_errors_name_the_expression_and_the_point(
    flow: str, t: float, x: float, reason: str
) -> None:
    cl = one_location(flow)
    with pytest.raises(EvaluationError) as info:
        cl.flow(t, np.array([x]))
    msg = str(info.value)
    assert isinstance(info.value, SimulationError)
    assert f"expression {flow!r}" in msg and "location 'a'" in msg and "flow of 'x'" in msg
    assert f"t={t:.12g}" in msg and reason in msg
    if "x" in flow:
        assert f"x={x:.12g}" in msg
    assert info.value.expression == flow and info.value.t == t
    # the same failure as a condition, at a point and over a grid
    cond = one_location("1", f"{flow} >= 0")
    with pytest.raises(EvaluationError, match="condition"):
        cond.atom_values(t, np.array([x]))
    with pytest.raises(EvaluationError, match=reason):
        cond.atom_values_grid(np.array([t, t]), np.array([[x, x]]))
    with pytest.raises(EvaluationError, match=reason):
        cl.flow_grid(np.array([t]), np.array([[x]]))


def test_errors_inside_algebraic_variables_name_the_variable() -> None:
    loc = location_from_text("a", {"x": "z + 1"}, "z <= 3", algebraic={"z": "log(x)"})
    cl = CompiledAutomaton(HybridAutomaton("e", ("x",), (loc,), (), "a", {"x": 1.0})).locations["a"]
    with pytest.raises(EvaluationError, match=r"algebraic variable 'z': expression 'log\(x\)'.*x=-1"):
        cl.flow(0.0, np.array([-1.0]))


def test_nan_conditions_never_become_false() -> None:
    def nan_signal(t: float, y: np.ndarray, loc: str) -> float:
        return math.nan if y[0] > 1 else 0.0

    loc = Location("a", {"x": parse_expression("1")}, invariant=parse_condition("g <= 1"))
    m = HybridAutomaton("n", ("x",), (loc,), (), "a", {"x": 0.0}, signals=(Signal("g", nan_signal),))
    ca = CompiledAutomaton(m)
    cl = ca.locations["a"]
    assert cl.atom_values(0.0, np.array([0.5])).tolist() == [1.0]
    with pytest.raises(
        EvaluationError, match=r"condition 'g <= 1' cannot be decided at t=0, g=nan: its value is nan"
    ):
        cl.atom_values(0.0, np.array([2.0]))
    with pytest.raises(EvaluationError, match="nan"):
        cl.atom_values_grid(np.array([0.0, 1.0]), np.array([[0.5, 2.0]]))
    with pytest.raises(EvaluationError, match="nan"):
        ca.holds("a", loc.invariant, 0.0, np.array([2.0]))
    # inf - inf from a plain expression
    cond = one_location("1", "x*1e308*10*(x - 1) >= 0")
    with pytest.raises(EvaluationError, match="nan"):
        cond.atom_values(0.0, np.array([1.0]))
    assert ca.holds("a", loc.invariant, 0.0, np.array([0.5]))


def test_a_simulation_reports_the_failing_expression() -> None:
    loc = location_from_text("a", {"x": "1/t"})
    tr = simulate(HybridAutomaton("d", ("x",), (loc,), (), "a", {"x": 1.0}), t_end=1.0)
    assert tr.termination.cause == "solver_failure"
    assert "expression '1/t'" in tr.termination.message and "division by zero" in tr.termination.message


# -- affine flows ------------------------------------------------------------------------


def test_large_affine_flows_are_a_matrix_product_equal_to_the_scalar_code() -> None:
    n = 20
    names = [f"x{i}" for i in range(n)]
    flow = {v: f"-k*{v} + {names[(i + 1) % n]} - z" for i, v in enumerate(names)}
    flow[names[0]] = "-x0 + w + 2*t"
    loc = location_from_text("a", flow, "x0 <= 10", algebraic={"z": "0.5*x3 - sin(t)"})
    m = HybridAutomaton(
        "aff",
        tuple(names),
        (loc,),
        (),
        "a",
        {v: 0.0 for v in names},
        inputs=(Input("w", parse_expression("cos(t)")),),
        parameters={"k": 0.75},
    )
    ca = CompiledAutomaton(m)
    fns = ca.locations["a"].functions
    assert fns.affine is not None and fns.affine[0].shape == (n, n)
    rng = np.random.default_rng(1)
    ts, Y = rng.uniform(0, 3, 4), rng.normal(0, 2, (n, 4))
    grid = ca.locations["a"].flow_grid(ts, Y)
    for j in range(4):
        y = Y[:, j]
        scalar = np.array(fns.flow_function.point(float(ts[j]), y.tolist(), []))
        np.testing.assert_allclose(ca.locations["a"].flow(ts[j], y), scalar, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(grid[:, j], scalar, rtol=1e-13, atol=1e-13)
        check_location(ca, "a", float(ts[j]), y)
    # not affine (a product of variables, a time-varying coefficient): the scalar code
    flow2 = dict(flow, x1="x1*x2", x2="t*x2")
    m2 = m.with_changes(locations=(location_from_text("a", flow2, "x0 <= 10", algebraic={"z": "x3"}),))
    cl2 = CompiledAutomaton(m2).locations["a"]
    assert cl2.functions.affine is None
    check_location(CompiledAutomaton(m2), "a", 0.5, Y[:, 0])


def test_the_memo_of_the_last_point_sees_every_change_of_the_state() -> None:
    cl = CompiledAutomaton(bouncing_ball()).locations["fall"]
    y = np.array([0.5, -1.0])
    first = cl.atom_values(1.0, y)
    y[0] = 0.25  # the same array object, changed in place
    assert cl.atom_values(1.0, y)[cl.atom_slot(cl.atoms[0])] == -0.25 != first[0]
    assert cl.atom_value(cl.atoms[2], 1.0, y) == 0.25
    values = cl.atom_values(1.0, y)
    values[:] = 7.0  # the caller's copy: the memo is not affected
    np.testing.assert_array_equal(cl.atom_values(1.0, y), [-0.25, 1.0, 0.25])
