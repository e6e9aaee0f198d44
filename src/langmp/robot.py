"""The robot interface: what the agent needs from any arm, simulated or real.

The MuJoCo tabletop (``langmp.sim``) is its first implementation; a driver for a real Franka
would implement the same protocol, so nothing above this layer knows which one it talks to.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from langmp.camera import RGBDFrame
from langmp.trajectory import CartesianTrajectory

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class EndEffectorState:
    """Measured gripper pose, gripper pointing down, and the gripper's last command.

    ``pose`` is (x_m, y_m, z_m, yaw_rad, gripper_closure) in the robot base frame, the same
    column order as ``CartesianTrajectory``; ``velocity`` is its time derivative.
    ``gripper_width_m`` is the measured finger opening. ``gripper_command`` is the closure last
    commanded (0 open, 1 closed): fingers stopped on a held object measure well below it, so
    whether the gripper is closed, and where the next motion's gripper starts, follow the command.
    """

    pose: FloatArray
    velocity: FloatArray
    gripper_width_m: float
    gripper_command: float

    @property
    def position_m(self) -> FloatArray:
        return self.pose[:3]

    @property
    def yaw_rad(self) -> float:
        return float(self.pose[3])

    @property
    def gripper_closure(self) -> float:
        return float(self.pose[4])


@dataclass(frozen=True)
class Observation:
    """What the robot senses at one instant: camera frames by name, end effector and joints."""

    frames: Mapping[str, RGBDFrame]
    end_effector: EndEffectorState
    joint_positions_rad: FloatArray = field(repr=False)
    time_s: float


@dataclass(frozen=True)
class ContactEvent:
    """Two bodies started touching at ``time_s``; ``body_a`` < ``body_b`` alphabetically."""

    time_s: float
    body_a: str
    body_b: str
    max_force_n: float


@dataclass(frozen=True)
class ExecutionResult:
    """What happened while a trajectory ran.

    ``measured_poses`` has one row per control tick, in the column order of
    ``CartesianTrajectory.positions``. ``aborted_reason`` is None when the trajectory ran to its
    end.
    """

    commanded: CartesianTrajectory
    measured_poses: FloatArray = field(repr=False)
    contacts: tuple[ContactEvent, ...]
    aborted_reason: str | None = None

    @property
    def completed(self) -> bool:
        return self.aborted_reason is None


StepCallback = Callable[[int, EndEffectorState], CartesianTrajectory | None]
"""Called after control tick k with the measured state; a returned trajectory replaces the rest
of the reference (moving goals, LMP-Adapt). Its sample 0 is the pose at tick k (it must start
where the reference is), and the sample one control period later applies at tick k + 1."""


SnapshotT = TypeVar("SnapshotT")
"""A robot's own saved-state type: opaque to callers, only the robot that made it restores it."""


@runtime_checkable
class Robot(Protocol[SnapshotT]):
    """An arm with a gripper and cameras that tracks Cartesian trajectories.

    Generic in its snapshot type, so ``SimRobot`` is a ``Robot[SimSnapshot]``.
    """

    @property
    def control_rate_hz(self) -> float: ...

    def observe(self) -> Observation: ...

    def end_effector_state(self) -> EndEffectorState:
        """The end effector alone, without rendering any camera."""
        ...

    def execute(
        self, trajectory: CartesianTrajectory, *, on_step: StepCallback | None = None
    ) -> ExecutionResult:
        """Track ``trajectory`` at ``control_rate_hz`` once it passes the safety envelope."""
        ...

    def snapshot(self) -> SnapshotT: ...

    def restore(self, snapshot: SnapshotT) -> None: ...
