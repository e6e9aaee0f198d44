"""Full-orientation DMP on unit quaternions, the paper's "Other Action Representations" option.

The DoFs are the rotation vector ``r = log(q * conj(g))`` (radians, base frame) of the current
orientation relative to the goal, so the linear DMP drives ``r`` to zero and every weight is an
angle about a base axis. Quaternions are (w, x, y, z) with w >= 0 for the results.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray
from langmp.dmp.config import DMPConfig
from langmp.dmp.rollout import rollout
from langmp.errors import InvalidInputError
from langmp.orientation import (
    quaternion_conjugate,
    quaternion_exp,
    quaternion_log,
    quaternion_multiply,
)

__all__ = [
    "orientation_rollout",
    "quaternion_conjugate",
    "quaternion_exp",
    "quaternion_log",
    "quaternion_multiply",
]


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
