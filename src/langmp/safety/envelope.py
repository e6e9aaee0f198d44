"""The safety envelope's limits, and the arm geometry its curved limits are measured in.

Each robot describes its own envelope (``RobotDescription.envelope``), with its arm's reach
passed in as an ``ArmReach``; nothing here knows which arm it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from langmp.arrays import FloatArray
from langmp.constants import TCP_MIN_HEIGHT_M, YAW


@dataclass(frozen=True)
class ArmReach:
    """Where the wrist centre of a downward-pointing gripper is, and how far it may be from the
    shoulder: the reach model of a 7-DoF arm with a wrist offset (Panda-like).

    The wrist centre sits ``wrist_lift_m`` above the TCP and ``wrist_offset_m`` closer to the
    base axis; ``shoulder_height_m`` is the shoulder (joint 2 axis) above the base origin.
    Beyond ``max_wrist_reach_m`` from the shoulder, differential IK stops tracking.
    """

    shoulder_height_m: float
    wrist_lift_m: float
    wrist_offset_m: float
    max_wrist_reach_m: float


@dataclass(frozen=True)
class SafetyEnvelope:
    """Limits on the end-effector reference (base frame, TCP = point between the finger pads).

    ``table_height_m`` is the table top's z in the base frame (0 when the base stands on it);
    ``min_height_m`` is the lowest TCP height above it. Speed limits are on the norm of the
    linear velocity and on |yaw rate|. ``max_reach_m`` bounds the TCP's horizontal distance from
    the base axis; ``arm_reach``, when given, also bounds the wrist centre's distance from the
    shoulder (``wrist_reach_m``), which the box alone cannot: it lets through poses the arm
    cannot reach. ``yaw_from_azimuth_range_rad``, when given, bounds ``yaw - atan2(y, x)``:
    for an arm whose last joint turns the hand, the joint's range seen from the base (the yaw is
    the continuous one the wrist turns through, not wrapped). ``max_start_offset_m`` is how far
    the first sample may be from the robot's commanded pose.
    """

    x_range_m: tuple[float, float] = (0.15, 0.85)
    y_range_m: tuple[float, float] = (-0.55, 0.55)
    z_max_m: float = 0.75
    table_height_m: float = 0.0
    min_height_m: float = TCP_MIN_HEIGHT_M
    max_reach_m: float = 0.86
    arm_reach: ArmReach | None = None
    yaw_from_azimuth_range_rad: tuple[float, float] | None = None
    max_speed_m_s: float = 1.0
    max_yaw_rate_rad_s: float = 3.0
    max_accel_m_s2: float = 12.0
    max_yaw_accel_rad_s2: float = 40.0
    max_start_offset_m: float = 0.01
    max_start_yaw_offset_rad: float = 0.1
    max_tilt_rad: float = 0.5
    max_angular_speed_rad_s: float = 3.0
    max_angular_accel_rad_s2: float = 40.0

    @property
    def floor_m(self) -> float:
        """The lowest TCP z in the base frame."""
        return self.table_height_m + self.min_height_m


def wrist_centers(positions: FloatArray, reach: ArmReach) -> FloatArray:
    """Wrist centres (N, 3) for TCP poses (N, >=3) with the gripper pointing down.

    The configuration a posture task keeps; the offset could point elsewhere, but only farther
    from the shoulder.
    """
    p = np.asarray(positions, dtype=np.float64)
    radius = np.linalg.norm(p[:, :2], axis=1)
    inward = np.where(radius > 1e-9, 1.0 - reach.wrist_offset_m / np.maximum(radius, 1e-9), 1.0)
    return np.column_stack((p[:, 0] * inward, p[:, 1] * inward, p[:, 2] + reach.wrist_lift_m))


def wrist_reach_m(positions: FloatArray, reach: ArmReach) -> FloatArray:
    """Distance (N,) from the shoulder to the wrist centre for each TCP pose."""
    shoulder = [0.0, 0.0, reach.shoulder_height_m]
    return np.asarray(np.linalg.norm(wrist_centers(positions, reach) - shoulder, axis=1))


def yaw_from_azimuth_rad(positions: FloatArray) -> FloatArray:
    """``yaw - atan2(y, x)`` (N,) of poses (N, 5): what a wrist-yaw range bounds."""
    p = np.asarray(positions, dtype=np.float64)
    return np.asarray(p[:, YAW] - np.arctan2(p[:, 1], p[:, 0]))
