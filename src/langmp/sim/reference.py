"""Reference helpers: resample a trajectory to the control rate (on the wrist's yaw branch),
minimum-jerk moves, smooth stops and the rest after an abort, and the circle used to measure
tracking. Both tabletop backends (``SimRobot``, ``PyBulletRobot``) build their references here."""

from __future__ import annotations

from typing import Final

import numpy as np

from langmp.angles import min_jerk_blend, unwrap_near
from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, YAW
from langmp.orientation import (
    heading_rad,
    nlerp,
    quaternion_exp,
    quaternion_multiply,
    turned_about_z,
)
from langmp.safety import SafetyEnvelope, check_trajectory
from langmp.trajectory import CartesianTrajectory


def on_yaw_branch(trajectory: CartesianTrajectory, yaw_rad: float) -> CartesianTrajectory:
    """``trajectory`` turned by whole turns so that its first yaw is nearest ``yaw_rad``."""
    first = float(trajectory.positions[0, YAW])
    turns = round((unwrap_near(first, yaw_rad) - first) / (2 * np.pi))
    if turns == 0:
        return trajectory
    positions = trajectory.positions.copy()
    positions[:, YAW] += 2 * np.pi * turns
    return CartesianTrajectory(
        trajectory.times_s,
        positions,
        trajectory.velocities,
        trajectory.accelerations,
        trajectory.orientations,
    )


def control_times_s(trajectory: CartesianTrajectory, dt_s: float) -> FloatArray:
    """The control ticks (s) that track ``trajectory``: one every ``dt_s`` after its start, at
    least one, to its end rounded to a whole tick."""
    n = max(1, round(trajectory.duration_s / dt_s))
    return trajectory.times_s[0] + dt_s * np.arange(1, n + 1)


def sample_at(trajectory: CartesianTrajectory, times_s: FloatArray) -> FloatArray:
    """Positions (N, 5) at ``times_s`` (clamped to the trajectory's span) by cubic Hermite
    interpolation of its positions and velocities, exact at the samples."""
    t = np.clip(np.asarray(times_s, float), trajectory.times_s[0], trajectory.times_s[-1])
    knots = trajectory.times_s
    i = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    h = knots[i + 1] - knots[i]
    s = ((t - knots[i]) / h)[:, None]
    p0, p1 = trajectory.positions[i], trajectory.positions[i + 1]
    m0, m1 = trajectory.velocities[i] * h[:, None], trajectory.velocities[i + 1] * h[:, None]
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1


def sample_oriented_at(trajectory: CartesianTrajectory, times_s: FloatArray) -> FloatArray:
    """``sample_at``'s positions (N, 5), followed for an oriented trajectory by its orientations
    (N, 4) interpolated along the short arc between samples: the controller's 9-number targets.
    A five-DoF trajectory gives ``sample_at``'s (N, 5) alone."""
    positions = sample_at(trajectory, times_s)
    q = trajectory.orientations
    if q is None:
        return positions
    knots = trajectory.times_s
    t = np.clip(np.asarray(times_s, float), knots[0], knots[-1])
    i = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    s = ((t - knots[i]) / (knots[i + 1] - knots[i]))[:, None]
    return np.hstack((positions, nlerp(q[i], q[i + 1], s)))


def holding_orientation(
    trajectory: CartesianTrajectory, orientation_wxyz: FloatArray
) -> CartesianTrajectory:
    """``trajectory`` with the tool held at ``orientation_wxyz``'s tilt, turned about base z as
    its yaw column turns from its first sample: a stop after an oriented reference keeps the
    tool's tilt instead of snapping back to pointing down."""
    yaw = trajectory.positions[:, YAW]
    # Heading matched to the first yaw exactly (they differ by interpolation error at most).
    turn = yaw - yaw[0] + float(np.angle(np.exp(1j * (yaw[0] - heading_rad(orientation_wxyz)))))
    return CartesianTrajectory(
        trajectory.times_s,
        trajectory.positions,
        trajectory.velocities,
        trajectory.accelerations,
        turned_about_z(np.broadcast_to(orientation_wxyz, (len(turn), 4)), turn),
    )


def oriented_stop(
    stop: CartesianTrajectory | None,
    pose: FloatArray,
    orientation_wxyz: FloatArray,
    angular_velocity_rad_s: FloatArray,
    envelope: SafetyEnvelope,
    start: FloatArray,
    dt_s: float,
) -> CartesianTrajectory | None:
    """The stop of an oriented reference: ``stop`` (the five-DoF stop of its position, or None
    when it does not move) with the rotation at ``angular_velocity_rad_s`` (3,), base frame,
    brought to rest too, along its axis, by the same minimum-jerk deceleration at half the
    envelope's angular acceleration limit; the yaw column follows the orientation's heading.
    None when nothing moves or the stop leaves ``envelope`` from ``start``."""
    omega = np.asarray(angular_velocity_rad_s, dtype=np.float64)
    rate = float(np.linalg.norm(omega))
    turn_s = MIN_JERK_PEAK_RATE * rate / (0.5 * envelope.max_angular_accel_rad_s2)
    if stop is None and rate < 1e-6:
        return None
    duration = max(turn_s, 0.0 if stop is None else stop.duration_s, 2 * dt_s)
    n = int(np.ceil(duration / dt_s)) + 1
    t = np.linspace(0.0, duration, n)
    if stop is None:
        positions = np.tile(np.asarray(pose, dtype=np.float64), (n, 1))
    else:
        positions = sample_at(stop, t - t[0] + stop.times_s[0])
    s = np.clip(t / max(turn_s, 1e-9), 0.0, 1.0)
    travelled = turn_s * (s - (2.5 * s**4 - 3 * s**5 + s**6))
    q = quaternion_multiply(quaternion_exp(travelled[:, None] * omega), orientation_wxyz)
    yaw = np.unwrap(heading_rad(q))
    positions[:, YAW] = yaw + (unwrap_near(float(yaw[0]), float(pose[YAW])) - yaw[0])
    velocities = np.gradient(positions, t, axis=0)
    velocities[-1] = 0.0
    if stop is not None:
        velocities[0, :YAW] = stop.velocities[0, :YAW]
    trajectory = CartesianTrajectory(
        t, positions, velocities, np.gradient(velocities, t, axis=0), q
    )
    return trajectory if check_trajectory(trajectory, envelope, start).ok else None


def min_jerk(
    start: FloatArray, goal: FloatArray, duration_s: float, dt_s: float = 0.01
) -> CartesianTrajectory:
    """Minimum-jerk straight line from ``start`` to ``goal`` (5,) over ``duration_s``."""
    n = max(2, int(np.ceil(duration_s / dt_s)) + 1)
    t = np.linspace(0.0, duration_s, n)
    pos, vel, acc = min_jerk_blend(t / duration_s)
    delta = np.asarray(goal, float) - np.asarray(start, float)
    return CartesianTrajectory(
        times_s=t,
        positions=start + pos[:, None] * delta,
        velocities=(vel / duration_s)[:, None] * delta,
        accelerations=(acc / duration_s**2)[:, None] * delta,
    )


MIN_JERK_PEAK_RATE: Final = 1.875
"""Peak of the minimum-jerk blend's derivative (at s = 1/2)."""


def stop_trajectory(
    pose: FloatArray,
    velocity: FloatArray,
    max_accel_m_s2: float,
    max_yaw_accel_rad_s2: float,
    dt_s: float = 0.002,
) -> CartesianTrajectory | None:
    """Bring a reference at ``pose`` moving at ``velocity`` (5,) to rest along its direction.

    The velocity falls as ``v0 (1 - b(t / T))`` with the minimum-jerk blend ``b``, so it starts
    with no acceleration step and ends at rest; ``T`` makes the peak deceleration
    ``1.875 |v0| / T`` equal the given limits. The stop covers ``v0 T / 2``; the gripper holds.
    None when nothing moves.
    """
    p0 = np.asarray(pose, dtype=np.float64)
    v0 = np.asarray(velocity, dtype=np.float64).copy()
    v0[GRIPPER] = 0.0
    speed, yaw_rate = float(np.linalg.norm(v0[:3])), abs(float(v0[YAW]))
    if speed < 1e-6 and yaw_rate < 1e-6:
        return None
    duration = max(
        MIN_JERK_PEAK_RATE * speed / max_accel_m_s2,
        MIN_JERK_PEAK_RATE * yaw_rate / max_yaw_accel_rad_s2,
        2 * dt_s,
    )
    n = int(np.ceil(duration / dt_s)) + 1
    t = np.linspace(0.0, duration, n)
    s = t / duration
    blend, rate, _ = min_jerk_blend(s)
    travelled = s - (2.5 * s**4 - 3 * s**5 + s**6)  # integral of 1 - blend over [0, s]
    return CartesianTrajectory(
        times_s=t,
        positions=p0 + (duration * travelled)[:, None] * v0,
        velocities=(1.0 - blend)[:, None] * v0,
        accelerations=-(rate / duration)[:, None] * v0,
    )


def stop_along_path(
    path: FloatArray,
    dt_s: float,
    velocity: FloatArray,
    max_accel_m_s2: float,
    max_yaw_accel_rad_s2: float,
) -> CartesianTrajectory | None:
    """Bring a reference to rest on its own path: ``path`` (M, 5) is the reference at the control
    rate from the current sample on, ``velocity`` (5,) its current velocity.

    Progress along the path slows as ``1 - b(t / T)`` (``b`` the minimum-jerk blend) with ``T``
    from the same peak-deceleration rule as ``stop_trajectory``, so the stop stays where the path
    was already checked; it covers half the path time ``T``. The gripper holds. None when nothing
    moves or the path is a single sample.
    """
    path = np.asarray(path, dtype=np.float64)
    v0 = np.asarray(velocity, dtype=np.float64)
    speed, yaw_rate = float(np.linalg.norm(v0[:3])), abs(float(v0[YAW]))
    if len(path) < 2 or (speed < 1e-6 and yaw_rate < 1e-6):
        return None
    duration = max(
        MIN_JERK_PEAK_RATE * speed / max_accel_m_s2,
        MIN_JERK_PEAK_RATE * yaw_rate / max_yaw_accel_rad_s2,
        2 * dt_s,
    )
    n = int(np.ceil(duration / dt_s))
    s = np.arange(n + 1) / n
    progress = np.minimum(n * (s - (2.5 * s**4 - 3 * s**5 + s**6)), len(path) - 1)
    index = np.arange(len(path))
    positions = np.column_stack([np.interp(progress, index, path[:, j]) for j in range(5)])
    positions = np.asarray(positions, dtype=np.float64)
    positions[:, GRIPPER] = path[0, GRIPPER]
    times: FloatArray = np.arange(n + 1, dtype=np.float64) * dt_s
    velocities = np.gradient(positions, times, axis=0)
    velocities[0] = v0
    velocities[0, GRIPPER] = 0.0
    velocities[-1] = 0.0
    return CartesianTrajectory(times, positions, velocities, np.gradient(velocities, times, axis=0))


STOP_ACCEL_FRACTIONS: Final = (0.5, 1.0)
"""Fractions of the envelope's acceleration limits tried, in order, to stop after an abort: half
leaves room for the tracking error, the full limit is the last stop still inside the envelope."""


def envelope_stop(
    pose: FloatArray,
    velocity: FloatArray,
    path: FloatArray,
    envelope: SafetyEnvelope,
    start: FloatArray,
    dt_s: float,
) -> tuple[CartesianTrajectory | None, float]:
    """The stop an aborting backend runs: a reference at ``pose`` moving at ``velocity`` (5,)
    comes to rest along its direction (``stop_trajectory``), else along ``path`` (the rest of
    the reference, ``stop_along_path``), each at the ``STOP_ACCEL_FRACTIONS`` of the envelope's
    acceleration limits in turn; the first that passes ``envelope`` from ``start``. None when
    none fits (or nothing moves), with the longest stop tried (s): how long to hold instead."""
    duration_s = 0.0
    for fraction in STOP_ACCEL_FRACTIONS:
        accel = fraction * envelope.max_accel_m_s2
        yaw_accel = fraction * envelope.max_yaw_accel_rad_s2
        for stop in (
            stop_trajectory(pose, velocity, accel, yaw_accel, dt_s),
            stop_along_path(path, dt_s, velocity, accel, yaw_accel),
        ):
            if stop is None:
                continue
            duration_s = max(duration_s, stop.duration_s)
            if check_trajectory(stop, envelope, start).ok:
                return stop, duration_s
    return None, duration_s


def abort_stop(
    pose: FloatArray,
    velocity: FloatArray,
    path: FloatArray,
    envelope: SafetyEnvelope,
    start: FloatArray,
    dt_s: float,
    orientation: FloatArray | None,
    angular_velocity_rad_s: FloatArray,
) -> tuple[CartesianTrajectory | None, float]:
    """``envelope_stop`` of a reference that may be oriented: with ``orientation`` (the last
    target's, w x y z; None after a five-DoF one) its rotation at ``angular_velocity_rad_s``
    comes to rest too (``oriented_stop``), or, if that stop does not fit, the position's stop
    holds the orientation (else it would hold the tilt the tool has). ``path`` may carry
    orientations (N, 9); the stop uses its poses."""
    stop, duration_s = envelope_stop(pose, velocity, path[:, :5], envelope, start, dt_s)
    if orientation is not None:
        oriented = oriented_stop(
            stop, pose, orientation, angular_velocity_rad_s, envelope, start, dt_s
        )
        if oriented is not None:
            return oriented, duration_s
        if stop is not None:
            stop = holding_orientation(stop, orientation)
    return stop, duration_s


REST_AFTER_ABORT_S: Final = 0.5
"""Longest hold after a watchdog abort while the arm comes to rest where it is."""
REST_SPEED_M_S: Final = 0.002
"""The TCP speed below which the arm counts as at rest."""


def min_jerk_duration(start: FloatArray, goal: FloatArray, speed_m_s: float = 0.25) -> float:
    """A comfortable duration: peak min-jerk speed is 1.875x the mean speed."""
    distance = float(np.linalg.norm(np.asarray(goal[:3]) - np.asarray(start[:3])))
    turn = float(abs(goal[3] - start[3]))
    return max(0.5, distance / speed_m_s, turn / 1.0)


def min_jerk_to(
    start: FloatArray, pose: FloatArray, duration_s: float | None = None
) -> CartesianTrajectory:
    """A robot's ``move_to``: minimum jerk from ``start`` to ``pose`` (x, y, z, yaw, gripper),
    the goal's yaw unwrapped near the start's, over ``duration_s`` (default
    ``min_jerk_duration``)."""
    goal = np.asarray(pose, float).copy()
    goal[YAW] = unwrap_near(float(goal[YAW]), float(start[YAW]))
    duration = duration_s or min_jerk_duration(start, goal)
    return min_jerk(start, goal, duration)


def circle_trajectory(
    center_m: tuple[float, float, float],
    radius_m: float,
    speed_m_s: float,
    laps: float,
    ramp_s: float = 0.5,
    dt_s: float = 0.01,
) -> tuple[CartesianTrajectory, float]:
    """Horizontal circle starting at center + (radius, 0, 0), speed ramped up smoothly over
    ``ramp_s``; returns the trajectory and the time at which full speed is reached."""
    omega = speed_m_s / radius_m
    duration = ramp_s + laps * 2 * np.pi / omega
    t = np.arange(0.0, duration + dt_s / 2, dt_s)
    s = np.clip(t / ramp_s, 0.0, 1.0)
    phid = omega * (3 * s**2 - 2 * s**3)
    phidd = np.where(t < ramp_s, omega * (6 * s - 6 * s**2) / ramp_s, 0.0)
    # Exact integral of the smoothstep ramp, then constant rate.
    ramp_phase = omega * ramp_s * (s**3 - s**4 / 2)
    phi = np.where(t < ramp_s, ramp_phase, omega * ramp_s / 2 + omega * (t - ramp_s))
    cx, cy, cz = center_m
    p = np.zeros((t.size, 5))
    v = np.zeros_like(p)
    a = np.zeros_like(p)
    p[:, 0] = cx + radius_m * np.cos(phi)
    p[:, 1] = cy + radius_m * np.sin(phi)
    p[:, 2] = cz
    v[:, 0] = -radius_m * np.sin(phi) * phid
    v[:, 1] = radius_m * np.cos(phi) * phid
    a[:, 0] = -radius_m * (np.cos(phi) * phid**2 + np.sin(phi) * phidd)
    a[:, 1] = radius_m * (-np.sin(phi) * phid**2 + np.cos(phi) * phidd)
    return CartesianTrajectory(t, p, v, a), ramp_s
