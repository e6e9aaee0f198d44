"""LMP-Adapt's reactive layer: lift the running motion over an obstacle at the look that sees it.

The model's re-generation takes its latency (a second or more); an obstacle that appears on the
path cannot wait for it. At every look, each object the motion was not planned around (new in
the scene, or moved ``MOVED_M``) that the subtask does not act on is checked against the rest of
the reference: wherever the hand's or the held object's footprint comes within ``MARGIN_M`` of
the object's, the lowest carried point must pass ``MARGIN_M`` above its top. The lift that
needs is added to z as an online deformation of the DMP's rollout: a minimum-jerk rise that
starts at this tick (zero lift, velocity and acceleration, so the reference stays continuous),
holds over the obstacle and comes down before the goal, with its peak acceleration within
``LIFT_ACCEL_M_S2``. The envelope checks the result like any other replacement.

The deformation rides on every later replacement (a moved goal, new weights) until the model's
own motion, asked for after the obstacle was seen, clears it alone, or the obstacle is seen gone.
An obstacle that stands where the motion ends (its footprint over the goal) is not lifted over:
the subtask has to go there, and the re-generation decides how.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Final

import numpy as np

from langmp.angles import min_jerk_blend
from langmp.arrays import FloatArray
from langmp.constants import YAW, Z
from langmp.perception.scene import SceneObject, SceneState
from langmp.robot import ToolGeometry
from langmp.trajectory import CartesianTrajectory

MARGIN_M: Final = 0.03
"""Gap kept between the obstacle and the hand or what it holds, in the plane and above."""
MOVED_M: Final = 0.05
"""How far an object must have moved since the motion was planned to be looked at again."""
LIFT_ACCEL_M_S2: Final = 4.0
"""Peak acceleration of the lift alone: a third of the envelope's 12 m/s^2."""
LIFT_RAMP_S: Final = 0.6
"""Duration of a rise or descent when there is time for it (shorter ones up to the limit)."""
NEEDS_NO_LIFT_M: Final = 0.005
"""A lift below this is none (the model's own motion clears the obstacle)."""
_MIN_JERK_PEAK_ACCEL: Final = 10.0 / math.sqrt(3.0)
"""Peak of the minimum-jerk blend's second derivative: h / tau^2 times this."""


@dataclass(frozen=True)
class Footprint:
    """A rectangle that moves with the tool: center offset (2,) m and yaw offset (rad) in the
    tool's yaw frame, half-sizes (2,) m along and across that yaw."""

    offset_m: FloatArray = field(repr=False)
    half_size_m: FloatArray = field(repr=False)
    yaw_offset_rad: float = 0.0


@dataclass(frozen=True)
class Carried:
    """What the arm moves through the scene: the hand's and the held object's footprints, and
    how far the lowest of them reaches below the tool point (m)."""

    footprints: tuple[Footprint, ...]
    below_tool_m: float

    @classmethod
    def of(cls, scene: SceneState, tool: ToolGeometry) -> Carried:
        """The hand (its width spans the closing direction, base y at yaw 0) and, while it
        holds one, the held object as grasped."""
        hand = Footprint(np.zeros(2), np.array([tool.hand_depth_m, tool.hand_width_m]) / 2)
        below = tool.finger_below_tcp_m
        held = scene.held_object
        if held is None or held not in scene.names:
            return cls((hand,), below)
        obj = scene.get(held)
        grasp = scene.grasp
        offset = np.zeros(2) if grasp is None else np.asarray(grasp.offset_m[:2], dtype=np.float64)
        yaw_offset = 0.0 if grasp is None or grasp.yaw_offset_rad is None else grasp.yaw_offset_rad
        size = np.asarray(obj.extent_m[:2], dtype=np.float64) / 2
        tool_z = float(scene.end_effector.position_m[Z])
        return cls(
            (hand, Footprint(offset, size, float(yaw_offset))),
            max(below, tool_z - obj.bottom_m),
        )


def planar_gap_m(poses: FloatArray, carried: Carried, obstacle: SceneObject) -> FloatArray:
    """Gap (N,) m in the plane between what the arm carries at each pose (N, >=4: x, y, z,
    yaw) and ``obstacle``'s footprint (a disk around its box); < 0 where they overlap."""
    center = np.asarray(obstacle.position_m[:2], dtype=np.float64)
    radius = obstacle.footprint_radius_m
    yaw = poses[:, YAW]
    gaps = np.full(len(poses), np.inf)
    for rect in carried.footprints:
        c, s = np.cos(yaw), np.sin(yaw)
        middle = poses[:, :2] + np.stack(
            (
                c * rect.offset_m[0] - s * rect.offset_m[1],
                s * rect.offset_m[0] + c * rect.offset_m[1],
            ),
            axis=1,
        )
        heading = yaw + rect.yaw_offset_rad
        ch, sh = np.cos(heading), np.sin(heading)
        d = center - middle
        along = np.abs(ch * d[:, 0] + sh * d[:, 1]) - rect.half_size_m[0]
        across = np.abs(-sh * d[:, 0] + ch * d[:, 1]) - rect.half_size_m[1]
        outside = np.hypot(np.maximum(along, 0.0), np.maximum(across, 0.0))
        inside = np.minimum(np.maximum(along, across), 0.0)
        gaps = np.minimum(gaps, outside + inside - radius)
    return gaps


def lift_needed_m(
    poses: FloatArray, carried: Carried, obstacles: Iterable[SceneObject]
) -> FloatArray:
    """How far (N,) m each pose must rise for the carried footprints to pass ``MARGIN_M`` over
    every obstacle they come within ``MARGIN_M`` of in the plane (0 elsewhere)."""
    need = np.zeros(len(poses))
    lowest = poses[:, Z] - carried.below_tool_m
    for obstacle in obstacles:
        near = planar_gap_m(poses, carried, obstacle) < MARGIN_M
        short = float(obstacle.top_height_m) + MARGIN_M - lowest
        need = np.maximum(need, np.where(near, np.maximum(short, 0.0), 0.0))
    return need


@dataclass(frozen=True)
class Lift:
    """A smooth rise of z over [rise_start_s, rise_start_s + rise_s] to ``height_m``, held, then a
    descent over [fall_start_s, fall_start_s + fall_s]; times on the reference's clock."""

    height_m: float
    rise_start_s: float
    rise_s: float
    fall_start_s: float
    fall_s: float

    def at(self, times_s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Lift (m), its velocity (m/s) and acceleration (m/s^2) at ``times_s``."""
        up, up_d, up_dd = min_jerk_blend((times_s - self.rise_start_s) / self.rise_s)
        down, down_d, down_dd = min_jerk_blend((times_s - self.fall_start_s) / self.fall_s)
        h = self.height_m
        return (
            h * (up - down),
            h * (up_d / self.rise_s - down_d / self.fall_s),
            h * (up_dd / self.rise_s**2 - down_dd / self.fall_s**2),
        )

    @property
    def peak_s(self) -> float:
        return self.rise_start_s + self.rise_s


def ramp_s(height_m: float) -> float:
    """The shortest rise of ``height_m`` whose peak acceleration is ``LIFT_ACCEL_M_S2``."""
    return math.sqrt(_MIN_JERK_PEAK_ACCEL * height_m / LIFT_ACCEL_M_S2)


def plan_lift(rest: CartesianTrajectory, need_m: FloatArray) -> Lift | None:
    """The lift that gives ``rest`` (from its first sample, now) ``need_m`` wherever it can:
    risen by the first sample that needs it (or as fast as the limit allows), held to the last,
    down before the end. None if nothing needs a lift, or if the motion ends in need of one (the
    obstacle stands at the goal)."""
    needing = np.flatnonzero(need_m > NEEDS_NO_LIFT_M)
    if len(needing) == 0 or needing[-1] >= len(need_m) - 1:
        return None
    times = rest.times_s
    height = float(need_m.max())
    shortest = ramp_s(height)
    now, first, last, end = times[0], times[needing[0]], times[needing[-1]], times[-1]
    rise = max(shortest, min(LIFT_RAMP_S, first - now))
    fall = min(LIFT_RAMP_S, end - last)
    if fall < shortest:
        return None
    return Lift(height, max(now, first - rise), rise, last, fall)


def lifted(rest: CartesianTrajectory, lift: Lift) -> CartesianTrajectory:
    """``rest`` with ``lift`` added to its z, velocity and acceleration."""
    dz, dv, da = lift.at(rest.times_s)
    positions, velocities, accelerations = (
        rest.positions.copy(),
        rest.velocities.copy(),
        rest.accelerations.copy(),
    )
    positions[:, Z] += dz
    velocities[:, Z] += dv
    accelerations[:, Z] += da
    return CartesianTrajectory(rest.times_s, positions, velocities, accelerations)


def unplanned_objects(
    planned: SceneState, seen: SceneState, involved: Iterable[str]
) -> tuple[SceneObject, ...]:
    """The objects of ``seen`` the plan did not know where they are: new ones and those moved
    ``MOVED_M`` in the plane, less the held one and those the subtask acts on."""
    skip = set(involved) | {seen.held_object, planned.held_object}
    found = []
    for obj in seen.objects:
        if obj.name in skip:
            continue
        if obj.name not in planned.names:
            found.append(obj)
            continue
        before = planned.get(obj.name).position_m
        if float(np.linalg.norm(np.asarray(obj.position_m[:2]) - before[:2])) > MOVED_M:
            found.append(obj)
    return tuple(found)


@dataclass(frozen=True)
class Avoided:
    """An obstacle the reactive layer lifts over: as last seen, and when it was first seen (s,
    the motion's clock)."""

    obstacle: SceneObject
    seen_s: float


class ReactiveLift:
    """The obstacles the running motion is lifted over, and the lift they need."""

    def __init__(self, carried: Carried) -> None:
        self.carried = carried
        self.avoided: dict[str, Avoided] = {}

    def threats(
        self, objects: Iterable[SceneObject], rest_poses: FloatArray
    ) -> tuple[SceneObject, ...]:
        """Those of ``objects`` (not yet avoided where they stand) the rest of the reference
        (poses (N, 5)) would pass too close to."""
        found = []
        for obj in objects:
            known = self.avoided.get(obj.name)
            if known is not None and np.allclose(
                known.obstacle.position_m[:2], obj.position_m[:2], atol=0.01
            ):
                continue
            if lift_needed_m(rest_poses, self.carried, (obj,)).max() > NEEDS_NO_LIFT_M:
                found.append(obj)
        return tuple(found)

    def add(self, obstacles: Iterable[SceneObject], now_s: float) -> None:
        for obj in obstacles:
            first = self.avoided.get(obj.name)
            self.avoided[obj.name] = Avoided(obj, now_s if first is None else first.seen_s)

    def forget(self, names: Iterable[str]) -> tuple[str, ...]:
        gone = tuple(n for n in names if n in self.avoided)
        for name in gone:
            del self.avoided[name]
        return gone

    def need_m(self, rest: CartesianTrajectory) -> FloatArray:
        return lift_needed_m(
            rest.positions, self.carried, (a.obstacle for a in self.avoided.values())
        )

    def apply(self, rest: CartesianTrajectory) -> tuple[CartesianTrajectory, Lift | None]:
        """``rest`` lifted over every avoided obstacle (unchanged, with None, if it needs no
        lift or cannot get one)."""
        if not self.avoided:
            return rest, None
        lift = plan_lift(rest, self.need_m(rest))
        return (rest, None) if lift is None else (lifted(rest, lift), lift)

    def hand_back(self, asked_s: float, rest: CartesianTrajectory) -> tuple[str, ...]:
        """After a reply asked for at ``asked_s``: the obstacles its look saw that its own
        motion ``rest`` clears without a lift, which are forgotten."""
        cleared = tuple(
            name
            for name, a in self.avoided.items()
            if a.seen_s <= asked_s
            and lift_needed_m(rest.positions, self.carried, (a.obstacle,)).max() <= NEEDS_NO_LIFT_M
        )
        return self.forget(cleared)
