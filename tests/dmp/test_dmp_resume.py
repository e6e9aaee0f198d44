"""The rest of a running DMP: from phase 0 it is the open-loop rollout; from any phase it is the
closed-loop stepper, step for step; a moved goal keeps position and velocity continuous."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.constants import GRIPPER
from langmp.dmp import CartesianDMP, DMPParameters, cartesian_rollout, saturated_gripper_weights
from langmp.dmp.basis import BasisKind
from langmp.dmp.resume import RunningDMP, resume_rollout
from langmp.dmp.stepper import DMPState, step
from langmp.errors import InvalidInputError


def _parameters(seed: int = 0) -> tuple[DMPParameters, np.ndarray]:
    rng = np.random.default_rng(seed)
    weights = rng.normal(0.0, 0.05, (5, 11))
    weights[GRIPPER] = 0.0
    weights[GRIPPER, 6] = 1.0
    start = np.array([0.3, -0.1, 0.4, 0.2, 0.0])
    return DMPParameters(weights, np.array([0.5, 0.1, 0.2, 0.6]), 3.0), start


def test_from_phase_zero_it_is_the_open_loop_rollout() -> None:
    parameters, start = _parameters()
    expected = cartesian_rollout(parameters, start, dt_s=0.01)
    got = resume_rollout(
        RunningDMP.from_parameters(parameters, start), 0.0, start, np.zeros(5), 0.01
    )
    assert got.n_samples == expected.n_samples
    np.testing.assert_allclose(got.times_s, expected.times_s, atol=1e-12)
    np.testing.assert_allclose(got.positions, expected.positions, atol=1e-12)
    np.testing.assert_allclose(got.velocities, expected.velocities, atol=1e-12)
    np.testing.assert_allclose(got.accelerations, expected.accelerations, atol=1e-9)


def test_from_any_phase_it_is_the_closed_loop_stepper_with_the_new_goal() -> None:
    parameters, start = _parameters(1)
    dmp = CartesianDMP()
    first = cartesian_rollout(parameters, start, dmp, dt_s=0.01)
    k = 120
    moved = parameters.goal + np.array([0.05, -0.03, 0.0, 0.0])
    running = RunningDMP.from_parameters(parameters, start).with_goal(moved)
    rest = resume_rollout(
        running, first.times_s[k] / 3.0, first.positions[k], first.velocities[k], 0.01, dmp,
        start_time_s=float(first.times_s[k]),
    )  # fmt: skip
    # continuity: the rest starts exactly where and how fast the running motion was
    np.testing.assert_allclose(rest.positions[0], first.positions[k], atol=1e-15)
    np.testing.assert_allclose(rest.velocities[0], first.velocities[k], atol=1e-15)
    # and it is the stepper, step for step, with the goal moved at that phase
    state = DMPState(
        first.times_s[k] / 3.0, first.positions[k, :GRIPPER], first.velocities[k, :GRIPPER]
    )
    for i in range(1, 40):
        state = step(state, parameters.weights[:GRIPPER], moved, 3.0, 0.01, dmp.config)
        np.testing.assert_allclose(rest.positions[i, :GRIPPER], state.position, atol=1e-12)
    grip = DMPState(
        first.times_s[k] / 3.0, first.positions[k, GRIPPER:], first.velocities[k, GRIPPER:]
    )
    steps = saturated_gripper_weights(0.0, parameters.weights[GRIPPER])[None]
    for i in range(1, 80):
        grip = step(grip, steps, [0.0], 3.0, 0.01, dmp.gripper_config, BasisKind.STEP)
        np.testing.assert_allclose(rest.positions[i, GRIPPER:], grip.position, atol=1e-12)
    assert abs(rest.positions[-1, 0] - moved[0]) < 0.01  # it converges to the moved goal


def test_bad_state_is_refused() -> None:
    parameters, start = _parameters(2)
    running = RunningDMP.from_parameters(parameters, start)
    with pytest.raises(InvalidInputError, match="tt >= 0"):
        resume_rollout(running, -0.1, start, np.zeros(5), 0.01)
    with pytest.raises(InvalidInputError, match="5 values"):
        resume_rollout(running, 0.1, start[:4], np.zeros(5), 0.01)
