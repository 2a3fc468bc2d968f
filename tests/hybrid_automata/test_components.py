"""Components of an automaton: texts of plug-in flows, resets and guards."""

from __future__ import annotations

import numpy as np

from hybrid_automata.components import CallableFlow, Location

from .model_helpers import base


def test_callable_flow_skips_flow_checks_and_texts() -> None:
    flow = CallableFlow(lambda t, y: np.zeros(2), description="zero flow")
    q0 = Location("q0", flow)
    m = base(locations=(q0, *base().locations[1:]))
    assert m.location("q0").flow_text() == {"*": "zero flow"}
    assert m.edges[1].reset_text() == {"v": "0"}
    assert m.edges[0].guard_text() == "x <= 0"
