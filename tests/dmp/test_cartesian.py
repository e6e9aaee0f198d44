"""The five-DoF end-effector DMP: gripper steps, bounds, quaternions, fitting, facts."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.constants import GRIPPER, Z
from langmp.dmp import (
    CartesianDMP,
    DMPConfig,
    DMPParameters,
    basis_centers,
    cartesian_rollout,
    fit_weights,
    orientation_rollout,
    rollout,
    step_effects,
)
from langmp.dmp.quaternion import quaternion_exp, quaternion_log, quaternion_multiply
from langmp.errors import InvalidInputError, WeightBoundsError

DMP = CartesianDMP()
START = np.array([0.4, 0.0, 0.3, 0.0, 0.0])
GOAL = np.array([0.5, 0.1, 0.05, 0.3])


def _weights() -> np.ndarray:
    return np.zeros((5, DMP.n_basis))


def test_one_weight_closes_the_gripper_at_60_percent() -> None:
    weights = _weights()
    index = int(np.argmin(np.abs(basis_centers(DMP.config) - 0.6)))
    weights[GRIPPER, index] = 1.0
    trajectory = cartesian_rollout(DMPParameters(weights, GOAL, 4.0), START, DMP, n_samples=1500)
    tt = trajectory.times_s / 4.0
    gripper = trajectory.positions[:, GRIPPER]
    assert np.all(gripper[tt < 0.6 - 1e-9] == 0.0)
    settled = step_effects(DMP.gripper_config)[index].settled_phase
    assert settled < 0.7
    assert gripper[np.searchsorted(tt, settled + 0.005)] >= 0.9
    assert gripper[-1] == pytest.approx(1.0, abs=1e-6)


def test_gripper_command_saturates_inside_0_1() -> None:
    weights = _weights()
    weights[GRIPPER, 2] = 1.0
    weights[GRIPPER, 4] = 1.0
    weights[GRIPPER, 8] = -0.5
    trajectory = cartesian_rollout(DMPParameters(weights, GOAL, 3.0), START, DMP, n_samples=900)
    gripper = trajectory.positions[:, GRIPPER]
    assert gripper.min() >= -1e-12 and gripper.max() <= 1.0 + 1e-12
    assert gripper[-1] == pytest.approx(0.5, abs=1e-5)


def test_cartesian_trajectory_reaches_goal_with_consistent_derivatives() -> None:
    rng = np.random.default_rng(5)
    weights = rng.uniform(-0.3, 0.3, (5, DMP.n_basis))
    weights[GRIPPER] = 0.0
    trajectory = cartesian_rollout(DMPParameters(weights, GOAL, 3.0), START, DMP, dt_s=2e-3)
    np.testing.assert_allclose(trajectory.positions[-1, :4], GOAL, atol=1e-3)
    numeric_velocity = np.gradient(trajectory.positions, trajectory.times_s, axis=0)
    np.testing.assert_allclose(trajectory.velocities[1:-1], numeric_velocity[1:-1], atol=2e-3)
    numeric_acceleration = np.gradient(trajectory.velocities, trajectory.times_s, axis=0)
    scale = np.max(np.abs(trajectory.accelerations), axis=0) + 1e-9
    assert (
        np.max(np.abs(trajectory.accelerations[1:-1] - numeric_acceleration[1:-1]) / scale) < 0.02
    )


def test_cartesian_rejects_bad_parameters() -> None:
    weights = _weights()
    weights[Z, 3] = 0.8
    with pytest.raises(WeightBoundsError, match=r"0\.8"):
        cartesian_rollout(DMPParameters(weights, GOAL, 3.0), START, DMP, n_samples=100)
    with pytest.raises(InvalidInputError, match="NaN"):
        DMPParameters(np.full((5, 11), np.nan), GOAL, 3.0)
    with pytest.raises(InvalidInputError, match="goal"):
        DMPParameters(_weights(), np.zeros(3), 3.0)
    with pytest.raises(InvalidInputError, match="duration_s"):
        DMPParameters(_weights(), GOAL, 0.0)
    with pytest.raises(InvalidInputError, match="gripper closure"):
        cartesian_rollout(
            DMPParameters(_weights(), GOAL, 3.0), [0.4, 0, 0.3, 0, 2.0], DMP, n_samples=100
        )
    with pytest.raises(InvalidInputError, match="n_basis"):
        CartesianDMP(config=DMPConfig(n_basis=8))


def test_fit_reproduces_a_smooth_path() -> None:
    n = 400
    tt = np.linspace(0.0, 1.0, n)
    blend = 10 * tt**3 - 15 * tt**4 + 6 * tt**5
    path = np.column_stack(
        (
            0.4 + 0.2 * blend,
            0.1 * np.sin(np.pi * tt),
            0.3 - 0.25 * blend + 0.08 * np.sin(np.pi * tt),
        )
    )
    result = fit_weights(path, DMPConfig(n_basis=25), weight_bound=0.5)
    assert np.all(result.residual_max < 5e-3)
    assert np.all(result.residual_rms < 2e-3)
    replay = rollout(
        result.weights, result.start, result.goal, 2.0, DMPConfig(n_basis=25), n_samples=601
    )
    on_path = replay.positions[:, :n]  # the first n samples span [0, T] exactly
    np.testing.assert_allclose(on_path.T[:: n // 4], path[:: n // 4], atol=5e-3)


def test_fit_respects_weight_bounds() -> None:
    tt = np.linspace(0.0, 1.0, 300)
    path = (0.5 * np.sin(2 * np.pi * tt))[:, None]
    result = fit_weights(path, weight_bound=0.3)
    assert np.max(np.abs(result.weights)) <= 0.3 + 1e-9


def test_quaternion_dmp_converges_to_goal_orientation() -> None:
    start = quaternion_exp(np.array([0.0, 0.0, 0.3]))
    goal = quaternion_exp(np.array([0.2, -0.4, 1.2]))
    rng = np.random.default_rng(6)
    times, quaternions = orientation_rollout(
        rng.uniform(-0.5, 0.5, (3, 11)), start, goal, 2.0, n_samples=800
    )
    assert times[-1] == pytest.approx(3.0)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=1), 1.0, atol=1e-12)
    error = quaternion_log(quaternion_multiply(quaternions[-1], goal * np.array([1, -1, -1, -1])))
    assert np.linalg.norm(error) < 1e-3
    np.testing.assert_allclose(quaternions[0], start, atol=1e-12)


def test_quaternion_log_exp_round_trip() -> None:
    vectors = np.random.default_rng(7).uniform(-1.5, 1.5, (50, 3))
    np.testing.assert_allclose(quaternion_log(quaternion_exp(vectors)), vectors, atol=1e-12)
