"""Geometric end-effector paths for the rule-based planner, as pure functions of arrays.

A ``PathPlan`` is a list of waypoints (x, y, z, yaw) with arrival times and gripper events.
Between waypoints the path follows a minimum-jerk profile (at rest at each waypoint), which the
DMP reproduces within millimeters once its weights are fitted. Helpers build the motions the
planner needs: clearance over obstacles on a route, circles for wiping and stirring, and
polylines for drawing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from langmp.angles import min_jerk_blend
from langmp.arrays import FloatArray
from langmp.errors import InvalidInputError
from langmp.policy.subtask import Shape

PoseLike = Sequence[float] | FloatArray


@dataclass(frozen=True)
class GripperEvent:
    """At ``time_s`` the gripper is commanded to ``closure`` (0 open, 1 closed)."""

    time_s: float
    closure: float


@dataclass(frozen=True)
class PathPlan:
    """Waypoints (k, 4) of x_m, y_m, z_m, yaw_rad reached at ``times_s`` (k,), from 0."""

    times_s: FloatArray = field(repr=False)
    poses: FloatArray = field(repr=False)
    events: tuple[GripperEvent, ...] = ()
    linear: FloatArray | None = field(default=None, repr=False)
    """Per segment (k - 1,): True where the segment runs at constant speed (curves), else the
    segment is a rest-to-rest minimum-jerk move."""
    marks: tuple[tuple[int, str, float], ...] = ()
    """(waypoint index, what it is, tolerance m) of the waypoints a fitted DMP must pass within
    that distance (``fit_check``)."""

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1])

    @property
    def end(self) -> FloatArray:
        return self.poses[-1]


def sample_path(plan: PathPlan, n_samples: int = 201) -> FloatArray:
    """The path at ``n_samples`` uniform times over [0, duration]: (n_samples, 4)."""
    times = np.linspace(0.0, plan.duration_s, n_samples)
    out = np.empty((n_samples, plan.poses.shape[1]))
    index = np.clip(
        np.searchsorted(plan.times_s, times, side="right") - 1, 0, len(plan.times_s) - 2
    )
    t0, t1 = plan.times_s[index], plan.times_s[index + 1]
    span = np.where(t1 > t0, t1 - t0, 1.0)
    fraction = np.clip((times - t0) / span, 0.0, 1.0)
    blend, _, _ = min_jerk_blend(fraction)
    if plan.linear is not None:
        blend = np.where(plan.linear[index], fraction, blend)
    out[:] = plan.poses[index] + (plan.poses[index + 1] - plan.poses[index]) * blend[:, None]
    return out


class PathBuilder:
    """Collects waypoints from a start pose; ``build`` returns the immutable ``PathPlan``."""

    def __init__(
        self, start: PoseLike, *, speed_m_s: float = 0.25, yaw_rate_rad_s: float = 1.2
    ) -> None:
        pose = np.asarray(start, dtype=np.float64)[:4]
        if pose.shape != (4,) or not np.all(np.isfinite(pose)):
            raise InvalidInputError(f"start must be (x, y, z, yaw) finite, got {start!r}")
        self.speed_m_s = speed_m_s
        self.yaw_rate_rad_s = yaw_rate_rad_s
        self._poses = [pose]
        self._times = [0.0]
        self._linear: list[bool] = []
        self._events: list[GripperEvent] = []
        self._marks: list[tuple[int, str, float]] = []

    @property
    def current(self) -> FloatArray:
        return self._poses[-1].copy()

    @property
    def time_s(self) -> float:
        return self._times[-1]

    def move_to(
        self, pose: PoseLike, *, speed_m_s: float | None = None, min_s: float = 0.5
    ) -> PathBuilder:
        """Go to ``pose`` at rest-to-rest minimum jerk whose peak speed is about ``speed_m_s``."""
        target = np.asarray(pose, dtype=np.float64)
        distance = float(np.linalg.norm(target[:3] - self._poses[-1][:3]))
        turn = abs(float(target[3] - self._poses[-1][3]))
        speed = speed_m_s or self.speed_m_s
        # a minimum-jerk segment peaks at 1.875 times its mean speed
        duration = max(min_s, 1.875 * distance / speed, 1.875 * turn / self.yaw_rate_rad_s)
        if distance < 1e-6 and turn < 1e-6:
            return self
        self._poses.append(target)
        self._times.append(self._times[-1] + duration)
        self._linear.append(False)
        return self

    def move_by(
        self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, **kw: float
    ) -> PathBuilder:
        return self.move_to(self.current + np.array([dx, dy, dz, 0.0]), **kw)

    def mark(self, name: str, tolerance_m: float) -> PathBuilder:
        """Name the last waypoint as one a fitted DMP must pass within ``tolerance_m``."""
        self._marks.append((len(self._poses) - 1, name, tolerance_m))
        return self

    def dwell(self, duration_s: float) -> PathBuilder:
        self._poses.append(self.current)
        self._times.append(self._times[-1] + duration_s)
        self._linear.append(False)
        return self

    def gripper(self, closure: float, settle_s: float = 0.6) -> PathBuilder:
        """Command the gripper here, then wait ``settle_s`` for the fingers."""
        self._events.append(GripperEvent(self.time_s, closure))
        return self.dwell(settle_s)

    def curve(self, points: FloatArray, *, speed_m_s: float) -> PathBuilder:
        """Trace ``points`` (m, 4) at constant speed (circles, strokes)."""
        for point in np.asarray(points, dtype=np.float64):
            distance = float(np.linalg.norm(point[:3] - self._poses[-1][:3]))
            if distance < 1e-9:
                continue
            self._poses.append(point)
            self._times.append(self._times[-1] + distance / speed_m_s)
            self._linear.append(True)
        return self

    def build(self) -> PathPlan:
        if len(self._poses) < 2:
            self.dwell(1.0)
        return PathPlan(
            np.asarray(self._times),
            np.vstack(self._poses),
            tuple(self._events),
            np.asarray(self._linear, dtype=bool),
            tuple(self._marks),
        )


def settle_gripper_events(plan: PathPlan, n_basis: int, settle_fraction: float = 0.1) -> PathPlan:
    """Stretch the waits after gripper events so the arm moves on only once the fingers are done.

    A DMP switches the gripper at basis centers (k / (n_basis - 1) of T), so an event is delayed
    to the next center; the wait after it must cover that delay plus ``settle_fraction`` T.
    """
    times = plan.times_s.copy()
    for _ in range(10):
        total = float(times[-1])
        spacing = total / (n_basis - 1)
        changed = False
        for event in plan.events:
            index = int(np.searchsorted(plan.times_s, event.time_s, side="left"))
            index = min(index, len(times) - 1)
            start = times[index]
            switch = np.ceil(start / spacing - 1e-9) * spacing
            ready = switch + settle_fraction * total
            if index + 1 < len(times) and times[index + 1] < ready - 1e-9:
                times[index + 1 :] += ready - times[index + 1]
                changed = True
        if not changed:
            break
    events = tuple(
        GripperEvent(
            float(times[min(int(np.searchsorted(plan.times_s, e.time_s)), len(times) - 1)]),
            e.closure,
        )
        for e in plan.events
    )
    return PathPlan(times, plan.poses, events, plan.linear, plan.marks)


def smooth_loop_samples(
    center_xy: FloatArray, radius_m: float, loops: float, n_points: int, phase_rad: float = 0.0
) -> FloatArray:
    """(n_points, 2) points on a circle, evenly spaced over ``loops`` turns from ``phase_rad``."""
    angles = phase_rad + np.linspace(0.0, 2 * np.pi * loops, n_points)
    return np.column_stack(
        (center_xy[0] + radius_m * np.cos(angles), center_xy[1] + radius_m * np.sin(angles))
    )


def shape_outline(shape: Shape, center_xy: FloatArray, size_m: float) -> FloatArray:
    """Stroke points (m, 2) of a shape centered at ``center_xy``, ``size_m`` across."""
    half = size_m / 2
    c = np.asarray(center_xy, dtype=np.float64)
    if shape is Shape.CIRCLE:
        return smooth_loop_samples(c, half, 1.0, 25)
    if shape in (Shape.SQUARE, Shape.RECTANGLE):
        corners = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1], [1, 1]], dtype=np.float64)
        return c + half * corners
    if shape is Shape.TRIANGLE:
        angles = np.pi / 2 + np.arange(4) * 2 * np.pi / 3
        return c + half * np.column_stack((np.cos(angles), np.sin(angles)))
    if shape is Shape.STAR:
        angles = np.pi / 2 + np.arange(6) * 4 * np.pi / 5
        return c + half * np.column_stack((np.cos(angles), np.sin(angles)))
    if shape in (Shape.ZIGZAG, Shape.WAVE):
        ys = np.linspace(half, -half, 6)
        xs = np.where(np.arange(6) % 2 == 0, -half / 2, half / 2)
        return c + np.column_stack((xs, ys))
    return c + np.array([[0.0, half], [0.0, -half]])


@dataclass(frozen=True)
class Obstacle:
    """A footprint disk (center, radius) and its top height, all meters; ``name`` for messages."""

    center_xy: FloatArray = field(repr=False)
    radius_m: float
    top_m: float
    name: str = ""


def distance_to_segment(point: FloatArray, a: FloatArray, b: FloatArray) -> float:
    """Distance (m) from ``point`` to the segment a-b in the plane."""
    ab = b - a
    length2 = float(ab @ ab)
    s = 0.0 if length2 < 1e-12 else float(np.clip((point - a) @ ab / length2, 0.0, 1.0))
    return float(np.linalg.norm(point - (a + s * ab)))


def route_top(
    a_xy: FloatArray,
    b_xy: FloatArray,
    obstacles: Sequence[Obstacle],
    corridor_m: float,
    table_height_m: float = 0.0,
) -> float:
    """Highest top (m) of the obstacles whose footprints come within ``corridor_m`` of a-b; the
    table's height when there are none."""
    tops = [
        o.top_m
        for o in obstacles
        if distance_to_segment(o.center_xy, a_xy, b_xy) <= o.radius_m + corridor_m
    ]
    return max(tops, default=table_height_m)
