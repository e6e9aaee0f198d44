"""The safety envelope: checked before anything moves; refuse with a report, or clamp on request.

Pure functions of a ``CartesianTrajectory`` and a ``SafetyEnvelope``, usable by any robot (a real
driver would apply the same envelope). A violation names the sample, its time, the DoF or limit
and by how much it is exceeded. ``clamp_trajectory`` clips positions into the box and slows the
whole trajectory down uniformly until speed and acceleration fit; its report lists what changed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from langmp.constants import GRIPPER, YAW
from langmp.errors import SafetyViolationError
from langmp.trajectory import CartesianTrajectory

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SafetyEnvelope:
    """Limits on the end-effector reference (base frame, TCP = point between the finger pads).

    ``min_height_m`` is the lowest TCP height above the table top (z = 0); the fingertips sit
    8.6 mm below the TCP. Speed limits are on the norm of the linear velocity and on |yaw rate|.
    """

    x_range_m: tuple[float, float] = (0.15, 0.85)
    y_range_m: tuple[float, float] = (-0.55, 0.55)
    z_max_m: float = 0.75
    min_height_m: float = 0.01
    max_reach_m: float = 0.86
    max_speed_m_s: float = 1.0
    max_yaw_rate_rad_s: float = 3.0
    max_accel_m_s2: float = 12.0
    max_yaw_accel_rad_s2: float = 40.0
    max_start_offset_m: float = 0.01
    max_start_yaw_offset_rad: float = 0.1


@dataclass(frozen=True)
class Violation:
    """One broken limit at one sample: ``value`` exceeds ``limit`` by ``excess`` (same units)."""

    sample_index: int
    time_s: float
    limit: str
    value: float
    bound: float

    @property
    def excess(self) -> float:
        return abs(self.value - self.bound)

    def describe(self) -> str:
        return (
            f"{self.limit} at sample {self.sample_index} (t = {self.time_s:.3f} s): "
            f"{self.value:.4f} vs limit {self.bound:.4f} (off by {self.excess:.4f})"
        )


@dataclass(frozen=True)
class SafetyReport:
    """All violations of one trajectory, worst per limit first in ``summary``."""

    violations: tuple[Violation, ...]

    @property
    def ok(self) -> bool:
        return not self.violations

    def worst(self) -> dict[str, Violation]:
        out: dict[str, Violation] = {}
        for v in self.violations:
            if v.limit not in out or v.excess > out[v.limit].excess:
                out[v.limit] = v
        return out

    def summary(self) -> str:
        if self.ok:
            return "trajectory inside the safety envelope"
        worst = self.worst()
        lines = [
            f"{len(self.violations)} samples violate the safety envelope; worst per limit:",
            *(f"- {v.describe()}" for v in worst.values()),
        ]
        return "\n".join(lines)


class EnvelopeViolationError(SafetyViolationError):
    """A trajectory was refused; ``report`` says where and by how much."""

    def __init__(self, report: SafetyReport) -> None:
        super().__init__(report.summary())
        self.report = report


def _exceed(
    out: list[Violation],
    times: FloatArray,
    values: FloatArray,
    bound: float,
    name: str,
    upper: bool,
) -> None:
    bad = values > bound + 1e-9 if upper else values < bound - 1e-9
    for i in np.flatnonzero(bad):
        out.append(Violation(int(i), float(times[i]), name, float(values[i]), bound))


def check_trajectory(
    trajectory: CartesianTrajectory,
    envelope: SafetyEnvelope,
    start_pose: FloatArray | None = None,
) -> SafetyReport:
    """Every sample that leaves ``envelope``; ``start_pose`` (5,) also checks the first sample is
    where the robot's reference is now (a jump would mean unbounded speed)."""
    t, p = trajectory.times_s, trajectory.positions
    v, a = trajectory.velocities, trajectory.accelerations
    out: list[Violation] = []
    _exceed(out, t, p[:, 0], envelope.x_range_m[0], "x min (m)", upper=False)
    _exceed(out, t, p[:, 0], envelope.x_range_m[1], "x max (m)", upper=True)
    _exceed(out, t, p[:, 1], envelope.y_range_m[0], "y min (m)", upper=False)
    _exceed(out, t, p[:, 1], envelope.y_range_m[1], "y max (m)", upper=True)
    _exceed(out, t, p[:, 2], envelope.min_height_m, "height above table (m)", upper=False)
    _exceed(out, t, p[:, 2], envelope.z_max_m, "z max (m)", upper=True)
    _exceed(out, t, np.linalg.norm(p[:, :2], axis=1), envelope.max_reach_m, "reach (m)", True)
    _exceed(out, t, p[:, GRIPPER], 0.0, "gripper closure", upper=False)
    _exceed(out, t, p[:, GRIPPER], 1.0, "gripper closure", upper=True)
    speed = np.linalg.norm(v[:, :3], axis=1)
    _exceed(out, t, speed, envelope.max_speed_m_s, "speed (m/s)", upper=True)
    _exceed(out, t, np.abs(v[:, YAW]), envelope.max_yaw_rate_rad_s, "yaw rate (rad/s)", True)
    accel = np.linalg.norm(a[:, :3], axis=1)
    _exceed(out, t, accel, envelope.max_accel_m_s2, "acceleration (m/s^2)", upper=True)
    _exceed(
        out, t, np.abs(a[:, YAW]), envelope.max_yaw_accel_rad_s2, "yaw acceleration (rad/s^2)", True
    )
    if start_pose is not None:
        offset = float(np.linalg.norm(p[0, :3] - start_pose[:3]))
        if offset > envelope.max_start_offset_m:
            out.append(
                Violation(
                    0,
                    float(t[0]),
                    "start offset from robot (m)",
                    offset,
                    envelope.max_start_offset_m,
                )
            )
        dyaw = float(abs((p[0, YAW] - start_pose[YAW] + np.pi) % (2 * np.pi) - np.pi))
        if dyaw > envelope.max_start_yaw_offset_rad:
            out.append(
                Violation(
                    0,
                    float(t[0]),
                    "start yaw offset from robot (rad)",
                    dyaw,
                    envelope.max_start_yaw_offset_rad,
                )
            )
    return SafetyReport(tuple(sorted(out, key=lambda x: (x.sample_index, x.limit))))


def clamp_trajectory(
    trajectory: CartesianTrajectory, envelope: SafetyEnvelope
) -> tuple[CartesianTrajectory, SafetyReport]:
    """A trajectory inside ``envelope`` and the report of what the original violated.

    Positions are clipped into the workspace box and reach; derivatives are then recomputed by
    finite differences, and time is stretched uniformly until speed and acceleration fit.
    The start offset cannot be fixed here and stays in the report if present.
    """
    report = check_trajectory(trajectory, envelope)
    if report.ok:
        return trajectory, report
    p = trajectory.positions.copy()
    p[:, 0] = np.clip(p[:, 0], *envelope.x_range_m)
    p[:, 1] = np.clip(p[:, 1], *envelope.y_range_m)
    p[:, 2] = np.clip(p[:, 2], envelope.min_height_m, envelope.z_max_m)
    reach = np.linalg.norm(p[:, :2], axis=1)
    scale = np.minimum(1.0, envelope.max_reach_m / np.maximum(reach, 1e-9))
    p[:, :2] *= scale[:, None]
    p[:, GRIPPER] = np.clip(p[:, GRIPPER], 0.0, 1.0)
    t = trajectory.times_s - trajectory.times_s[0]
    if np.array_equal(p, trajectory.positions):
        v, a = trajectory.velocities, trajectory.accelerations
    else:
        v = np.gradient(p, t, axis=0)
        a = np.gradient(v, t, axis=0)
    stretch = max(
        1.0,
        float(np.linalg.norm(v[:, :3], axis=1).max()) / envelope.max_speed_m_s,
        float(np.abs(v[:, YAW]).max()) / envelope.max_yaw_rate_rad_s,
        float(np.sqrt(np.linalg.norm(a[:, :3], axis=1).max() / envelope.max_accel_m_s2)),
        float(np.sqrt(np.abs(a[:, YAW]).max() / envelope.max_yaw_accel_rad_s2)),
    ) * (1.0 + 1e-6)
    clamped = CartesianTrajectory(
        times_s=trajectory.times_s[0] + t * stretch,
        positions=p,
        velocities=v / stretch,
        accelerations=a / stretch**2,
    )
    return clamped, report
