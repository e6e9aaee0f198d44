"""What one DMP attempt leaves on disk: its parameters as JSON, its trajectories as ``.npz``.

``AttemptParameters`` holds everything needed to roll the DMP out again (weights per DoF with
their units, absolute goal, offsets, duration, start pose, DMP configuration, rollout rate), so
``cartesian_rollout(saved.parameters(), saved.start_array(), saved.dmp(), dt_s=saved.dt_s)``
reproduces the commanded trajectory exactly. ``save_trajectories`` writes the commanded
trajectory and what the robot measured (with times and contacts) as one compressed archive.
Both writers go through a temporary file and ``os.replace``, so a crash never leaves half a file.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict

from langmp.arrays import FloatArray
from langmp.constants import CARTESIAN_DOFS, DOF_UNITS, N_CARTESIAN_DOFS
from langmp.dmp import (
    ORIENTATION_DOFS,
    CartesianDMP,
    DMPConfig,
    DMPParameters,
    OrientationParameters,
    cartesian_rollout,
    oriented_rollout,
)
from langmp.errors import InvalidInputError
from langmp.robot import ContactEvent
from langmp.trajectory import CartesianTrajectory, without_settled_tail

WEIGHT_UNITS = {
    dof: ("closure step" if dof == "gripper" else unit)
    for dof, unit in zip(CARTESIAN_DOFS, DOF_UNITS, strict=True)
}
"""Unit of one weight per DoF: meters for x, y, z, radians for yaw, closure steps (+1 closes
fully) for the gripper's step bases."""


class FrozenRecord(BaseModel):
    """A run-folder record: immutable, and no field it does not declare."""

    model_config = ConfigDict(frozen=True, extra="forbid")


class DoFWeights(FrozenRecord):
    """One DoF's weights, one per basis, in ``unit``."""

    unit: str
    values: tuple[float, ...]


class GoalPose(FrozenRecord):
    """The absolute DMP goal g in the robot base frame."""

    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float


class StartPose(FrozenRecord):
    """Where the rollout started: the measured TCP pose and the commanded gripper closure."""

    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float
    gripper_closure: float


class OrientationRecord(FrozenRecord):
    """The quaternion option's orientation DMP (``langmp.dmp.oriented``): rx, ry, rz weights
    (rad), the goal rotation the generator wrote, and the anchored goal and the start as unit
    quaternions (w, x, y, z)."""

    weights: dict[str, DoFWeights]
    goal_rotation_rad: tuple[float, float, float]
    goal_wxyz: tuple[float, float, float, float]
    start_wxyz: tuple[float, float, float, float]


class DMPSettings(FrozenRecord):
    """The DMP's hyper-parameters (``DMPConfig`` fields) for the shaped DoFs and the gripper."""

    config: dict[str, float | int | None]
    gripper_config: dict[str, float | int | None]
    weight_bounds: tuple[float, float, float, float, float]


class AttemptParameters(FrozenRecord):
    """One DMP as the generator set it and the agent anchored and sampled it."""

    subtask: str
    attempt: int
    label: str
    goal_object: str
    reason: str
    weights: dict[str, DoFWeights]
    goal: GoalPose
    dz_m: float
    dyaw_rad: float
    duration_s: float
    start_pose: StartPose
    dmp: DMPSettings
    rollout_rate_hz: float
    settle_tolerance: tuple[float, float, float, float, float] | None = None
    """The agent's ``settle_tolerance``: the commanded trajectory is the rollout without its
    settled tail (``langmp.trajectory.without_settled_tail``); None, the whole horizon."""
    orientation: OrientationRecord | None = None
    """The orientation DMP in place of yaw (``--orientation quaternion``); None: yaw."""

    @property
    def dt_s(self) -> float:
        return 1.0 / self.rollout_rate_hz

    def commanded(self) -> CartesianTrajectory:
        """The trajectory the agent sent, rolled out again from these parameters."""
        if self.orientation is None:
            trajectory = cartesian_rollout(
                self.parameters(), self.start_array(), self.cartesian_dmp(), dt_s=self.dt_s
            )
        else:
            record = self.orientation
            weights = [record.weights[name].values for name in ORIENTATION_DOFS]
            trajectory = oriented_rollout(
                self.parameters(),
                OrientationParameters(np.array(weights), np.array(record.goal_wxyz)),
                self.start_array(),
                np.array(record.start_wxyz),
                self.cartesian_dmp(),
                dt_s=self.dt_s,
            )
        if self.settle_tolerance is None:
            return trajectory
        return without_settled_tail(trajectory, np.array(self.settle_tolerance))

    def weight_matrix(self) -> FloatArray:
        """Weights (5, n_basis) in ``CARTESIAN_DOFS`` order."""
        return np.array([self.weights[dof].values for dof in CARTESIAN_DOFS], dtype=np.float64)

    def parameters(self) -> DMPParameters:
        g = self.goal
        return DMPParameters(
            self.weight_matrix(), np.array([g.x_m, g.y_m, g.z_m, g.yaw_rad]), self.duration_s
        )

    def start_array(self) -> FloatArray:
        s = self.start_pose
        return np.array([s.x_m, s.y_m, s.z_m, s.yaw_rad, s.gripper_closure])

    def cartesian_dmp(self) -> CartesianDMP:
        return CartesianDMP(
            DMPConfig(**self.dmp.config),  # type: ignore[arg-type]
            DMPConfig(**self.dmp.gripper_config),  # type: ignore[arg-type]
            self.dmp.weight_bounds,
        )


def attempt_parameters(
    *,
    subtask: str,
    attempt: int,
    label: str,
    goal_object: str,
    reason: str,
    parameters: DMPParameters,
    dz_m: float,
    dyaw_rad: float,
    start_pose: FloatArray,
    dmp: CartesianDMP,
    rollout_rate_hz: float,
    settle_tolerance: tuple[float, float, float, float, float] | None = None,
    orientation: OrientationParameters | None = None,
    goal_rotation_rad: FloatArray | None = None,
    start_wxyz: FloatArray | None = None,
) -> AttemptParameters:
    """The record of one anchored DMP (pure: arrays in, a frozen model out); ``orientation``,
    ``goal_rotation_rad`` and ``start_wxyz`` together for a quaternion-option DMP."""
    weights = np.asarray(parameters.weights, dtype=np.float64)
    if weights.shape[0] != N_CARTESIAN_DOFS:
        raise InvalidInputError(f"weights must have {N_CARTESIAN_DOFS} rows, got {weights.shape}")
    start = [float(v) for v in np.asarray(start_pose, dtype=np.float64)]
    goal = [float(v) for v in parameters.goal]
    return AttemptParameters(
        subtask=subtask,
        attempt=attempt,
        label=label,
        goal_object=goal_object,
        reason=reason,
        weights={
            dof: DoFWeights(unit=WEIGHT_UNITS[dof], values=tuple(float(w) for w in row))
            for dof, row in zip(CARTESIAN_DOFS, weights, strict=True)
        },
        goal=GoalPose(x_m=goal[0], y_m=goal[1], z_m=goal[2], yaw_rad=goal[3]),
        dz_m=float(dz_m),
        dyaw_rad=float(dyaw_rad),
        duration_s=float(parameters.duration_s),
        start_pose=StartPose(
            x_m=start[0], y_m=start[1], z_m=start[2], yaw_rad=start[3], gripper_closure=start[4]
        ),
        dmp=DMPSettings(
            config=asdict(dmp.config),
            gripper_config=asdict(dmp.gripper_config),
            weight_bounds=tuple(float(b) for b in dmp.weight_bounds),  # type: ignore[arg-type]
        ),
        rollout_rate_hz=float(rollout_rate_hz),
        settle_tolerance=settle_tolerance,
        orientation=_orientation_record(orientation, goal_rotation_rad, start_wxyz),
    )


def _orientation_record(
    orientation: OrientationParameters | None,
    goal_rotation_rad: FloatArray | None,
    start_wxyz: FloatArray | None,
) -> OrientationRecord | None:
    if orientation is None:
        return None
    if goal_rotation_rad is None or start_wxyz is None:
        raise InvalidInputError("an orientation record needs its goal rotation and its start")
    r = [float(v) for v in goal_rotation_rad]
    g = [float(v) for v in orientation.goal_wxyz]
    q = [float(v) for v in start_wxyz]
    return OrientationRecord(
        weights={
            name: DoFWeights(unit="rad", values=tuple(float(w) for w in row))
            for name, row in zip(ORIENTATION_DOFS, orientation.weights_rad, strict=True)
        },
        goal_rotation_rad=(r[0], r[1], r[2]),
        goal_wxyz=(g[0], g[1], g[2], g[3]),
        start_wxyz=(q[0], q[1], q[2], q[3]),
    )


def write_bytes_atomically(path: Path, data: bytes) -> None:
    temporary = path.with_name(path.name + ".tmp")
    with temporary.open("wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def write_json_atomically(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so a reader sees the old file or the new one, never a part."""
    write_bytes_atomically(Path(path), text.encode("utf-8"))


def save_parameters(path: Path, record: AttemptParameters) -> None:
    write_json_atomically(path, record.model_dump_json(indent=2))


def load_parameters(path: Path) -> AttemptParameters:
    return AttemptParameters.model_validate_json(Path(path).read_text("utf-8"))


@dataclass(frozen=True)
class SavedTrajectories:
    """The arrays of one attempt's ``.npz``.

    ``commanded`` is the reference the robot was given (rollout rate, times from 0 at the start
    of the DMP). ``measured_times_s`` (k,) and ``measured_poses`` (k, 5) are the robot's
    measurements, one per control tick, on the same clock (both empty when the motion was refused
    before it ran). ``contact_*`` list the contacts that started while it ran: start time (sim
    seconds), the two bodies, and the peak normal force (N).
    """

    commanded: CartesianTrajectory
    measured_times_s: FloatArray = field(repr=False)
    measured_poses: FloatArray = field(repr=False)
    contact_times_s: FloatArray = field(repr=False)
    contact_bodies: NDArray[np.str_] = field(repr=False)
    contact_max_force_n: FloatArray = field(repr=False)


def measured_times(
    commanded: CartesianTrajectory, n_measured: int, control_rate_hz: float
) -> FloatArray:
    """Times of the robot's measurements: tick k ends 1 / rate after tick k - 1 began."""
    return commanded.times_s[0] + np.arange(1, n_measured + 1) / control_rate_hz


def save_trajectories(
    path: Path,
    commanded: CartesianTrajectory,
    measured_times_s: FloatArray,
    measured_poses: FloatArray,
    contacts: tuple[ContactEvent, ...] = (),
) -> None:
    """Write one attempt's trajectories as a compressed ``.npz`` (atomically)."""
    poses = np.asarray(measured_poses, dtype=np.float64).reshape(-1, N_CARTESIAN_DOFS)
    times = np.asarray(measured_times_s, dtype=np.float64).reshape(-1)
    if len(times) != len(poses):
        raise InvalidInputError(
            f"{len(times)} measurement times for {len(poses)} measured poses; they must match"
        )
    path = Path(path)
    temporary = path.with_name(path.name + ".tmp")
    orientations: dict[str, Any] = {}
    if commanded.orientations is not None:
        orientations["commanded_orientations_wxyz"] = commanded.orientations
    with temporary.open("wb") as handle:
        np.savez_compressed(
            handle,
            **orientations,
            dofs=np.array(CARTESIAN_DOFS),
            units=np.array(DOF_UNITS),
            commanded_times_s=commanded.times_s,
            commanded_positions=commanded.positions,
            commanded_velocities=commanded.velocities,
            commanded_accelerations=commanded.accelerations,
            measured_times_s=times,
            measured_poses=poses,
            contact_times_s=np.array([c.time_s for c in contacts], dtype=np.float64),
            contact_bodies=np.array([(c.body_a, c.body_b) for c in contacts], dtype=str).reshape(
                -1, 2
            ),
            contact_max_force_n=np.array([c.max_force_n for c in contacts], dtype=np.float64),
        )
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def load_trajectories(path: Path) -> SavedTrajectories:
    with np.load(Path(path), allow_pickle=False) as data:
        commanded = CartesianTrajectory(
            data["commanded_times_s"],
            data["commanded_positions"],
            data["commanded_velocities"],
            data["commanded_accelerations"],
            data.get("commanded_orientations_wxyz", None),
        )
        return SavedTrajectories(
            commanded,
            data["measured_times_s"],
            data["measured_poses"],
            data["contact_times_s"],
            data["contact_bodies"],
            data["contact_max_force_n"],
        )
