"""The quaternion option on the MuJoCo Panda: a tilted orientation DMP is tracked as a full
orientation target, and the envelope refuses tilts beyond its bound before anything moves."""

from __future__ import annotations

import numpy as np
import pytest

from langmp.dmp import CartesianDMP, DMPParameters, OrientationParameters, oriented_rollout
from langmp.orientation import (
    angle_between_rad,
    quaternion_exp,
    quaternion_multiply,
    tilt_rad,
    tool_quaternion,
)
from langmp.safety import EnvelopeViolationError
from langmp.sim import SceneSpec, SimRobot
from langmp.sim.reference import sample_oriented_at


def _tilted_goal(tilt_about_x_rad: float, yaw_rad: float) -> np.ndarray:
    return quaternion_multiply(
        quaternion_exp(np.array([tilt_about_x_rad, 0.0, 0.0])), tool_quaternion(yaw_rad)
    )


def test_sim_robot_tracks_a_tilted_orientation_dmp_and_refuses_too_much_tilt() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    dmp = CartesianDMP()
    start = robot.commanded_pose()
    start_q = robot.commanded_orientation()
    assert float(tilt_rad(start_q)) < 0.01  # home points down
    weights = np.zeros((5, dmp.n_basis))
    goal = np.array([0.5, 0.1, 0.25, 0.0])
    # Tilt 0.35 rad about base x, with a bump about base y in the middle of the motion.
    rotation = np.zeros((3, dmp.n_basis))
    rotation[1, 3:6] = 0.15
    goal_q = _tilted_goal(0.35, 0.3)
    trajectory = oriented_rollout(
        DMPParameters(weights, goal, 3.0),
        OrientationParameters(rotation, goal_q),
        start,
        start_q,
        dmp,
        dt_s=0.01,
    )
    result = robot.execute(trajectory)
    assert result.completed, result.aborted_reason
    measured = robot.end_effector_state().orientation_wxyz
    assert measured is not None
    assert float(angle_between_rad(measured, goal_q)) < 0.01
    assert abs(float(tilt_rad(measured)) - 0.35) < 0.01
    np.testing.assert_allclose(robot.end_effector_state().position_m, goal[:3], atol=0.003)
    # The rotation on the way is followed too, not only the goal: compare at the ticks.
    dt = 1.0 / robot.control_rate_hz
    reference = sample_oriented_at(trajectory, dt * np.arange(1, len(result.measured_poses) + 1))
    assert reference.shape[1] == 9
    assert np.max(np.abs(result.measured_poses[:, 3] - reference[:, 3])) < 0.02

    # From the tilted tool, a five-DoF (pointing-down) trajectory would snap the wrist round.
    pose = robot.commanded_pose()
    with pytest.raises(EnvelopeViolationError, match="start orientation offset"):
        robot.move_to(pose + np.array([0.0, 0.0, 0.02, 0.0, 0.0]))

    # Tilting on to 0.9 rad passes every other limit but the envelope's tilt bound.
    steep = oriented_rollout(
        DMPParameters(weights, np.array([*pose[:3], 0.0]), 3.0),
        OrientationParameters(np.zeros((3, dmp.n_basis)), _tilted_goal(0.9, 0.3)),
        pose,
        robot.commanded_orientation(),
        dmp,
        dt_s=0.01,
    )
    with pytest.raises(EnvelopeViolationError, match="tilt from tool-down") as refused:
        robot.execute(steep)
    assert "rx and ry weights" in refused.value.report.feedback()


ABORT_TICK = 100


@pytest.mark.parametrize("reach_x_m", [0.55, None], ids=["moving", "turning-in-place"])
def test_an_abort_mid_rotation_brings_the_rotation_to_rest_without_snapping_down(
    reach_x_m: float | None,
) -> None:
    """A refused replacement stops the reference smoothly: the rotation decelerates along its
    axis and the tool keeps its tilt (a five-DoF stop would swing it back to pointing down, and
    a turn in place would stop dead)."""
    robot = SimRobot(SceneSpec(objects=()))
    dmp = CartesianDMP()
    start = robot.commanded_pose()
    goal = np.array([reach_x_m if reach_x_m is not None else start[0], *start[1:3], 0.0])
    goal_q = _tilted_goal(0.4, 0.0)
    trajectory = oriented_rollout(
        DMPParameters(np.zeros((5, dmp.n_basis)), goal, 2.0),
        OrientationParameters(np.zeros((3, dmp.n_basis)), goal_q),
        start,
        robot.commanded_orientation(),
        dmp,
        dt_s=0.01,
    )
    far = oriented_rollout(
        DMPParameters(np.zeros((5, dmp.n_basis)), np.array([0.6, 0.2, 0.3, 0.0]), 2.0),
        OrientationParameters(np.zeros((3, dmp.n_basis)), goal_q),
        np.array([0.6, 0.2, 0.3, 0.0, 0.0]),
        goal_q,
        dmp,
        dt_s=0.01,
    )
    tilts: list[float] = []

    def replace_midway(tick: int, state: object) -> object:
        del state
        tilts.append(float(tilt_rad(robot.end_effector_state().orientation_wxyz)))
        return far if tick == ABORT_TICK else None  # 0.2 s in, while the tool turns fast

    result = robot.execute(trajectory, on_step=replace_midway)  # type: ignore[arg-type]
    assert result.abort is not None and "replacement trajectory refused" in result.abort.message
    at_abort = tilts[ABORT_TICK]
    assert 0.05 < at_abort < 0.35
    robot.hold(0.2)
    final = float(tilt_rad(robot.end_effector_state().orientation_wxyz))
    # It comes to rest a little further along its rotation (decelerating), not at 0.
    assert at_abort + 0.005 < final < at_abort + 0.15
    assert abs(float(tilt_rad(robot.commanded_orientation())) - final) < 0.01
