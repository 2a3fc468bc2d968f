"""STL: the parser, the robustness semantics against hand-computed values on piecewise-linear
signals, hybrid time at jumps, the ``stl:`` property kind and its errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from examples import bouncing_ball

from conftest import G, write_ball
from hybrid_automata.errors import SpecError
from hybrid_automata.runtime import CompiledAutomaton
from hybrid_automata.simulate import simulate
from hybrid_automata.verify import (
    PropertySpec,
    SampleGrid,
    SignalTable,
    StlSyntaxError,
    build_property,
    build_stl_property,
    evaluate,
    load_plan,
    parse_stl,
)
from hybrid_automata.verify.stl import Always, Eventually, InLocation, Not, Predicate, StlAnd, StlOr, Until

# -- parser ----------------------------------------------------------------------------------


def test_precedence_intervals_and_locations() -> None:
    f = parse_stl("always[0, 5](x >= 0) and eventually[2:4] v < 1 implies not in(fall)")
    assert isinstance(f, StlOr)  # a and b implies c == not (a and b) or c
    left, right = f.children
    assert isinstance(left, Not) and isinstance(left.child, StlAnd)
    a, b = left.child.children
    assert isinstance(a, Always) and (a.lo, a.hi) == (0.0, 5.0) and isinstance(a.child, Predicate)
    assert isinstance(b, Eventually) and (b.lo, b.hi) == (2.0, 4.0) and b.child.text == "v < 1"
    assert isinstance(right, Not) and right.child == InLocation(("fall",))
    u = parse_stl("(x + 1) >= 0 until[0, inf] in(q1, q2)")
    assert isinstance(u, Until) and math.isinf(u.hi) and u.right == InLocation(("q1", "q2"))
    assert isinstance(u.left, Predicate) and u.left.text == "(x + 1) >= 0"
    nested = parse_stl("always (eventually[0,1] (max(abs(x), abs(v)) <= 3))")
    assert isinstance(nested, Always) and math.isinf(nested.hi) and isinstance(nested.child, Eventually)


@pytest.mark.parametrize(
    ("text", "offset", "words"),
    [
        ("always[0,5](x >= )", 12, "comparison 'x >='"),
        ("always[5,1](x >= 0)", 6, "empty interval"),
        ("always[0,5(x >= 0)", 10, "']'"),
        ("eventually x + 1", 11, "bare expression"),
        ("x >= 0 and", 10, "end of formula"),
        ("in(nowhere)", 3, "unknown location"),
        ("always (x >= 0", 14, "')'"),
        ("x >= 0 $ y", 7, "unexpected character"),
    ],
)
def test_syntax_errors_point_at_the_offending_column(text: str, offset: int, words: str) -> None:
    with pytest.raises(StlSyntaxError) as err:
        parse_stl(text, known={"x", "v"}, locations=["fall"])
    assert err.value.offset == offset
    assert words in str(err.value)


def test_unknown_name_in_a_comparison() -> None:
    with pytest.raises(StlSyntaxError, match="zz"):
        parse_stl("always (zz >= 0)", known={"x"})


# -- semantics on hand-made piecewise-linear signals -------------------------------------------

T = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
X = np.array([1.0, 0.5, -1.0, 2.0, 3.0])


def table(t: np.ndarray, x: np.ndarray, locs: list[str] | None = None) -> SignalTable:
    """A grid of given samples for an automaton with variables (x, v); v = 0."""
    ca = CompiledAutomaton(bouncing_ball())
    names = tuple(dict.fromkeys(locs or ["fall"]))
    loc = np.array([names.index(n) for n in (locs or ["fall"] * len(t))], dtype=np.int64)
    grid = SampleGrid(t, np.column_stack([x, np.zeros_like(x)]), np.zeros(len(t), dtype=np.int64),
                      np.zeros(len(t), dtype=np.int64), loc, names)
    return SignalTable(grid, ca)


def rob(text: str, tab: SignalTable) -> np.ndarray:
    f = parse_stl(text)
    return evaluate(f, tab, {}).run(f)[0]


def test_hand_computed_robustness() -> None:
    tab = table(T, X)
    # always over the window [t, t + 2] (truncated at the end): min of x there
    assert rob("always[0,2](x >= 0)", tab).tolist() == [-1.0, -1.0, -1.0, 2.0, 3.0]
    assert rob("eventually[1,3](x >= 2.5)", tab).tolist() == [-0.5, 0.5, 0.5, 0.5, -math.inf]
    assert rob("always(x >= 0)", tab)[0] == -1.0 and rob("eventually(x >= 0)", tab)[0] == 3.0
    assert rob("not (x >= 0) or x > 0.75", tab).tolist() == [0.25, -0.25, 1.0, 1.25, 2.25]
    # f until g at i: max over k >= i of min(g_k, f_i, ..., f_k); here f = x - 2, g = 0.5 - x
    u = rob("(x >= 2) until (x <= 0.5)", tab)
    assert u[0] == -1.0  # k = 0: min(-0.5, -1); k = 1: min(0, -1, -1.5); later k: f_1 = -1.5 caps
    assert u[3] == -1.5  # k = 3: min(-1.5, 0); k = 4: min(-2.5, 0, 1)
    bounded = rob("(x >= -2) until[1, 2] (x >= 1.5)", tab)
    # at 0: k in {1, 2}: min(x_k - 1.5, min x[0..k] + 2) -> k=1: -1, k=2: -2.5 -> -1
    assert bounded[0] == -1.0
    # at 1: k in {2, 3}: k=2: -2.5; k=3: min(0.5, 1.0) = 0.5
    assert bounded[1] == 0.5
    nested = rob("always[0,1](eventually[0,1](x >= 1))", tab)
    # eventually[0,1](x>=1) = [0, -0.5, 1, 2, 2]; always[0,1] of it = [-0.5, -0.5, 1, 2, 2]
    assert nested.tolist() == [-0.5, -0.5, 1.0, 2.0, 2.0]


def test_locations_and_equality_robustness() -> None:
    tab = table(T, X, ["a", "a", "b", "b", "a"])
    r = rob("in(b) implies x >= 0", tab)
    assert r.tolist() == [math.inf, math.inf, -1.0, 2.0, math.inf]
    assert rob("x == 0.5", tab).tolist() == [-0.5, 0.0, -1.5, -1.5, -2.5]
    assert rob("always (in(a) or x > 1)", tab)[0] == -2.0  # in b at x = -1: max(-inf, -1 - 1)
    assert rob("always (in(a))", tab)[0] == -math.inf


# -- hybrid time ------------------------------------------------------------------------------


def ball_run(h0: float = 1.0, t_end: float = 1.5):  # type: ignore[no-untyped-def]
    m = bouncing_ball(h0=h0, e=0.8)
    return simulate(m, t_end=t_end, rtol=1e-10, atol=1e-12), CompiledAutomaton(m)


def check_stl(text: str, h0: float = 1.0, **kw: float):  # type: ignore[no-untyped-def]
    traj, ca = ball_run(h0)
    prop = build_property(PropertySpec.model_validate({"name": "p", "stl": text, **kw}))
    return prop.check(traj, ca, {}), traj


def test_a_jump_instant_has_both_samples_in_hybrid_order() -> None:
    traj, _ca = ball_run()
    grid = SampleGrid.build(traj, 10)
    t1 = traj.jumps[0].t
    at = np.flatnonzero(grid.t == t1)
    assert len(at) >= 3  # segment end, pre-jump side, post-jump side (+ next segment start)
    v = grid.y[at, 1]
    assert v[0] < 0 and v[-1] > 0 and np.all(np.diff(grid.t) >= 0)
    # the pre-jump sample sees the post-jump one at the same instant ...
    ok, _ = check_stl("always ((x <= 1e-9 and v < 0) implies eventually[0, 0] (v > 0))")
    assert ok.holds
    # ... and a post-jump sample never looks back at the pre-jump one
    ok, _ = check_stl("always ((x <= 1e-9 and v > 0) implies always[0, 0] (v > 0))")
    assert ok.holds
    # at the impact both x = 0 and the pre-jump speed -sqrt(2 g h0) are seen
    res, _ = check_stl("always (v >= -4)")
    assert not res.holds and res.violation is not None
    assert res.violation.value == pytest.approx(4 - math.sqrt(2 * G), abs=1e-6)
    assert res.violation.t == pytest.approx(t1) and res.violation.j == 0


def test_stl_property_reports_robustness_time_and_location() -> None:
    res, _traj = check_stl("always[0, 0.3] (x >= 0.8)")
    # x = 1 - g t^2 / 2 is smallest at t = 0.3 (a grid point? no: the last sample <= 0.3)
    assert not res.holds and res.violation is not None
    viol = res.violation
    assert viol.location == "fall" and viol.t <= 0.3
    assert viol.value == pytest.approx(0.2 - G * viol.t**2 / 2, abs=1e-9)
    assert viol.value == pytest.approx(0.2 - G * 0.09 / 2, abs=0.02)
    assert "decided at t=" in viol.message and "'x >= 0.8'" in viol.message
    ok, _ = check_stl("eventually[0.5, 1.0] (v > 2)")  # after the first bounce v = 0.8 * 4.43
    assert ok.holds and ok.robustness is not None and ok.robustness > 0


def test_always_and_eventually_are_sugar_over_stl() -> None:
    traj, ca = ball_run(h0=1.7)
    for cond in ("v >= -5.5", "x >= 0", "x < 1.2 or v > 0", "0.5*v**2 + g*x <= 16.7"):
        for kind, wrap in (("always", "always ({})"), ("eventually", "eventually ({})")):
            sugar = build_property(PropertySpec.model_validate({"name": "s", kind: cond})).check(traj, ca, {})
            stl = build_property(PropertySpec.model_validate({"name": "s", "stl": wrap.format(cond)})).check(
                traj, ca, {})
            assert sugar.holds == stl.holds, (kind, cond)
            assert sugar.robustness == pytest.approx(stl.robustness), (kind, cond)


def test_build_stl_property_for_other_front_ends() -> None:
    traj, ca = ball_run()
    prop = build_stl_property("forbidden", "always (not (in(fall) and x > 1.01))", locations=["fall"])
    assert prop.check(traj, ca, {}).holds
    bad = build_stl_property("forbidden", "always (not (in(fall) and x > 0.99))")
    res = bad.check(traj, ca, {})
    assert not res.holds and res.violation is not None and res.violation.t == 0.0
    assert res.violation.value == pytest.approx(-0.01)


def test_bad_formula_in_a_spec_is_a_file_line_column_error(tmp_path: Path) -> None:
    path = write_ball(tmp_path, '    - {name: s, stl: "always[0,5](x >= )"}\n'
                                "    - name: t\n      stl: eventually in(nowhere)\n")
    with pytest.raises(SpecError) as err:
        load_plan(str(path))
    lines = str(err.value).splitlines()
    text = path.read_text().splitlines()
    row = next(i for i, line in enumerate(text) if "x >= )" in line)
    col = text[row].index("x >= )")  # 0-based column of the comparison that does not parse
    assert any(line.startswith(f"{path}:{row + 1}:{col + 1}:") and "comparison" in line for line in lines)
    row2 = next(i for i, line in enumerate(text) if "nowhere" in line)
    col2 = text[row2].index("nowhere")
    assert any(line.startswith(f"{path}:{row2 + 1}:{col2 + 1}:") and "unknown location" in line
               for line in lines)


# -- cross-check against rtamt (the reference monitor; see docs/verification.md) ----------------

RTAMT_FORMULAS = [
    "always[0,3](x>=0)",
    "eventually[1,4](x >= 1)",
    "(x >= -1) until[0,3] (x >= 1.5)",
    "(x >= -1) until (x >= 1.5)",
    "always[0,2](eventually[0,2](x >= 0.5))",
    "not (x >= 0) or x <= 1",
    "eventually[2,2](x >= 0) implies always(x >= -3)",
]


@pytest.mark.parametrize("formula", RTAMT_FORMULAS)
def test_robustness_equals_rtamt_discrete_time_on_uniform_samples(formula: str) -> None:
    import rtamt

    rng = np.random.default_rng(7)
    t = np.arange(40, dtype=float)
    x = rng.normal(size=len(t)).round(3)
    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    spec.declare_var("x", "float")
    spec.declare_var("out", "float")
    spec.spec = "out = " + formula.replace(",", ":")
    spec.parse()
    theirs = np.array([v for _, v in spec.evaluate({"time": t.tolist(), "x": x.tolist()})])
    ours = rob(formula, table(t, x))
    assert ours.tolist() == theirs.tolist()
