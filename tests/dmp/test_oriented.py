"""The quaternion action space's DMP: the orientation DMP sampled with x, y, z on one grid, its
facts measured through quaternions, and the rule-based planner's rotation-vector fits."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.constants import YAW
from langmp.dmp import (
    CartesianDMP,
    DMPConfig,
    DMPParameters,
    OrientationParameters,
    basis_effects,
    cartesian_rollout,
    oriented_rollout,
    worst_case_final_error,
)
from langmp.dmp.facts import orientation_facts
from langmp.errors import InvalidInputError, PlanningError
from langmp.orientation import (
    angle_between_rad,
    heading_rad,
    quaternion_exp,
    quaternion_multiply,
    tilt_rad,
    tool_quaternion,
)
from langmp.policy.generator import MotionPlan
from langmp.policy.rule_based.orientation_fit import in_quaternion_space, rotation_path_rad

DMP = CartesianDMP()
N = DMP.n_basis


def _tilted(rotation: list[float], yaw_rad: float) -> np.ndarray:
    return quaternion_multiply(quaternion_exp(np.array(rotation)), tool_quaternion(yaw_rad))


def test_oriented_rollout_matches_positions_and_reaches_a_tilted_goal() -> None:
    weights = np.zeros((5, N))
    weights[2, 2:5] = 0.1
    parameters = DMPParameters(weights, np.array([0.5, 0.1, 0.1, 0.0]), 3.0)
    rotation = np.zeros((3, N))
    rotation[0, 3] = 0.5  # a tilt bump about base x on the way
    goal = _tilted([0.0, 0.3, 0.0], 1.0)
    start = np.array([0.4, 0.0, 0.3, 2 * np.pi, 0.0])  # yaw one turn up: the branch is kept
    trajectory = oriented_rollout(
        parameters, OrientationParameters(rotation, goal), start, tool_quaternion(0.0), DMP,
        dt_s=0.01,
    )  # fmt: skip
    euler = cartesian_rollout(parameters, start, DMP, dt_s=0.01)
    np.testing.assert_array_equal(trajectory.times_s, euler.times_s)
    np.testing.assert_array_equal(trajectory.positions[:, :3], euler.positions[:, :3])
    assert trajectory.orientations is not None
    q = trajectory.orientations
    assert float(angle_between_rad(q[-1], goal)) < 1e-3
    assert abs(float(tilt_rad(q[-1])) - 0.3) < 1e-3
    assert float(np.max(tilt_rad(q))) > 0.3 + 0.02  # the bump tilts beyond the goal's tilt
    # The yaw column is the heading, continuous and on the start's branch.
    wrapped = np.angle(np.exp(1j * (trajectory.positions[:, YAW] - heading_rad(q))))
    assert np.abs(wrapped).max() < 1e-9
    assert abs(trajectory.positions[0, YAW] - 2 * np.pi) < 1e-9
    gap = np.abs(np.gradient(trajectory.positions[:, YAW], trajectory.times_s))
    np.testing.assert_allclose(trajectory.velocities[:, YAW], np.gradient(
        trajectory.positions[:, YAW], trajectory.times_s, edge_order=2), atol=1e-12)  # fmt: skip
    assert gap.max() < 3.0


def test_oriented_rollout_refuses_yaw_weights_bad_quaternions_and_weights_past_bounds() -> None:
    weights = np.zeros((5, N))
    weights[YAW, 0] = 0.1
    parameters = DMPParameters(weights, np.array([0.5, 0.0, 0.2, 0.0]), 2.0)
    start = np.array([0.4, 0.0, 0.3, 0.0, 0.0])
    down = tool_quaternion(0.0)
    with pytest.raises(InvalidInputError, match="yaw weights must be zero"):
        oriented_rollout(parameters, OrientationParameters(np.zeros((3, N)), down), start, down)
    with pytest.raises(InvalidInputError, match="unit quaternion"):
        OrientationParameters(np.zeros((3, N)), [0.0, 2.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="finite"):
        OrientationParameters(np.zeros((3, N)), [np.nan, 1.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"shape \(3, n_basis\)"):
        OrientationParameters(np.zeros((2, N)), down)
    parameters = DMPParameters(np.zeros((5, N)), np.array([0.5, 0.0, 0.2, 0.0]), 2.0)
    with pytest.raises(InvalidInputError, match="allowed range"):
        oriented_rollout(parameters, OrientationParameters(np.full((3, N), 4.0), down), start, down)


def test_orientation_facts_are_measured_through_quaternions_and_agree_with_the_linear_dmp() -> None:
    config = DMPConfig()
    facts = orientation_facts(config, np.pi)
    linear = basis_effects(config)
    # A single small weight: the angle from the goal is the linear displacement.
    np.testing.assert_allclose(
        facts.peak_angle_per_rad, [b.peak_gain for b in linear], rtol=1e-3, atol=1e-4
    )
    # All three axes at the bound: sqrt(3) times one DoF's worst case.
    assert facts.worst_case_final_rad == pytest.approx(
        np.sqrt(3) * worst_case_final_error(config, np.pi), rel=1e-3
    )
    assert facts.remaining[0] == pytest.approx(1.0)
    assert 0.0 < facts.remaining[5] < facts.remaining[2] < 1.0
    rotations = {r: (tilt, axis) for r, tilt, _, axis in facts.composed}
    tilt, axis = rotations[(0.3, 0.0, 0.0)]
    assert tilt == pytest.approx(0.3) and axis[1] > 0  # +rx tilts the fingertips toward +y
    # A DMP with other gains gives other facts: nothing is hard-coded.
    other = orientation_facts(DMPConfig(n_basis=7), np.pi)
    assert len(other.peak_angle_per_rad) == 7


def test_rule_based_rotation_fit_follows_a_turning_path_about_z_only() -> None:
    times = np.linspace(0.0, 1.0, 201)
    blend = 10 * times**3 - 15 * times**4 + 6 * times**5
    path = np.zeros((201, 4))
    path[:, :3] = [0.5, 0.0, 0.2]
    path[:, YAW] = 0.2 + 1.1 * blend
    euler = MotionPlan(np.zeros((5, N)), 0.05, 1.1, 3.0, "banana")
    plan, error_rad = in_quaternion_space(euler, path, 0.2, DMP)
    assert plan.orientation is not None and plan.dyaw_rad == 0.0
    assert np.all(plan.weights[YAW] == 0.0)
    np.testing.assert_allclose(plan.orientation.weights_rad[:2], 0.0, atol=1e-12)
    np.testing.assert_allclose(plan.orientation.goal_rotation_rad, [0.0, 0.0, 1.1], atol=1e-9)
    assert error_rad < 0.005
    # Rolled out, the fitted orientation DMP follows the path's orientation.
    goal = quaternion_multiply(
        quaternion_exp(plan.orientation.goal_rotation_rad), tool_quaternion(0.2)
    )
    trajectory = oriented_rollout(
        DMPParameters(plan.weights, np.array([0.5, 0.0, 0.2, 1.3]), 1.0),
        OrientationParameters(plan.orientation.weights_rad, goal),
        np.array([0.5, 0.0, 0.2, 0.2, 0.0]),
        tool_quaternion(0.2),
        DMP,
        n_samples=round(200 * DMP.config.horizon_phase) + 1,
    )
    assert trajectory.orientations is not None
    along = angle_between_rad(trajectory.orientations[:201], tool_quaternion(path[:, YAW]))
    assert float(along.max()) < 0.01
    with pytest.raises(PlanningError, match="half a turn"):
        rotation_path_rad(tool_quaternion(np.linspace(0.0, 4.0, 50)))
