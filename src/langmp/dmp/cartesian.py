"""The paper's five-DoF end-effector DMP: x, y, z and yaw on Gaussian bases, the gripper on steps.

Units: x, y, z weights in meters, yaw weights in radians, gripper weights in closure (0 open,
1 closed). Each Gaussian weight displaces that DoF's virtual goal while its basis is active; the
path always ends at the goal. The gripper has no goal of its own (the paper's goal vector has
none): its command starts at the current closure and each step weight ``w_i`` adds ``w_i`` from
``tt = c_i`` on, so "close the gripper at 60 % of the motion" is the single weight ``+1`` on the
basis centered at 0.6. The command saturates at 0 and 1, so an extra "close" is harmless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, N_CARTESIAN_DOFS
from langmp.dmp.basis import BasisKind
from langmp.dmp.config import DMPConfig
from langmp.dmp.rollout import check_weights, rollout
from langmp.errors import InvalidInputError
from langmp.trajectory import CartesianTrajectory

DEFAULT_WEIGHT_BOUNDS = (0.5, 0.5, 0.5, math.pi, 1.0)
"""Largest |weight| per DoF: 0.5 m for x, y, z, pi rad for yaw, a full stroke for the gripper."""


@dataclass(frozen=True)
class CartesianDMP:
    """Configuration of the five-DoF DMP.

    The gripper spring is stiffer (``gripper_config``) so a step settles within about 8 % of T
    instead of 30 %; both share ``n_basis`` and the settling horizon of ``config``.
    """

    config: DMPConfig = DMPConfig()
    gripper_config: DMPConfig = DMPConfig(alpha=100.0)
    weight_bounds: tuple[float, float, float, float, float] = DEFAULT_WEIGHT_BOUNDS

    def __post_init__(self) -> None:
        if self.gripper_config.n_basis != self.config.n_basis:
            raise InvalidInputError(
                f"gripper_config.n_basis ({self.gripper_config.n_basis}) must equal "
                f"config.n_basis ({self.config.n_basis})"
            )
        if self.gripper_config.settle_fraction != self.config.settle_fraction:
            raise InvalidInputError(
                "gripper_config.settle_fraction must equal config.settle_fraction so both DoF "
                "kinds share one sample grid"
            )

    @property
    def n_basis(self) -> int:
        return self.config.n_basis


@dataclass(frozen=True)
class DMPParameters:
    """One DMP action: weights (5, n_basis) and the absolute goal (x_m, y_m, z_m, yaw_rad).

    The generator's goal offsets (dz, dyaw) are already added to the target object's pose here.
    """

    weights: FloatArray = field(repr=False)
    goal: FloatArray
    duration_s: float

    def __post_init__(self) -> None:
        weights = np.asarray(self.weights, dtype=np.float64)
        goal = np.asarray(self.goal, dtype=np.float64)
        if weights.ndim != 2 or weights.shape[0] != N_CARTESIAN_DOFS:
            raise InvalidInputError(
                f"weights must have shape ({N_CARTESIAN_DOFS}, n_basis), got {weights.shape}"
            )
        if goal.shape != (4,):
            raise InvalidInputError(f"goal must be (x_m, y_m, z_m, yaw_rad), got {goal.shape}")
        for name, array in (("weights", weights), ("goal", goal)):
            if not np.all(np.isfinite(array)):
                raise InvalidInputError(f"{name} contains NaN or inf: {array.tolist()}")
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise InvalidInputError(f"duration_s must be positive, got {self.duration_s}")
        object.__setattr__(self, "weights", weights)
        object.__setattr__(self, "goal", goal)


def saturated_gripper_weights(start_closure: float, weights: ArrayLike) -> FloatArray:
    """Step weights whose running sum keeps the command inside [0, 1].

    Each step saturates as it is applied, like a gripper at its stop: when already closed, +1
    does nothing and -0.5 then opens halfway.

    The critically damped spring's impulse response is non-negative, so a command inside
    [0, 1] keeps the sampled gripper inside [0, 1] too.
    """
    command = [start_closure]
    for weight in np.asarray(weights, dtype=np.float64):
        command.append(min(1.0, max(0.0, command[-1] + weight)))
    return np.diff(np.asarray(command))


def cartesian_rollout(
    parameters: DMPParameters,
    start_pose: ArrayLike,
    dmp: CartesianDMP = CartesianDMP(),
    *,
    n_samples: int | None = None,
    dt_s: float | None = None,
    start_velocity: ArrayLike | None = None,
) -> CartesianTrajectory:
    """Sample the five-DoF DMP from ``start_pose`` (x, y, z, yaw, closure) to its goal."""
    start = np.asarray(start_pose, dtype=np.float64)
    if start.shape != (N_CARTESIAN_DOFS,) or not np.all(np.isfinite(start)):
        raise InvalidInputError(f"start_pose must be 5 finite numbers, got {start!r}")
    if not 0.0 <= start[GRIPPER] <= 1.0:
        raise InvalidInputError(f"start gripper closure must be in [0, 1], got {start[GRIPPER]}")
    if parameters.weights.shape[1] != dmp.n_basis:
        raise InvalidInputError(
            f"weights have {parameters.weights.shape[1]} bases per DoF, the DMP has {dmp.n_basis}"
        )
    check_weights(parameters.weights, dmp.weight_bounds)
    velocity = np.zeros(N_CARTESIAN_DOFS) if start_velocity is None else np.asarray(start_velocity)
    shaped = rollout(
        parameters.weights[:GRIPPER],
        start[:GRIPPER],
        parameters.goal,
        parameters.duration_s,
        dmp.config,
        n_samples=n_samples,
        dt_s=dt_s,
        start_velocity=velocity[:GRIPPER],
        derivatives=True,
    )
    gripper = rollout(
        saturated_gripper_weights(start[GRIPPER], parameters.weights[GRIPPER])[None],
        start[GRIPPER : GRIPPER + 1],
        start[GRIPPER : GRIPPER + 1],
        parameters.duration_s,
        dmp.gripper_config,
        n_samples=shaped.grid.n_samples,
        start_velocity=velocity[GRIPPER : GRIPPER + 1],
        kind=BasisKind.STEP,
        derivatives=True,
    )
    assert shaped.velocities is not None
    assert shaped.accelerations is not None
    assert gripper.velocities is not None
    assert gripper.accelerations is not None
    return CartesianTrajectory(
        times_s=shaped.grid.times_s,
        positions=np.vstack((shaped.positions, gripper.positions)).T,
        velocities=np.vstack((shaped.velocities, gripper.velocities)).T,
        accelerations=np.vstack((shaped.accelerations, gripper.accelerations)).T,
    )
