"""Clamping on request: a refused trajectory moved into the workspace and slowed down until it
fits, and ``admit_trajectory``, the one way every backend lets a trajectory through.

``clamp_trajectory`` clips positions into the workspace, picks velocities that keep the tracked
path inside (monotone tangents, then straight segments where needed) and slows the whole
trajectory down uniformly until speed and acceleration fit; its report lists what changed.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.orientation import turned_about_z
from langmp.safety.check import check_trajectory, position_limits
from langmp.safety.envelope import SafetyEnvelope, wrist_centers, wrist_reach_m
from langmp.safety.limits import Violation
from langmp.safety.path import between_poses
from langmp.safety.rates import angular_rates, sampled_rates
from langmp.safety.report import EnvelopeViolationError, SafetyReport
from langmp.trajectory import CartesianTrajectory

YAW_CLIP_INSET_RAD: Final = 0.01
"""``clip_to_workspace`` puts a clipped wrist yaw this far inside its range: the azimuth bends
along the path between samples (about 1 mrad over a 3 cm segment at 0.3 m from the base)."""


def clip_to_workspace(positions: FloatArray, envelope: SafetyEnvelope) -> FloatArray:
    """Poses (N, 5) moved into the workspace: the box, the horizontal reach, the wrist reach,
    the wrist's yaw range and gripper closure in [0, 1]. One place for every caller that clips
    a target."""
    p = np.array(positions, dtype=np.float64, ndmin=2, copy=True)
    e = envelope
    for _ in range(4):  # box and reach sphere alternate; a few rounds settle any corner
        p[:, 0] = np.clip(p[:, 0], *e.x_range_m)
        p[:, 1] = np.clip(p[:, 1], *e.y_range_m)
        p[:, 2] = np.clip(p[:, 2], e.floor_m, e.z_max_m)
        radius = np.linalg.norm(p[:, :2], axis=1)
        p[:, :2] *= np.minimum(1.0, e.max_reach_m / np.maximum(radius, 1e-9))[:, None]
        arm = e.arm_reach
        if arm is None:
            break
        reach = wrist_reach_m(p, arm)
        far = reach > arm.max_wrist_reach_m
        if not far.any():
            break
        # Pull the wrist centre straight towards the shoulder onto the reach sphere, then put the
        # TCP back under it: its direction from the base axis does not change.
        shoulder = np.array([0.0, 0.0, arm.shoulder_height_m])
        wrist = wrist_centers(p[far], arm) - shoulder
        wrist *= (arm.max_wrist_reach_m * (1 - 1e-9) / reach[far])[:, None]
        radius = np.linalg.norm(p[far, :2], axis=1)
        new_radius = np.linalg.norm(wrist[:, :2], axis=1) + arm.wrist_offset_m
        p[far, :2] *= (new_radius / np.maximum(radius, 1e-9))[:, None]
        p[far, 2] = wrist[:, 2] + arm.shoulder_height_m - arm.wrist_lift_m
    if e.yaw_from_azimuth_range_rad is not None:
        azimuth = np.arctan2(p[:, 1], p[:, 0])
        low, high = e.yaw_from_azimuth_range_rad
        inset = YAW_CLIP_INSET_RAD
        p[:, YAW] = azimuth + np.clip(p[:, YAW] - azimuth, low + inset, high - inset)
    p[:, GRIPPER] = np.clip(p[:, GRIPPER], 0.0, 1.0)
    return p


def _contained_tangents(
    t: FloatArray, p: FloatArray, given: FloatArray, envelope: SafetyEnvelope
) -> FloatArray:
    """Velocities at the samples ``p`` (N, 5) whose Hermite path stays inside ``envelope``.

    Monotone (PCHIP) tangents keep each coordinate of each segment between its two samples, so
    inside the box; the first and last velocities are the given ones where that keeps their
    segment inside. A segment whose path still leaves a curved limit (reach, wrist) gets zero
    tangents at both ends: every coordinate then follows one smoothstep, a straight chord.
    Stretching time later does not change the path's shape.
    """
    v = np.asarray(PchipInterpolator(t, p, axis=0).derivative()(t), dtype=np.float64)
    ends = v.copy()
    ends[[0, -1]] = given[[0, -1]]
    if not _leaving_segments(t, p, ends, envelope)[[0, -1]].any():
        v = ends
    for _ in range(len(t)):
        bad = _leaving_segments(t, p, v, envelope)
        if not bad.any():
            break
        v[np.flatnonzero(bad)] = 0.0
        v[np.flatnonzero(bad) + 1] = 0.0
    return v


def _leaving_segments(
    t: FloatArray, p: FloatArray, v: FloatArray, envelope: SafetyEnvelope
) -> NDArray[np.bool_]:
    """Per segment (N-1,): does the Hermite path through ``p`` with ``v`` leave a position limit
    between the samples?"""
    segment, times, poses = between_poses(CartesianTrajectory(t, p, v, np.zeros_like(v)))
    out: list[Violation] = []
    position_limits(out, times, poses, envelope)
    bad = np.zeros(len(t) - 1, dtype=bool)
    bad[segment[[x.sample_index for x in out]]] = True
    return bad


def clamp_trajectory(
    trajectory: CartesianTrajectory, envelope: SafetyEnvelope
) -> tuple[CartesianTrajectory, SafetyReport]:
    """A trajectory inside ``envelope`` and the report of what the original violated.

    Positions are clipped into the workspace (``clip_to_workspace``). Where they changed, where
    the given velocities do not match them, or where the tracked path leaves the workspace
    between samples, velocities are chosen so that path stays inside (``_contained_tangents``)
    and accelerations are their finite differences. Time is then stretched uniformly until
    speed and acceleration fit, both the given ones and those between samples. The start offset
    cannot be fixed here and stays in the report if present.
    """
    report = check_trajectory(trajectory, envelope)
    if report.ok:
        return trajectory, report
    e = envelope
    p = clip_to_workspace(trajectory.positions, e)
    t = trajectory.times_s - trajectory.times_s[0]
    mismatch = any(v.limit.is_mismatch for v in report.violations)
    between = any(v.between for v in report.violations)
    if np.array_equal(p, trajectory.positions) and not (mismatch or between):
        v, a = trajectory.velocities, trajectory.accelerations
    else:
        v = _contained_tangents(t, p, trajectory.velocities, e)
        a = np.gradient(v, t, axis=0)
    rates = sampled_rates(CartesianTrajectory(t, p, v, a))
    h = rates.segment_s
    q = trajectory.orientations
    turn: list[float] = []
    if q is not None:
        # A clipped wrist yaw turns the whole orientation with it; a tilt is never clamped.
        q = turned_about_z(q, p[:, YAW] - trajectory.positions[:, YAW])
        speed, accel = angular_rates(q, t)
        turn = [
            float(speed.max()) / e.max_angular_speed_rad_s,
            float(np.sqrt(np.max(accel, initial=0.0) / e.max_angular_accel_rad_s2)),
        ]
    # Stretching time by s divides speeds by s, accelerations by s^2, and the mismatch by s
    # while its bound (max accel * h / 2) grows by s.
    stretch = max(
        1.0,
        float(np.linalg.norm(v[:, :3], axis=1).max()) / e.max_speed_m_s,
        float(np.abs(v[:, YAW]).max()) / e.max_yaw_rate_rad_s,
        float(rates.speed_m_s.max()) / e.max_speed_m_s,
        float(rates.yaw_rate_rad_s.max()) / e.max_yaw_rate_rad_s,
        float(np.sqrt(np.linalg.norm(a[:, :3], axis=1).max() / e.max_accel_m_s2)),
        float(np.sqrt(np.abs(a[:, YAW]).max() / e.max_yaw_accel_rad_s2)),
        float(np.sqrt(np.max(rates.accel_m_s2, initial=0.0) / e.max_accel_m_s2)),
        float(np.sqrt(np.max(rates.yaw_accel_rad_s2, initial=0.0) / e.max_yaw_accel_rad_s2)),
        float(np.sqrt((2 * rates.velocity_mismatch_m_s / (e.max_accel_m_s2 * h)).max())),
        float(np.sqrt((2 * rates.yaw_rate_mismatch_rad_s / (e.max_yaw_accel_rad_s2 * h)).max())),
        *turn,
    ) * (1.0 + 1e-6)
    clamped = CartesianTrajectory(
        times_s=trajectory.times_s[0] + t * stretch,
        positions=p,
        velocities=v / stretch,
        accelerations=a / stretch**2,
        orientations=q,
    )
    return clamped, report


def admit_trajectory(
    trajectory: CartesianTrajectory,
    envelope: SafetyEnvelope,
    start_pose: FloatArray,
    *,
    clamp: bool,
    start_orientation: FloatArray | None = None,
) -> CartesianTrajectory:
    """What a robot may track: ``trajectory`` if it passes ``envelope`` from ``start_pose`` (and
    ``start_orientation``), else (``clamp``) its clamped version if that passes; otherwise
    ``EnvelopeViolationError``. Every backend admits trajectories through this one function."""
    report = check_trajectory(trajectory, envelope, start_pose, start_orientation)
    if report.ok:
        return trajectory
    if not clamp:
        raise EnvelopeViolationError(report)
    clamped, _ = clamp_trajectory(trajectory, envelope)
    clamped_report = check_trajectory(clamped, envelope, start_pose, start_orientation)
    if not clamped_report.ok:
        raise EnvelopeViolationError(clamped_report)
    return clamped
