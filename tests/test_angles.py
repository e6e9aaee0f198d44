"""Shared angle helpers."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.angles import half_turn_near, min_jerk_blend, unwrap_near, wrap_half_turn


@pytest.mark.parametrize(
    ("angle", "reference", "expected"),
    [(3.1, -3.1, 3.1 - 2 * np.pi), (0.2, 6.4, 0.2 + 2 * np.pi), (-1.0, -1.0, -1.0)],
)
def test_unwrap_near_takes_the_short_way(angle: float, reference: float, expected: float) -> None:
    assert unwrap_near(angle, reference) == pytest.approx(expected)


def test_half_turn_near_and_wrap_half_turn() -> None:
    assert half_turn_near(np.pi - 0.1, 0.0) == pytest.approx(-0.1)
    assert half_turn_near(0.3, np.pi) == pytest.approx(np.pi + 0.3)
    wrapped = wrap_half_turn(np.array([np.pi / 2, -np.pi / 2, 2.0, -2.0]))
    np.testing.assert_allclose(wrapped, [np.pi / 2, np.pi / 2, 2.0 - np.pi, np.pi - 2.0])


def test_min_jerk_blend_endpoints_and_derivatives() -> None:
    s = np.linspace(0.0, 1.0, 2001)
    value, rate, curvature = min_jerk_blend(s)
    assert value[0] == 0.0 and value[-1] == 1.0
    assert rate[0] == rate[-1] == 0.0 and curvature[0] == curvature[-1] == 0.0
    np.testing.assert_allclose(np.gradient(value, s)[1:-1], rate[1:-1], atol=1e-5)
    np.testing.assert_allclose(np.gradient(rate, s)[1:-1], curvature[1:-1], atol=1e-4)
