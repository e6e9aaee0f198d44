"""Full-orientation DMP on unit quaternions, the paper's "Other Action Representations" option.

The DoFs are the rotation vector ``r = log(q * conj(g))`` (radians, base frame) of the current
orientation relative to the goal, so the linear DMP drives ``r`` to zero and every weight is an
angle about a base axis. Quaternions are (w, x, y, z) with w >= 0 for the results.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from langmp.dmp.config import DMPConfig
from langmp.dmp.rollout import rollout
from langmp.errors import InvalidInputError

FloatArray = NDArray[np.float64]


def quaternion_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product of (..., 4) arrays."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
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
    return q * np.array([1.0, -1.0, -1.0, -1.0])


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
    return scale * vector


def _unit(name: str, q: ArrayLike) -> FloatArray:
    array = np.asarray(q, dtype=np.float64)
    if array.shape != (4,) or not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{name} must be a finite quaternion (w, x, y, z), got {array!r}")
    norm = np.linalg.norm(array)
    if not 0.5 < norm < 2.0:
        raise InvalidInputError(f"{name} must be a unit quaternion, its norm is {norm:.3g}")
    return array / norm


def orientation_rollout(
    weights_rad: ArrayLike,
    start_quaternion: ArrayLike,
    goal_quaternion: ArrayLike,
    duration_s: float,
    config: DMPConfig = DMPConfig(),
    *,
    n_samples: int | None = None,
    dt_s: float | None = None,
    weight_bound_rad: float = np.pi,
) -> tuple[FloatArray, FloatArray]:
    """Sample an orientation DMP; returns (times_s (n,), quaternions (n, 4)).

    ``weights_rad`` (3, n_basis) shape the rotation vector about the base x, y and z axes.
    """
    start = _unit("start_quaternion", start_quaternion)
    goal = _unit("goal_quaternion", goal_quaternion)
    relative_start = quaternion_log(quaternion_multiply(start, quaternion_conjugate(goal)))
    result = rollout(
        weights_rad,
        relative_start,
        np.zeros(3),
        duration_s,
        config,
        n_samples=n_samples,
        dt_s=dt_s,
        weight_bound=weight_bound_rad,
    )
    quaternions = quaternion_multiply(quaternion_exp(result.positions.T), goal)
    quaternions = np.where(quaternions[:, :1] < 0, -quaternions, quaternions)
    return result.grid.times_s, quaternions
