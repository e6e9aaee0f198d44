"""Per-object pose from its robot-frame points: center, top height, oriented box and yaw.

The yaw comes from the top-down footprint's convex hull, which is what a top-down grasp aligns
with. A box looks the same turned by pi, so yaw lies in (-pi/2, pi/2]; it is measured about +z
from +x to the footprint's long side.

Yaw rule: the minimum-area rectangle (rotating calipers) fixes the yaw of rectangular
footprints, whose bounding box grows at least twofold when turned 45 degrees (``spread`` >= 2;
~1.7 once pixelated). When the spread is below ``RECTANGLE_MIN_SPREAD`` the footprint is
nearly round (a mug: a disk with a handle), every rectangle fits about as well, and the smallest
one sits on an arbitrary hull edge ~30-45 degrees off; then the yaw is the major principal axis
of the hull polygon's area (its second moments), which the handle decides. The principal axis
also serves elongated footprints (major / minor moment >= ``ELONGATED_MIN_INERTIA_RATIO``, a
length at least twice the width), whose whole outline decides it: the smallest rectangle of a
spoon (a thin handle with a wide bowl at one end) tilts a few degrees toward the bowl.

Roundness rule: an object is round (``yaw_rad`` None) when its footprint is nearly square
(long side / short side of the minimum rectangle <= ``ROUND_MAX_ASPECT``), turning it
changes its bounding box little (largest / smallest bounding-box area over all yaws
<= ``ROUND_MAX_SPREAD``), and its hull's area is spread about evenly (major / minor second
moment <= ``ROUND_MAX_INERTIA_RATIO``, which a mug's handle exceeds). A disk's box is the same at
every yaw (spread 1; a pixelated disk stays under ~1.15), while any rectangle's box at 45
degrees off its sides is at least twice its own area, so a square box keeps its yaw and a can
does not. The spread is used rather than the hull's fill of its rectangle because pixelation
pushes a small disk's fill (ideally pi/4) toward a square's.

Round objects seen from the side show only their near half: the middle of the visible points
lies toward the camera. With the camera position given, their center is placed one radius
(half the footprint's width across the horizontal viewing ray, where the outline is whole)
beyond the nearest visible point along that ray.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Final

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from langmp.angles import wrap_half_turn
from langmp.arrays import FloatArray
from langmp.errors import InvalidInputError

ROUND_MAX_ASPECT: Final = 1.2
ROUND_MAX_SPREAD: Final = 1.35
ROUND_MAX_INERTIA_RATIO: Final = ROUND_MAX_ASPECT**2
"""An ellipse of aspect a has second-moment ratio a^2: the same bound as the aspect's."""
RECTANGLE_MIN_SPREAD: Final = 1.5
ELONGATED_MIN_INERTIA_RATIO: Final = 4.0
"""A rectangle's major / minor second moment is (length / width)^2: 4 means twice as long."""
DISK_MIN_ARC_VERTICES: Final = 6
DISK_MIN_ARC_RAD: Final = np.radians(120.0)
DISK_MAX_RESIDUAL: Final = 0.05
"""RMS distance of the arc from its circle, as a share of the radius."""
DISK_OUTSIDE_MARGIN: Final = 0.1
DISK_OUTSIDE_MARGIN_M: Final = 0.004
DISK_MAX_OUTSIDE_SHARE: Final = 0.005
ARC_SAMPLES: Final = 64
DISK_MAX_FILL: Final = 0.9
"""A disk, whole or cut by a chord, fills at most pi/4 of its minimum rectangle (~0.85 once
pixelated); footprints that fill more are not tried as disks, which saves the fit for boxes."""
DISK_MAX_WIDTH_MISMATCH: Final = 0.15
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
    For round objects seen from the side it is the disk's center (see the module docstring).
    ``extent_m`` is (length along yaw, width across it, height); (diameter, diameter, height)
    for round objects. ``footprint_fill`` (hull area over rectangle area), ``footprint_spread``
    and ``footprint_inertia_ratio`` (see the rules) describe the shape.
    """

    position_m: FloatArray = field(repr=False)
    top_height_m: float
    bottom_height_m: float
    extent_m: FloatArray = field(repr=False)
    yaw_rad: float | None
    footprint_fill: float
    footprint_spread: float
    n_points: int
    footprint_inertia_ratio: float = 1.0


def _next(values: FloatArray) -> FloatArray:
    """``values`` shifted so row i holds row i + 1 (cyclic): ``np.roll(values, -1, 0)``, faster."""
    return np.concatenate((values[1:], values[:1]))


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
    edges = _next(octagon) - octagon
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
    return 0.5 * abs(float(np.dot(x, _next(y)) - np.dot(y, _next(x))))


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
    edges = _next(hull_m) - hull_m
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
    (u_lo, v_lo), (u_hi, v_hi) = np.percentile(
        np.column_stack((u, v)), [trim_percent, 100.0 - trim_percent], axis=0
    )
    center = np.array(
        [
            0.5 * (u_lo + u_hi) * cos - 0.5 * (v_lo + v_hi) * sin,
            0.5 * (u_lo + u_hi) * sin + 0.5 * (v_lo + v_hi) * cos,
        ]
    )
    return Rectangle(center, float(u_hi - u_lo), float(v_hi - v_lo), yaw_rad)


def principal_axis(hull_m: FloatArray) -> tuple[float, float]:
    """Yaw of the major principal axis of a convex polygon's area, and major / minor moment.

    Exact second moments of the polygon (Green's theorem over its edges), so the density of the
    visible points does not matter, only the outline. Degenerate polygons (no area) give the
    direction of their longest extent and an infinite ratio.
    """
    area = polygon_area_m2(hull_m)
    if hull_m.shape[0] < 3 or area <= 1e-12:
        centered = hull_m - hull_m.mean(axis=0)
        if not np.any(centered):
            return 0.0, np.inf
        _, _, vt = np.linalg.svd(centered, full_matrices=False)
        return float(wrap_half_turn(np.arctan2(vt[0, 1], vt[0, 0]))), np.inf
    x0, y0 = hull_m[:, 0], hull_m[:, 1]
    x1, y1 = _next(x0), _next(y0)
    cross = x0 * y1 - x1 * y0
    signed = 0.5 * float(cross.sum())
    cx = float(((x0 + x1) * cross).sum()) / (6 * signed)
    cy = float(((y0 + y1) * cross).sum()) / (6 * signed)
    x0, x1, y0, y1 = x0 - cx, x1 - cx, y0 - cy, y1 - cy
    sxx = float(((x0 * x0 + x0 * x1 + x1 * x1) * cross).sum()) / 12
    syy = float(((y0 * y0 + y0 * y1 + y1 * y1) * cross).sum()) / 12
    sxy = float(((x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * cross).sum()) / 24
    eigenvalues, eigenvectors = np.linalg.eigh(np.array([[sxx, sxy], [sxy, syy]]) / signed)
    major = eigenvectors[:, 1]
    ratio = float(eigenvalues[1] / eigenvalues[0]) if eigenvalues[0] > 0 else np.inf
    return float(wrap_half_turn(np.arctan2(major[1], major[0]))), ratio


def is_round(rectangle: Rectangle, spread: float, inertia_ratio: float = 1.0) -> bool:
    """Apply the module's roundness rule to a footprint rectangle, area spread, moment ratio."""
    if rectangle.width_m <= 0.0:
        return False
    aspect = rectangle.length_m / rectangle.width_m
    return (
        aspect <= ROUND_MAX_ASPECT
        and spread <= ROUND_MAX_SPREAD
        and inertia_ratio <= ROUND_MAX_INERTIA_RATIO
    )


def footprint_yaw(rectangle: Rectangle, spread: float, hull_m: FloatArray) -> tuple[float, float]:
    """The yaw rule of the module docstring, and the hull's second-moment ratio."""
    axis_rad, ratio = principal_axis(hull_m)
    if ratio >= ELONGATED_MIN_INERTIA_RATIO or spread < RECTANGLE_MIN_SPREAD:
        return axis_rad, ratio
    return rectangle.yaw_rad, ratio


@dataclass(frozen=True)
class DiskFit:
    """A circle fitted to the camera-facing arc of a footprint's hull, and how well it fits.

    ``residual_rms_m`` is the RMS distance of points spread along the arc from the circle;
    ``arc_rad`` the angle the arc spans about the center; ``outside_share`` the share of
    footprint points beyond the circle by more than ``DISK_OUTSIDE_MARGIN`` of the radius (at
    least ``DISK_OUTSIDE_MARGIN_M``); ``width_ratio`` the radius over half the hull's width
    across the horizontal viewing ray (a disk's outline is whole across the ray).
    """

    center_m: FloatArray = field(repr=False)
    radius_m: float
    residual_rms_m: float
    arc_rad: float
    outside_share: float
    width_ratio: float
    n_arc: int

    @property
    def is_disk(self) -> bool:
        """Whether the footprint is a disk seen partly: the partial-view roundness rule."""
        return (
            self.n_arc >= DISK_MIN_ARC_VERTICES
            and self.arc_rad >= DISK_MIN_ARC_RAD
            and self.residual_rms_m <= DISK_MAX_RESIDUAL * self.radius_m
            and self.outside_share <= DISK_MAX_OUTSIDE_SHARE
            and abs(self.width_ratio - 1.0) <= DISK_MAX_WIDTH_MISMATCH
        )


def fit_circle(points_m: FloatArray, iterations: int = 4) -> tuple[FloatArray, float]:
    """Least-squares circle through 2D points (M, 2), M >= 3: algebraic (Kasa) start, then
    Gauss-Newton on the geometric distances, which removes the algebraic fit's short-arc bias.
    Collinear points give a NaN center and an infinite radius."""
    x, y = points_m[:, 0], points_m[:, 1]
    design = np.column_stack((2 * x, 2 * y, np.ones_like(x)))
    try:
        solution = np.linalg.solve(design.T @ design, design.T @ (x * x + y * y))
        center: FloatArray = np.array(solution[:2], dtype=np.float64)
        radius = float(np.sqrt(max(float(solution[2] + center @ center), 0.0)))
        jacobian = np.empty((points_m.shape[0], 3))
        jacobian[:, 2] = -1.0
        for _ in range(iterations):
            offset = points_m - center
            distance = np.maximum(np.hypot(offset[:, 0], offset[:, 1]), 1e-12)
            jacobian[:, :2] = -offset / distance[:, None]
            step = np.linalg.solve(jacobian.T @ jacobian, jacobian.T @ (radius - distance))
            center = center + step[:2]
            radius += float(step[2])
    except np.linalg.LinAlgError:  # collinear points: no circle, or one of infinite radius
        return np.full(2, np.nan), np.inf
    return center, abs(radius)


def fit_disk(
    points_xy_m: FloatArray,
    hull_m: FloatArray,
    camera_position_m: FloatArray,
) -> DiskFit | None:
    """Fit a circle to the hull edges that face the camera (the outline the camera sees whole).

    None when fewer than 3 vertices face the camera or the camera is straight above the object.
    """
    camera_xy = np.asarray(camera_position_m, dtype=np.float64)[:2]
    ray = points_xy_m.mean(axis=0) - camera_xy
    ray_length = float(np.hypot(ray[0], ray[1]))
    if hull_m.shape[0] < 3 or ray_length < 1e-6:
        return None
    edges = _next(hull_m) - hull_m
    outward = np.column_stack((edges[:, 1], -edges[:, 0]))  # hull is counterclockwise
    facing = np.einsum("ij,ij->i", outward, camera_xy - (hull_m + 0.5 * edges)) > 0
    both_ends = facing | np.concatenate((facing[-1:], facing[:-1]))  # of every facing edge
    n_arc = int(np.count_nonzero(both_ends))
    if n_arc < 3:
        return None
    arc = _sample_edges(hull_m[facing], edges[facing])
    center, radius = fit_circle(arc)
    if not (np.all(np.isfinite(center)) and np.isfinite(radius) and radius > 0):
        return None
    offset = arc - center
    residual = float(np.sqrt(np.mean((np.hypot(offset[:, 0], offset[:, 1]) - radius) ** 2)))
    angles = np.sort(np.arctan2(offset[:, 1], offset[:, 0]))
    gaps = np.diff(np.concatenate((angles, angles[:1] + 2 * np.pi)))
    arc_rad = float(2 * np.pi - gaps.max())
    spread = points_xy_m - center
    margin = max(DISK_OUTSIDE_MARGIN * radius, DISK_OUTSIDE_MARGIN_M)
    outside = np.hypot(spread[:, 0], spread[:, 1]) > radius + margin
    across = hull_m @ (np.array([-ray[1], ray[0]]) / ray_length)
    half_width = 0.5 * float(across.max() - across.min())
    return DiskFit(
        center_m=center,
        radius_m=radius,
        residual_rms_m=residual,
        arc_rad=arc_rad,
        outside_share=float(np.mean(outside)),
        width_ratio=radius / half_width if half_width > 0 else np.inf,
        n_arc=n_arc,
    )


def _sample_edges(starts_m: FloatArray, edges_m: FloatArray) -> FloatArray:
    """``ARC_SAMPLES`` points spread evenly by length along the given edges.

    Fitting these rather than the hull's vertices matters: the corners of any rectangle lie on
    one circle, but the middles of its sides do not.
    """
    lengths = np.hypot(edges_m[:, 0], edges_m[:, 1])
    cumulative = np.concatenate(([0.0], np.cumsum(lengths)))
    if cumulative[-1] <= 0:
        return np.asarray(starts_m, dtype=np.float64)
    at = (np.arange(ARC_SAMPLES) + 0.5) / ARC_SAMPLES * cumulative[-1]
    edge = np.clip(np.searchsorted(cumulative, at, side="right") - 1, 0, len(lengths) - 1)
    t = (at - cumulative[edge]) / np.maximum(lengths[edge], 1e-12)
    return np.asarray(starts_m[edge] + t[:, None] * edges_m[edge], dtype=np.float64)


@dataclass(frozen=True)
class Footprint:
    """The top-down shape of an object: center (x, y), sides, yaw (None: round), and the
    measures the yaw and roundness rules use; ``disk_radius_m`` is set for partly seen disks."""

    center_m: FloatArray = field(repr=False)
    length_m: float
    width_m: float
    yaw_rad: float | None
    fill: float
    spread: float
    inertia_ratio: float
    disk_radius_m: float | None = None


def analyze_footprint(
    points_xy_m: FloatArray, camera_position_m: FloatArray | None, trim_percent: float
) -> Footprint:
    """Apply the module's yaw and roundness rules to the footprint points (N, 2)."""
    hull = convex_hull_2d(points_xy_m)
    rectangle, spread = footprint_rectangle(hull)
    fill = polygon_area_m2(hull) / rectangle.area_m2 if rectangle.area_m2 > 0 else 1.0
    yaw, inertia_ratio = footprint_yaw(rectangle, spread, hull)
    robust = robust_footprint(points_xy_m, yaw, trim_percent)
    length, width = rectangle.length_m, rectangle.width_m
    if yaw != rectangle.yaw_rad:  # sides along the principal axis, not the unused rectangle's
        length, width = max(robust.length_m, robust.width_m), min(robust.length_m, robust.width_m)
        if robust.width_m > robust.length_m:
            yaw = float(wrap_half_turn(yaw + np.pi / 2))
    measures = (float(fill), spread, inertia_ratio)
    disk = (
        fit_disk(points_xy_m, hull, camera_position_m) if (camera_position_m is not None) else None
    )
    if disk is not None and disk.is_disk:
        diameter = 2 * disk.radius_m
        return Footprint(disk.center_m, diameter, diameter, None, *measures, disk.radius_m)
    round_object = is_round(rectangle, spread, inertia_ratio)
    return Footprint(robust.center_m, length, width, None if round_object else yaw, *measures)


def hidden_underside_m(
    radius_m: float, center_m: FloatArray, camera_position_m: FloatArray
) -> float:
    """How high above its resting point a ball of ``radius_m`` shows its lowest visible point.

    Seen from elevation e the visible half of a sphere ends at the great circle facing away
    from the camera, whose lowest point lies radius * (1 - cos e) above the sphere's bottom.
    """
    offset = np.asarray(camera_position_m, dtype=np.float64) - center_m
    elevation = float(np.arctan2(offset[2], np.hypot(offset[0], offset[1])))
    return radius_m * (1.0 - np.cos(elevation))


def estimate_pose(
    points_base_m: FloatArray,
    *,
    table_height_m: float | None = None,
    snap_to_table_m: float = TABLE_SNAP_M,
    trim_percent: float = FOOTPRINT_TRIM_PERCENT,
    camera_position_m: FloatArray | None = None,
) -> ObjectPose:
    """Estimate an object's pose from its visible robot-frame points (N, 3), N >= 3.

    The bottom is the lowest robust visible point. When ``table_height_m`` is given and that
    point lies less than ``snap_to_table_m`` above the table, the object is taken to rest on the
    table and the bottom snaps to it: the lowest strip of a side is often hidden by a neighbor
    or lost to depth holes. The margin grows by the underside a ball hides from the camera: of
    the fitted radius for a partly seen disk (a ball, a fruit), else of half the smaller of
    footprint width and height (a bottle lying on its side curves away below its waist).
    Objects seen only from the top keep bottom = top, since nothing visible says how tall they
    are. ``camera_position_m`` (robot
    frame) lets round objects be centered on their hidden far half (module docstring).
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
    footprint = analyze_footprint(points[:, :2], camera_position_m, trim_percent)
    bottom, top = (
        float(h) for h in np.percentile(points[:, 2], [BOTTOM_PERCENTILE, TOP_PERCENTILE])
    )
    if table_height_m is not None:
        margin = snap_to_table_m
        if camera_position_m is not None:
            # a ball, or a cylinder lying on its side, hides its underside below its waist
            radius = footprint.disk_radius_m
            if radius is None:
                radius = 0.5 * min(top - table_height_m, footprint.width_m)
            middle = np.array([*footprint.center_m, 0.5 * (bottom + top)])
            margin += hidden_underside_m(max(radius, 0.0), middle, camera_position_m)
        if bottom - table_height_m < margin and table_height_m < top:
            bottom = min(bottom, table_height_m)
    center = np.array([footprint.center_m[0], footprint.center_m[1], 0.5 * (bottom + top)])
    extent = np.array([footprint.length_m, footprint.width_m, max(top - bottom, 0.0)])
    return ObjectPose(
        position_m=center,
        top_height_m=top,
        bottom_height_m=bottom,
        extent_m=extent,
        yaw_rad=footprint.yaw_rad,
        footprint_fill=footprint.fill,
        footprint_spread=footprint.spread,
        n_points=int(points.shape[0]),
        footprint_inertia_ratio=footprint.inertia_ratio,
    )
