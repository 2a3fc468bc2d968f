"""Model validation: every invalid definition raises its specific error with a useful message."""

from __future__ import annotations

import re
from typing import Any

import pytest

from hybrid_automata.components import Edge, ImplicitAlgebraic, Input, Location, Signal
from hybrid_automata.errors import (
    DuplicateNameError,
    FlowMismatchError,
    HybridAutomatonError,
    InvalidInitialStateError,
    ModelError,
    UnknownLabelError,
    UnknownLocationError,
    UnknownResetVariableError,
    UnknownVariableError,
)
from hybrid_automata.expressions import parse_expression

from .model_helpers import E, L, base


def with_edge(index: int, edge: Edge) -> dict[str, Any]:
    edges = list(base().edges)
    edges[index] = edge
    return {"edges": tuple(edges)}


def raises(cls: type[Exception], message: str, **changes: Any) -> None:
    with pytest.raises(cls) as info:
        base(**changes)
    assert type(info.value) is cls, f"expected exactly {cls.__name__}, got {type(info.value).__name__}"
    assert str(info.value) == message


def test_edge_targets_unknown_location() -> None:
    raises(
        UnknownLocationError,
        "edge 3 targets unknown location 'q9'; known locations: q0, q1, q3",
        **with_edge(3, E("q3", "q9", "a")),
    )


def test_edge_with_unknown_source() -> None:
    raises(
        UnknownLocationError,
        "edge 1 has unknown source location 'qq'; known locations: q0, q1, q3",
        **with_edge(1, E("qq", "q3")),
    )


def test_unknown_label() -> None:
    raises(
        UnknownLabelError,
        "edge 1 (q1 -> q3) has unknown label 'zz'; known labels: a, b",
        **with_edge(1, E("q1", "q3", "zz")),
    )


def test_unknown_initial_location() -> None:
    raises(
        UnknownLocationError,
        "initial location 'q7' is unknown; known locations: q0, q1, q3",
        initial_location="q7",
    )


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"variables": ("x", "v", "x"), "initial_state": {"x": 1, "v": 0}}, "duplicate variable name 'x'"),
        ({"labels": ("a", "b", "a")}, "duplicate label name 'a'"),
        (
            {
                "locations": (
                    L("q0", {"x": "v", "v": "0"}),
                    L("q1", {"x": "0", "v": "0"}),
                    L("q3", {"x": "0", "v": "0"}),
                    L("q1", {"x": "0", "v": "0"}),
                )
            },
            "duplicate location name 'q1'",
        ),
        ({"parameters": {"g": 1.0, "x": 2.0}}, "name 'x' is both a parameter and a variable"),
        (
            {"inputs": (Input("g", parse_expression("t")),)},
            "name 'g' is both a parameter and an input",
        ),
        (
            {"signals": (Signal("v", lambda t, y, loc: 0.0),)},
            "name 'v' is both a variable and a signal",
        ),
    ],
)
def test_duplicate_names(changes: dict[str, Any], message: str) -> None:
    raises(DuplicateNameError, message, **changes)


def test_duplicate_input_names() -> None:
    raises(
        DuplicateNameError,
        "duplicate input name 'w'",
        inputs=(Input("w", parse_expression("t")), Input("w", parse_expression("1"))),
    )


@pytest.mark.parametrize("name", ["t", "pi", "sin", "max"])
def test_reserved_names(name: str) -> None:
    with pytest.raises(DuplicateNameError) as info:
        base(
            variables=("x", "v", name),
            initial_state={"x": 1, "v": 0, name: 0},
            locations=(L("q0", {"x": "0", "v": "0", name: "0"}),),
            edges=(),
        )
    msg = str(info.value)
    assert msg.startswith(f"variable name {name!r} is reserved (reserved names: abs, acos, asin,")
    assert "pi," in msg and "t, tan, tanh" in msg
    with pytest.raises(DuplicateNameError, match=f"parameter name {name!r} is reserved"):
        base(parameters={"g": 1.0, name: 1.0})


@pytest.mark.parametrize("name", ["_x", "2x", "a-b", "", "x y"])
def test_invalid_identifiers(name: str) -> None:
    with pytest.raises(ModelError, match=re.escape(f"label name {name!r} is not a valid identifier")):
        base(labels=("a", "b", name))


def test_flow_misses_a_variable() -> None:
    raises(
        FlowMismatchError,
        "location 'q1': flow misses variable(s) v; every variable needs a derivative (use 0 to hold it); "
        "variables: v, x",
        locations=(L("q0", {"x": "v", "v": "-g"}), L("q1", {"x": "0"}), L("q3", {"x": "1", "v": "0"})),
    )


def test_flow_adds_a_variable() -> None:
    raises(
        FlowMismatchError,
        "location 'q3': flow defines unknown variable 'w'; variables: v, x",
        locations=(
            L("q0", {"x": "v", "v": "-g"}),
            L("q1", {"x": "0", "v": "0"}),
            L("q3", {"x": "1", "v": "0", "w": "1"}),
        ),
    )


def test_reset_of_unknown_variable() -> None:
    raises(
        UnknownResetVariableError,
        "edge 1 (q1 -> q3): reset assigns unknown variable 'y'; variables: v, x",
        **with_edge(1, E("q1", "q3", "b", "v >= 1", {"y": "0"})),
    )


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {
                "locations": (
                    L("q0", {"x": "v*k", "v": "-g"}),
                    L("q1", {"x": "0", "v": "0"}),
                    L("q3", {"x": "1", "v": "0"}),
                )
            },
            "location 'q0' flow 'x': expression 'v*k' uses unknown name 'k'; known names: g, t, v, x",
        ),
        (
            {
                "locations": (
                    L("q0", {"x": "v", "v": "-g"}, "x >= h"),
                    L("q1", {"x": "0", "v": "0"}),
                    L("q3", {"x": "1", "v": "0"}),
                )
            },
            "location 'q0' invariant: expression 'x >= h' uses unknown name 'h'; known names: g, t, v, x",
        ),
        (
            with_edge(0, E("q0", "q1", "a", "x <= 0 and y < 0")),
            "edge 0 (q0 -> q1) guard: expression 'y < 0' uses unknown name 'y'; known names: g, t, v, x",
        ),
        (
            with_edge(1, E("q1", "q3", "b", "v >= 1", {"v": "-e*v"})),
            "edge 1 (q1 -> q3) reset 'v': expression '-e*v' uses unknown name 'e'; known names: g, t, v, x",
        ),
    ],
)
def test_unknown_name_in_an_expression(changes: dict[str, Any], message: str) -> None:
    raises(UnknownVariableError, message, **changes)


def test_algebraic_variables_are_local_to_their_location() -> None:
    q0 = Location(
        "q0",
        {"x": parse_expression("z"), "v": parse_expression("0")},
        algebraic={"z": parse_expression("2*x")},
    )
    m = base(locations=(q0, *base().locations[1:]), edges=(E("q0", "q1", None, "z >= 4"),))
    assert m.location("q0").algebraic_names == ("z",)
    # q1 does not define z: its flow may not use it.
    q1 = L("q1", {"x": "z", "v": "0"})
    with pytest.raises(
        UnknownVariableError, match=re.escape("location 'q1' flow 'x': expression 'z' uses unknown name 'z'")
    ):
        base(locations=(q0, q1, base().locations[2]))
    # An edge from q1 may not use q0's z in its guard.
    with pytest.raises(UnknownVariableError, match=re.escape("edge 0 (q1 -> q0) guard")):
        base(locations=(q0, *base().locations[1:]), edges=(E("q1", "q0", None, "z >= 4"),))


def test_algebraic_variable_shadowing_a_variable() -> None:
    q0 = Location(
        "q0",
        {"x": parse_expression("0"), "v": parse_expression("0")},
        algebraic={"v": parse_expression("2*x")},
    )
    raises(
        DuplicateNameError,
        "location 'q0': algebraic variable 'v' shadows a variable",
        locations=(q0, *base().locations[1:]),
    )


def test_implicit_algebraic_shape_and_names() -> None:
    def loc(imp: ImplicitAlgebraic) -> dict[str, Any]:
        q0 = Location("q0", {"x": parse_expression("0"), "v": parse_expression("0")}, implicit=imp)
        return {"locations": (q0, *base().locations[1:])}

    raises(
        ModelError,
        "location 'q0': implicit algebraic equations need one residual and one guess per unknown; "
        "got 1 unknowns, 1 residuals, 2 guesses",
        **loc(ImplicitAlgebraic(("z",), (parse_expression("z - x"),), (0.0, 1.0))),
    )
    raises(
        UnknownVariableError,
        "location 'q0' implicit residual 0: expression 'z - w' uses unknown name 'w'; "
        "known names: g, t, v, x, z",
        **loc(ImplicitAlgebraic(("z",), (parse_expression("z - w"),), (0.0,))),
    )
    raises(
        DuplicateNameError,
        "location 'q0': algebraic variable 'x' is defined twice",
        **loc(ImplicitAlgebraic(("x",), (parse_expression("x"),), (0.0,))),
    )


@pytest.mark.parametrize(
    ("state", "cls", "message"),
    [
        ({"x": 1.0}, InvalidInitialStateError, "initial state misses variable(s) v; variables: v, x"),
        (
            {"x": 1.0, "v": 0.0, "w": 2.0},
            UnknownVariableError,
            "initial state names unknown variable 'w'; variables: v, x",
        ),
        (
            {"x": float("nan"), "v": 0.0},
            InvalidInitialStateError,
            "initial value of 'x' must be a finite number, got nan",
        ),
        (
            {"x": "abc", "v": 0.0},
            InvalidInitialStateError,
            "initial value of 'x' must be a finite number, got 'abc'",
        ),
    ],
)
def test_bad_initial_state(state: dict[str, Any], cls: type[Exception], message: str) -> None:
    raises(cls, message, initial_state=state)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"name": ""}, "the automaton needs a non-empty name"),
        ({"locations": (), "edges": ()}, "the automaton needs at least one location"),
        ({"parameters": {"g": float("inf")}}, "parameter 'g' has the non-finite value inf"),
        (
            {"locations": (L("q0", {"x": "v", "v": "-g"}, max_step=0.0), *base().locations[1:])},
            "location 'q0': max_step must be positive, got 0.0",
        ),
        (
            with_edge(0, E("q0", "q1", "a", priority=1.5)),  # type: ignore[arg-type]
            "edge 0 (q0 -> q1): priority must be an integer, got 1.5",
        ),
    ],
)
def test_other_model_errors(changes: dict[str, Any], message: str) -> None:
    raises(ModelError, message, **changes)


def test_input_expressions_may_use_only_parameters_and_t() -> None:
    raises(
        UnknownVariableError,
        "input 'w': expression 'x*t' uses unknown name 'x'; known names: g, t",
        inputs=(Input("w", parse_expression("x*t")),),
    )
    m = base(
        inputs=(Input("w", parse_expression("g*t")),),
        locations=(L("q0", {"x": "w", "v": "0"}), *base().locations[1:]),
    )
    assert "w" in m.namespace


def test_every_model_error_is_a_hybrid_automaton_error() -> None:
    for cls in (
        DuplicateNameError,
        FlowMismatchError,
        InvalidInitialStateError,
        UnknownLabelError,
        UnknownLocationError,
        UnknownResetVariableError,
        UnknownVariableError,
    ):
        assert issubclass(cls, ModelError) and issubclass(cls, HybridAutomatonError)
