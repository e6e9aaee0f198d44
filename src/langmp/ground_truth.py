"""What a task checker may read: the simulator's truth, from any simulated backend.

The policy never sees any of it. A backend that can be checked (the MuJoCo tabletop, the PyBullet
Panda) implements ``GroundTruthRobot`` beside ``langmp.robot.Robot``; a real arm has no ground
truth, and its runs are judged by a person or a VLM instead.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from langmp.arrays import FloatArray
from langmp.robot import RobotDescription


def quat_to_matrix(quat_wxyz: FloatArray) -> FloatArray:
    """Rotation matrix (3, 3) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(quat_wxyz, dtype=np.float64) / np.linalg.norm(quat_wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


@dataclass(frozen=True)
class GroundTruthPose:
    """True pose of a scene object's root body in the robot base frame (checker-only)."""

    position_m: FloatArray = field(repr=False)
    quat_wxyz: FloatArray = field(repr=False)

    @property
    def yaw_rad(self) -> float:
        w, x, y, z = self.quat_wxyz
        return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))

    @property
    def up_axis(self) -> FloatArray:
        """The object's local z axis in the world; (0, 0, 1) when upright."""
        return quat_to_matrix(self.quat_wxyz)[:, 2]


@dataclass(frozen=True)
class GroundTruthContact:
    """Two entities (scene objects by name, robot links, "table") touching since ``start_s``;
    ``entity_a`` < ``entity_b`` alphabetically."""

    entity_a: str
    entity_b: str
    start_s: float


TickListener = Callable[[Any], None]
"""Called with the robot itself after control ticks, to sample ground truth while it moves."""


@runtime_checkable
class GroundTruthRobot(Protocol):
    """The checker's view of a simulated robot. Heights are judged from its table
    (``description.table_height_m``)."""

    @property
    def description(self) -> RobotDescription: ...

    def ground_truth_object_poses(self) -> Mapping[str, GroundTruthPose]: ...

    def ground_truth_contacts(self) -> tuple[GroundTruthContact, ...]:
        """The contacts active now."""
        ...

    def ground_truth_time_s(self) -> float:
        """Simulated time, which ``restore`` rewinds."""
        ...

    def add_tick_listener(self, listener: TickListener, every_s: float) -> None: ...

    def remove_tick_listener(self, listener: TickListener) -> None: ...
