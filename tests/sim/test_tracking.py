"""The arm tracks an 8 cm-radius circle at 0.4 m/s within the issue's floors."""

from __future__ import annotations

import numpy as np

from langmp.robot import Robot
from langmp.sim import SceneSpec, SimRobot
from langmp.sim.reference import circle_trajectory, sample_at


def test_circle_tracking_error_within_floor() -> None:
    robot = SimRobot(SceneSpec(objects=()))
    assert isinstance(robot, Robot)
    assert robot.control_rate_hz >= 500
    trajectory, full_speed_s = circle_trajectory((0.45, 0.0, 0.3), 0.08, 0.4, laps=1.5)
    robot.move_to(trajectory.positions[0], 1.5)
    robot.hold(0.3)
    result = robot.execute(trajectory)
    assert result.completed
    dt = 1.0 / robot.control_rate_hz
    tick_times = dt * np.arange(1, len(result.measured_poses) + 1)
    reference = sample_at(trajectory, tick_times)
    error = np.linalg.norm(result.measured_poses[:, :3] - reference[:, :3], axis=1)
    speed = np.linalg.norm(np.diff(reference[:, :2], axis=0), axis=1) / dt
    at_speed = tick_times > full_speed_s
    assert abs(np.median(speed[at_speed[1:]]) - 0.4) < 0.01  # really 0.4 m/s
    assert error[at_speed].mean() <= 0.002
    assert error.max() <= 0.005
    assert np.abs(result.measured_poses[:, 3]).max() < 0.01  # yaw held at 0
