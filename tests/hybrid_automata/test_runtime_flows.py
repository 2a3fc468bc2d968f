"""Compiled flow code against numpy and the scalar code: random polynomial flows, large
affine flows as a matrix product."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from hybrid_automata.expressions import parse_expression
from hybrid_automata.model import HybridAutomaton, Input, edge_from_text, location_from_text
from hybrid_automata.runtime import CompiledAutomaton

from .runtime_oracle import check_location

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
