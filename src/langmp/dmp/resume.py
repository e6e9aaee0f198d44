"""The rest of a running five-DoF DMP, sampled from any phase with any goal and weights.

LMP-Adapt changes the goal (a moving target) or the weights (a re-generated shape) while the arm
moves. The DMP's state (phase, position, velocity) carries over, so the remaining motion starts
exactly where the running one is, with the same velocity: ``resume_rollout`` integrates it with
the closed-loop stepper's exact one-step map (``langmp.dmp.stepper``), so from phase 0 it equals
``cartesian_rollout`` on the same grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from langmp.arrays import FloatArray
from langmp.constants import GRIPPER, N_CARTESIAN_DOFS
from langmp.dmp.basis import BasisKind, forcing_matrix
from langmp.dmp.cartesian import CartesianDMP, DMPParameters, saturated_gripper_weights
from langmp.dmp.config import DMPConfig
from langmp.dmp.discretize import step_transition
from langmp.dmp.rollout import check_weights
from langmp.errors import InvalidInputError
from langmp.trajectory import CartesianTrajectory


@dataclass(frozen=True)
class RunningDMP:
    """What a running motion follows: weights (5, n_basis), the goal (x_m, y_m, z_m, yaw_rad),
    T in seconds, and the gripper's start closure (its step weights are saturated from it).

    A moving target changes the goal; a re-generated plan may change everything, and its
    gripper steps are saturated from the closure the motion started with, as the first plan's
    were, so the hand opens or closes only where a plan's own steps say.
    """

    weights: FloatArray = field(repr=False)
    goal: FloatArray
    duration_s: float
    gripper_start: float

    @classmethod
    def from_parameters(cls, parameters: DMPParameters, start_pose: ArrayLike) -> RunningDMP:
        start = np.asarray(start_pose, dtype=np.float64)
        return cls(
            parameters.weights, parameters.goal, parameters.duration_s, float(start[GRIPPER])
        )

    def with_goal(self, goal: ArrayLike) -> RunningDMP:
        return RunningDMP(
            self.weights, np.asarray(goal, float), self.duration_s, self.gripper_start
        )

    @property
    def parameters(self) -> DMPParameters:
        return DMPParameters(self.weights, self.goal, self.duration_s)


def _accelerations(
    tt: FloatArray,
    positions: FloatArray,
    velocities: FloatArray,
    weights: FloatArray,
    goal: FloatArray,
    duration_s: float,
    config: DMPConfig,
    kind: BasisKind,
) -> FloatArray:
    """x'' per second squared from the transformation system at each sample (D, N)."""
    ab = config.alpha * config.beta_value
    forcing = weights @ forcing_matrix(tt, config, kind).T
    error = positions - goal[:, None]
    e_ddot = -ab * error - config.alpha * velocities * duration_s + ab * forcing
    return np.asarray(e_ddot / duration_s**2)


def _integrate(
    tt0: float,
    n_steps: int,
    dtt: float,
    position: FloatArray,
    rate: FloatArray,
    weights: FloatArray,
    goal: FloatArray,
    config: DMPConfig,
    kind: BasisKind,
) -> tuple[FloatArray, FloatArray]:
    """Positions and ``dx/dtt`` (D, n_steps + 1) from ``tt0`` by the exact one-step map."""
    phi, gamma = step_transition(config, dtt)
    mid = np.asarray(tt0 + (np.arange(n_steps) + 0.5) * dtt, dtype=np.float64)
    forcing = np.asarray(weights @ forcing_matrix(mid, config, kind).T)  # (D, n_steps)
    error = np.empty((len(goal), n_steps + 1))
    e_rate = np.empty_like(error)
    error[:, 0], e_rate[:, 0] = position - goal, rate
    for k in range(n_steps):
        e, r, f = error[:, k], e_rate[:, k], forcing[:, k]
        error[:, k + 1] = phi[0, 0] * e + phi[0, 1] * r + gamma[0] * f
        e_rate[:, k + 1] = phi[1, 0] * e + phi[1, 1] * r + gamma[1] * f
    return error + goal[:, None], e_rate


def resume_rollout(
    running: RunningDMP,
    tt: float,
    pose: ArrayLike,
    velocity: ArrayLike,
    dt_s: float,
    dmp: CartesianDMP = CartesianDMP(),
    *,
    start_time_s: float = 0.0,
) -> CartesianTrajectory:
    """The motion from phase ``tt`` (t / T), pose (5,) and velocity (5,) per second, sampled
    every ``dt_s`` to the end of the settling horizon ``(1 + settle_fraction) T``; its first
    sample is the given state at ``start_time_s``. At least two samples."""
    x0 = np.asarray(pose, dtype=np.float64)
    v0 = np.asarray(velocity, dtype=np.float64)
    if x0.shape != (N_CARTESIAN_DOFS,) or v0.shape != (N_CARTESIAN_DOFS,):
        raise InvalidInputError(f"pose and velocity must be 5 values, got {x0.shape}, {v0.shape}")
    if not (np.all(np.isfinite(x0)) and np.all(np.isfinite(v0)) and np.isfinite(tt) and tt >= 0):
        raise InvalidInputError(f"state must be finite with tt >= 0, got tt={tt}")
    if not dt_s > 0:
        raise InvalidInputError(f"dt_s must be > 0, got {dt_s}")
    weights = running.parameters.weights
    check_weights(weights, dmp.weight_bounds)
    T = running.duration_s
    dtt = dt_s / T
    n_steps = max(1, int(np.ceil((dmp.config.horizon_phase - tt) / dtt - 1e-9)))
    shaped_w, goal = weights[:GRIPPER], np.asarray(running.goal, dtype=np.float64)
    grip_w = saturated_gripper_weights(running.gripper_start, weights[GRIPPER])[None]
    grip_goal = np.array([running.gripper_start])
    times_tt = np.asarray(tt + np.arange(n_steps + 1) * dtt, dtype=np.float64)
    pos, rate = _integrate(
        tt, n_steps, dtt, x0[:GRIPPER], v0[:GRIPPER] * T, shaped_w, goal, dmp.config,
        BasisKind.GAUSSIAN,
    )  # fmt: skip
    g_pos, g_rate = _integrate(
        tt, n_steps, dtt, x0[GRIPPER:], v0[GRIPPER:] * T, grip_w, grip_goal, dmp.gripper_config,
        BasisKind.STEP,
    )  # fmt: skip
    vel, g_vel = rate / T, g_rate / T
    acc = _accelerations(times_tt, pos, vel, shaped_w, goal, T, dmp.config, BasisKind.GAUSSIAN)
    g_acc = _accelerations(
        times_tt, g_pos, g_vel, grip_w, grip_goal, T, dmp.gripper_config, BasisKind.STEP
    )
    return CartesianTrajectory(
        times_s=np.asarray(start_time_s + (times_tt - tt) * T, dtype=np.float64),
        positions=np.vstack((pos, g_pos)).T,
        velocities=np.vstack((vel, g_vel)).T,
        accelerations=np.vstack((acc, g_acc)).T,
    )
