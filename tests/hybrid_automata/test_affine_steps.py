"""Scalar bounds of affine atoms over one RK step (:mod:`hybrid_automata.affine_steps`):
Bernstein forms, their halving, and the spans they give."""

from __future__ import annotations

import random

import numpy as np
import pytest

from hybrid_automata import affine_steps


def test_bernstein_forms_agree_with_the_general_formula() -> None:
    rng = random.Random(3)
    for n in (3, 4):
        for _ in range(200):
            a = [rng.uniform(-1, 1) for _ in range(n)]
            s0, X = rng.uniform(-1, 1), rng.uniform(0.01, 1.0)
            d = [s0] + [ak * X ** (k + 1) for k, ak in enumerate(a)]
            general = [sum(w * di for w, di in zip(row, d, strict=False)) for row in affine_steps._WEIGHTS[n]]
            assert affine_steps._bernstein(s0, a, X) == pytest.approx(general, abs=1e-14)


def test_bernstein_pieces_bound_the_polynomial() -> None:
    """de Casteljau halving keeps each piece's coefficients a bound of the polynomial there."""
    rng = random.Random(5)
    for _ in range(100):
        a = [rng.uniform(-1, 1) for _ in range(4)]
        s0, X = rng.uniform(-1, 1), rng.uniform(0.1, 1.0)
        pieces = [affine_steps._bernstein(s0, a, X)]
        for _ in range(3):
            pieces = [half for b in pieces for half in affine_steps._halves(b)]
        for p, b in enumerate(pieces):
            xs = np.linspace(X * p / len(pieces), X * (p + 1) / len(pieces), 50)
            values = s0 + sum(ak * xs ** (k + 1) for k, ak in enumerate(a))
            assert min(b) - 1e-12 <= values.min() and values.max() <= max(b) + 1e-12


def test_near_span_directions_and_resting_margins() -> None:
    """A rising line is moving (no resting margin); a flat one near zero may rest: a ">="
    atom's bounds widen up by its band, a ">" atom's down."""
    beta, slack = 1e-9, 1e-15
    rising = affine_steps._bernstein(-0.5, [1.0, 0.0, 0.0, 0.0], 1.0)
    assert affine_steps.near_span(rising, 1.0, 0.1, beta, slack, "ge").direction == 1
    flat = affine_steps._bernstein(0.0, [0.0, 0.0, 0.0, 0.0], 1.0)
    ge = affine_steps.near_span(flat, 1.0, 0.1, beta, slack, "ge")
    gt = affine_steps.near_span(flat, 1.0, 0.1, beta, slack, "gt")
    assert ge.direction == gt.direction == 0
    assert ge.hi >= beta and ge.lo == -slack
    assert gt.lo <= -beta and gt.hi == slack


def test_an_accelerating_atom_is_monotone_by_the_crude_slope_bound() -> None:
    """The ball's last step before an impact: ``x`` falls faster and faster, so its slope's
    linear part ``a_1 + 2 a_2 x`` grows in size. The crude bound must see it move (a span with
    a direction, no Bernstein form), and the span must hold the polynomial's values."""
    from types import SimpleNamespace

    from hybrid_automata.simulate import SimulationOptions, _Runner

    from .examples import bouncing_ball

    runner = _Runner(bouncing_ball(), SimulationOptions(t_end=5.0), None)
    slots = runner.discrete.slots(runner.ca.locations["fall"])
    h, x0, v0, X = 0.1, 0.08735884861959974, -0.6266584785762226, 0.8407570718751697
    Q = np.array([[v0, -4.905 * h, 0.0, 0.0], [-9.81, 0.0, 0.0, 0.0]])
    step = SimpleNamespace(h=h, t_old=1.0, Q=Q, y_old=np.array([x0, v0]))
    found = affine_steps.slot_polys(slots, step, X)
    assert found is not None
    polys, _, _ = found
    for i, atom in enumerate(slots.atoms):
        if atom.text in ("x >= 0", "x <= 0"):
            span = polys[i]
            assert isinstance(span, affine_steps.SlotSpan)
            assert span.direction == (-1 if atom.text == "x >= 0" else 1)
            sign = 1.0 if atom.text == "x >= 0" else -1.0
            xs = np.linspace(0.0, X, 201)
            values = sign * (x0 + h * (v0 * xs - 4.905 * h * xs**2))
            assert span.lo <= values.min() and values.max() <= span.hi
