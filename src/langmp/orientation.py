"""Unit quaternions (w, x, y, z) of the tool: the math of the quaternion orientation option.

The DMP module's orientation DMP (``langmp.dmp.quaternion``), the trajectory's optional
orientation track, the safety envelope's tilt and angular-rate limits and the controller's full
orientation target all use these, so there is one Hamilton product and one convention: the tool
points down at tilt 0 and its heading (the yaw column of a trajectory) is the base-frame angle
of its x axis, ``atan2(R[1, 0], R[0, 0])`` as ``langmp.sim.controller.yaw_from_rotation``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray


def quaternion_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product of (..., 4) arrays."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=np.float64), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=np.float64), -1, 0)
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def quaternion_conjugate(q: FloatArray) -> FloatArray:
    return np.asarray(q, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])


def quaternion_exp(rotation_vector_rad: FloatArray) -> FloatArray:
    """Unit quaternion (..., 4) of the rotation by |r| radians about r/|r|."""
    r = np.asarray(rotation_vector_rad, dtype=np.float64)
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    half = 0.5 * angle
    scale = np.where(angle > 1e-12, np.sin(half) / np.maximum(angle, 1e-300), 0.5)
    return np.concatenate((np.cos(half), scale * r), axis=-1)


def quaternion_log(q: FloatArray) -> FloatArray:
    """Rotation vector (..., 3), radians, of unit quaternions; the shorter rotation is taken."""
    q = np.asarray(q, dtype=np.float64)
    q = np.where(q[..., :1] < 0, -q, q)
    vector = q[..., 1:]
    sin_half = np.linalg.norm(vector, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(sin_half, q[..., :1])
    scale = np.where(sin_half > 1e-12, angle / np.maximum(sin_half, 1e-300), 2.0)
    return np.asarray(scale * vector, dtype=np.float64)


def angle_between_rad(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Geodesic angle (...,) in [0, pi] between unit quaternions (q and -q are one rotation)."""
    dot = np.abs(np.sum(np.asarray(a, np.float64) * np.asarray(b, np.float64), axis=-1))
    return np.asarray(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)), dtype=np.float64)


def tool_quaternion(yaw_rad: ArrayLike) -> FloatArray:
    """The tool pointing down, turned by ``yaw_rad`` about base z: (..., 4) = (0, cos(yaw/2),
    sin(yaw/2), 0), the orientation the five-DoF (Euler) action space commands."""
    half = 0.5 * np.asarray(yaw_rad, dtype=np.float64)
    zero = np.zeros_like(half)
    return np.stack((zero, np.cos(half), np.sin(half), zero), axis=-1)


def heading_rad(q: ArrayLike) -> FloatArray:
    """The heading (...,) in (-pi, pi] of the tool's x axis about base z: the trajectory's yaw."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    return np.asarray(np.arctan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z)), dtype=np.float64)


def tilt_rad(q: ArrayLike) -> FloatArray:
    """Angle (...,) in [0, pi] between the tool's z axis and straight down."""
    _, x, y, _ = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    down = -(1 - 2 * (x * x + y * y))
    return np.asarray(np.arccos(np.clip(down, -1.0, 1.0)), dtype=np.float64)


def tool_axis(q: ArrayLike) -> FloatArray:
    """The tool's z axis (..., 3) in the base frame: where the fingertips point (down at tilt 0)."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    return np.stack((2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)), axis=-1)


def turned_about_z(q: ArrayLike, angle_rad: ArrayLike) -> FloatArray:
    """``q`` turned by ``angle_rad`` about base z (its heading grows by the angle, tilt kept)."""
    half = 0.5 * np.asarray(angle_rad, dtype=np.float64)
    zero = np.zeros_like(half)
    turn = np.stack((np.cos(half), zero, zero, np.sin(half)), axis=-1)
    return quaternion_multiply(turn, np.asarray(q, dtype=np.float64))


def continuous_signs(q: ArrayLike) -> FloatArray:
    """Quaternions (n, 4) with each sign flipped to the hemisphere of its predecessor, so that
    neighbours interpolate the short way."""
    q = np.asarray(q, dtype=np.float64)
    flips = np.sum(q[1:] * q[:-1], axis=1) < 0
    signs = np.concatenate(([1.0], np.cumprod(np.where(flips, -1.0, 1.0))))
    return np.asarray(q * signs[:, None], dtype=np.float64)


def nlerp(a: FloatArray, b: FloatArray, s: FloatArray) -> FloatArray:
    """Normalized linear interpolation (..., 4) from ``a`` to ``b`` at fractions ``s`` (..., 1):
    within 1e-5 rad of slerp for the few-milliradian steps between trajectory samples."""
    b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -b, b)
    mixed = (1.0 - s) * a + s * b
    return np.asarray(mixed / np.linalg.norm(mixed, axis=-1, keepdims=True), dtype=np.float64)


def angular_velocity_rad_s(q: FloatArray, times_s: FloatArray) -> FloatArray:
    """Mean angular velocity (n - 1, 3), base frame, over each segment of a sampled orientation:
    ``log(q[i+1] conj(q[i])) / h``."""
    relative = quaternion_multiply(q[1:], quaternion_conjugate(q[:-1]))
    return quaternion_log(relative) / np.diff(times_s)[:, None]
