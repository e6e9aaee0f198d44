"""Compare an ink trace (points where a marker tip or the closed fingers touched the table) with
a shape: a five-pointed star or a circle, at whatever position, size and rotation it was drawn.

Distances are normalised by the drawn shape's radius, so the tolerances hold at any size.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.errors import InvalidInputError

STAR_INNER_RATIO: Final = 0.382
"""Inner to outer vertex radius of a regular pentagram ({5/2}: 1 / phi^2)."""
STAR_MAX_MEAN_DISTANCE: Final = 0.08
"""Largest mean distance between trace and star template (both ways), per outer radius."""
STAR_MIN_COVERAGE: Final = 0.9
"""Share of the template within ``COVERAGE_RADIUS`` of the trace."""
COVERAGE_RADIUS: Final = 0.12
"""Per shape radius: how close the trace must pass to a template point to cover it."""
CIRCLE_MAX_RMS: Final = 0.05
"""Largest RMS radial deviation of the trace from the fitted circle, per radius."""
CIRCLE_MAX_DEVIATION: Final = 0.15
"""Largest single radial deviation, per radius (a square's corners stick out by 0.26)."""
CIRCLE_MIN_COVERAGE: Final = 0.9
"""Share of the 36 ten-degree sectors around the centre that the trace passes through."""
MIN_POINTS: Final = 10


@dataclass(frozen=True)
class ShapeMatch:
    """How well a trace matches a shape; ``passed`` applies the documented tolerances."""

    passed: bool
    radius_m: float
    mean_distance: float
    """Mean trace-template distance (symmetric Chamfer), per radius."""
    max_distance: float
    """Largest distance from a trace point to the template (or radial deviation), per radius."""
    coverage: float
    """Share of the template (star) or of the angle around the centre (circle) drawn."""


def _points_xy(trace: FloatArray) -> FloatArray:
    points = np.asarray(trace, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] < 2 or not np.all(np.isfinite(points)):
        raise InvalidInputError(f"a trace is an (N, 2) or (N, 3) finite array, got {points.shape}")
    return points[:, :2]


def star_template(
    center_xy_m: FloatArray, outer_radius_m: float, rotation_rad: float, n: int = 400
) -> FloatArray:
    """``n`` points (n, 2) evenly along the outline of a five-pointed star."""
    angles = rotation_rad + np.pi / 2 + np.arange(10) * np.pi / 5
    radii = np.where(np.arange(10) % 2 == 0, outer_radius_m, STAR_INNER_RATIO * outer_radius_m)
    corners = np.column_stack((radii * np.cos(angles), radii * np.sin(angles)))
    closed = np.vstack((corners, corners[:1]))
    lengths = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.linspace(0.0, lengths.sum(), n, endpoint=False)
    cumulative = np.concatenate(([0.0], np.cumsum(lengths)))
    k = np.searchsorted(cumulative, s, side="right") - 1
    t = (s - cumulative[k]) / lengths[k]
    outline = closed[k] + t[:, None] * (closed[k + 1] - closed[k])
    return np.asarray(outline + np.asarray(center_xy_m)[None, :2])


def _distances(a: FloatArray, b: FloatArray) -> FloatArray:
    """Distance (len(a),) from each point of ``a`` to the nearest point of ``b``."""
    return np.asarray(np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2), axis=1))


def match_star(trace: FloatArray) -> ShapeMatch:
    """Best match of ``trace`` to a five-pointed star centred on the trace's centroid, with outer
    radius the farthest trace point, over every rotation (1 degree steps). The centroid of ink
    laid evenly along a star's outline is the star's centre; its bounding box's centre is not
    (the two lower points stand 0.81 of the radius below it, the upper one 1.0 above)."""
    points = _points_xy(trace)
    if len(points) < MIN_POINTS:
        return ShapeMatch(False, 0.0, np.inf, np.inf, 0.0)
    center = points.mean(axis=0)
    radius = float(np.max(np.linalg.norm(points - center, axis=1)))
    if radius <= 0:
        return ShapeMatch(False, 0.0, np.inf, np.inf, 0.0)
    best: ShapeMatch | None = None
    for rotation in np.radians(np.arange(0.0, 72.0, 1.0)):
        template = star_template(center, radius, float(rotation))
        to_template = _distances(points, template) / radius
        to_trace = _distances(template, points) / radius
        mean = float((to_template.mean() + to_trace.mean()) / 2)
        if best is None or mean < best.mean_distance:
            coverage = float(np.mean(to_trace <= COVERAGE_RADIUS))
            passed = mean <= STAR_MAX_MEAN_DISTANCE and coverage >= STAR_MIN_COVERAGE
            best = ShapeMatch(passed, radius, mean, float(to_template.max()), coverage)
    assert best is not None
    return best


def match_circle(trace: FloatArray) -> ShapeMatch:
    """Least-squares circle (Kasa fit) through ``trace``: round enough and all the way round."""
    points = _points_xy(trace)
    if len(points) < MIN_POINTS:
        return ShapeMatch(False, 0.0, np.inf, np.inf, 0.0)
    a = np.column_stack((2 * points, np.ones(len(points))))
    b = np.sum(points**2, axis=1)
    (cx, cy, c), *_ = np.linalg.lstsq(a, b, rcond=None)
    radius = float(np.sqrt(max(c + cx**2 + cy**2, 0.0)))
    if radius <= 0:
        return ShapeMatch(False, 0.0, np.inf, np.inf, 0.0)
    offset = points - [cx, cy]
    deviation = np.abs(np.linalg.norm(offset, axis=1) - radius) / radius
    sectors = np.floor((np.arctan2(offset[:, 1], offset[:, 0]) + np.pi) / (2 * np.pi) * 36)
    coverage = len(np.unique(np.clip(sectors, 0, 35))) / 36
    rms = float(np.sqrt(np.mean(deviation**2)))
    passed = (
        rms <= CIRCLE_MAX_RMS
        and float(deviation.max()) <= CIRCLE_MAX_DEVIATION
        and coverage >= CIRCLE_MIN_COVERAGE
    )
    return ShapeMatch(passed, radius, rms, float(deviation.max()), coverage)
