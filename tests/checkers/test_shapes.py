"""Ink traces against a star and a circle: good drawings pass, plausible wrong ones fail."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from langmp.checkers.shapes import match_circle, match_star, star_template
from langmp.errors import InvalidInputError

RNG = np.random.default_rng(0)
CENTER = np.array([0.5, 0.1])


def _jitter(points: np.ndarray, sigma_m: float = 0.002) -> np.ndarray:
    return points + RNG.normal(0.0, sigma_m, points.shape)


def _circle(radius_m: float, start: float = 0.0, stop: float = 2 * np.pi) -> np.ndarray:
    t = np.linspace(start, stop, 300)
    return CENTER + radius_m * np.column_stack((np.cos(t), np.sin(t)))


def _polygon_star(points: int, inner: float) -> np.ndarray:
    angles = np.arange(2 * points) * np.pi / points
    radii = np.where(np.arange(2 * points) % 2 == 0, 0.08, inner * 0.08)
    corners = np.column_stack((radii * np.cos(angles), radii * np.sin(angles)))
    closed = np.vstack((corners, corners[:1]))
    return CENTER + np.vstack(
        [a + (b - a) * t for a, b in itertools.pairwise(closed) for t in np.linspace(0, 1, 30)]
    )


def test_a_drawn_star_at_any_rotation_passes() -> None:
    for rotation in np.radians(np.arange(0.0, 72.0, 9.0)):
        assert match_star(_jitter(star_template(CENTER, 0.08, rotation))).passed, rotation
    star = _jitter(star_template(CENTER, 0.08, 0.4))
    assert match_star(np.column_stack((star, np.zeros(len(star))))).passed  # (N, 3) traces


@pytest.mark.parametrize(
    "wrong",
    [
        _circle(0.08),
        np.column_stack((np.linspace(0.4, 0.6, 100), np.full(100, 0.1))),
        CENTER + RNG.uniform(-0.08, 0.08, (200, 2)),
        _polygon_star(4, 0.382),
        star_template(CENTER, 0.08, 0.0)[:200],
    ],
    ids=["circle", "line", "scribble", "four-pointed star", "half a star"],
)
def test_wrong_drawings_are_not_a_star(wrong: np.ndarray) -> None:
    assert not match_star(wrong).passed


def test_a_drawn_circle_passes() -> None:
    match = match_circle(_jitter(_circle(0.06)))
    assert match.passed
    assert match.radius_m == pytest.approx(0.06, abs=0.003)


@pytest.mark.parametrize(
    "wrong",
    [
        CENTER
        + np.vstack(
            [
                np.column_stack((np.linspace(-0.05, 0.05, 50), np.full(50, s * 0.05)))
                for s in (-1, 1)
            ]
            + [
                np.column_stack((np.full(50, s * 0.05), np.linspace(-0.05, 0.05, 50)))
                for s in (-1, 1)
            ]
        ),
        _circle(0.06, 0.0, np.pi),
        star_template(CENTER, 0.08, 0.0),
    ],
    ids=["square", "half circle arc", "star"],
)
def test_wrong_drawings_are_not_a_circle(wrong: np.ndarray) -> None:
    assert not match_circle(wrong).passed


def test_too_few_points_fail_and_bad_arrays_are_refused() -> None:
    assert not match_circle(CENTER[None, :]).passed
    assert not match_star(np.zeros((3, 2))).passed
    with pytest.raises(InvalidInputError, match="trace"):
        match_star(np.array([1.0, 2.0]))
