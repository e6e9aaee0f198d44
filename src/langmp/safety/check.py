"""Checking a trajectory against the envelope: every sample, the tracked path between samples,
the rates the positions imply, the full orientation, and where the motion starts.
"""

from __future__ import annotations

import numpy as np

from langmp.angles import unwrap_near
from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.orientation import angle_between_rad, tilt_rad, tool_quaternion
from langmp.safety.envelope import SafetyEnvelope, wrist_reach_m, yaw_from_azimuth_rad
from langmp.safety.limits import Limit, Violation
from langmp.safety.path import between_poses
from langmp.safety.rates import angular_rates, sampled_rates
from langmp.safety.report import SafetyReport
from langmp.trajectory import CartesianTrajectory


def _exceed(
    out: list[Violation],
    times: FloatArray,
    values: FloatArray,
    bound: float | FloatArray,
    limit: Limit,
    upper: bool,
) -> None:
    bounds = np.broadcast_to(np.asarray(bound, dtype=np.float64), values.shape)
    bad = values > bounds + 1e-9 if upper else values < bounds - 1e-9
    for i in np.flatnonzero(bad):
        out.append(Violation(int(i), float(times[i]), limit, float(values[i]), float(bounds[i])))


def position_limits(out: list[Violation], t: FloatArray, p: FloatArray, e: SafetyEnvelope) -> None:
    """Workspace, reach, wrist and gripper limits of poses ``p`` (N, 5) at times ``t``."""
    _exceed(out, t, p[:, 0], e.x_range_m[0], Limit.X_MIN, upper=False)
    _exceed(out, t, p[:, 0], e.x_range_m[1], Limit.X_MAX, upper=True)
    _exceed(out, t, p[:, 1], e.y_range_m[0], Limit.Y_MIN, upper=False)
    _exceed(out, t, p[:, 1], e.y_range_m[1], Limit.Y_MAX, upper=True)
    _exceed(out, t, p[:, 2] - e.table_height_m, e.min_height_m, Limit.HEIGHT_ABOVE_TABLE, False)
    _exceed(out, t, p[:, 2], e.z_max_m, Limit.Z_MAX, upper=True)
    _exceed(out, t, np.linalg.norm(p[:, :2], axis=1), e.max_reach_m, Limit.REACH, True)
    if e.arm_reach is not None:
        reach = wrist_reach_m(p, e.arm_reach)
        bound = e.arm_reach.max_wrist_reach_m
        _exceed(out, t, reach, bound, Limit.WRIST_REACH, upper=True)
    if e.yaw_from_azimuth_range_rad is not None:
        low, high = e.yaw_from_azimuth_range_rad
        relative = yaw_from_azimuth_rad(p)
        _exceed(out, t, relative, low, Limit.WRIST_YAW, upper=False)
        _exceed(out, t, relative, high, Limit.WRIST_YAW, upper=True)
    _exceed(out, t, p[:, GRIPPER], 0.0, Limit.GRIPPER, upper=False)
    _exceed(out, t, p[:, GRIPPER], 1.0, Limit.GRIPPER, upper=True)


def check_trajectory(
    trajectory: CartesianTrajectory,
    envelope: SafetyEnvelope,
    start_pose: FloatArray | None = None,
    start_orientation: FloatArray | None = None,
) -> SafetyReport:
    """Every sample that leaves ``envelope``; ``start_pose`` (5,) also checks the first sample is
    where the robot's reference is now (a jump would mean unbounded speed), and
    ``start_orientation`` (w, x, y, z) the same for the full orientation (a five-DoF trajectory
    starts pointing down), for a robot whose tool may be tilted.

    Limits checked on the positions themselves are reported at the first sample of the segment
    (or at the middle sample of the pair of segments) they belong to.
    """
    t, p = trajectory.times_s, trajectory.positions
    v, a = trajectory.velocities, trajectory.accelerations
    e = envelope
    out: list[Violation] = []
    position_limits(out, t, p, e)
    segment, between_t, between = between_poses(trajectory)
    if len(segment):
        inner: list[Violation] = []
        position_limits(inner, between_t, between, e)
        out.extend(
            Violation(
                int(segment[x.sample_index]), x.time_s, x.limit, x.value, x.bound, between=True
            )
            for x in inner
        )
    speed = np.linalg.norm(v[:, :3], axis=1)
    _exceed(out, t, speed, e.max_speed_m_s, Limit.SPEED, upper=True)
    _exceed(out, t, np.abs(v[:, YAW]), e.max_yaw_rate_rad_s, Limit.YAW_RATE, True)
    accel = np.linalg.norm(a[:, :3], axis=1)
    _exceed(out, t, accel, e.max_accel_m_s2, Limit.ACCEL, upper=True)
    _exceed(out, t, np.abs(a[:, YAW]), e.max_yaw_accel_rad_s2, Limit.YAW_ACCEL, True)
    rates = sampled_rates(trajectory)
    seg_t, mid_t = t[:-1], t[1:-1]
    h = rates.segment_s
    _exceed(out, seg_t, rates.speed_m_s, e.max_speed_m_s, Limit.SPEED_BETWEEN, upper=True)
    _exceed(
        out,
        seg_t,
        rates.yaw_rate_rad_s,
        e.max_yaw_rate_rad_s,
        Limit.YAW_RATE_BETWEEN,
        upper=True,
    )
    _exceed(
        out,
        mid_t,
        rates.accel_m_s2,
        e.max_accel_m_s2,
        Limit.ACCEL_BETWEEN,
        upper=True,
    )
    _exceed(
        out,
        mid_t,
        rates.yaw_accel_rad_s2,
        e.max_yaw_accel_rad_s2,
        Limit.YAW_ACCEL_BETWEEN,
        upper=True,
    )
    _exceed(
        out,
        seg_t,
        rates.velocity_mismatch_m_s,
        e.max_accel_m_s2 * h / 2,
        Limit.VELOCITY_MISMATCH,
        upper=True,
    )
    _exceed(
        out,
        seg_t,
        rates.yaw_rate_mismatch_rad_s,
        e.max_yaw_accel_rad_s2 * h / 2,
        Limit.YAW_RATE_MISMATCH,
        upper=True,
    )
    if start_pose is not None:
        offset = float(np.linalg.norm(p[0, :3] - start_pose[:3]))
        if offset > e.max_start_offset_m:
            out.append(Violation(0, float(t[0]), Limit.START_OFFSET, offset, e.max_start_offset_m))
        start_yaw = float(start_pose[YAW])
        dyaw = abs(unwrap_near(float(p[0, YAW]), start_yaw) - start_yaw)
        if dyaw > e.max_start_yaw_offset_rad:
            out.append(
                Violation(
                    0,
                    float(t[0]),
                    Limit.START_YAW_OFFSET,
                    dyaw,
                    e.max_start_yaw_offset_rad,
                )
            )
    if trajectory.orientations is not None:
        _orientation_limits(out, t, trajectory.orientations, e)
    if start_orientation is not None:
        first = trajectory.orientations
        q0 = first[0] if first is not None else tool_quaternion(float(p[0, YAW]))
        turn = float(angle_between_rad(q0, start_orientation))
        if turn > e.max_start_yaw_offset_rad:
            out.append(
                Violation(
                    0,
                    float(t[0]),
                    Limit.START_ORIENTATION_OFFSET,
                    turn,
                    e.max_start_yaw_offset_rad,
                )
            )
    return SafetyReport(
        tuple(sorted(out, key=lambda x: (x.sample_index, x.limit.text))),
        (float(t[0]), float(t[-1])),
    )


def _orientation_limits(
    out: list[Violation], t: FloatArray, q: FloatArray, e: SafetyEnvelope
) -> None:
    """Tilt at the samples, angular speed and acceleration between them (the robot interpolates
    neighbouring samples along the short arc, a few milliradians, so the samples bound it)."""
    _exceed(out, t, tilt_rad(q), e.max_tilt_rad, Limit.TILT, upper=True)
    speed, accel = angular_rates(q, t)
    _exceed(out, t[:-1], speed, e.max_angular_speed_rad_s, Limit.ANGULAR_SPEED_BETWEEN, True)
    _exceed(
        out,
        t[1:-1],
        accel,
        e.max_angular_accel_rad_s2,
        Limit.ANGULAR_ACCEL_BETWEEN,
        upper=True,
    )
