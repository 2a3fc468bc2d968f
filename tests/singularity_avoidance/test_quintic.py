"""Tests of the quintic rest-to-rest polynomial."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from singularity_avoidance.quintic import Quintic, quintic_coefficients

values = st.floats(-5.0, 5.0, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(values, values, values, values, values, st.floats(0.1, 10.0))
def test_boundary_conditions(t0: float, p0: float, v0: float, a0: float, pf: float,
                             duration: float) -> None:
    q = Quintic(t0, p0, v0, a0, pf, duration)
    np.testing.assert_allclose(q.evaluate(t0), (p0, v0, a0), atol=1e-9)
    c = q.coefficients
    tau = duration
    end = (np.polynomial.polynomial.polyval(tau, c),
           np.polynomial.polynomial.polyval(tau, c[1:] * np.arange(1, 6)),
           np.polynomial.polynomial.polyval(tau, c[2:] * np.array([2, 6, 12, 20])))
    scale = 1.0 + abs(p0) + abs(pf) + abs(v0) * tau + abs(a0) * tau**2
    np.testing.assert_allclose(end, (pf, 0.0, 0.0), atol=1e-9 * scale / min(1.0, tau**2))
    assert q.evaluate(q.t_end + 1.0) == (pf, 0.0, 0.0)


def test_symmetric_rest_to_rest() -> None:
    q = Quintic(t0=1.0, p0=0.0, v0=0.0, a0=0.0, pf=2.0, duration=4.0)
    assert q.position(3.0) == pytest.approx(1.0)
    assert q.velocity(3.0) == pytest.approx(1.875 * 2.0 / 4.0)
    assert q.acceleration(3.0) == pytest.approx(0.0, abs=1e-12)
    assert q.position(0.0) == 0.0  # clamps before t0


def test_derivatives_match_finite_differences() -> None:
    q = Quintic(t0=0.0, p0=0.3, v0=-0.2, a0=0.1, pf=1.0, duration=2.0)
    t = np.linspace(0.1, 1.9, 7)
    h = 1e-5
    _, v, a = q.sample(t)
    np.testing.assert_allclose(v, (q.sample(t + h)[0] - q.sample(t - h)[0]) / (2 * h),
                               atol=1e-8)
    np.testing.assert_allclose(a, (q.sample(t + h)[1] - q.sample(t - h)[1]) / (2 * h),
                               atol=1e-8)


def test_invalid_duration() -> None:
    with pytest.raises(ValueError, match="duration"):
        quintic_coefficients(0.0, 0.0, 0.0, 1.0, 0.0)
