"""The path a robot tracks between samples, where the position limits are checked.

Position limits are checked on the path a robot tracks, not only at the samples: the cubic
Hermite interpolant of positions and velocities (``hermite_critical_poses``), whose extremum in
each coordinate on each segment is found in closed form. The box and the floor are exact this
way; curved limits (reach, wrist reach, wrist yaw) are checked where a coordinate peaks and at
the 500 Hz ticks between 100 Hz samples (``BETWEEN_FRACTIONS``).
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray

from langmp.arrays import FloatArray
from langmp.trajectory import CartesianTrajectory


def hermite_critical_poses(
    trajectory: CartesianTrajectory,
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """Where the tracked path (the cubic Hermite interpolant of positions and velocities, as
    ``langmp.sim.reference.sample_at`` evaluates it) turns inside a segment.

    Returns ``(segment, times_s, poses)``: for every interior extremum of any coordinate, the
    segment index (M,), its time (M,) and the whole pose there (M, 5). With the samples, these
    hold the path's extremes in each coordinate exactly: per segment, the cubic
    ``p(s) = d + c s + b s^2 + a s^3`` has its extrema where ``3 a s^2 + 2 b s + c = 0``.
    """
    t, p, v = trajectory.times_s, trajectory.positions, trajectory.velocities
    h = np.diff(t)[:, None]
    p0, p1, m0, m1 = p[:-1], p[1:], v[:-1] * h, v[1:] * h
    a = 2 * p0 + m0 - 2 * p1 + m1
    b = -3 * p0 - 2 * m0 + 3 * p1 - m1
    c = m0
    disc = np.maximum(b * b - 3 * a * c, 0.0)
    cubic = np.abs(a) > 1e-12
    safe_a = np.where(cubic, a, 1.0)
    safe_b = np.where(np.abs(b) > 1e-12, b, 1.0)
    roots = np.stack(
        (
            np.where(cubic, (-b + np.sqrt(disc)) / (3 * safe_a), -c / (2 * safe_b)),
            np.where(cubic, (-b - np.sqrt(disc)) / (3 * safe_a), np.nan),
        )
    )  # (2, N-1, 5)
    valid = np.isfinite(roots) & (roots > 0.0) & (roots < 1.0)
    valid &= cubic | (np.abs(b) > 1e-12)
    _, segment, _ = np.nonzero(valid)
    s = roots[valid][:, None]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    poses = h00 * p0[segment] + h10 * m0[segment] + h01 * p1[segment] + h11 * m1[segment]
    times = t[segment] + s[:, 0] * h[segment, 0]
    return (
        segment.astype(np.int64),
        np.asarray(times, dtype=np.float64),
        np.asarray(poses, dtype=np.float64).reshape(-1, 5),
    )


BETWEEN_FRACTIONS: Final = (0.2, 0.4, 0.6, 0.8)
"""Points inside each segment where curved limits are also checked: the 500 Hz ticks a robot
tracks between 100 Hz samples."""


def between_poses(
    trajectory: CartesianTrajectory,
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """``hermite_critical_poses`` plus the path at ``BETWEEN_FRACTIONS`` of every segment."""
    segment, times, poses = hermite_critical_poses(trajectory)
    t = trajectory.times_s
    h = np.diff(t)
    inner = (t[:-1, None] + np.asarray(BETWEEN_FRACTIONS)[None] * h[:, None]).ravel()
    index = np.repeat(np.arange(len(h)), len(BETWEEN_FRACTIONS))
    return (
        np.concatenate((segment, index)),
        np.concatenate((times, inner)),
        np.vstack((poses, _hermite_at(trajectory, index, inner))),
    )


def _hermite_at(
    trajectory: CartesianTrajectory, segment: NDArray[np.int64], times_s: FloatArray
) -> FloatArray:
    """The tracked path at ``times_s`` (M,), each inside its ``segment``."""
    t, p, v = trajectory.times_s, trajectory.positions, trajectory.velocities
    h = (t[segment + 1] - t[segment])[:, None]
    s = (times_s - t[segment])[:, None] / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    out = h00 * p[segment] + h10 * v[segment] * h + h01 * p[segment + 1] + h11 * v[segment + 1] * h
    return np.asarray(out, dtype=np.float64)
