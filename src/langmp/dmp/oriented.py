"""The quaternion action space: the five-DoF DMP's x, y, z and gripper with the orientation DMP
(``langmp.dmp.quaternion``) in place of yaw, sampled into one oriented ``CartesianTrajectory``.

The paper runs Euler-angle (yaw) DMPs throughout and names quaternions as the alternative
parameterization ("Other Action Representations"); this module is that alternative. Its three
orientation DoFs are the rotation vector about the base x, y and z axes (radians), so a weight
tilts or turns the tool about a fixed axis; the trajectory's yaw column is the heading of the
sampled orientation, so everything that reads yaw (the wrist range, the watchdog) still works.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike

from langmp.angles import unwrap_near
from langmp.arrays import FloatArray
from langmp.constants import YAW
from langmp.dmp.cartesian import CartesianDMP, DMPParameters, cartesian_rollout
from langmp.dmp.quaternion import orientation_rollout
from langmp.dmp.rollout import check_weights
from langmp.errors import InvalidInputError
from langmp.orientation import continuous_signs, heading_rad
from langmp.trajectory import CartesianTrajectory


class Orientation(StrEnum):
    """How an action sets the tool's orientation (``--orientation``): the paper's Euler angle
    (yaw about base z, tool pointing down) or the full orientation on unit quaternions."""

    EULER = "euler"
    QUATERNION = "quaternion"

    @classmethod
    def parse(cls, text: str) -> Orientation:
        try:
            return cls(text.strip().lower())
        except ValueError:
            raise InvalidInputError(
                f"--orientation {text!r} is not valid; use euler (yaw, the tool pointing down: "
                "the paper's default) or quaternion (the full orientation: rx, ry, rz weights "
                "and a goal rotation)"
            ) from None


ORIENTATION_DOFS = ("rx", "ry", "rz")
"""The orientation DMP's DoFs: rotation about base x, y and z, radians."""


def unit_quaternion(name: str, q: ArrayLike, tolerance: float = 1e-3) -> FloatArray:
    """``q`` (w, x, y, z) normalized; ``InvalidInputError`` naming ``name`` when it is not finite
    or its norm is off 1 by more than ``tolerance``."""
    array = np.asarray(q, dtype=np.float64)
    if array.shape != (4,) or not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{name} must be 4 finite numbers (w, x, y, z), got {array!r}")
    norm = float(np.linalg.norm(array))
    if abs(norm - 1.0) > tolerance:
        raise InvalidInputError(
            f"{name} must be a unit quaternion (w, x, y, z); its norm is {norm:.4g}"
        )
    return array / norm


@dataclass(frozen=True)
class OrientationParameters:
    """The orientation half of one quaternion-mode action: weights (3, n_basis), radians, on the
    rotation vector about base x, y, z, and the absolute goal orientation (w, x, y, z)."""

    weights_rad: FloatArray = field(repr=False)
    goal_wxyz: FloatArray

    def __post_init__(self) -> None:
        weights = np.asarray(self.weights_rad, dtype=np.float64)
        if weights.ndim != 2 or weights.shape[0] != len(ORIENTATION_DOFS):
            raise InvalidInputError(
                f"orientation weights must have shape (3, n_basis) for {ORIENTATION_DOFS}, got "
                f"{weights.shape}"
            )
        if not np.all(np.isfinite(weights)):
            raise InvalidInputError(f"orientation weights contain NaN or inf: {weights.tolist()}")
        object.__setattr__(self, "weights_rad", weights)
        object.__setattr__(self, "goal_wxyz", unit_quaternion("goal_wxyz", self.goal_wxyz))


def oriented_rollout(
    parameters: DMPParameters,
    orientation: OrientationParameters,
    start_pose: ArrayLike,
    start_wxyz: ArrayLike,
    dmp: CartesianDMP = CartesianDMP(),
    *,
    n_samples: int | None = None,
    dt_s: float | None = None,
) -> CartesianTrajectory:
    """Sample x, y, z and the gripper as ``cartesian_rollout`` does and the orientation DMP from
    ``start_wxyz`` to ``orientation.goal_wxyz`` on the same grid.

    ``parameters``' yaw weights must be zero (the orientation weights replace them) and its goal
    yaw is ignored. The yaw column is the heading of the orientations, unwrapped near
    ``start_pose``'s yaw; its derivatives are second-order finite differences.
    """
    if np.any(parameters.weights[YAW] != 0.0):
        raise InvalidInputError(
            "in the quaternion action space the rx, ry, rz weights replace the yaw weights; "
            "the yaw weights must be zero"
        )
    if orientation.weights_rad.shape[1] != dmp.n_basis:
        raise InvalidInputError(
            f"orientation weights have {orientation.weights_rad.shape[1]} bases per DoF, the "
            f"DMP has {dmp.n_basis}"
        )
    bound = dmp.weight_bounds[YAW]
    check_weights(orientation.weights_rad, (bound, bound, bound))
    start = unit_quaternion("start_wxyz", start_wxyz)
    positional = cartesian_rollout(parameters, start_pose, dmp, n_samples=n_samples, dt_s=dt_s)
    times, quaternions = orientation_rollout(
        orientation.weights_rad,
        start,
        orientation.goal_wxyz,
        parameters.duration_s,
        dmp.config,
        n_samples=None if dt_s is not None else positional.n_samples,
        dt_s=dt_s,
        weight_bound_rad=bound,
    )
    if times.shape != positional.times_s.shape or not np.allclose(times, positional.times_s):
        raise InvalidInputError("internal: the orientation and position grids differ")
    quaternions = continuous_signs(quaternions)
    yaw = np.unwrap(heading_rad(quaternions))
    yaw += unwrap_near(float(yaw[0]), float(np.asarray(start_pose, np.float64)[YAW])) - yaw[0]
    positions = positional.positions.copy()
    velocities = positional.velocities.copy()
    accelerations = positional.accelerations.copy()
    positions[:, YAW] = yaw
    velocities[:, YAW] = np.gradient(yaw, times, edge_order=2)
    accelerations[:, YAW] = np.gradient(velocities[:, YAW], times, edge_order=2)
    return CartesianTrajectory(times, positions, velocities, accelerations, quaternions)
