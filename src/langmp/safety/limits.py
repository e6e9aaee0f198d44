"""The limits of the envelope a trajectory can break, and one broken limit at one sample.

A ``Limit`` is what a violation is about; its text (the member's value) is what reports, records
and models read, so nothing inside the project decodes that text.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Final


class Limit(Enum):
    """One limit of the safety envelope; the value is its text in reports, with its unit."""

    X_MIN = "x min (m)"
    X_MAX = "x max (m)"
    Y_MIN = "y min (m)"
    Y_MAX = "y max (m)"
    HEIGHT_ABOVE_TABLE = "height above table (m)"
    Z_MAX = "z max (m)"
    REACH = "reach (m)"
    WRIST_REACH = "wrist reach from shoulder (m)"
    WRIST_YAW = "wrist yaw from azimuth (rad)"
    GRIPPER = "gripper closure"
    SPEED = "speed (m/s)"
    YAW_RATE = "yaw rate (rad/s)"
    ACCEL = "acceleration (m/s^2)"
    YAW_ACCEL = "yaw acceleration (rad/s^2)"
    SPEED_BETWEEN = "speed between samples (m/s)"
    YAW_RATE_BETWEEN = "yaw rate between samples (rad/s)"
    ACCEL_BETWEEN = "acceleration between samples (m/s^2)"
    YAW_ACCEL_BETWEEN = "yaw acceleration between samples (rad/s^2)"
    VELOCITY_MISMATCH = "velocity mismatch with positions (m/s)"
    YAW_RATE_MISMATCH = "yaw rate mismatch with positions (rad/s)"
    START_OFFSET = "start offset from robot (m)"
    START_YAW_OFFSET = "start yaw offset from robot (rad)"
    START_ORIENTATION_OFFSET = "start orientation offset from robot (rad)"
    TILT = "tilt from tool-down (rad)"
    ANGULAR_SPEED_BETWEEN = "angular speed between samples (rad/s)"
    ANGULAR_ACCEL_BETWEEN = "angular acceleration between samples (rad/s^2)"

    @property
    def text(self) -> str:
        """The limit as reports write it ("height above table (m)")."""
        return self.value

    @property
    def is_mismatch(self) -> bool:
        """Whether the given velocities disagree with the positions (``rates``)."""
        return self in MISMATCH_LIMITS


MISMATCH_LIMITS: Final = frozenset({Limit.VELOCITY_MISMATCH, Limit.YAW_RATE_MISMATCH})


@dataclass(frozen=True)
class Violation:
    """One broken limit at one sample: ``value`` exceeds ``limit`` by ``excess`` (same units)."""

    sample_index: int
    time_s: float
    limit: Limit
    value: float
    bound: float
    between: bool = False
    """True when found on the tracked path inside segment ``sample_index``, not at a sample."""

    @property
    def excess(self) -> float:
        return abs(self.value - self.bound)

    def describe(self) -> str:
        where = "after sample" if self.between else "at sample"
        return (
            f"{self.limit.text} {where} {self.sample_index} (t = {self.time_s:.3f} s): "
            f"{self.value:.4f} vs limit {self.bound:.4f} (off by {self.excess:.4f})"
        )
