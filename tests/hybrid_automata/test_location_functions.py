"""Per-location compiled tables: the band scales of atoms that read parameters."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pytest
import sympy

from hybrid_automata import location_functions
from hybrid_automata.location_functions import _band_scale

if TYPE_CHECKING:
    from hybrid_automata.model import HybridAutomaton

x, v, k = sympy.symbols("x v k", real=True)


def test_band_scales_put_the_parameters_in_after_the_symbolic_work() -> None:
    """``sum_a |ds/da| (1 + |a|)`` over the atom's names other than parameters: for
    ``x - k*v`` with ``k = 2``, ``(1 + |x|) + 2 (1 + |v|)``; models that differ only in ``k``
    (a campaign's examples) share the derivatives."""
    sym = x - k * v
    scale = _band_scale(sym, {"k": 2.0, "unused": 1.0})
    assert scale.free_symbols == {x, v}
    for px, pv in ((0.5, -3.0), (-2.0, 0.25)):
        value = float(scale.subs({x: px, v: pv}))
        assert abs(value - ((1 + abs(px)) + 2 * (1 + abs(pv)))) < 1e-12
    misses = location_functions._band_scale_shape.cache_info().misses
    other = _band_scale(sym, {"k": -0.5})
    assert location_functions._band_scale_shape.cache_info().misses == misses
    assert abs(float(other.subs({x: 1.0, v: 1.0})) - (2 + 0.5 * 2)) < 1e-12
    assert _band_scale(sympy.Float(3.0) + 0 * x, {}) == 0  # no names: no band beyond event_tol


def _automaton(variables: tuple[str, ...], flow: dict[str, str], **kwargs: object) -> HybridAutomaton:
    from hybrid_automata.model import HybridAutomaton, location_from_text

    return HybridAutomaton(
        name="kernel",
        variables=variables,
        locations=(location_from_text("a", flow),),
        edges=(),
        labels=(),
        initial_location="a",
        initial_state={v: 0.0 for v in variables},
        **kwargs,  # type: ignore[arg-type]
    )


@pytest.mark.parametrize(
    ("variables", "flow"),
    [
        (("x", "v"), {"x": "v", "v": "-g"}),  # every variable read
        (("x", "v", "w"), {"x": "w", "v": "0", "w": "-k*w + sin(t)"}),  # x, v unread; an integer output
        (tuple(f"x{i}" for i in range(20)), {f"x{i}": f"-x{i} + {i}" for i in range(20)}),  # affine
    ],
)
def test_the_flow_kernel_gives_the_flow_values_as_float_arrays(
    variables: tuple[str, ...], flow: dict[str, str]
) -> None:
    """The solver's bare flow function: the same values as ``LocationFunctions.flow``, a float
    array of the state's shape, whichever form the location compiled to."""
    from hybrid_automata.runtime import CompiledAutomaton

    loc = CompiledAutomaton(_automaton(variables, flow, parameters={"g": 9.81, "k": 0.5})).locations["a"]
    kernel = loc.flow_kernel
    rng = np.random.default_rng(1)
    for _ in range(20):
        t, y = float(rng.uniform(-3, 3)), rng.normal(size=len(variables)) * 4
        dy = kernel(t, y)
        assert dy.dtype == np.float64 and dy.shape == y.shape
        assert np.array_equal(dy, loc.functions.flow(t, y))  # the wrapped path: evaluate, select, point


def test_a_plugin_flow_kernel_is_its_callable_as_floats() -> None:
    from hybrid_automata.model import CallableFlow, HybridAutomaton, Location
    from hybrid_automata.runtime import CompiledAutomaton

    m = HybridAutomaton(
        name="plugin",
        variables=("x", "v"),
        locations=(Location("a", CallableFlow(lambda t, y: [y[1], 1])),),
        edges=(),
        labels=(),
        initial_location="a",
        initial_state={"x": 0.0, "v": 0.0},
    )
    dy = CompiledAutomaton(m).locations["a"].flow_kernel(0.0, np.array([1.0, 2.0]))
    assert dy.dtype == np.float64 and dy.tolist() == [2.0, 1.0]


def test_a_flow_kernel_failure_names_the_expression() -> None:
    from hybrid_automata.errors import EvaluationError
    from hybrid_automata.runtime import CompiledAutomaton

    loc = CompiledAutomaton(_automaton(("x",), {"x": "1/x"})).locations["a"]
    with pytest.raises(EvaluationError, match="x"):
        loc.flow_kernel(0.0, np.array([0.0]))
