"""Speed and acceleration implied by the positions themselves, which the robot tracks.

Speed and acceleration are checked on the given derivatives *and* on the positions, because the
robot tracks the positions (``SimRobot`` interpolates positions with the given velocities; it
never reads the accelerations):

- *between samples*: ``|p[i+1] - p[i]| / h`` is the mean speed over a segment, so any motion
  through the samples reaches at least that speed; the second divided difference of positions is
  a weighted mean of the acceleration over two segments (Peano kernel), so any motion reaches at
  least that acceleration. Neither can refuse a trajectory whose true motion is inside the limits.
- *mismatch*: a motion whose acceleration stays within ``max_accel_m_s2`` has a mean speed over a
  segment within ``max_accel_m_s2 * h / 2`` of its velocity at either end. A larger gap means the
  given velocities do not belong to the positions (or the acceleration limit is broken inside the
  segment), and the interpolated reference would jerk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from langmp.arrays import FloatArray
from langmp.constants import YAW
from langmp.orientation import angular_velocity_rad_s
from langmp.trajectory import CartesianTrajectory


@dataclass(frozen=True)
class SampledRates:
    """Speed and acceleration implied by the positions alone, and how far the given velocities
    are from them (see the module docstring). Per segment (N-1,) or per inner sample (N-2,)."""

    segment_s: FloatArray
    speed_m_s: FloatArray
    yaw_rate_rad_s: FloatArray
    accel_m_s2: FloatArray
    yaw_accel_rad_s2: FloatArray
    velocity_mismatch_m_s: FloatArray
    yaw_rate_mismatch_rad_s: FloatArray


def sampled_rates(trajectory: CartesianTrajectory) -> SampledRates:
    """Divided differences of the positions and their gap to the given velocities."""
    t, p, v = trajectory.times_s, trajectory.positions, trajectory.velocities
    h = np.diff(t)
    chord = np.diff(p, axis=0) / h[:, None]
    # Second divided difference times 2: a mean of the acceleration over [t[i-1], t[i+1]].
    second = 2.0 * np.diff(chord, axis=0) / (h[:-1] + h[1:])[:, None]
    linear_gap = np.maximum(
        np.linalg.norm(chord[:, :3] - v[:-1, :3], axis=1),
        np.linalg.norm(chord[:, :3] - v[1:, :3], axis=1),
    )
    return SampledRates(
        segment_s=h,
        speed_m_s=np.linalg.norm(chord[:, :3], axis=1),
        yaw_rate_rad_s=np.abs(chord[:, YAW]),
        accel_m_s2=np.linalg.norm(second[:, :3], axis=1),
        yaw_accel_rad_s2=np.abs(second[:, YAW]),
        velocity_mismatch_m_s=linear_gap,
        yaw_rate_mismatch_rad_s=np.maximum(
            np.abs(chord[:, YAW] - v[:-1, YAW]), np.abs(chord[:, YAW] - v[1:, YAW])
        ),
    )


def angular_rates(q: FloatArray, t: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Mean angular speed per segment (N-1,) and the acceleration between segments (N-2,)."""
    omega = angular_velocity_rad_s(q, t)
    h = np.diff(t)
    accel = 2.0 * np.diff(omega, axis=0) / (h[:-1] + h[1:])[:, None]
    return np.linalg.norm(omega, axis=1), np.linalg.norm(accel, axis=1)
