"""Per-object pose from its robot-frame points: center, top height, oriented box and yaw.

The yaw comes from the minimum-area rectangle of the top-down footprint (rotating calipers on its
convex hull), which is what a top-down grasp aligns with. A box looks the same turned by pi, so
yaw lies in (-pi/2, pi/2]; it is measured about +z from +x to the rectangle's long side.

Roundness rule: an object is round (``yaw_rad`` None) when its footprint is nearly square
(long side / short side of the minimum rectangle <= ``ROUND_MAX_ASPECT``) and turning it
changes its bounding box little (largest / smallest bounding-box area over all yaws
<= ``ROUND_MAX_SPREAD``). A disk's box is the same at every yaw (spread 1; a pixelated disk
stays under ~1.15), while any rectangle's box at 45 degrees off its sides is at least twice its
own area (spread >= 2; ~1.7 once pixelated at 14 pixels a side), so a square box keeps its yaw
and a can does not. The spread is used rather than the hull's fill of
its rectangle because pixelation pushes a small disk's fill (ideally pi/4) toward a square's.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from langmp.errors import InvalidInputError

FloatArray = NDArray[np.float64]

ROUND_MAX_ASPECT: Final = 1.2
ROUND_MAX_SPREAD: Final = 1.35
TOP_PERCENTILE: Final = 95.0
BOTTOM_PERCENTILE: Final = 1.0
FOOTPRINT_TRIM_PERCENT: Final = 1.0
"""Share of footprint points ignored at each end when placing the center, against stray pixels."""
MIN_POINTS: Final = 3
TABLE_SNAP_M: Final = 0.02
"""A visible bottom this close above the table means the object rests on it."""


@dataclass(frozen=True)
class Rectangle:
    """A rectangle in the table plane: center (x_m, y_m), sides, and the yaw of ``length_m``."""

    center_m: FloatArray = field(repr=False)
    length_m: float
    width_m: float
    yaw_rad: float

    @property
    def area_m2(self) -> float:
        return self.length_m * self.width_m


@dataclass(frozen=True)
class ObjectPose:
    """Geometry of one object estimated from its visible points, robot frame, meters.

    ``position_m`` is the center of the oriented bounding box of the visible points: (x, y) the
    center of the footprint rectangle, z halfway between ``bottom_height_m`` and ``top_height_m``.
    ``extent_m`` is (length along yaw, width across it, height). ``footprint_fill`` (hull area
    over rectangle area) and ``footprint_spread`` (see the roundness rule) describe the shape.
    """

    position_m: FloatArray = field(repr=False)
    top_height_m: float
    bottom_height_m: float
    extent_m: FloatArray = field(repr=False)
    yaw_rad: float | None
    footprint_fill: float
    footprint_spread: float
    n_points: int


def wrap_half_turn(angle_rad: float | FloatArray) -> FloatArray:
    """Map angles to (-pi/2, pi/2], the range of a yaw with a half-turn symmetry."""
    wrapped = np.pi / 2 - np.mod(np.pi / 2 - np.asarray(angle_rad, dtype=np.float64), np.pi)
    return np.asarray(wrapped)


def _octagon_prefilter(points: FloatArray) -> FloatArray:
    """Drop points strictly inside the octagon of 8 extreme points (Akl-Toussaint).

    No such point can be a hull vertex, so the hull is unchanged and Qhull gets far fewer points.
    """
    x, y = points[:, 0], points[:, 1]
    keys = (x, x + y, y, y - x, -x, -x - y, -y, x - y)
    extremes = np.unique([int(np.argmax(k)) for k in keys])
    octagon = points[extremes]
    if octagon.shape[0] < 3:
        return points
    center = octagon.mean(axis=0)
    order = np.argsort(np.arctan2(octagon[:, 1] - center[1], octagon[:, 0] - center[0]))
    octagon = octagon[order]
    edges = np.roll(octagon, -1, axis=0) - octagon
    # Cross product of each edge with (point - edge start): > 0 means left of that edge (inside).
    cross = edges[:, 0][:, None] * (y[None, :] - octagon[:, 1][:, None]) - edges[:, 1][:, None] * (
        x[None, :] - octagon[:, 0][:, None]
    )
    inside = np.all(cross > 1e-12, axis=0)
    return points[~inside]


def convex_hull_2d(points_xy_m: FloatArray) -> FloatArray:
    """Convex hull vertices (M, 2), counterclockwise; degenerate inputs give their two extremes."""
    points = np.asarray(points_xy_m, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise InvalidInputError(f"points_xy_m must be (N, 2), got {points.shape}")
    if points.shape[0] == 0:
        raise InvalidInputError("cannot take the convex hull of zero points")
    if points.shape[0] >= 3:
        candidates = _octagon_prefilter(points) if points.shape[0] > 64 else points
        try:
            hull = ConvexHull(candidates)
            return candidates[hull.vertices]
        except QhullError:
            pass  # collinear or repeated points: fall through to the segment below
    centered = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centered, full_matrices=False)
    along = centered @ vt[0]
    return points[[int(np.argmin(along)), int(np.argmax(along))]]


def polygon_area_m2(vertices_m: FloatArray) -> float:
    """Area of a simple polygon (M, 2) by the shoelace formula."""
    if vertices_m.shape[0] < 3:
        return 0.0
    x, y = vertices_m[:, 0], vertices_m[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _box_areas(hull_m: FloatArray, angles_rad: FloatArray) -> tuple[FloatArray, ...]:
    """Bounding-box area and ranges of the hull along and across each angle."""
    directions = np.column_stack((np.cos(angles_rad), np.sin(angles_rad)))
    normals = np.column_stack((-directions[:, 1], directions[:, 0]))
    u = directions @ hull_m.T  # (E, M): coordinate of each vertex along each direction
    v = normals @ hull_m.T
    u_min, u_max = u.min(axis=1), u.max(axis=1)
    v_min, v_max = v.min(axis=1), v.max(axis=1)
    return (u_max - u_min) * (v_max - v_min), u_min, u_max, v_min, v_max


COARSE_STEP_RAD: Final = np.radians(1.0)


def min_area_rectangle(hull_m: FloatArray) -> Rectangle:
    """Minimum-area enclosing rectangle of a convex polygon by rotating calipers."""
    return footprint_rectangle(hull_m)[0]


def footprint_rectangle(hull_m: FloatArray) -> tuple[Rectangle, float]:
    """Minimum-area rectangle of a convex polygon, and the spread of its bounding-box area.

    The optimal rectangle has one side on a hull edge, so only edge directions are candidates.
    To stay fast on hulls with hundreds of vertices, a 1-degree scan first finds the best few
    basins, and only the edge directions near them are evaluated exactly.
    """
    if hull_m.shape[0] == 1:
        return Rectangle(hull_m[0].copy(), length_m=0.0, width_m=0.0, yaw_rad=0.0), 1.0
    edges = np.roll(hull_m, -1, axis=0) - hull_m
    edge_angles = np.unique(np.mod(np.arctan2(edges[:, 1], edges[:, 0]), np.pi / 2))
    coarse = np.arange(0.0, np.pi / 2, COARSE_STEP_RAD)
    coarse_areas = _box_areas(hull_m, coarse)[0]
    if edge_angles.size > 32:
        best_coarse = coarse[np.argsort(coarse_areas)[:3]]
        gap = np.abs(np.mod(edge_angles[:, None] - best_coarse[None, :] + np.pi / 4, np.pi / 2))
        near = np.any(np.abs(gap - np.pi / 4) <= 2 * COARSE_STEP_RAD, axis=1)
        if np.any(near):
            edge_angles = edge_angles[near]
    areas, u_min, u_max, v_min, v_max = _box_areas(hull_m, edge_angles)
    best = int(np.argmin(areas))
    rectangle = _rectangle_from_ranges(
        float(edge_angles[best]),
        (float(u_min[best]), float(u_max[best])),
        (float(v_min[best]), float(v_max[best])),
    )
    spread = float(coarse_areas.max() / areas[best]) if areas[best] > 0 else np.inf
    return rectangle, spread


def _rectangle_from_ranges(
    angle_rad: float, u_range_m: tuple[float, float], v_range_m: tuple[float, float]
) -> Rectangle:
    """Build the rectangle spanned by ranges along ``angle_rad`` (u) and across it (v)."""
    cos, sin = np.cos(angle_rad), np.sin(angle_rad)
    u_mid = 0.5 * (u_range_m[0] + u_range_m[1])
    v_mid = 0.5 * (v_range_m[0] + v_range_m[1])
    center = np.array([u_mid * cos - v_mid * sin, u_mid * sin + v_mid * cos])
    side_u = u_range_m[1] - u_range_m[0]
    side_v = v_range_m[1] - v_range_m[0]
    if side_u >= side_v:
        return Rectangle(center, side_u, side_v, float(wrap_half_turn(angle_rad)))
    return Rectangle(center, side_v, side_u, float(wrap_half_turn(angle_rad + np.pi / 2)))


def robust_footprint(points_xy_m: FloatArray, yaw_rad: float, trim_percent: float) -> Rectangle:
    """Footprint rectangle at ``yaw_rad`` spanned by trimmed percentiles, against stray points."""
    cos, sin = np.cos(yaw_rad), np.sin(yaw_rad)
    u = points_xy_m[:, 0] * cos + points_xy_m[:, 1] * sin
    v = -points_xy_m[:, 0] * sin + points_xy_m[:, 1] * cos
    u_lo, u_hi = np.percentile(u, [trim_percent, 100.0 - trim_percent])
    v_lo, v_hi = np.percentile(v, [trim_percent, 100.0 - trim_percent])
    center = np.array(
        [
            0.5 * (u_lo + u_hi) * cos - 0.5 * (v_lo + v_hi) * sin,
            0.5 * (u_lo + u_hi) * sin + 0.5 * (v_lo + v_hi) * cos,
        ]
    )
    return Rectangle(center, float(u_hi - u_lo), float(v_hi - v_lo), yaw_rad)


def is_round(rectangle: Rectangle, spread: float) -> bool:
    """Apply the module's roundness rule to a footprint rectangle and its area spread."""
    if rectangle.width_m <= 0.0:
        return False
    aspect = rectangle.length_m / rectangle.width_m
    return aspect <= ROUND_MAX_ASPECT and spread <= ROUND_MAX_SPREAD


def estimate_pose(
    points_base_m: FloatArray,
    *,
    table_height_m: float | None = None,
    snap_to_table_m: float = TABLE_SNAP_M,
    trim_percent: float = FOOTPRINT_TRIM_PERCENT,
) -> ObjectPose:
    """Estimate an object's pose from its visible robot-frame points (N, 3), N >= 3.

    The bottom is the lowest robust visible point. When ``table_height_m`` is given and that
    point lies less than ``snap_to_table_m`` above the table, the object is taken to rest on the
    table and the bottom snaps to it: the lowest strip of a side is often hidden by a neighbor
    or lost to depth holes. Objects seen only from the top keep bottom = top, since nothing
    visible says how tall they are.
    """
    points = np.asarray(points_base_m, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InvalidInputError(f"points_base_m must be (N, 3), got {points.shape}")
    if points.shape[0] < MIN_POINTS:
        raise InvalidInputError(
            f"need at least {MIN_POINTS} points to estimate a pose, got {points.shape[0]}"
        )
    if not np.all(np.isfinite(points)):
        raise InvalidInputError("points_base_m holds NaN or inf; drop invalid depth first")
    z = points[:, 2]
    bottom, top = (float(h) for h in np.percentile(z, [BOTTOM_PERCENTILE, TOP_PERCENTILE]))
    if table_height_m is not None and bottom - table_height_m < snap_to_table_m:
        bottom = min(bottom, table_height_m) if table_height_m < top else bottom
    footprint = points[:, :2]
    hull = convex_hull_2d(footprint)
    rectangle, spread = footprint_rectangle(hull)
    hull_area = polygon_area_m2(hull)
    fill = hull_area / rectangle.area_m2 if rectangle.area_m2 > 0 else 1.0
    round_object = is_round(rectangle, spread)
    robust = robust_footprint(footprint, rectangle.yaw_rad, trim_percent)
    center = np.array([robust.center_m[0], robust.center_m[1], 0.5 * (bottom + top)])
    extent = np.array([rectangle.length_m, rectangle.width_m, max(top - bottom, 0.0)])
    return ObjectPose(
        position_m=center,
        top_height_m=top,
        bottom_height_m=bottom,
        extent_m=extent,
        yaw_rad=None if round_object else rectangle.yaw_rad,
        footprint_fill=float(fill),
        footprint_spread=spread,
        n_points=int(points.shape[0]),
    )
