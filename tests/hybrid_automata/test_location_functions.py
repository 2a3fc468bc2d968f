"""Per-location compiled tables: the band scales of atoms that read parameters."""

from __future__ import annotations

import sympy

from hybrid_automata import location_functions
from hybrid_automata.location_functions import _band_scale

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
